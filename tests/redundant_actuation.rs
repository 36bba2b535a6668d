//! Redundant actuation (docs/tolerance-file.md, `actuated`): a 6-UPS Stewart head on a yaw
//! body has seven motors for six degrees of freedom (tests/fixtures/stewart_yaw.urdf, the
//! count in its header: dof 7, mobility 6, locked 0, 1 redundant actuator). `check` accepts
//! it and counts the redundant actuator; an actuator that moves no end effector is still a
//! failure; `init` proposes an actuated set that `check` accepts, the URDF's motors first.

use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;
use common::{run, text};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// A temporary folder holding the fixture URDF (edited by `edit`) as `robot.urdf` and
/// the fixture tolerance file (edited by `edit_yaml`) as `robot.yaml`.
fn setup(
    edit: impl Fn(String) -> String,
    edit_yaml: impl Fn(String) -> String,
) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let urdf = std::fs::read_to_string(fixture("stewart_yaw.urdf")).expect("fixture");
    let yaml = std::fs::read_to_string(fixture("stewart_yaw.yaml")).expect("fixture");
    std::fs::write(dir.path().join("robot.urdf"), edit(urdf)).expect("write");
    let yaml = yaml.replace("robot: stewart_yaw.urdf", "robot: robot.urdf");
    std::fs::write(dir.path().join("robot.yaml"), edit_yaml(yaml)).expect("write");
    dir
}

fn check_json(dir: &Path, file: &str) -> (Option<i32>, Value) {
    let out = run(dir, &["check", file, "--json"]);
    let v = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", text(&out.stdout)));
    (out.status.code(), v)
}

fn counts(v: &Value) -> [u64; 4] {
    let p = &v["initial_pose"];
    ["dof", "mobility", "locked_mobility", "redundant_actuators"]
        .map(|k| p[k].as_u64().unwrap_or_else(|| panic!("{k}: {p}")))
}

#[test]
fn seven_motors_for_six_dof_pass_check_with_one_redundant() {
    let dir = setup(|u| u, |y| y);
    let (code, v) = check_json(dir.path(), "robot.yaml");
    assert_eq!(code, Some(0), "{v}");
    assert_eq!(counts(&v), [7, 6, 0, 1], "{}", v["initial_pose"]);
    assert_eq!(v["initial_pose"]["idle_actuated"], serde_json::json!([]));
    assert_eq!(v["failures"], serde_json::json!([]));
    let out = run(dir.path(), &["check", "robot.yaml"]);
    let t = text(&out.stdout);
    assert!(
        t.contains("7 actuators for 6 platform degrees of freedom, 1 redundant"),
        "{t}"
    );
    assert!(!t.contains("idle:"), "{t}");
}

#[test]
fn an_actuator_that_moves_no_end_effector_is_still_flagged() {
    // An arm on the body that nothing closes on: its motor turns it and moves nothing else.
    let arm = "  <link name=\"arm\"/>\n  <joint name=\"arm_motor\" type=\"revolute\">\n    \
               <parent link=\"body\"/><child link=\"arm\"/>\n    <origin xyz=\"0.3 0 0\" rpy=\"0 0 0\"/>\n    \
               <axis xyz=\"0 1 0\"/>\n    <limit lower=\"-1\" upper=\"1\" effort=\"0\" velocity=\"0\"/>\n  </joint>\n</robot>";
    let dir = setup(
        |u| u.replace("</robot>", arm),
        |y| y.replace("actuated: [body_yaw,", "actuated: [arm_motor, body_yaw,"),
    );
    let (code, v) = check_json(dir.path(), "robot.yaml");
    assert_eq!(code, Some(1), "{v}");
    assert_eq!(
        v["initial_pose"]["idle_actuated"],
        serde_json::json!(["arm_motor"])
    );
    assert_eq!(v["failures"], serde_json::json!(["idle_actuator"]));
    // The seven others still drive the head, one of them redundantly.
    assert_eq!(counts(&v), [8, 6, 0, 1], "{}", v["initial_pose"]);
    let t = text(&run(dir.path(), &["check", "robot.yaml"]).stdout);
    assert!(
        t.contains("`arm_motor` idle: they move no end effector"),
        "{t}"
    );
}

