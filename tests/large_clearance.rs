//! Clearances far beyond the robot's scale, and a status defect they once exposed: a set
//! that is known to be non-empty is never called `infeasible`, and its lower bound is
//! finite.

use std::path::{Path, PathBuf};

use paratol::kin::{forward_kinematics, Data};
use paratol::linear::{linear_model, Layout};
use paratol::model::Clearance;
use paratol::model::{load, Model};
use paratol::problem::{self, ErrorPart, SourceSet};
use paratol::solve::bnb::FEASIBLE_TOL;
use paratol::solve::{max_norm, BoundStatus, SolveSettings};
use paratol::sweep::PoseStatus;
use paratol::sweep::{analyse_pose, assemble_grid, Grid, PoseAnalysis, PoseSettings};

fn project(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// tolerances/five_bar.yaml with `from` replaced by `to` (which must occur), written into
/// `dir` with the robot's absolute path, and loaded.
fn five_bar_with(dir: &Path, from: &str, to: &str) -> Model {
    let text = std::fs::read_to_string(project("tolerances/five_bar.yaml")).expect("reads");
    assert!(text.contains(from), "{from:?} not in five_bar.yaml");
    let urdf = project("robots/five_bar.urdf");
    let text = text.replace(from, to).replace(
        "robot: ../robots/five_bar.urdf",
        &format!("robot: {}", urdf.display()),
    );
    let path = dir.join("five_bar_large.yaml");
    std::fs::write(&path, text).expect("writes");
    load(&path, None).unwrap_or_else(|e| panic!("{e}"))
}

/// The grid pose (0, 400 mm), where the URDF is assembled: its kinematics.
fn centre(model: &Model) -> Data {
    let grid = Grid::new(model).expect("the grid fits");
    let assemblies = assemble_grid(model, &grid);
    let k = grid
        .poses
        .iter()
        .position(|p| p.coords[0].abs() < 1e-12 && (p.coords[1] - 0.4).abs() < 1e-12)
        .expect("the grid holds (0, 400 mm)");
    let a = assemblies[k]
        .as_ref()
        .filter(|a| a.converged)
        .expect("assembles");
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &a.q);
    data
}

const RADIAL: &str = "radial_rotation: 1e-3 rad, axial_rotation: 10 rad,";
const RADIAL_6283: &str = "radial_rotation: 6283 rad, axial_rotation: 10 rad,";

/// Every analysis of the centre pose for one source set.
fn analyse(model: &Model, set: SourceSet) -> PoseAnalysis {
    let data = centre(model);
    let graph = paratol::graph::build(model);
    analyse_pose(
        model,
        &graph,
        &Layout::new(model),
        &data,
        &PoseSettings::new(set),
    )
    .expect("analyses")
}

fn report(a: &PoseAnalysis) -> String {
    format!(
        "t* {} ({}), E* {} ({}), orientation [{}, {}] {}, position [{}, {}] {}",
        a.assembly_margin,
        a.assembly_status,
        a.energy,
        a.energy_status,
        a.orientation.lb,
        a.orientation.ub,
        a.orientation.status,
        a.position.lb,
        a.position.ub,
        a.position.status
    )
}

/// Both bounds of `a`: never `infeasible`, LB finite (a feasible point is known: the
/// origin for clearances only, the energy state outside the assembly zone), LB ≤ UB
/// (to the feasibility tolerance of the point that sets LB), and
/// `certified` only within the gap.
fn assert_honest(model: &Model, a: &PoseAnalysis) {
    let what = report(a);
    assert_ne!(a.status(), PoseStatus::Infeasible, "{what}");
    for (b, gap) in [
        (&a.orientation, model.gaps.orientation),
        (&a.position, model.gaps.position),
    ] {
        assert!(
            matches!(
                b.status,
                BoundStatus::Certified | BoundStatus::NotConverged(_)
            ),
            "{what}"
        );
        // LB is the norm at a point that meets the constraints to FEASIBLE_TOL
        // (relative), so it may pass the rigorous UB by that much, never more.
        let slack = FEASIBLE_TOL * b.ub.abs();
        assert!(
            b.lb.is_finite() && b.lb >= 0.0 && b.lb <= b.ub + slack,
            "{what}"
        );
        if b.status.is_certified() {
            assert!(b.ub - b.lb <= gap, "{what}");
        }
    }
}

