//! The `paratol` binary run in a temporary folder: `check --json` against the
//! docs/design.md §7 contract and robots/EXPECTED.md, `graph --dot`, `--robot`, and the
//! exit codes (0 success, 2 bad input or usage, with a message naming the file).

use std::path::{Path, PathBuf};
use std::process::Output;

use serde_json::Value;

use paratol::model::Tree;

mod common;
use common::{run, text};

fn project(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// A temporary folder holding copies of `tolerances/` and `robots/` for `files`.
fn workdir(files: &[&str]) -> tempfile::TempDir {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    for f in files {
        let to = tmp.path().join(f);
        std::fs::create_dir_all(to.parent().expect("a parent")).expect("mkdir");
        std::fs::copy(project(f), &to).unwrap_or_else(|e| panic!("copy {f}: {e}"));
    }
    tmp
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap_or_else(|| panic!("{v} is not a list"))
        .iter()
        .map(|s| {
            s.as_str()
                .unwrap_or_else(|| panic!("{s} is not a string"))
                .to_string()
        })
        .collect()
}

const IRSBOT2: [&str; 2] = ["tolerances/irsbot2.yaml", "robots/irsbot2.urdf"];

/// The two tree paths of a closure between links `a` and `b`, shared prefix dropped.
fn paths(tree: &Tree, a: &str, b: &str) -> (Vec<String>, Vec<String>) {
    let chain =
        |l: &str| tree.chain_to(tree.link_index(l).unwrap_or_else(|| panic!("no link {l}")));
    let (ca, cb) = (chain(a), chain(b));
    let common = ca.iter().zip(&cb).take_while(|(x, y)| x == y).count();
    let names = |c: &[usize]| {
        c[common..]
            .iter()
            .map(|&j| tree.joints[j].name.clone())
            .collect()
    };
    (names(&ca), names(&cb))
}

#[test]
fn check_json_has_the_contract_keys_and_the_expected_values() {
    let dir = workdir(&IRSBOT2);
    let out = run(dir.path(), &["check", "tolerances/irsbot2.yaml", "--json"]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", text(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("not JSON ({e}): {}", text(&out.stdout)));
    let tree = Tree::from_file(&project("robots/irsbot2.urdf")).expect("the URDF parses");

    let links = strings(&v["links"]);
    let joints = strings(&v["joints"]);
    assert_eq!(links.len(), 43);
    assert_eq!(joints.len(), 42);
    assert_eq!(
        links,
        tree.links
            .iter()
            .map(|l| l.name.clone())
            .collect::<Vec<_>>()
    );
    assert_eq!(strings(&v["actuated"]), ["leg1_q1", "leg2_q1"]);
    let compliant = strings(&v["compliant"]);
    assert_eq!(compliant.len(), 8);
    assert!(
        compliant
            .iter()
            .all(|j| j.starts_with("leg") && j[4..].starts_with("_outer_")),
        "{compliant:?}"
    );
    let passive = strings(&v["passive"]);
    assert_eq!(passive.len(), 14);
    let moving = tree.joints.iter().filter(|j| j.kind.is_moving()).count();
    assert_eq!(
        moving,
        2 + 8 + passive.len(),
        "every moving joint has exactly one role"
    );
    assert!(passive
        .iter()
        .all(|j| !compliant.contains(j) && !j.ends_with("_q1")));

    let closures = v["closures"].as_array().expect("closures is a list");
    let want = [
        ("leg1_par_cut_a", "leg1_par_cut_b"),
        ("leg1_distal_cut_a", "leg1_distal_cut_b"),
        ("leg2_par_cut_a", "leg2_par_cut_b"),
        ("leg2_distal_cut_a", "leg2_distal_cut_b"),
        ("leg2_platform", "platform"),
    ];
    assert_eq!(closures.len(), want.len());
    for (c, (a, b)) in closures.iter().zip(want) {
        assert_eq!(
            (c["a"].as_str(), c["b"].as_str(), c["type"].as_str()),
            (Some(a), Some(b), Some("weld"))
        );
        let (pa, pb) = paths(&tree, a, b);
        assert_eq!(strings(&c["path_a"]), pa, "path_a of {a}~{b}");
        assert_eq!(strings(&c["path_b"]), pb, "path_b of {a}~{b}");
    }

    let es = &v["error_sources"];
    let counts = ["geometric", "clearance", "flexibility", "elasticity"].map(|k| es[k].as_u64());
    assert_eq!(counts, [Some(12), Some(8), Some(4), Some(8)]);

    let ip = &v["initial_pose"];
    let res_m = ip["closure_residual_m"]
        .as_f64()
        .expect("closure_residual_m");
    let res_rad = ip["closure_residual_rad"]
        .as_f64()
        .expect("closure_residual_rad");
    assert!(
        (0.0..=1e-12).contains(&res_m) && (0.0..=1e-12).contains(&res_rad),
        "{ip}"
    );
    let ints = ["dof", "mobility", "locked_mobility", "redundant_rows"].map(|k| ip[k].as_u64());
    assert_eq!(ints, [Some(2), Some(2), Some(0), Some(8)], "{ip}");
    assert_eq!(strings(&ip["idle_joints"]), Vec::<String>::new());
}

#[test]
fn graph_dot_draws_one_dashed_edge_per_closure() {
    let dir = workdir(&IRSBOT2);
    let out = run(dir.path(), &["graph", "tolerances/irsbot2.yaml", "--dot"]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", text(&out.stderr));
    let dot = text(&out.stdout);
    assert!(
        dot.trim_start().starts_with("digraph") && dot.trim_end().ends_with('}'),
        "{dot}"
    );
    let dashed: Vec<&str> = dot
        .lines()
        .filter(|l| l.contains("->") && l.contains("dashed"))
        .collect();
    let solid = dot
        .lines()
        .filter(|l| l.contains("->") && !l.contains("dashed"))
        .count();
    assert_eq!(solid, 42, "one edge per joint");
    let pairs = [
        ("leg1_par_cut_a", "leg1_par_cut_b"),
        ("leg1_distal_cut_a", "leg1_distal_cut_b"),
        ("leg2_par_cut_a", "leg2_par_cut_b"),
        ("leg2_distal_cut_a", "leg2_distal_cut_b"),
        ("leg2_platform", "platform"),
    ];
    assert_eq!(dashed.len(), pairs.len(), "{dot}");
    for (line, (a, b)) in dashed.iter().zip(pairs) {
        assert!(
            line.trim_start()
                .starts_with(&format!("\"{a}\" -> \"{b}\"")),
            "{line}"
        );
    }
}

fn assert_exit_2_naming(out: &Output, names: &[&str]) {
    let err = text(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "stdout: {}\nstderr: {err}",
        text(&out.stdout)
    );
    for n in names {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
}

#[test]
fn bad_input_and_usage_exit_with_2_and_name_the_file() {
    let dir = workdir(&IRSBOT2);
    let out = run(dir.path(), &["check", "tolerances/missing.yaml"]);
    assert_exit_2_naming(&out, &["tolerances/missing.yaml"]);

    std::fs::write(
        dir.path().join("tolerances/broken.yaml"),
        "robot: ../robots/irsbot2.urdf\nclosures: [\n",
    )
    .expect("write");
    let out = run(dir.path(), &["check", "tolerances/broken.yaml"]);
    assert_exit_2_naming(&out, &["tolerances/broken.yaml:"]);

    let out = run(
        dir.path(),
        &[
            "check",
            "tolerances/irsbot2.yaml",
            "--robot",
            "robots/missing.urdf",
        ],
    );
    assert_exit_2_naming(&out, &["robots/missing.urdf"]);

    for args in [
        &["check"][..],
        &["frobnicate", "x.yaml"],
        &["check", "tolerances/irsbot2.yaml", "--no-such-flag"],
        &[],
    ] {
        let out = run(dir.path(), args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&out.stderr)
        );
        assert!(
            text(&out.stderr).contains("Usage"),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
}

#[test]
fn closure_frames_that_cannot_meet_exit_with_2_and_print_the_residual() {
    // A copy of the five-bar with its (planar) distal pin lifted 50 mm out of the plane of
    // motion: every joint axis is ∥ z, so no configuration closes it and the smallest
    // residual is exactly the 50 mm lift.
    let dir = workdir(&["tolerances/five_bar.yaml", "robots/five_bar.urdf"]);
    let original =
        std::fs::read_to_string(dir.path().join("tolerances/five_bar.yaml")).expect("read");
    let closure = "{a: tip, b: distal_2_end, type: weld}";
    assert!(
        original.contains(closure),
        "the fixture changed: update this test"
    );
    let bogus = original.replace(
        closure,
        "{a: tip, b: distal_2_end, type: weld, offset_a: {xyz: [0, 0, 50 mm]}}",
    );
    std::fs::write(dir.path().join("tolerances/bogus.yaml"), bogus).expect("write");
    let out = run(dir.path(), &["check", "tolerances/bogus.yaml"]);
    assert_exit_2_naming(&out, &["tolerances/bogus.yaml", "residual"]);
    let err = text(&out.stderr);
    let after = &err[err.find("residual").expect("residual") + "residual".len()..];
    let number: String = after
        .trim_start()
        .chars()
        .take_while(|c| !c.is_whitespace())
        .collect();
    let r: f64 = number
        .trim_end_matches(',')
        .parse()
        .unwrap_or_else(|_| panic!("no number after `residual`: {err}"));
    assert!(
        (r - 0.05).abs() <= 1e-4
            && after.trim_start()[number.len()..]
                .trim_start()
                .starts_with('m'),
        "{err}"
    );
}

#[test]
fn robot_option_overrides_the_sidecars_robot() {
    // The sidecar alone, away from its robot: its `robot:` does not resolve.
    let tmp = tempfile::tempdir().expect("a temporary folder");
    std::fs::copy(
        project("tolerances/five_bar.yaml"),
        tmp.path().join("five_bar.yaml"),
    )
    .expect("copy");
    let out = run(tmp.path(), &["check", "five_bar.yaml", "--json"]);
    assert_exit_2_naming(&out, &["five_bar.yaml", "five_bar.urdf"]);

    // A renamed copy of the URDF given with --robot is the one that is read.
    let urdf = std::fs::read_to_string(project("robots/five_bar.urdf")).expect("read");
    let renamed = urdf.replacen(
        "<robot name=\"five_bar\"",
        "<robot name=\"five_bar_copy\"",
        1,
    );
    assert_ne!(
        renamed, urdf,
        "the URDF's robot name changed: update this test"
    );
    std::fs::write(tmp.path().join("other.urdf"), renamed).expect("write");
    let out = run(
        tmp.path(),
        &["check", "five_bar.yaml", "--robot", "other.urdf", "--json"],
    );
    assert_eq!(out.status.code(), Some(0), "stderr: {}", text(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["robot"].as_str(), Some("five_bar_copy"));
    let ip = &v["initial_pose"];
    let ints = ["dof", "mobility", "locked_mobility", "redundant_rows"].map(|k| ip[k].as_u64());
    assert_eq!(ints, [Some(2), Some(2), Some(0), Some(3)], "{ip}");
}
