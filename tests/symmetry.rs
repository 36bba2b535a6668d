//! docs/design.md §6, symmetry: the IRSbot-2's legs are mirror images in the plane x = 0, so with
//! clearances only its error maps are mirror-symmetric, UB(x, z) = UB(−x, z).
//!
//! Two checks per mirrored pair of poses (and at x = 0, a pose that is its own image):
//! * the sets of platform errors are mirror images, to solver accuracy: the support
//!   functions agree, h₊(u) = h₋(σu) with σ = diag(−1, 1, 1), along a fixed set of
//!   directions (for the orientation, a pseudovector, the mirror is −σ; the clearance-only
//!   sets are symmetric, V = −V, so σ serves both);
//!   Each value is an interval [u·v at the SOCP's primal solution, the rigorous dual
//!   bound]; the intervals of mirror images must overlap, and each must be narrow
//!   ([`SUPPORT_WIDTH`]) for the check to mean something;
//! * the certified bounds agree to within their certified gap (the sidecar's, 1e-6 rad
//!   and 1e-3 mm), the most two certified bounds of one value can differ, and their
//!   intervals overlap. Tighter gaps do not certify everywhere: the support SOCPs often
//!   end `almost_solved`, with dual bounds up to ~1e-3 relative above the primal value
//!   (e.g. the position at (0, −390 mm)), and the branch and bound stops `not_converged`.

use std::path::Path;

use paratol::graph::Graph;
use paratol::kin::{Data, Prescribed};
use paratol::linear::{linear_model, Layout};
use paratol::model::{load, Model, PlatformCoord};
use paratol::problem::{self, ErrorPart, SourceSet};
use paratol::solve::{BoundStatus, SupportOracle};
use paratol::sweep::{analyse_pose, assemble_at, PoseAnalysis, PoseSettings};

/// Each support value is known to this, relative: its SOCP's primal value and its rigorous
/// dual bound are this close. The two intervals of mirror images must overlap.
const SUPPORT_WIDTH: f64 = 1e-3;

/// Mirrored pairs (the x > 0 pose of each; m) spread over the grid.
const PAIRS: [(f64, f64); 6] = [
    (0.025, -0.49),
    (0.1, -0.565),
    (0.175, -0.44),
    (0.25, -0.515),
    (0.325, -0.54),
    (0.4, -0.59),
];
/// Poses on the symmetry plane x = 0 (z, m): each is its own mirror image.
const AXIS: [f64; 2] = [-0.49, -0.39];

/// Unit directions for the support functions (one on the mirror axis, the others generic).
const DIRECTIONS: [[f64; 3]; 5] = [
    [1.0, 0.0, 0.0],
    [0.6, 0.0, 0.8],
    [0.48, 0.6, 0.64],
    [0.9, -0.3, 0.316_227_766_016_837_94],
    [0.1, 0.7, -std::f64::consts::FRAC_1_SQRT_2],
];

/// Assembles (x, z) into `data` and analyses it; both bounds must be certified.
fn analyse(
    model: &Model,
    graph: &Graph,
    layout: &Layout,
    data: &mut Data,
    x: f64,
    z: f64,
) -> PoseAnalysis {
    let target = [
        Prescribed::Platform(PlatformCoord::X, x),
        Prescribed::Platform(PlatformCoord::Z, z),
    ];
    assert!(
        assemble_at(model, data, &target).converged,
        "({x}, {z}) assembles"
    );
    let settings = PoseSettings {
        sources: SourceSet::Clearances,
        solve: Default::default(),
        cache: None,
    };
    let a = analyse_pose(model, graph, layout, data, &settings).expect("pose analysis");
    assert_eq!(
        (&a.orientation.status, &a.position.status),
        (&BoundStatus::Certified, &BoundStatus::Certified),
        "({x}, {z})"
    );
    a
}

/// What the support comparisons saw.
#[derive(Debug, Default)]
struct Tally {
    /// Pairs of support values compared.
    compared: usize,
    /// Pairs skipped because an SOCP did not end solved (no information on symmetry).
    unsolved: usize,
    /// The widest support interval seen, relative.
    widest: f64,
}

