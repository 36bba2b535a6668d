//! The closed forms of docs/design.md §6 as robots + tolerance files in tests/fixtures:
//! each certified bound contains the closed form and meets the gap.

use std::path::{Path, PathBuf};

use paratol::model::{load, Model};
use paratol::problem::SourceSet;
use paratol::solve::{BoundStatus, NotCertifiedReason};
use paratol::sweep::{sweep, PoseSettings, PoseStatus, SweepResult};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn case_data(name: &str) -> (Model, SweepResult) {
    let model = load(&fixture(name), None).unwrap_or_else(|e| panic!("{name}: {e}"));
    let settings = PoseSettings {
        sources: SourceSet::All,
        solve: Default::default(),
        cache: None,
    };
    let result = sweep(&model, &settings, 1, &|| {}).unwrap();
    (model, result)
}

/// LB ≤ expected ≤ UB and UB − LB ≤ gap.
fn assert_certified(what: &str, lb: f64, ub: f64, expected: f64, gap: f64) {
    assert!(
        lb <= expected * (1.0 + 1e-9) + 1e-15,
        "{what}: LB {lb} above the closed form {expected}"
    );
    assert!(
        ub >= expected * (1.0 - 1e-9) - 1e-15,
        "{what}: UB {ub} below the closed form {expected}"
    );
    assert!(
        ub - lb <= gap * (1.0 + 1e-9),
        "{what}: gap {} above {gap}",
        ub - lb
    );
}

#[test]
fn two_radial_translation_clearances_give_twice_the_clearance() {
    let (model, result) = case_data("serial_two_radial.yaml");
    assert_eq!(result.records.len(), 3);
    for r in &result.records {
        let a = r.analysis.as_ref().expect("reachable");
        assert_certified(
            "position",
            a.position.lb,
            a.position.ub,
            20e-6,
            model.gaps.position,
        );
        assert!(
            a.orientation.ub <= model.gaps.orientation,
            "no rotation clearance: {}",
            a.orientation.ub
        );
        assert!(a.assembly_margin < 1e-9, "t* = {}", a.assembly_margin);
        assert!(a.assembles && a.energy == 0.0);
    }
}

#[test]
fn a_rotation_clearance_at_a_distance_gives_clearance_times_lever() {
    let (model, result) = case_data("serial_lever.yaml");
    for r in &result.records {
        let a = r.analysis.as_ref().expect("reachable");
        assert_certified(
            "position",
            a.position.lb,
            a.position.ub,
            1e-3 * 0.2,
            model.gaps.position,
        );
        assert_certified(
            "orientation",
            a.orientation.lb,
            a.orientation.ub,
            1e-3,
            model.gaps.orientation,
        );
    }
}

#[test]
fn a_symmetric_assembly_that_just_fits_has_margin_one() {
    let (_, result) = case_data("two_pins_just_fit.yaml");
    let a = result.records[0].analysis.as_ref().expect("one pose");
    assert!(
        (a.assembly_margin - 1.0).abs() < 1e-7,
        "t* = {}",
        a.assembly_margin
    );
    assert!(a.assembles);
    assert_eq!(a.energy, 0.0);
}

#[test]
fn two_springs_share_the_gap_as_hookes_law_says() {
    let (_, result) = case_data("two_springs.yaml");
    let a = result.records[0].analysis.as_ref().expect("one pose");
    let (g, ka, kb) = (1e-4, 1e6, 3e6);
    let k = ka * kb / (ka + kb);
    assert_eq!(
        a.assembly_margin,
        f64::INFINITY,
        "no clearance can close a geometric gap"
    );
    assert!(!a.assembles);
    let e = 0.5 * k * g * g;
    assert!(
        (a.energy - e).abs() <= 1e-6 * e,
        "E* = {} expected {e}",
        a.energy
    );
    // Force through the closure along x: k g; side a (slider_a, pushed back by -g k_b/(k_a+k_b))
    // pulls side b back toward it, i.e. the wrench on b points to -x... the sign is what we test.
    let w = a.closure_wrenches[0];
    assert!(
        (w[3].abs() - k * g).abs() <= 1e-6 * k * g,
        "closure force {w}"
    );
    assert!(w[4].abs() < 1e-6 && w[5].abs() < 1e-6 && w.fixed_rows::<3>(0).norm() == 0.0);
    // Geometric error +g on a's joint pushes a's end to +x; the closure pulls b to +x
    // (x_b = g k_a/(k_a+k_b) > 0), so the force on b is +x.
    assert!(w[3] > 0.0, "force on side b must be +x, got {}", w[3]);
    // Platform = slider_a: the closure acts on it with the opposite force.
    assert!(
        (a.platform_wrench[3] + k * g).abs() <= 1e-6 * k * g,
        "platform wrench {}",
        a.platform_wrench
    );
}