/// A radial-rotation clearance of 6283 rad (2000π, accepted by the loader) on both
/// passive joints. Clearances only: the set holds the origin; it ended `infeasible` with
/// NaN bounds when a `PrimalInfeasible` support SOCP was taken as a proof, and now
/// certifies. The image of the set reaches at least one joint's clearance.
#[test]
fn huge_rotation_clearance_certifies_with_clearances_only() {
    let dir = tempfile::tempdir().expect("temp dir");
    let model = five_bar_with(dir.path(), RADIAL, RADIAL_6283);
    let a = analyse(&model, SourceSet::Clearances);
    assert_honest(&model, &a);
    assert_eq!(a.status(), PoseStatus::Certified, "{}", report(&a));
    // LB is the value a point moved into the set proves, less its rounding margin.
    assert!(a.orientation.lb >= 6283.0 * (1.0 - 1e-13), "{}", report(&a));
}

/// The same robot with every source: the assembly solve ends `AlmostSolved` at
/// t* = 3.8e-7 with its closures violated by 100 %; taken as "assembles", it left a rigid
/// max-error set that is empty (proven below), hence `infeasible`. The pose's in-plane
/// errors still need t* = 1.3 (the radial rotations move the tip out of the plane only):
/// it does not assemble, and the bounds hold the energy state, LB finite.
#[test]
fn huge_rotation_clearance_with_every_source_is_not_called_infeasible() {
    let dir = tempfile::tempdir().expect("temp dir");
    let model = five_bar_with(dir.path(), RADIAL, RADIAL_6283);
    let a = analyse(&model, SourceSet::All);
    assert!(!a.assembles, "{}", report(&a));
    assert!(a.held.is_some(), "{}", report(&a));
    assert_honest(&model, &a);
}

/// The rigid max-error set of that pose (no elastic state) is empty, and that is still
/// said: `infeasible` rests on a Farkas certificate checked by weak duality.
#[test]
fn an_empty_set_is_still_proven_infeasible() {
    let dir = tempfile::tempdir().expect("temp dir");
    let model = five_bar_with(dir.path(), RADIAL, RADIAL_6283);
    let data = centre(&model);
    let layout = Layout::new(&model);
    let lin = linear_model(&model, &data, &layout);
    for part in [ErrorPart::Orientation, ErrorPart::Position] {
        let me = problem::max_error(&model, &layout, &lin, SourceSet::All, part, None);
        let b =
            max_norm(&me.problem, 1e-6, me.symmetric, &SolveSettings::default()).expect("solves");
        assert_eq!(b.status, BoundStatus::Infeasible, "{part:?}: {b:?}");
    }
}

/// A radial-translation clearance of 1e12 m (beyond the loader's limit, set on the
/// model: the library must tell the truth on any data). It ended `not_converged` with
/// LB = −∞; LB is now finite for both source sets, and nothing is called infeasible.
#[test]
fn huge_translation_clearance_keeps_a_finite_lower_bound() {
    let mut model =
        load(&project("tolerances/five_bar.yaml"), None).unwrap_or_else(|e| panic!("{e}"));
    for c in model.clearance.iter_mut().flatten() {
        if let Clearance::Axisymmetric {
            radial_translation, ..
        } = c
        {
            *radial_translation = 1e12;
        }
    }
    for set in [SourceSet::All, SourceSet::Clearances] {
        assert_honest(&model, &analyse(&model, set));
    }
}

/// The unchanged five-bar keeps its figures (tolerances/five_bar.yaml at (0, 400 mm),
/// as before this fix): 1007.778 ≤ max orientation error ≤ 1008.654 µrad, position
/// 206.688 µm, both certified for the energy state.
#[test]
fn ordinary_five_bar_is_unchanged() {
    let model = load(&project("tolerances/five_bar.yaml"), None).unwrap_or_else(|e| panic!("{e}"));
    let a = analyse(&model, SourceSet::All);
    assert_eq!(
        a.status(),
        PoseStatus::CertifiedForEnergyState,
        "{}",
        report(&a)
    );
    assert!(
        (a.assembly_margin - 1.300_373_42).abs() < 1e-6,
        "{}",
        report(&a)
    );
    assert!(
        (a.orientation.lb - 1007.778e-6).abs() < 1e-9,
        "{}",
        report(&a)
    );
    assert!(
        (a.orientation.ub - 1008.654e-6).abs() < 1e-9,
        "{}",
        report(&a)
    );
    assert!((a.position.lb - 206.688e-6).abs() < 1e-9, "{}", report(&a));
}

/// `analyze --at` on the 6283 rad sidecar: exit 1 (not every bound is certified), and
/// the word `infeasible` appears nowhere.
#[test]
fn cli_exits_one_and_never_says_infeasible() {
    let dir = tempfile::tempdir().expect("temp dir");
    five_bar_with(dir.path(), RADIAL, RADIAL_6283);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_paratol"))
        .args(["analyze", "--at", "x=0,y=0.4"])
        .arg(dir.path().join("five_bar_large.yaml"))
        .output()
        .expect("runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(!text.contains("infeasible"), "{text}");
    assert!(text.contains("not_converged"), "{text}");
}
