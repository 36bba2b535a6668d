//! `paratol init` choices (README, "Starting from a bare URDF"): a workspace grid of at
//! most 100 poses with its size stated, `initial:` values to the closure tolerance, and a
//! way forward when frames do not meet at q = 0: the near misses with their distances and
//! `--close A~B`. On the Stewart head of tests/fixtures/stewart_yaw.urdf (6 platform
//! coordinates: a 5-per-axis grid would be 15 625 poses).

use std::path::{Path, PathBuf};

use paratol::init::yaml::{axis_counts, MAX_POSES};

mod common;
use common::{run, text};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

#[test]
fn grids_stay_within_the_default_size() {
    for axes in 0..=6 {
        let c = axis_counts(axes);
        assert_eq!(c.len(), axes);
        assert!(c.iter().product::<usize>() <= MAX_POSES, "{c:?}");
        assert!(c.iter().all(|&n| n == 1 || n == 3 || n == 5), "{c:?}");
    }
    assert_eq!(axis_counts(2), vec![5, 5]);
    assert_eq!(axis_counts(6), vec![3, 3, 3, 3, 1, 1]);
}

#[test]
fn init_on_a_six_dof_head_writes_a_grid_of_at_most_100_poses() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::copy(fixture("stewart_yaw.urdf"), dir.path().join("r.urdf")).expect("copy");
    let out = run(dir.path(), &["init", "r.urdf", "--out", "r.yaml"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let body = std::fs::read_to_string(dir.path().join("r.yaml")).expect("written");
    assert!(body.contains("# 81 poses (3 × 3 × 3 × 3 × 1 × 1"), "{body}");
    let model = paratol::model::load(&dir.path().join("r.yaml"), None).expect("loads");
    let grid = paratol::sweep::Grid::new(&model).expect("grid");
    assert_eq!(grid.poses.len(), 81);
}

#[test]
fn frames_apart_at_zero_are_listed_and_closed_on_request() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    // The platform's balls on a link 1 mm above it: nothing meets at q = 0.
    let urdf = std::fs::read_to_string(fixture("stewart_yaw.urdf")).expect("fixture");
    let open = urdf.replace(
        "<parent link=\"platform\"/><child link=\"platform_ball_",
        "<parent link=\"platform_up\"/><child link=\"platform_ball_",
    );
    let open = open.replace(
        "</robot>",
        "  <link name=\"platform_up\"/>\n  <joint name=\"platform_up_fix\" type=\"fixed\">\n    \
         <parent link=\"platform\"/><child link=\"platform_up\"/>\n    <origin xyz=\"0 0 0.001\" rpy=\"0 0 0\"/>\n  </joint>\n</robot>",
    );
    std::fs::write(dir.path().join("open.urdf"), &open).expect("write");
    let out = run(dir.path(), &["init", "open.urdf", "--out", "a.yaml"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let body = std::fs::read_to_string(dir.path().join("a.yaml")).expect("written");
    let listed: Vec<&str> = body
        .lines()
        .filter(|l| l.starts_with("#   --close "))
        .collect();
    assert_eq!(listed.len(), 5, "{body}");
    for k in 2..=6 {
        let want = format!("#   --close leg{k}_tip~platform_ball_{k}   (1 mm apart)");
        assert!(listed.contains(&want.as_str()), "{want}\n{body}");
    }
    let mut args = vec!["init", "open.urdf", "--out", "b.yaml"];
    let closes: Vec<String> = (2..=6)
        .map(|k| format!("leg{k}_tip~platform_ball_{k}"))
        .collect();
    for c in &closes {
        args.extend(["--close", c.as_str()]);
    }
    let out = run(dir.path(), &args);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let body = std::fs::read_to_string(dir.path().join("b.yaml")).expect("written");
    let check = run(dir.path(), &["check", "b.yaml", "--json"]);
    assert_eq!(
        check.status.code(),
        Some(0),
        "{body}\n{}",
        text(&check.stdout)
    );
    let v: serde_json::Value = serde_json::from_slice(&check.stdout).expect("JSON");
    assert_eq!(v["initial_pose"]["dof"], 7, "{}", v["initial_pose"]);
    // initial: values to the closure tolerance (1 µm, 1.835 µrad on this 0.545 m head: 6
    // decimals in rad).
    let initial = body
        .lines()
        .find(|l| l.trim_start().starts_with("initial:"))
        .expect("initial");
    for v in initial
        .split([',', '{', '}'])
        .filter(|s| s.contains(" rad"))
    {
        let number = v
            .rsplit(':')
            .next()
            .unwrap()
            .trim()
            .trim_end_matches(" rad");
        let decimals = number.split('.').nth(1).map_or(0, str::len);
        assert!(decimals <= 6, "{initial}");
    }
    assert!(
        initial.contains("rad"),
        "the closed loops moved the passive joints: {initial}"
    );
    // A frame that does not exist: exit 2, the name in the message.
    let out = run(
        dir.path(),
        &[
            "init",
            "open.urdf",
            "--out",
            "c.yaml",
            "--close",
            "leg2_tip~nope",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("`nope`"),
        "{}",
        text(&out.stderr)
    );
    assert!(!dir.path().join("c.yaml").exists());
}
