//! Gazebo loop joints (docs/tolerance-file.md, "Gazebo loop joints"): SDF `<joint>`
//! elements of a URDF's `<gazebo>` blocks become closures, in `init` and through a
//! tolerance file's `closures: [{gazebo: NAME}]`. The Delta of
//! tests/fixtures/delta_gazebo.urdf (count in its header: dof 9, mobility 3, locked 0) and a
//! planar four-bar whose revolute loop joint is written in a turned joint frame.

use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;
use common::{run, text};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn check(dir: &Path, file: &str) -> (Option<i32>, Value) {
    let out = run(dir, &["check", file, "--json"]);
    let v = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}{}", text(&out.stdout), text(&out.stderr)));
    (out.status.code(), v)
}

fn counts(v: &Value) -> (u64, u64, u64) {
    let p = &v["initial_pose"];
    let n = |k: &str| p[k].as_u64().unwrap_or_else(|| panic!("{k}: {p}"));
    (n("dof"), n("mobility"), n("locked_mobility"))
}

#[test]
fn a_delta_closed_by_gazebo_ball_joints_has_the_counted_mobility() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    for f in ["delta_gazebo.urdf", "delta_gazebo.yaml"] {
        std::fs::copy(fixture(f), dir.path().join(f)).expect("copy");
    }
    let (code, v) = check(dir.path(), "delta_gazebo.yaml");
    assert_eq!(code, Some(0), "{v}");
    assert_eq!(counts(&v), (9, 3, 0));
    let closures = v["closures"].as_array().expect("closures");
    assert_eq!(closures.len(), 5);
    assert!(
        closures.iter().all(|c| c["type"] == "point"),
        "{closures:?}"
    );
    assert_eq!(closures[0]["name"], "leg1_rod_b_ball");
    // init finds the five, writes them as `gazebo:` entries, and check agrees.
    let init = run(
        dir.path(),
        &["init", "delta_gazebo.urdf", "--out", "init.yaml"],
    );
    assert_eq!(init.status.code(), Some(0), "{}", text(&init.stderr));
    let body = std::fs::read_to_string(dir.path().join("init.yaml")).expect("written");
    assert_eq!(body.matches("- {gazebo: ").count(), 5, "{body}");
    let (code, v) = check(dir.path(), "init.yaml");
    assert_eq!(code, Some(0), "{body}\n{v}");
    assert_eq!(counts(&v), (9, 3, 0));
}

/// A planar four-bar (A = 0, D = (0.3, 0), crank AB and rocker DC 0.1 m along y, coupler
/// BC 0.3 m along x) whose pin at C is a Gazebo joint of `kind`, its frame on the rocker
/// at C turned by a roll of 90°, so the joint's y axis is the rocker's z.
fn four_bar(kind: &str) -> String {
    let j = |name: &str, parent: &str, child: &str, xyz: &str| {
        format!(
            "<joint name=\"{name}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"{child}\"/>\
             <origin xyz=\"{xyz}\"/><axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint>\n"
        )
    };
    format!(
        "<robot name=\"four_bar\">\n<link name=\"base\"/><link name=\"crank\"/><link name=\"coupler\"/><link name=\"rocker\"/>\n{}{}{}\
         <gazebo>\n  <joint name=\"pin_c\" type=\"{kind}\">\n    <parent>coupler</parent><child>rocker</child>\n    \
         <pose>0 0.1 0 1.5707963267948966 0 0</pose>\n    <axis><xyz>0 1 0</xyz></axis>\n  </joint>\n</gazebo>\n</robot>\n",
        j("crank_motor", "base", "crank", "0 0 0"),
        j("coupler_pin", "crank", "coupler", "0 0.1 0"),
        j("rocker_pin", "base", "rocker", "0.3 0 0"),
    )
}

#[test]
fn a_revolute_gazebo_joint_is_a_revolute_cut_about_its_axis() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("fb.urdf"), four_bar("revolute")).expect("write");
    let yaml = "robot: fb.urdf\nplatform: coupler\nclosures:\n  - {gazebo: pin_c}\nactuated: [crank_motor]\n";
    std::fs::write(dir.path().join("fb.yaml"), yaml).expect("write");
    let (code, v) = check(dir.path(), "fb.yaml");
    assert_eq!(code, Some(0), "{v}");
    // 3 pins, 5 rows of which 2 independent (planar): dof 1, 3 redundant rows.
    assert_eq!(counts(&v), (1, 1, 0));
    assert_eq!(v["initial_pose"]["redundant_rows"], 3);
    assert_eq!(v["closures"][0]["type"], "revolute");
    // Welded (`fixed`), the same place locks the linkage.
    std::fs::write(dir.path().join("fb.urdf"), four_bar("fixed")).expect("write");
    let (_, v) = check(dir.path(), "fb.yaml");
    assert_eq!(v["initial_pose"]["dof"], 0, "{v}");
    // A name that is not there: the error lists the joints that are.
    std::fs::write(dir.path().join("fb.urdf"), four_bar("revolute")).expect("write");
    std::fs::write(dir.path().join("fb.yaml"), yaml.replace("pin_c", "pin_d")).expect("write");
    let out = run(dir.path(), &["check", "fb.yaml"]);
    assert_eq!(out.status.code(), Some(2));
    let e = text(&out.stderr);
    assert!(
        e.contains("fb.yaml:4:") && e.contains("(it has pin_c)"),
        "{e}"
    );
}