/// The value of the named variable in a bound's worst case.
fn worst_value(b: &paratol::sweep::ErrorBound, name: &str) -> f64 {
    let k = b
        .names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no variable {name} in {:?}", b.names));
    b.worst[k]
}

/// Outside the assembly zone the max-error set is the paper's: the elastic state held at
/// the energy solution, every clearance free (tests/fixtures/forced_with_play.yaml). The
/// pad's play is pinned by the closure where the flexures put it and the tool's play
/// ranges freely: the tip's maximum position error is d + δL = 40 µm + 100 µm, its
/// maximum orientation error δ. Holding the tool's play too would miss the 100 µm; a
/// bound over "energy ≤ E*(1 + slack)" would let the flexures give and exceed 140 µm.
///
/// The held state is the numerical energy solution: its bounds are certified for that
/// state (status `certified_for_energy_state`) and the state's own error is proven
/// separately (`Held::state_error`, J). The check here is that status' equivalent of
/// `assert_certified`: the closed form of the computed state lies in [LB, UB] with
/// UB − LB ≤ gap, the exact state lies within the proven error of the computed one, and
/// so the exact 140 µm lies in [LB, UB] widened by that error's effect on the tip.
#[test]
fn a_forced_assembly_frees_every_clearance_around_its_elastic_state() {
    let (model, result) = case_data("forced_with_play.yaml");
    let a = result.records[0].analysis.as_ref().expect("one pose");
    let (g, c, ka, kb, delta, lever) = (1e-4, 2e-5, 1e6, 3e6, 1e-3, 0.1);
    assert!(
        (a.assembly_margin - g / c).abs() < 1e-7 * g / c,
        "t* = {}",
        a.assembly_margin
    );
    let k = ka * kb / (ka + kb);
    let e = 0.5 * k * (g - c) * (g - c);
    assert!(
        (a.energy - e).abs() <= 1e-6 * e,
        "E* = {} expected {e}",
        a.energy
    );
    assert_eq!(a.status(), PoseStatus::CertifiedForEnergyState);
    let held = a.held.as_ref().expect("an elastic state is held");
    let rho = held.state_error;
    let p = &a.position;
    // The exact flexure displacement x_a = −(g − c) k_b/(k_a + k_b) = −60 µm and the
    // computed one: ½ k_a (x_a* − x_a)² ≤ ρ is what the proof claims.
    let xa_exact = -(g - c) * kb / (ka + kb);
    let xa = worst_value(p, "elasticity:spring_a:TZ");
    let reach = (2.0 * rho / ka).sqrt();
    assert!(
        (xa - xa_exact).abs() <= reach,
        "computed x_a {xa:e}, exact {xa_exact:e}: further apart than the proven {reach:e}"
    );
    assert!(
        reach < model.gaps.position,
        "the proven state error {reach:e} m is not small"
    );
    // At the computed state the closed form is d* + δL with d* = g + x_a*.
    let at_state = g + xa + delta * lever;
    assert_certified("position", p.lb, p.ub, at_state, model.gaps.position);
    let exact = g + xa_exact + delta * lever;
    assert!(
        p.lb - reach <= exact && exact <= p.ub + reach,
        "exact {exact:e} outside [{:e}, {:e}] widened by {reach:e}",
        p.lb,
        p.ub
    );
    // The worst case: the pad pinned at the contact −c (to the state's accuracy), the
    // tool tilted about +y by δ, which moves the tip (0.1 m above) along +x, with d — a
    // wrong sign in the tilt or the held displacement would point them apart and give
    // |d − δL| = 60 µm.
    let pad = worst_value(p, "clearance:pad:TX");
    assert!(
        (pad + c).abs() <= 1e-6 * c,
        "pad play in the worst case: {pad}"
    );
    let ry = worst_value(p, "clearance:tool:RY");
    let rx = worst_value(p, "clearance:tool:RX");
    assert!(
        (ry - delta).abs() <= 1e-6 * delta && rx.abs() <= 1e-6 * delta,
        "tool tilt in the worst case: RX {rx}, RY {ry}"
    );
    let o = &a.orientation;
    assert_eq!(o.status, BoundStatus::Certified);
    assert_certified("orientation", o.lb, o.ub, delta, model.gaps.orientation);
}

