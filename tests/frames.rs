//! `check --frames` against closed forms, and small user-facing behaviours through the
//! binary: idle actuated joints, `<mimic>`, URDF line
//! numbers, `--json` on error, grid values without float noise.

use std::path::Path;
use std::process::Output;

use serde_json::Value;

mod common;
use common::{run, text};

fn revolute(name: &str, parent: &str, child: &str, xyz: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
    <origin xyz="{xyz}"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="0" velocity="0"/></joint>
"#
    )
}

/// A planar five-bar (joints ∥ z): legs from (∓0.1, 0, 0), 0.2 m up, tips `t1` and
/// `t2` at (0, 0.3, 0) at q = 0 — assembled as given. `t2` is turned by 0.5 rad
/// about z; `extra` is appended inside <robot>.
fn five_bar(extra: &str) -> String {
    format!(
        r#"<robot name="fb">
<link name="base"/><link name="a1"/><link name="a2"/><link name="b1"/><link name="b2"/>
<link name="t1"/><link name="t2"/><link name="arm"/>
{}{}{}{}{}<joint name="fa" type="fixed"><parent link="a2"/><child link="t1"/><origin xyz="0.1 0.1 0"/></joint>
<joint name="fb" type="fixed"><parent link="b2"/><child link="t2"/><origin xyz="-0.1 0.1 0" rpy="0 0 0.5"/></joint>
{extra}</robot>
"#,
        revolute("ja1", "base", "a1", "-0.1 0 0"),
        revolute("ja2", "a1", "a2", "0 0.2 0"),
        revolute("jb1", "base", "b1", "0.1 0 0"),
        revolute("jb2", "b1", "b2", "0 0.2 0"),
        revolute("p3", "base", "arm", "0 -0.5 0"),
    )
}

const SIDECAR: &str = "robot: fb.urdf\nplatform: t1\nclosures: [{a: t1, b: t2, type: point}]\n\
                       actuated: [ja1, jb1]\n";

fn setup(urdf: &str, sidecar: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("fb.urdf"), urdf).expect("write");
    std::fs::write(dir.path().join("fb.yaml"), sidecar).expect("write");
    dir
}

fn json(out: &Output) -> Value {
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("not JSON ({e}): {}", text(&out.stdout)))
}

fn close(a: &Value, b: f64) {
    let a = a.as_f64().unwrap_or_else(|| panic!("{a} is not a number"));
    assert!((a - b).abs() < 1e-12, "{a} vs {b}");
}

