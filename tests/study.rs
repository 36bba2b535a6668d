//! The tolerance study (`paratol study`): its two scales follow from homogeneity of the
//! linear model, so re-running the analyses at those scales must give back exactly the
//! limits — t* = 1 at the worst pose, the accuracy target at the worst position error —
//! and a scale that did nothing or acted on the wrong tolerance would miss them. Each
//! scale is also bracketed: 1 % below it the property it claims holds at every pose,
//! 1 % above it fails at one, proven by the certified bounds. And t* scales as s/k
//! (geometric errors × s, clearances × k), so the combined run needs s·k, not s.

use std::path::Path;
use std::process::Command;

use paratol::model::{load, Model};
use paratol::problem::SourceSet;
use paratol::sweep::pose::ASSEMBLY_TOLERANCE;
use paratol::sweep::study::{margins, study, INSIDE_LIMIT};
use paratol::sweep::{assemble_grid, sweep_assembled, Grid, PoseSettings};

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
    // t*(s) = s·t*(1): the re-run meets t* = 1 to the solver's tolerance.
    assert!(
        (r.max_margin_at_scale - 1.0).abs() < 1e-6,
        "max t* at the geometric scale = {}",
        r.max_margin_at_scale
    );
    // Just above the scale, the worst pose no longer assembles.
    let assemblies = assemble_grid(&model, &Grid::new(&model).expect("the grid fits"));
    let margins_at = |s: f64, k: f64| -> Vec<f64> {
        margins(&model.with_tolerance_scales(s, k), &assemblies, 2)
            .expect("margins")
            .into_iter()
            .filter_map(|(_, t)| t)
            .collect()
    };
    let max = |t: &[f64]| t.iter().copied().fold(0.0, f64::max);
    let assembling = |t: &[f64]| t.iter().filter(|&&t| t <= 1.0 + ASSEMBLY_TOLERANCE).count();
    let above = margins_at(1.01 * r.geometric_scale, 1.0);
    assert!(
        (max(&above) - 1.01).abs() < 1e-6 && assembling(&above) < r.reachable,
        "max t* at 1.01 × the scale = {}, {} poses assemble",
        max(&above),
        assembling(&above)
    );
    // Just below it, every reachable pose assembles.
    let below = margins_at(0.99 * r.geometric_scale, 1.0);
    assert_eq!(below.len(), r.reachable);
    assert_eq!(
        assembling(&below),
        r.reachable,
        "max t* at 0.99 × the scale = {}",
        max(&below)
    );

    // Both scales as found (s, k): t* = (s/k)·t*(1, 1) = 1/k at the worst pose — the
    // clearances shrink, so the robot assembles nowhere with k < 1. The combined run
    // uses 0.99·s·k and then assembles everywhere, with t* = 0.99 at the worst pose.
    let k = r.clearance_scale;
    let both = margins_at(r.geometric_scale, k);
    assert!(
        (max(&both) * k - 1.0).abs() < 1e-6,
        "max t* with both scales = {}, 1/k = {}",
        max(&both),
        1.0 / k
    );
    assert_eq!(INSIDE_LIMIT, 0.99);
    assert!((r.combined_geometric_scale - 0.99 * r.geometric_scale * k).abs() <= 1e-15);
    assert!(
        (r.combined_max_margin - 0.99).abs() < 1e-6,
        "combined max t* = {}",
        r.combined_max_margin
    );
    assert_eq!(r.combined_assembled, r.reachable, "combined run assembles");

    // Clearances only: every certified interval [LB, UB] holds the true maximum V, and
    // V(k) = k·V(1), so the re-run's UB is k·UB(1) to within the gaps.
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

    // The clearance scale, bracketed with gaps g' = 1e-3 × the target. V(k) ≤ k·UB(1) =
    // target and V(k) ≥ k·LB(1) ≥ target − k·gap. At 0.99 k every certified UB is at most
    // 0.99·target + g' < target; at 1.01 k some certified LB is at least
    // 1.01·(target − k·gap) − g' > target.
    let fine = 1e-3 * target;
    assert!(
        1.01 * k * gap + fine < 0.01 * target,
        "the first run's gap is too coarse"
    );
    let clearances = PoseSettings::new(SourceSet::Clearances);
    let run = |scale: f64| {
        let mut m = model.with_tolerance_scales(1.0, scale);
        m.gaps.position = fine;
        sweep_assembled(&m, &assemblies, &clearances, 2, &|| {}).expect("sweep")
    };
    let position = |sweep: &paratol::sweep::SweepResult| -> Vec<(f64, f64)> {
        sweep
            .records
            .iter()
            .filter_map(|rec| rec.analysis.as_ref())
            .map(|a| (a.position.lb, a.position.ub))
            .collect()
    };
    let below = position(&run(0.99 * k));
    assert_eq!(below.len(), r.reachable);
    let worst_ub = below.iter().map(|b| b.1).fold(0.0, f64::max);
    assert!(
        worst_ub <= target,
        "at 0.99 k the max position UB is {worst_ub:e} > target {target:e}"
    );
    let above = position(&run(1.01 * k));
    let worst_lb = above.iter().map(|b| b.0).fold(0.0, f64::max);
    assert!(
        worst_lb > target,
        "at 1.01 k the max position LB is {worst_lb:e} ≤ target {target:e}"
    );
}

#[test]
fn the_assembly_margin_scales_as_the_geometric_over_the_clearance_scale_at_every_pose() {
    // Assembly: min t s.t. C x = −s·g, ‖x_j‖ ≤ t·k·c_j. (x, t) ↦ (x/s, t·k/s) maps the
    // feasible set at (s, k) onto the one at (1, 1), so t*(s, k) = (s/k)·t*(1, 1). A
    // scale applied to the wrong tolerance, or clearances that did not scale, break it.
    let model = five_bar();
    let assemblies = assemble_grid(&model, &Grid::new(&model).expect("the grid fits"));
    let base = margins(&model, &assemblies, 2).expect("margins");
    assert!(
        base.iter().all(|(_, t)| t.is_some()),
        "every pose reachable"
    );
    for (s, k) in [(0.5, 2.0), (3.0, 0.25), (1.0, 0.1), (0.02, 1.0)] {
        let scaled = margins(&model.with_tolerance_scales(s, k), &assemblies, 2).expect("margins");
        for ((at, t1), (_, t)) in base.iter().zip(&scaled) {
            let (t1, t) = (t1.expect("reachable"), t.expect("reachable"));
            let predicted = s / k * t1;
            assert!(
                (t - predicted).abs() <= 1e-6 * predicted,
                "at {at:?} with (s, k) = ({s}, {k}): t* = {t}, (s/k)·t*(1, 1) = {predicted}"
            );
        }
    }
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