/// `init` on the URDF, then `check` of what it wrote: (actuated joints, check object).
fn init_then_check(dir: &Path) -> (Vec<String>, Value) {
    let init = run(dir, &["init", "robot.urdf", "--out", "init.yaml"]);
    assert_eq!(init.status.code(), Some(0), "{}", text(&init.stderr));
    let (code, v) = check_json(dir, "init.yaml");
    let body = std::fs::read_to_string(dir.join("init.yaml")).expect("written");
    assert_eq!(code, Some(0), "{body}\n{v}");
    let names = v["actuated"]
        .as_array()
        .expect("actuated")
        .iter()
        .map(|n| n.as_str().expect("a name").to_string())
        .collect();
    (names, v)
}

#[test]
fn init_proposes_the_motors_of_the_transmissions_and_check_accepts_them() {
    let dir = setup(|u| u, |y| y);
    let (names, v) = init_then_check(dir.path());
    let mut expected: Vec<String> = (1..=6).map(|k| format!("leg{k}_p")).collect();
    expected.insert(0, "body_yaw".into());
    assert_eq!(names, expected);
    assert_eq!(counts(&v), [7, 6, 0, 1], "{}", v["initial_pose"]);
}

#[test]
fn init_without_motor_hints_still_locks_the_head() {
    // No transmissions: every single lock of the body yaw or of the platform's own yaw
    // leaves the head free, the other backs it up. The old greedy stopped there with five
    // joints and the head still free to turn (locked mobility 1).
    let strip = |u: String| {
        let mut out = String::new();
        let mut rest = u.as_str();
        while let Some(a) = rest.find("<transmission name=") {
            out.push_str(&rest[..a]);
            let end = rest[a..].find("</transmission>").expect("closed") + a;
            rest = &rest[end + "</transmission>".len()..];
        }
        out.push_str(rest);
        out
    };
    let dir = setup(strip, |y| y);
    let (names, v) = init_then_check(dir.path());
    let p = &v["initial_pose"];
    assert_eq!(
        (p["dof"].as_u64(), p["locked_mobility"].as_u64()),
        (Some(7), Some(0)),
        "{p}"
    );
    assert!(names.len() >= 6, "{names:?}");
    assert_eq!(v["initial_pose"]["idle_actuated"], serde_json::json!([]));
}

#[test]
fn ten_radians_of_play_on_a_motor_are_warned_about() {
    let dir = setup(
        |u| u,
        |y| y.replace("axial_rotation: 20 urad", "axial_rotation: 10 rad"),
    );
    let (code, v) = check_json(dir.path(), "robot.yaml");
    assert_eq!(code, Some(0), "{v}");
    let warnings = v["warnings"].as_array().expect("warnings");
    assert!(
        warnings.iter().any(|w| w
            .as_str()
            .is_some_and(|w| w.contains("`body_yaw` has 10 rad of play"))),
        "{warnings:?}"
    );
    // 20 µrad is a motor's backlash: no warning.
    let dir = setup(|u| u, |y| y);
    let (_, v) = check_json(dir.path(), "robot.yaml");
    assert_eq!(v["warnings"], serde_json::json!([]), "{v}");
}

#[test]
fn small_cli_items_on_the_stewart_head() {
    // `actuated:` takes patterns (the fixture writes "leg?_p"); one matching nothing fails.
    let dir = setup(|u| u, |y| y.replace("\"leg?_p\"", "\"legs?_p\""));
    let out = run(dir.path(), &["check", "robot.yaml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("pattern `legs?_p` matches no moving joint"),
        "{}",
        text(&out.stderr)
    );
    // `--frames` takes names separated by spaces as well as commas.
    let dir = setup(|u| u, |y| y);
    let out = run(
        dir.path(),
        &["check", "robot.yaml", "--frames", "platform", "body"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let t = text(&out.stdout);
    assert!(
        t.contains("frame `body`") && t.contains("platform `platform`"),
        "{t}"
    );
    // `analyze --at` says which requirement made it exit 1.
    let dir = setup(
        |u| u,
        |y| format!("{y}requirements: {{max_position_error: 1 um}}\n"),
    );
    let out = run(dir.path(), &["analyze", "robot.yaml", "--at", "z=400mm"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let t = text(&out.stdout);
    assert!(
        t.contains("requirement max_position_error NOT met at this pose"),
        "{t}"
    );
}
