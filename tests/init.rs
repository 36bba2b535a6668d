//! `paratol init` on third-party URDFs (tests/data/third_party, SOURCES.md):
//! the written file loads in `check` as written and with its templates
//! uncommented, and its dof / mobility are the ones counted by hand in SOURCES.md.
//! Skips with a message when the folder is absent; fails when `CI` is set.

use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;
use common::{run, text};

/// The vendored third-party robots: see `common::third_party`.
fn third_party() -> PathBuf {
    common::third_party("")
}

/// What a case must give: dof, platform mobility, closure types in file order.
struct Expected {
    urdf: &'static str,
    dof: u64,
    mobility: u64,
    types: &'static [&'static str],
    /// The actuated joints the robot's own sidecar names (`name_mot`), when it has one:
    /// init must propose the same set. Empty: not checked.
    motors: &'static [&'static str],
}

/// init, then check --json; returns the check object and the written text.
fn init_and_check(urdf: &Path, dir: &Path) -> (Value, String) {
    let out_path = dir.join("robot.yaml");
    let args = [
        "init",
        urdf.to_str().unwrap(),
        "--out",
        out_path.to_str().unwrap(),
    ];
    let init = run(dir, &args);
    assert_eq!(init.status.code(), Some(0), "init: {}", text(&init.stderr));
    let body = std::fs::read_to_string(&out_path).expect("init wrote the file");
    let check = run(dir, &["check", "robot.yaml", "--json"]);
    assert_eq!(
        check.status.code(),
        Some(0),
        "check of\n{body}\nstderr: {}",
        text(&check.stderr)
    );
    let v: Value = serde_json::from_slice(&check.stdout).expect("check --json is JSON");
    (v, body)
}

fn check_case(root: &Path, e: &Expected) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let (v, body) = init_and_check(&root.join(e.urdf), dir.path());
    let pose = &v["initial_pose"];
    assert_eq!(pose["dof"], e.dof, "{}: {pose}", e.urdf);
    assert_eq!(pose["mobility"], e.mobility, "{}: {pose}", e.urdf);
    assert_eq!(pose["locked_mobility"], 0, "{}: {pose}", e.urdf);
    let types: Vec<&str> = v["closures"]
        .as_array()
        .expect("closures")
        .iter()
        .map(|c| c["type"].as_str().unwrap_or(""))
        .collect();
    assert_eq!(types, e.types, "{}", e.urdf);
    // The proposed actuators lock the platform and none of them is idle.
    let actuated = v["actuated"].as_array().expect("actuated").len() as u64;
    assert!(actuated >= e.mobility, "{}: {actuated} actuators", e.urdf);
    if !e.motors.is_empty() {
        let mut names: Vec<&str> = v["actuated"]
            .as_array()
            .expect("actuated")
            .iter()
            .filter_map(|a| a.as_str())
            .collect();
        names.sort_unstable();
        assert_eq!(names, e.motors, "{}: the joints named as motors", e.urdf);
    }
    // Every template uncommented still loads.
    let live: String = body
        .lines()
        .map(|l| match l.strip_prefix("    # ") {
            Some(rest)
                if ["clearance:", "stiffness:", "geometric_error:"]
                    .iter()
                    .any(|k| rest.starts_with(k)) =>
            {
                format!("    {rest}\n")
            }
            _ => format!("{l}\n"),
        })
        .collect();
    assert_ne!(live, body, "{}: the file has templates", e.urdf);
    std::fs::write(dir.path().join("live.yaml"), &live).expect("write");
    let out = run(dir.path(), &["check", "live.yaml"]);
    assert_eq!(out.status.code(), Some(0), "{live}\n{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("clearance"),
        "{}",
        text(&out.stdout)
    );
}

