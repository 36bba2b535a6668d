//! Grids too large to build (once a panic and a silently wrong result), kept as regression
//! tests: grids whose size overflows or would not fit in memory are refused at load with
//! the file, the line of the workspace block and the count (also with `--at`, which does
//! not build the grid); a `base:` with no legs gets a graph instead of an index out of
//! bounds in `check` and `graph`.

use std::path::Path;
use std::process::{Command, Output};

use paratol::model::GridAxis;
use paratol::sweep::grid::{pose_count, MAX_POSES};
use paratol::sweep::Grid;

const BIN: &str = env!("CARGO_BIN_EXE_paratol");

/// A folder with the five-bar URDF and `name.yaml`: its tolerance file with the workspace
/// axes replaced by `axes` (YAML lines under `prescribe:`).
fn case_data(name: &str, axes: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::copy(
        root.join("robots/five_bar.urdf"),
        dir.path().join("five_bar.urdf"),
    )
    .expect("copy the URDF");
    let text = std::fs::read_to_string(root.join("tolerances/five_bar.yaml"))
        .expect("the five-bar tolerance file")
        .replace("../robots/five_bar.urdf", "five_bar.urdf");
    let old = "    x: {from: -50 mm, to: 50 mm, step: 25 mm}\n    y: {from: 350 mm, to: 450 mm, step: 25 mm}\n";
    assert!(text.contains(old), "the five-bar workspace lines");
    std::fs::write(
        dir.path().join(format!("{name}.yaml")),
        text.replace(old, axes),
    )
    .expect("write the tolerance file");
    dir
}

/// `n` values along `key` (1 µm or 1 µrad steps).
fn axis(key: &str, n: usize) -> String {
    let unit = if key == "yaw" { "urad" } else { "um" };
    format!(
        "    {key}: {{from: 0 {unit}, to: {} {unit}, step: 1 {unit}}}\n",
        n - 1
    )
}

/// The line of `prescribe:` in the tolerance file.
fn prescribe_line(dir: &Path, name: &str) -> usize {
    let text = std::fs::read_to_string(dir.join(format!("{name}.yaml"))).unwrap();
    1 + text
        .lines()
        .position(|l| l.trim_start().starts_with("prescribe:"))
        .expect("a prescribe block")
}

fn paratol(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run paratol")
}

