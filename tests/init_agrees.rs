//! `paratol init` and `paratol check` share one characteristic length L
//! (`model::placements::characteristic_length`), one zero rule (`kin::numeric_zero`) and
//! one assembly path (`kin::assemble_initial`, docs/design.md §7): the length `init` writes
//! is the one `check --json` reports for the written file, and every rank `init` decided
//! (dof, platform mobility with the actuators free and locked, idle motions, redundant
//! closure rows, the number of prescribed coordinates) is the one `check` counts on it.

use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;
use common::{run, text};

fn root(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The number after `key` in the header line that holds it (a count, or "n/a").
fn after<'a>(body: &'a str, key: &str) -> &'a str {
    let line = body
        .lines()
        .find(|l| l.starts_with('#') && l.contains(key))
        .unwrap_or_else(|| panic!("no `{key}` in\n{body}"));
    let rest = &line[line.find(key).unwrap() + key.len()..];
    rest.trim_start()
        .split(|c: char| c.is_whitespace() || c == ',' || c == ';')
        .next()
        .unwrap()
}

/// The count before `key` in the header line that holds it.
fn before<'a>(body: &'a str, key: &str) -> &'a str {
    let line = body
        .lines()
        .find(|l| l.starts_with('#') && l.contains(key))
        .unwrap_or_else(|| panic!("no `{key}` in\n{body}"));
    line[..line.find(key).unwrap()]
        .split_whitespace()
        .last()
        .unwrap()
}

fn count(v: &Value) -> String {
    v.as_u64().map_or("n/a".into(), |n| n.to_string())
}

/// init `urdf` into a fresh folder, check the written file; returns the written text and
/// check's JSON.
fn init_then_check(urdf: &Path) -> (String, Value) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let out = dir.path().join("r.yaml");
    let init = run(
        dir.path(),
        &[
            "init",
            urdf.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(init.status.code(), Some(0), "init: {}", text(&init.stderr));
    let body = std::fs::read_to_string(&out).expect("written");
    let check = run(dir.path(), &["check", "r.yaml", "--json"]);
    let v: Value = serde_json::from_slice(&check.stdout)
        .unwrap_or_else(|_| panic!("check --json of\n{body}\n{}", text(&check.stderr)));
    (body, v)
}

fn agrees(rel: &str) -> f64 {
    let (body, v) = init_then_check(&root(rel));
    let pose = &v["initial_pose"];
    assert!(v["error"].is_null(), "{rel}: {v}");
    // The written length (mm, three decimals) is check's L to its printed precision: init
    // measures the robot at the `initial:` values as written (rounded to the closure
    // tolerance), which is where check measures it.
    let written: f64 = after(&body, "# Characteristic length").parse().unwrap();
    let checked = pose["characteristic_length_m"].as_f64().expect("L") * 1e3;
    assert!(
        (written - checked).abs() <= 5e-4 + 1e-12 * checked,
        "{rel}: init writes L = {written} mm, check reports {checked} mm"
    );
    // The ranks, as init's header states them and as check counts them on the file.
    assert_eq!(
        after(&body, "Mobility there: dof"),
        count(&pose["dof"]),
        "{rel}: {pose}"
    );
    assert_eq!(
        after(&body, "platform mobility"),
        count(&pose["mobility"]),
        "{rel}: {pose}"
    );
    assert_eq!(
        before(&body, "with the proposed actuators locked"),
        count(&pose["locked_mobility"]),
        "{rel}: {pose}"
    );
    assert_eq!(
        before(&body, "idle motions"),
        count(&pose["idle_dof"]),
        "{rel}: {pose}"
    );
    assert_eq!(
        before(&body, "redundant closure rows"),
        count(&pose["redundant_rows"]),
        "{rel}: {pose}"
    );
    // As many prescribed coordinates as check's platform mobility (one platform).
    let prescribed = body
        .lines()
        .skip_while(|l| l.trim() != "prescribe:")
        .skip(1)
        .take_while(|l| l.starts_with("    ") && !l.trim_start().starts_with('#'))
        .count();
    assert_eq!(
        prescribed as u64,
        pose["mobility"].as_u64().unwrap_or(0),
        "{rel}:\n{body}"
    );
    checked
}

/// The proposal's L against the L the loader computes from the rendered file: equal to
/// rounding, not only to the three decimals the header prints.
fn same_length_as_loaded(rel: &str) {
    let urdf = root(rel);
    let text = std::fs::read_to_string(&urdf).expect("the URDF");
    let tree = paratol::model::Tree::from_urdf_str(&text, &urdf).expect("parses");
    let p = paratol::init::propose(tree, &text);
    assert!(p.converged, "{rel}");
    let dir = tempfile::tempdir().expect("a temporary folder");
    let file = dir.path().join("r.yaml");
    let body = paratol::init::yaml::render(&p, urdf.to_str().unwrap(), "r.urdf");
    std::fs::write(&file, &body).expect("write");
    let model = paratol::model::load(&file, None).expect("the written file loads");
    assert!(
        (p.length - model.length).abs() <= 1e-12 * model.length,
        "{rel}: proposal L = {} m, loaded L = {} m",
        p.length,
        model.length
    );
    assert_eq!(p.model.closure_tolerance, model.closure_tolerance, "{rel}");
}

#[test]
fn init_writes_the_length_and_ranks_that_check_reports() {
    // The bundled robots, a Stewart head, a spherical 3-RRR and two third-party robots
    // (a weld-cut planar delta and a URDF+ four-bar whose closure point is off its link).
    for rel in [
        "robots/five_bar.urdf",
        "robots/delta3.urdf",
        "robots/irsbot2.urdf",
        "tests/fixtures/stewart_yaw.urdf",
        "tests/fixtures/spm_3rrr.urdf",
        "tests/data/third_party/gepetto_planar_delta.urdf",
        "tests/data/third_party/mit_urdfplus_four_bar.urdf",
    ] {
        agrees(rel);
        same_length_as_loaded(rel);
    }
}

#[test]
fn init_on_the_five_bar_writes_the_length_of_its_hand_written_file() {
    // tolerances/five_bar.yaml is assembled at q = 0 with the closure init finds (the tip
    // welded to distal_2_end): both files describe one pose, hence one L.
    let from_init = agrees("robots/five_bar.urdf");
    let out = run(&root(""), &["check", "tolerances/five_bar.yaml", "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let hand = v["initial_pose"]["characteristic_length_m"]
        .as_f64()
        .unwrap()
        * 1e3;
    assert!(
        (from_init - hand).abs() <= 1e-9 * hand,
        "{from_init} mm against {hand} mm"
    );
}