#[test]
fn init_files_load_in_check_with_the_counted_mobility() {
    let root = third_party();
    let cases = [
        // 5 revolute joints − 3 point-closure equations = 2 (SOURCES.md); the
        // `closedloop3D_1A/B` names carry `3D`: a point closure.
        Expected {
            urdf: "gepetto_5bar_iso3d.urdf",
            dof: 2,
            mobility: 2,
            types: &["point"],
            motors: &["mot1", "mot2"],
        },
        // 14 revolute − 3 planar loops × 3 = 5 dof: 2 real, 3 idle spins of the
        // welded sphere copies (SOURCES.md); the welds tie only those spins.
        Expected {
            urdf: "gepetto_planar_delta.urdf",
            dof: 5,
            mobility: 2,
            types: &["weld", "weld", "weld"],
            motors: &[],
        },
        Expected {
            urdf: "gepetto/robot_delta/robot.urdf",
            dof: 5,
            mobility: 2,
            types: &["weld", "weld", "weld"],
            motors: &["mot1_rod1", "mot1_rod2"],
        },
        // The URDF+ <constraint> (dropped by urdf-rs) read from the raw XML: link3
        // at 0.3 m meets link2 at 0.2 m. Both base pivots are at the origin and
        // 0.1 + 0.2 = 0.3: the loop is a flat triangle at q = 0, so the first-order
        // count is 3 joints − 1 independent equation = 2 (finite motion: 1).
        Expected {
            urdf: "mit_urdfplus_four_bar.urdf",
            dof: 2,
            mobility: 2,
            types: &["point"],
            motors: &[],
        },
    ];
    for e in &cases {
        check_case(&root, e);
    }
}

#[test]
fn init_names_the_closure_and_platform_and_refuses_to_overwrite() {
    let root = third_party();
    let dir = tempfile::tempdir().expect("a temporary folder");
    let urdf = root.join("mit_urdfplus_four_bar.urdf");
    let (v, body) = init_and_check(&urdf, dir.path());
    assert_eq!(v["closures"][0]["a"], "link3");
    assert_eq!(v["closures"][0]["b"], "link2");
    assert!(
        body.contains("offset_a: {xyz: [300 mm, 0 mm, 0 mm]"),
        "{body}"
    );
    assert!(body.contains("constraint1"), "{body}");
    assert!(body.contains("platform: \"link2\""), "{body}");
    // The flat triangle: the loop closes at q = 0 with no iteration.
    assert_eq!(v["initial_pose"]["iterations"], 0);
    let out_path = dir.path().join("robot.yaml");
    let again = run(
        dir.path(),
        &[
            "init",
            urdf.to_str().unwrap(),
            "--out",
            out_path.to_str().unwrap(),
        ],
    );
    assert_eq!(again.status.code(), Some(2));
    assert!(
        text(&again.stderr).contains("--force"),
        "{}",
        text(&again.stderr)
    );
    assert_eq!(std::fs::read_to_string(&out_path).unwrap(), body);
    let forced = run(
        dir.path(),
        &[
            "init",
            urdf.to_str().unwrap(),
            "--out",
            out_path.to_str().unwrap(),
            "--force",
        ],
    );
    assert_eq!(forced.status.code(), Some(0), "{}", text(&forced.stderr));
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(names.len(), 1, "no temporary file is left");
}

/// A planar five-bar whose two legs end in leaf links at the same point (0, 0.3, 0)
/// at q = 0; `rpy2` orients the second leaf, `names` renames the two leaves.
fn five_bar(rpy2: &str, names: [&str; 2]) -> String {
    let rev = |name: &str, parent: &str, child: &str, xyz: &str| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
            <origin xyz="{xyz}"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="0" velocity="0"/></joint>"#
        )
    };
    format!(
        r#"<robot name="fb"><link name="base"/><link name="a1"/><link name="a2"/><link name="b1"/>
        <link name="b2"/><link name="{t1}"/><link name="{t2}"/>
        {}{}{}{}
        <joint name="fa" type="fixed"><parent link="a2"/><child link="{t1}"/><origin xyz="0.1 0.1 0"/></joint>
        <joint name="fb" type="fixed"><parent link="b2"/><child link="{t2}"/><origin xyz="-0.1 0.1 0" rpy="{rpy2}"/></joint>
        </robot>"#,
        rev("ja1", "base", "a1", "-0.1 0 0"),
        rev("ja2", "a1", "a2", "0 0.2 0"),
        rev("jb1", "base", "b1", "0.1 0 0"),
        rev("jb2", "b1", "b2", "0 0.2 0"),
        t1 = names[0],
        t2 = names[1],
    )
}

fn proposal(urdf: &str) -> paratol::init::Proposal {
    let tree = paratol::model::Tree::from_urdf_str(urdf, Path::new("fb.urdf")).expect("parses");
    paratol::init::propose(tree, urdf)
}