/// The proven energy-state error holds however loosely the energy is solved: on the forced
/// assembly, solved to 1e-4 … 1e-12, the exact flexure displacement −60 µm always lies
/// within √(2ρ/k_a) of the state returned, and the bound shrinks with the tolerance.
#[test]
fn the_energy_state_error_bounds_the_exact_state_at_any_tolerance() {
    use paratol::kin::{forward_kinematics, Data};
    use paratol::linear::{linear_model, Layout};
    use paratol::solve::{energy_state::state_error, solve, SolveSettings, Status};
    let model = load(&fixture("forced_with_play.yaml"), None).expect("fixture loads");
    let layout = Layout::new(&model);
    let mut data = Data::new(&model);
    let q = paratol::sweep::initial_q(&model);
    forward_kinematics(&model, &mut data, &q);
    let lin = linear_model(&model, &data, &layout);
    let en = paratol::problem::energy(&model, &layout, &lin, SourceSet::All);
    let blocks = paratol::problem::energy::elastic_blocks(&model, &layout, &en.columns);
    let xa_col = en
        .columns
        .names
        .iter()
        .position(|n| n == "elasticity:spring_a:TZ")
        .expect("spring_a's axial elasticity is a variable");
    let (g, c, ka, kb) = (1e-4, 2e-5, 1e6, 3e6);
    let xa_exact = -(g - c) * kb / (ka + kb);
    let mut last = f64::INFINITY;
    for tol in [1e-4, 1e-6, 1e-8, 1e-10, 1e-12] {
        let settings = SolveSettings::with_tolerances(tol, tol).expect("valid");
        let sol = solve(&en.problem, &settings).expect("solves");
        assert!(sol.status == Status::Solved || sol.status == Status::AlmostSolved);
        let (x, rho) = state_error(&en, &blocks, &sol.x, &sol.z, settings.variable_bound)
            .expect("a feasible point is built");
        let reach = (2.0 * rho / ka).sqrt();
        assert!(
            (x[xa_col] - xa_exact).abs() <= reach,
            "tol {tol:e}: x_a {:e}, exact {xa_exact:e}, proven within {reach:e}",
            x[xa_col]
        );
        assert!(
            rho <= last * (1.0 + 1e-6),
            "tol {tol:e}: ρ {rho:e} after {last:e}"
        );
        eprintln!("tol {tol:e}: ρ = {rho:e} J, x_a within {reach:e} m");
        last = rho;
    }
    // E* = 2.4e-3 J: solved to 1e-12 the state is proven to 1e-8 of its energy.
    assert!(last < 2.4e-11, "ρ at 1e-12: {last:e} J");
}

/// An energy solve that does not end `Solved` is never held as the elastic state: with
/// two interior-point iterations allowed, the forced assembly's energy stops early at
/// every retry and its bounds are `not_converged`, not a number read off that state.
#[test]
fn an_unsolved_energy_state_is_never_held() {
    let model = load(&fixture("forced_with_play.yaml"), None).expect("fixture loads");
    let settings = PoseSettings {
        sources: SourceSet::All,
        solve: paratol::solve::SolveSettings {
            max_iter: 2,
            ..Default::default()
        },
        cache: None,
    };
    let result = sweep(&model, &settings, 1, &|| {}).expect("sweeps");
    let a = result.records[0].analysis.as_ref().expect("one pose");
    assert!(!a.assembles);
    assert!(a.held.is_none(), "a held state from {}", a.energy_status);
    assert_eq!(
        a.energy_status,
        paratol::sweep::EnergyStatus::Solver(paratol::solve::Status::MaxIterations)
    );
    for b in [&a.orientation, &a.position] {
        assert!(
            matches!(
                &b.status,
                BoundStatus::NotConverged(NotCertifiedReason::NoEnergyState {
                    solver: Some(paratol::solve::Status::MaxIterations)
                })
            ),
            "{}",
            b.status
        );
        assert!(b.lb.is_nan() && b.ub.is_nan());
    }
    assert_eq!(a.status(), PoseStatus::NotConverged);
}