/// h₊(u) and h₋(σu) along every direction, for both parts, poses in `plus` and `minus`.
fn supports_are_mirrored(
    what: &str,
    model: &Model,
    layout: &Layout,
    plus: &Data,
    minus: &Data,
    tally: &mut Tally,
) {
    let (lin_p, lin_m) = (
        linear_model(model, plus, layout),
        linear_model(model, minus, layout),
    );
    for part in [ErrorPart::Orientation, ErrorPart::Position] {
        let oracle = |lin| {
            let me = problem::max_error(model, layout, lin, SourceSet::Clearances, part, None);
            SupportOracle::new(&me.problem, &Default::default()).expect("support oracle")
        };
        let (mut op, mut om) = (oracle(&lin_p), oracle(&lin_m));
        for u in DIRECTIONS {
            // [u·v at the SOCP's primal solution, the rigorous dual bound] contains h(u).
            let h = |o: &mut SupportOracle, u: [f64; 3]| {
                let s = o.eval(u).expect("support SOCP");
                if !s.status.is_solved() {
                    eprintln!(
                        "{what} {part:?} along {u:?}: the support SOCP ended {}",
                        s.status
                    );
                    return None;
                }
                Some((s.v[0] * u[0] + s.v[1] * u[1] + s.v[2] * u[2], s.ub))
            };
            let (Some(hp), Some(hm)) = (h(&mut op, u), h(&mut om, [-u[0], u[1], u[2]])) else {
                tally.unsolved += 1;
                continue;
            };
            tally.compared += 1;
            let size = hp.1.abs().max(hm.1.abs());
            let width = (hp.1 - hp.0).max(hm.1 - hm.0) / size;
            let apart = (hp.0.max(hm.0) - hp.1.min(hm.1)) / size;
            tally.widest = tally.widest.max(width);
            assert!(
                width <= SUPPORT_WIDTH,
                "{what} {part:?} along {u:?}: support known to {width:e} relative only"
            );
            // The lower end u·v is taken at a primal point that meets the constraints to
            // the solver's feasibility tolerance (1e-10, relative) only, and the passive
            // motions are eliminated through each pose's own pseudo-inverse: intervals
            // may miss each other by that much, not more.
            assert!(
                apart <= 1e-9,
                "{what} {part:?}: h₊({u:?}) ∈ [{:e}, {:e}] but h₋(σu) ∈ [{:e}, {:e}]",
                hp.0,
                hp.1,
                hm.0,
                hm.1
            );
        }
    }
}

/// The certified bounds of two mirror images agree within the gaps.
fn bounds_agree(what: &str, model: &Model, plus: &PoseAnalysis, minus: &PoseAnalysis) {
    for (part, p, m, gap) in [
        (
            "orientation",
            &plus.orientation,
            &minus.orientation,
            model.gaps.orientation,
        ),
        (
            "position",
            &plus.position,
            &minus.position,
            model.gaps.position,
        ),
    ] {
        let diff = (p.ub - m.ub).abs();
        eprintln!("{what} {part}: UB {:.10e} / {:.10e}, difference {diff:.2e} ({:.2e} relative), gap {gap:.0e}", p.ub, m.ub, diff / p.ub);
        assert!(
            diff <= gap * (1.0 + 1e-9),
            "{what} {part}: UB {:e} and {:e} differ by more than the gap {gap:e}",
            p.ub,
            m.ub
        );
        assert!(
            p.lb.max(m.lb) <= p.ub.min(m.ub) * (1.0 + 1e-12),
            "{what} {part}: [{}, {}] and [{}, {}] are disjoint",
            p.lb,
            p.ub,
            m.lb,
            m.ub
        );
    }
}

#[test]
fn clearance_error_maps_are_mirror_symmetric_in_x() {
    let sidecar = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/irsbot2.yaml");
    let model = load(&sidecar, None).expect("IRSbot-2 loads");
    let graph = paratol::graph::build(&model);
    let layout = Layout::new(&model);
    let (mut plus, mut minus) = (Data::new(&model), Data::new(&model));
    let mut tally = Tally::default();
    for z in AXIS {
        analyse(&model, &graph, &layout, &mut plus, 0.0, z);
        supports_are_mirrored(
            &format!("(0, {z})"),
            &model,
            &layout,
            &plus,
            &plus,
            &mut tally,
        );
    }
    for (x, z) in PAIRS {
        let p = analyse(&model, &graph, &layout, &mut plus, x, z);
        let m = analyse(&model, &graph, &layout, &mut minus, -x, z);
        let what = format!("(±{x}, {z})");
        supports_are_mirrored(&what, &model, &layout, &plus, &minus, &mut tally);
        bounds_agree(&what, &model, &p, &m);
    }
    eprintln!("support comparisons: {tally:?}");
    // An unsolved SOCP says nothing about symmetry, but most comparisons must be made.
    assert!(
        tally.unsolved * 10 <= tally.compared + tally.unsolved,
        "too many unsolved support SOCPs: {tally:?}"
    );
}