/// Exit 2 (not a panic, not an abort), the file, line and count in the message, and no
/// output folder.
fn assert_refused(dir: &Path, name: &str, args: &[&str], count: &str) {
    let file = format!("{name}.yaml");
    let mut all = args.to_vec();
    all.insert(1, &file);
    let r = paratol(dir, &all);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
    let place = format!("error: {file}:{}:", prescribe_line(dir, name));
    assert!(err.starts_with(&place), "{args:?}: {err}");
    assert!(err.contains(count), "{args:?}: {err}");
    assert!(
        err.contains(&format!("more than the limit of {MAX_POSES}")),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(!dir.join("out").exists(), "{args:?}: nothing written");
}

#[test]
fn three_axes_of_a_million_values_are_refused_also_with_at() {
    let axes = axis("x", 1_000_000) + &axis("y", 1_000_000) + &axis("z", 1_000_000);
    let case = case_data("three", &axes);
    let count = "1000000 × 1000000 × 1000000 = 1000000000000000000 poses";
    assert_refused(case.path(), "three", &["analyze", "--out", "out"], count);
    let at = ["analyze", "--at", "x=0,y=0,z=0", "--out", "out"];
    assert_refused(case.path(), "three", &at, count);
    assert_refused(case.path(), "three", &["check"], count);
}

#[test]
fn two_axes_of_a_million_values_are_refused_before_allocating() {
    let case = case_data("two", &(axis("x", 1_000_000) + &axis("y", 1_000_000)));
    let count = "1000000 × 1000000 = 1000000000000 poses";
    assert_refused(case.path(), "two", &["analyze", "--out", "out"], count);
}

#[test]
fn four_axes_whose_pose_count_wraps_are_refused() {
    // 2¹⁹ ⁴ = 2⁷⁶ wraps to 0 in 64 bits: an empty results.csv and exit 1 before the fix.
    let n = 1 << 19;
    let axes = axis("x", n) + &axis("y", n) + &axis("z", n) + &axis("yaw", n);
    let case = case_data("four", &axes);
    let count = "524288 × 524288 × 524288 × 524288 = 7.556e22 poses";
    assert_refused(case.path(), "four", &["analyze", "--out", "out"], count);
}

#[test]
fn the_limit_is_exact_and_checked_without_wrapping() {
    let values = |n: usize| GridAxis::Platform(paratol::model::PlatformCoord::X, vec![0.0; n]);
    assert_eq!(pose_count(&[]), Ok(1));
    assert_eq!(pose_count(&[values(1000), values(1000)]), Ok(MAX_POSES));
    let over = pose_count(&[values(1001), values(1000)]).unwrap_err();
    assert_eq!(over.poses, Some(1_001_000));
    let wraps = pose_count(&vec![values(1 << 16); 4]).unwrap_err();
    assert_eq!(wraps.poses, None, "2⁶⁴ does not fit");
    assert!(wraps.to_string().contains("1.845e19 poses"), "{wraps}");
}

#[test]
fn a_hand_built_model_with_too_large_a_grid_gets_an_error_not_a_panic() {
    let case = case_data("small", &(axis("x", 3) + &axis("y", 3)));
    let mut model =
        paratol::model::load(&case.path().join("small.yaml"), None).expect("the file loads");
    assert_eq!(Grid::new(&model).expect("9 poses").poses.len(), 9);
    let huge = GridAxis::Platform(paratol::model::PlatformCoord::X, vec![0.0; 1 << 20]);
    model.workspace.axes = vec![huge.clone(), huge];
    let e = Grid::new(&model).unwrap_err().to_string();
    assert!(e.contains("1048576 × 1048576 = 1099511627776 poses"), "{e}");
}

/// A base link fixed to the URDF root with nothing below it: the only moving joint hangs
/// from the root, so no leg leaves the base, and one closure welds the arm to the base.
const NO_LEGS_URDF: &str = r#"<?xml version="1.0"?>
<robot name="nolegs">
  <link name="world"/><link name="base"/><link name="arm"/>
  <joint name="fix" type="fixed"><parent link="world"/><child link="base"/></joint>
  <joint name="j1" type="revolute"><parent link="world"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="0" velocity="0"/></joint>
</robot>
"#;

#[test]
fn a_base_with_no_legs_gets_a_graph_in_check_and_graph() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("nolegs.urdf"), NO_LEGS_URDF).unwrap();
    let yaml = "robot: nolegs.urdf\nbase: base\nplatform: arm\nclosures:\n  - {a: arm, b: base, type: weld}\n";
    std::fs::write(dir.path().join("nolegs.yaml"), yaml).unwrap();
    for args in [
        &["graph", "nolegs.yaml"][..],
        &["graph", "nolegs.yaml", "--dot"],
        &["check", "nolegs.yaml"],
        &["check", "nolegs.yaml", "--json"],
    ] {
        let r = paratol(dir.path(), args);
        let (out, err) = (
            String::from_utf8_lossy(&r.stdout),
            String::from_utf8_lossy(&r.stderr),
        );
        assert_eq!(r.status.code(), Some(0), "{args:?}: {err}");
        assert!(out.contains("platform to base"), "{args:?}: {out}");
        assert!(
            !out.contains("leg 1"),
            "{args:?}: no leg is invented: {out}"
        );
    }
    let json = paratol(dir.path(), &["check", "nolegs.yaml", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).expect("JSON");
    assert_eq!(v["legs"], serde_json::json!([]));
    assert_eq!(v["closures"][0]["path_a"], serde_json::json!(["j1"]));
    // The weld on a single revolute: the robot cannot move.
    assert_eq!(v["initial_pose"]["dof"], serde_json::json!(0));
}

#[test]
fn a_closure_from_a_leg_to_the_base_names_that_leg_once() {
    let case = case_data("grounded", &(axis("x", 3) + &axis("y", 3)));
    let path = case.path().join("grounded.yaml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "closures:\n",
        "closures:\n  - {a: distal_1, b: base_link, type: point, name: strut}\n",
    );
    std::fs::write(&path, text).unwrap();
    let r = paratol(case.path(), &["graph", "grounded.yaml"]);
    let out = String::from_utf8_lossy(&r.stdout);
    assert_eq!(
        r.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    // Before: "between leg 1 and leg 1".
    assert!(out.contains("`strut` (point, leg 1 to base)"), "{out}");
}