#[test]
fn coincident_leaves_and_closing_names_are_paired_with_the_right_kind() {
    use paratol::init::Detection;
    use paratol::model::ClosureKind;
    // Leaves at one point, orientations 0.5 rad apart: a point closure, the
    // five-bar's 4 joints − 2 planar equations = 2 dof, both motors at the base.
    let p = proposal(&five_bar("0 0 0.5", ["tip1", "tip2"]));
    assert_eq!(p.closures.len(), 1);
    assert_eq!(p.closures[0].kind, ClosureKind::Point);
    assert!(matches!(
        p.closures[0].candidate.detection,
        Detection::Coincident { distance, angle } if distance < 1e-12 && (angle - 0.5).abs() < 1e-9
    ));
    assert_eq!((p.mobility.dof, p.mobility.mobility), (2, Some(2)));
    let names: Vec<&str> = p
        .actuated
        .iter()
        .map(|&j| p.model.tree.joints[j].name.as_str())
        .collect();
    assert_eq!(names, ["ja1", "jb1"]);
    // Same orientation: a weld would freeze the pin between the legs (mobility 2 → 1),
    // so the aligned frames are read as a pin cut: a point closure, dof 2.
    let p = proposal(&five_bar("0 0 0", ["tip1", "tip2"]));
    assert_eq!(p.closures[0].kind, ClosureKind::Point);
    assert_eq!((p.mobility.dof, p.mobility.mobility), (2, Some(2)));
    // With a spin joint under the second tip (Gepetto's half joint), welding ties only
    // that spin: the weld keeps the mobility and is kept; 5 joints − 6 rows, 3 of them
    // redundant in the plane = 2 dof.
    let spun = five_bar("0 0 0", ["tip1", "tip2"]).replace(
        r#"<joint name="fb" type="fixed"><parent link="b2"/><child link="tip2"/>"#,
        r#"<joint name="fb" type="continuous"><axis xyz="0 0 1"/><parent link="b2"/><child link="tip2"/>"#,
    );
    let p = proposal(&spun);
    assert_eq!(p.closures[0].kind, ClosureKind::Weld);
    assert_eq!((p.mobility.dof, p.mobility.mobility), (2, Some(2)));
    assert_eq!(p.mobility.redundant_rows, 3);
    // placo's `closing_<name>_1/_2` is a position constraint: a point closure
    // whatever the orientations, and the names win over the geometry.
    let p = proposal(&five_bar("0 0 0", ["closing_tip_1", "closing_tip_2"]));
    assert_eq!(p.closures.len(), 1);
    assert_eq!(p.closures[0].kind, ClosureKind::Point);
    assert_eq!(p.closures[0].candidate.detection, Detection::Closing);
    assert_eq!(p.closures[0].candidate.a, "closing_tip_1");
    assert_eq!(p.mobility.dof, 2);
    // Leaves 1 mm apart on a 0.32 m robot are not "the same place" (10 µm × 0.32).
    let apart = five_bar("0 0 0", ["tip1", "tip2"]).replace("-0.1 0.1 0\"", "-0.099 0.1 0\"");
    assert!(proposal(&apart).closures.is_empty());
}

#[test]
fn init_on_the_project_five_bar_rebuilds_its_hand_written_sidecar() {
    // tolerances/five_bar.yaml (robots/EXPECTED.md): the tip, on a pin, welded to
    // distal_2_end; 5 joints − 3 independent planar rows = 2 dof, motors mot1 and mot2.
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/five_bar.urdf");
    let dir = tempfile::tempdir().expect("a temporary folder");
    let (v, body) = init_and_check(&urdf, dir.path());
    assert_eq!(v["closures"][0]["a"], "tip");
    assert_eq!(v["closures"][0]["b"], "distal_2_end");
    assert_eq!(v["closures"][0]["type"], "weld");
    assert_eq!(v["platform"], "tip");
    assert_eq!(v["actuated"], serde_json::json!(["mot1", "mot2"]));
    let pose = &v["initial_pose"];
    assert_eq!(
        (pose["dof"].as_u64(), pose["mobility"].as_u64()),
        (Some(2), Some(2))
    );
    assert_eq!(pose["redundant_rows"], 3);
    // The robot: key is relative to the written file and loads from elsewhere too.
    assert!(
        body.contains("robot: \"/") || body.contains("robot: \"."),
        "{body}"
    );
    // The workspace grid is centred on the tip, at (0, 400 mm) per the fixture.
    assert!(body.contains("x: {from: -"), "{body}");
    assert!(
        body.contains("y: {from: 3") && body.contains("to: 4"),
        "{body}"
    );
}
