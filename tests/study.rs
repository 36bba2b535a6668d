//! The tolerance study (`paratol study`): its two scales follow from homogeneity of the
//! linear model, so re-running the analyses at those scales must give back exactly the
//! limits — t* = 1 at the worst pose, the accuracy target at the worst position error —
//! and a scale that did nothing or acted on the wrong tolerance would miss them.

use std::path::Path;
use std::process::Command;

use paratol::model::{load, Model};
use paratol::sweep::study::{margins, study};
use paratol::sweep::{assemble_grid, Grid};

fn five_bar() -> Model {
    let sidecar = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/five_bar.yaml");
    load(&sidecar, None).expect("the five-bar loads")
}

#[test]
fn the_scales_give_back_the_limits_when_the_analyses_rerun() {
    let model = five_bar();
    let gap = model.gaps.position;
    let target = 5e-5;
    let r = study(&model, target, 2).expect("the study runs");
    assert!(r.reachable > 0, "no reachable pose");
    assert!(
        r.max_margin.value > 1.0,
        "the five-bar's geometric errors should not assemble rigidly (t* = {})",
        r.max_margin.value
    );
    assert!((r.geometric_scale * r.max_margin.value - 1.0).abs() < 1e-12);
    // t*(s) = s·t*(1): the re-run meets t* = 1 to the solver's tolerance.
    assert!(
        (r.max_margin_at_scale - 1.0).abs() < 1e-6,
        "max t* at the geometric scale = {}",
        r.max_margin_at_scale
    );
    // Just above the scale, the worst pose no longer assembles.
    let assemblies = assemble_grid(&model, &Grid::new(&model).expect("the grid fits"));
    let above = margins(
        &model.with_tolerance_scales(1.01 * r.geometric_scale, 1.0),
        &assemblies,
        2,
    )
    .expect("margins")
    .into_iter()
    .filter_map(|(_, t)| t)
    .fold(0.0, f64::max);
    assert!(
        (above - 1.01).abs() < 1e-6,
        "max t* at 1.01 × the scale = {above}"
    );

    // Clearances only: every certified interval [LB, UB] holds the true maximum V, and
    // V(k) = k·V(1), so the re-run's UB is k·UB(1) to within the gaps.
    let k = r.clearance_scale;
    assert!((k * r.max_position_error.value - target).abs() < 1e-15);
    // UB(1) ∈ [V, V + gap] and the re-run (gaps × k when k < 1) brackets V(k) = k·V to
    // its own gap, so k·UB(1) and UB(k) are within k·gap of each other, and LB(k) ≤ k·UB(1).
    let predicted = k * r.max_position_error.value;
    assert!(
        r.max_position_error_lb_at_scale <= predicted * (1.0 + 1e-9),
        "LB {:e} at the clearance scale above k·UB(1) = {predicted:e}",
        r.max_position_error_lb_at_scale
    );
    assert!(
        (r.max_position_error_at_scale - predicted).abs() <= k * gap * (1.0 + 1e-9),
        "UB at the clearance scale {:e} against k·UB(1) = {predicted:e}",
        r.max_position_error_at_scale
    );
    let o_gap = model.gaps.orientation;
    let predicted = k * r.max_orientation_error.value;
    assert!(
        (r.max_orientation_error_at_scale - predicted).abs() <= k * o_gap * (1.0 + 1e-9),
        "orientation UB at the clearance scale {:e} against k·UB(1) = {predicted:e}",
        r.max_orientation_error_at_scale
    );
    assert_eq!(r.combined_certified, r.reachable, "combined run certifies");
}

#[test]
fn the_command_writes_study_json_and_rejects_a_bad_target() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sidecar = root.join("tolerances/five_bar.yaml");
    let out = Command::new(env!("CARGO_BIN_EXE_paratol"))
        .args([
            "study",
            sidecar.to_str().expect("utf-8"),
            "--accuracy",
            "50um",
        ])
        .arg("--out")
        .arg(tmp.path())
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("study.json")).expect("study.json written"),
    )
    .expect("study.json is JSON");
    assert!((json["target_position_error_m"].as_f64().expect("target") - 5e-5).abs() < 1e-18);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("clearance scale that meets 50.00 µm"),
        "{stdout}"
    );

    let bad = Command::new(env!("CARGO_BIN_EXE_paratol"))
        .args([
            "study",
            sidecar.to_str().expect("utf-8"),
            "--accuracy",
            "20 parsecs",
        ])
        .arg("--out")
        .arg(tmp.path())
        .output()
        .expect("the binary runs");
    assert!(!bad.status.success());
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert!(
        msg.contains("--accuracy") && msg.contains("20 parsecs"),
        "{msg}"
    );
}