#[test]
fn frames_give_the_closed_form_poses_and_the_mismatch() {
    let dir = setup(&five_bar(""), SIDECAR);
    let out = run(dir.path(), &["check", "fb.yaml", "--frames", "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let v = json(&out);
    assert_eq!(v["assembled"], true);
    let p = &v["platform"];
    assert_eq!(p["name"], "t1");
    for (k, x) in [0.0, 0.3, 0.0].iter().enumerate() {
        close(&p["position_m"][k], *x);
    }
    let c = &v["closures"][0];
    assert_eq!(
        (c["type"].as_str(), c["constrained"].as_bool()),
        (Some("point"), Some(false))
    );
    assert_eq!(c["b"]["name"], "t2");
    // t2 = Rz(0.5): yaw 0.5, R = [[cos, −sin, 0], [sin, cos, 0], [0, 0, 1]].
    close(&c["b"]["rpy_rad"][2], 0.5);
    close(&c["b"]["rotation"][0][1], -(0.5f64).sin());
    close(&c["b"]["rotation"][1][0], (0.5f64).sin());
    close(&c["b"]["rotation"][2][2], 1.0);
    close(&c["angle_rad"], 0.5);
    close(&c["distance_m"], 0.0);
    // Names restrict the report: a joint is its child link's frame, b2 at (0.1, 0.2, 0).
    let out = run(
        dir.path(),
        &["check", "fb.yaml", "--frames", "jb2", "--json"],
    );
    let v = json(&out);
    assert!(v["platform"].is_null() && v["closures"].as_array().unwrap().is_empty());
    assert_eq!(v["frames"][0]["link"], "b2");
    for (k, x) in [0.1, 0.2, 0.0].iter().enumerate() {
        close(&v["frames"][0]["position_m"][k], *x);
    }
    // The text names the same numbers in mm.
    let out = run(dir.path(), &["check", "fb.yaml", "--frames", "t1~t2"]);
    let t = text(&out.stdout);
    assert!(
        t.contains("closure `t1~t2` (point)") && t.contains("y 300.000000"),
        "{t}"
    );
    assert!(!t.contains("platform"), "{t}");
    // An unknown name: exit 2, named, with a suggestion; --json gives an error object.
    let out = run(
        dir.path(),
        &["check", "fb.yaml", "--frames", "jb3", "--json"],
    );
    assert_eq!(out.status.code(), Some(2));
    let v = json(&out);
    let e = v["error"].as_str().unwrap_or("");
    assert!(e.contains("`jb3`") && e.contains("did you mean"), "{e}");
}

#[test]
fn frames_are_printed_where_the_solve_stopped_when_closures_do_not_meet() {
    // t2 lifted 50 mm out of the plane of motion: no configuration closes it.
    let dir = setup(
        &five_bar("").replace("-0.1 0.1 0\"", "-0.1 0.1 0.05\""),
        SIDECAR,
    );
    let out = run(dir.path(), &["check", "fb.yaml", "--frames", "--json"]);
    assert_eq!(out.status.code(), Some(2));
    // Two objects: the frames, then the error; the first says it is not assembled.
    let s = text(&out.stdout);
    let first: Value = serde_json::Deserializer::from_str(&s)
        .into_iter::<Value>()
        .next()
        .expect("an object")
        .expect("JSON");
    assert_eq!(first["assembled"], false);
    close(&first["closures"][0]["offset_m"][2], 0.05);
    let err = text(&out.stderr);
    assert!(
        err.contains("closure `t1~t2` (point): residual 5.000e-2 m"),
        "{err}"
    );
}

#[test]
fn an_idle_actuated_joint_fails_check_by_name() {
    // `p3` turns an arm that no closure and not the platform reaches.
    let dir = setup(
        &five_bar(""),
        &SIDECAR.replace("[ja1, jb1]", "[ja1, jb1, p3]"),
    );
    let out = run(dir.path(), &["check", "fb.yaml"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));
    assert!(
        text(&out.stdout).contains("`p3` idle"),
        "{}",
        text(&out.stdout)
    );
    let v = json(&run(dir.path(), &["check", "fb.yaml", "--json"]));
    assert_eq!(v["initial_pose"]["idle_actuated"][0], "p3");
    // The same file without p3 passes.
    let dir = setup(&five_bar(""), SIDECAR);
    assert_eq!(
        run(dir.path(), &["check", "fb.yaml"]).status.code(),
        Some(0)
    );
}

#[test]
fn mimic_is_a_coupling_and_urdf_errors_have_a_line() {
    let mimic = five_bar("").replace(
        "<axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" effort=\"0\" velocity=\"0\"/></joint>\n<joint name=\"fa\"",
        "<axis xyz=\"0 0 1\"/><mimic joint=\"ja1\" multiplier=\"2\"/></joint>\n<joint name=\"fa\"",
    );
    assert_ne!(mimic, five_bar(""), "the replacement applies");
    let dir = setup(&mimic, SIDECAR);
    let out = run(dir.path(), &["check", "fb.yaml"]);
    let t = text(&out.stdout);
    // The mimic is a coupling of the model (a loop `mimic:p3`), not a warning.
    assert!(
        t.contains("`mimic:p3`") && !t.contains("not modelled"),
        "{t}"
    );
    // A tag left open on line 3: the message and the JSON object give the line.
    let broken = five_bar("").replacen("<link name=\"t1\"/>", "<link name=\"t1\">", 1);
    let dir = setup(&broken, SIDECAR);
    let out = run(dir.path(), &["check", "fb.yaml", "--json"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("fb.urdf: line 3"),
        "{}",
        text(&out.stderr)
    );
    let v = json(&out);
    assert_eq!(v["line"], 3, "{v}");
    assert!(v["file"].as_str().unwrap_or("").ends_with("fb.urdf"), "{v}");
    // A sidecar typo: file and line of the sidecar.
    let dir = setup(&five_bar(""), &format!("{SIDECAR}workspce: {{}}\n"));
    let v = json(&run(dir.path(), &["check", "fb.yaml", "--json"]));
    assert_eq!(v["line"], 5, "{v}");
    assert!(
        v["error"].as_str().unwrap_or("").contains("workspace"),
        "{v}"
    );
}

#[test]
fn grid_values_are_the_decimal_values_written() {
    let sidecar = format!(
        "{SIDECAR}workspace:\n  prescribe:\n    x: {{from: -30 mm, to: 30 mm, step: 10 mm}}\n    \
         y: {{from: 0.25 m, to: 0.35 m, step: 0.01 m}}\n    z: {{from: -62.036 mm, to: -58.036 mm, step: 1 mm}}\n"
    );
    let urdf = five_bar("");
    let m = paratol::model::load_from_str(
        &sidecar,
        Path::new("fb.yaml"),
        Some((&urdf, Path::new("fb.urdf"))),
    )
    .expect("loads");
    let printed: Vec<Vec<String>> = m
        .workspace
        .axes
        .iter()
        .map(|a| match a {
            paratol::model::GridAxis::Platform(_, v) | paratol::model::GridAxis::Actuator(_, v) => {
                v.iter().map(|x| x.to_string()).collect()
            }
        })
        .collect();
    assert_eq!(
        printed[0],
        ["-0.03", "-0.02", "-0.01", "0", "0.01", "0.02", "0.03"]
    );
    let y: Vec<&str> = printed[1].iter().map(String::as_str).collect();
    assert_eq!(
        y,
        ["0.25", "0.26", "0.27", "0.28", "0.29", "0.3", "0.31", "0.32", "0.33", "0.34", "0.35"]
    );
    // The unit conversion adds noise of its own: −58.036 mm = −0.058036000000000004 m.
    assert_eq!(
        printed[2],
        [
            "-0.062036",
            "-0.061036",
            "-0.060036",
            "-0.059036",
            "-0.058036"
        ]
    );
    assert_eq!((-58.036f64 * 1e-3).to_string(), "-0.058036000000000004");
    // Computed naively as from + k·step, both axes carry noise (the finding):
    // −0.03 + 1·0.01 = −0.019999999999999997, 0.25 + 9·0.01 = 0.33999999999999997.
    assert_eq!((-0.03f64 + 0.01).to_string(), "-0.019999999999999997");
    assert_eq!((0.25f64 + 9.0 * 0.01).to_string(), "0.33999999999999997");
}

#[test]
fn prismatic_joint_values_are_printed_in_metres() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(
        dir.path().join("pr.urdf"),
        r#"<robot name="pr"><link name="base"/><link name="slider"/>
<joint name="p" type="prismatic"><parent link="base"/><child link="slider"/><axis xyz="1 0 0"/>
<limit lower="-1" upper="1" effort="0" velocity="0"/></joint></robot>"#,
    )
    .expect("write");
    std::fs::write(
        dir.path().join("pr.yaml"),
        "robot: pr.urdf\nplatform: slider\nactuated: [p]\njoints:\n  p: {clearance: {radial_rotation: 0 rad, \
         axial_rotation: 0 rad, radial_translation: 10 um, axial_translation: 0 um}}\n\
         workspace:\n  actuators: {p: {from: 0 mm, to: 20 mm, step: 10 mm}}\n",
    )
    .expect("write");
    let out = run(dir.path(), &["analyze", "pr.yaml", "--at", "p=10mm"]);
    let t = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{t}{}", text(&out.stderr));
    assert!(t.contains("p = 0.010000 m"), "{t}");
    assert!(!t.contains("p = 0.010000 rad"), "{t}");
}
