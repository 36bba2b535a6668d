//! What a run certifies, and what it says when it does not: a robot whose support SOCPs once all failed now certifies every pose; a
//! robot with no certified pose and a grid with no reachable pose exit 1 and say so.

use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::DVector;
use paratol::kin::{forward_kinematics, Data};
use paratol::linear::{linear_model, Layout};
use paratol::model::load;
use paratol::problem::{self, ErrorPart, SourceSet};
use paratol::solve::{max_norm, BoundStatus, SolveSettings};
use paratol::sweep::{assemble_grid, Grid};

mod common;

/// The vendored third-party robots: see `common::third_party`.
fn shared() -> PathBuf {
    common::third_party("")
}

fn project(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// Gepetto's 5bar_linkage_iso6d: the six passive motions absorb every closure direction,
/// so after their elimination nothing of the weld is left but rounding. Every pose of the
/// 3 × 3 grid certifies (it ended `not_converged` with LB = −∞ when those rounding rows
/// were kept as equalities), and each worst case meets the unreduced closures and its
/// clearance sets: the dropped rows constrained nothing.
#[test]
fn iso6d_five_bar_certifies_every_pose() {
    let dir = shared();
    let urdf = dir.join("gepetto/5bar_linkage_iso6d/robot.urdf");
    let model = load(
        &project("tests/third_party/5bar_linkage_iso6d.yaml"),
        Some(&urdf),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let grid = Grid::new(&model).expect("the grid fits");
    let layout = Layout::new(&model);
    let mut data = Data::new(&model);
    let assemblies = assemble_grid(&model, &grid);
    assert_eq!(assemblies.len(), 9);
    let settings = SolveSettings::default();
    for a in &assemblies {
        let a = a
            .as_ref()
            .filter(|a| a.converged)
            .expect("every pose assembles");
        forward_kinematics(&model, &mut data, &a.q);
        let lin = linear_model(&model, &data, &layout);
        for (part, gap) in [
            (ErrorPart::Orientation, model.gaps.orientation),
            (ErrorPart::Position, model.gaps.position),
        ] {
            let me = problem::max_error(&model, &layout, &lin, SourceSet::All, part, None);
            let b = max_norm(&me.problem, gap, me.symmetric, &settings).expect("solves");
            assert_eq!(b.status, BoundStatus::Certified, "{part:?}: {b:?}");
            assert!(
                b.lb.is_finite() && b.lb > 0.0 && b.ub - b.lb <= gap,
                "{part:?}: {b:?}"
            );
            // The full state of the worst case: every closure row of the linear model holds.
            let full = DVector::from_vec(me.complete(&b.x_at_lb));
            let c = lin.closure.select_columns(me.all.layout_col.iter());
            let terms: f64 = c
                .abs()
                .column_iter()
                .zip(full.iter())
                .map(|(c, x)| c.sum() * x.abs())
                .sum();
            let residual = (&c * &full).amax();
            assert!(
                residual <= 1e-9 * terms,
                "{part:?}: closure residual {residual:e} of {terms:e}"
            );
            // And it attains LB.
            let g = lin.platform.select_columns(me.all.layout_col.iter());
            let r0 = if part == ErrorPart::Orientation { 0 } else { 3 };
            let v = (&g * &full).rows(r0, 3).norm();
            assert!(
                (v - b.lb).abs() <= 1e-9 * b.lb,
                "{part:?}: |G x| {v:e} against LB {:e}",
                b.lb
            );
        }
    }
}

fn analyze(fixture: &str) -> (i32, String, serde_json::Value) {
    let out_dir = tempfile::tempdir().expect("temporary folder");
    let out = Command::new(env!("CARGO_BIN_EXE_paratol"))
        .arg("analyze")
        .arg(project(&format!("tests/fixtures/{fixture}")))
        .args(["--no-plots", "--out"])
        .arg(out_dir.path())
        .output()
        .expect("paratol runs");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let summary = std::fs::read_to_string(out_dir.path().join("summary.json")).expect("summary");
    let json: serde_json::Value = serde_json::from_str(&summary).expect("summary.json parses");
    (out.status.code().unwrap_or(-1), text, json)
}

/// A passive elbow in no loop: the tip moves freely, every pose is singular. The summary
/// line and summary.json say nothing is certified, and the run exits 1.
#[test]
fn a_robot_with_no_certified_pose_exits_1_and_says_so() {
    let (code, text, json) = analyze("serial_free_elbow.yaml");
    assert_eq!(code, 1, "{text}");
    assert!(
        text.contains("NOT CERTIFIED: 3 of 3 reachable poses"),
        "{text}"
    );
    assert_eq!(json["certified"], 0);
    assert_eq!(json["not_certified"], 3);
    assert_eq!(json["all_certified"], false);
}

/// No reachable pose: no maximum is NaN (they are null), and the run exits 1.
#[test]
fn an_unreachable_grid_exits_1_without_nan() {
    let (code, text, json) = analyze("serial_out_of_reach.yaml");
    assert_eq!(code, 1, "{text}");
    assert!(
        text.contains("NOT CERTIFIED: no pose is reachable"),
        "{text}"
    );
    assert!(!text.to_lowercase().contains("nan"), "{text}");
    assert!(json["max_energy_J"].is_null() && json["max_position_error_ub_m"].is_null());
    assert_eq!(json["reachable"], 0);
    assert_eq!(json["all_certified"], false);
}

/// A certified robot exits 0 and counts every pose.
#[test]
fn a_certified_run_exits_0() {
    let (code, text, json) = analyze("serial_two_radial.yaml");
    assert_eq!(code, 0, "{text}");
    assert_eq!(json["certified"], 3);
    assert_eq!(json["all_certified"], true);
}
