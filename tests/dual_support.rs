//! The dedicated support solver (src/solve/dual.rs) against Clarabel on 1000 support
//! problems of the bundled robots: the IRSbot-2, the five-bar and the delta, each at
//! poses of its grid, with clearances only and with every source (the geometric offsets
//! make the sets asymmetric), along random directions.
//!
//! For each problem: the dedicated solver's upper bound is never below the true optimum
//! (bounded below by any feasible point: Clarabel's solution and the solver's own point,
//! each first moved into the set by the repair of the lower bound and checked), and it is
//! within the requested accuracy of Clarabel's certified upper bound.

use std::path::Path;

use paratol::analysis::Robot;
use paratol::kin::Prescribed;
use paratol::linear::linear_model;
use paratol::model::{GridAxis, Workspace};
use paratol::problem::{self, ErrorPart, SourceSet};
use paratol::solve::repair::Repairer;
use paratol::solve::{SolveSettings, SupportOracle};
use paratol::sweep::assemble_at;

/// A small deterministic generator (splitmix64), so failures reproduce.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A uniform unit vector.
    fn direction(&mut self) -> [f64; 3] {
        loop {
            let v = [0, 1, 2].map(|_| 2.0 * self.next() - 1.0);
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if n > 0.1 && n <= 1.0 {
                return v.map(|x| x / n);
            }
        }
    }
}

/// u·(Gx + g) at `x` moved into the set and checked, or None when the repair fails.
fn proven_value(r: &Repairer, x: &[f64], u: [f64; 3]) -> Option<f64> {
    let p = r.repair(x)?;
    let value = u[0] * p.v[0] + u[1] * p.v[1] + u[2] * p.v[2];
    // Rounding of v (a few ε of its size), as the repair's own value allows.
    Some(value - 1e-14 * (p.v[0].abs() + p.v[1].abs() + p.v[2].abs()))
}

/// The k-th of a few poses spread over the grid: each axis at its own stride.
fn pose(ws: &Workspace, k: usize) -> Vec<Prescribed> {
    ws.axes
        .iter()
        .enumerate()
        .map(|(i, axis)| {
            let pick = |v: &[f64]| v[(k * (3 + 2 * i) + i) % v.len()];
            match axis {
                GridAxis::Platform(c, v) => Prescribed::Platform(*c, pick(v)),
                GridAxis::Actuator(j, v) => Prescribed::Joint(*j, pick(v)),
            }
        })
        .collect()
}

#[derive(Debug, Default)]
struct Tally {
    compared: usize,
    not_product: usize,
    fallbacks: usize,
    widest: f64,
    newton_steps: usize,
}

fn check_robot(file: &str, per_problem: usize, rng: &mut Rng, tally: &mut Tally) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let robot = Robot::load(&root.join(file), None).expect("robot loads");
    let (model, layout) = (&robot.model, &robot.layout);
    let mut data = paratol::kin::Data::new(model);
    for k in 0..6 {
        let target = pose(&model.workspace, k);
        if !assemble_at(model, &mut data, &target).converged {
            continue;
        }
        let lin = linear_model(model, &data, layout);
        for sources in [SourceSet::Clearances, SourceSet::All] {
            for part in [ErrorPart::Orientation, ErrorPart::Position] {
                let me = problem::max_error(model, layout, &lin, sources, part, None);
                if !me.consistent {
                    continue;
                }
                let settings = SolveSettings::default();
                let Ok(mut dual) = SupportOracle::new(&me.problem, &settings) else {
                    continue;
                };
                let mut clarabel = SupportOracle::new(&me.problem, &settings)
                    .expect("oracle")
                    .without_dual();
                let Some(repairer) = Repairer::new(&me.problem) else {
                    // Not a product of simple sets (a free passive motion): Clarabel's only.
                    tally.not_product += 1;
                    continue;
                };
                let size: f64 = me.problem.variable_bounds.iter().sum();
                for _ in 0..per_problem {
                    let u = rng.direction();
                    let c = clarabel.eval(u).expect("Clarabel support");
                    if !c.status.is_solved() {
                        continue;
                    }
                    // The accuracy asked of the dedicated solver: relative to the set's size.
                    let scale = c.ub.abs().max(1e-9 * size);
                    let target = 1e-7 * scale;
                    dual.set_target(target);
                    let d = dual.eval(u).expect("dual support");
                    let lb_c = proven_value(&repairer, clarabel.last_x(), u);
                    let lb_d = proven_value(&repairer, dual.last_x(), u);
                    let lb = lb_c
                        .into_iter()
                        .chain(lb_d)
                        .fold(f64::NEG_INFINITY, f64::max);
                    assert!(
                        lb.is_finite(),
                        "{file} {sources:?} {part:?} {u:?}: no feasible point"
                    );
                    assert!(
                        d.ub >= lb,
                        "{file} {sources:?} {part:?} {u:?}: dual UB {:e} below a feasible value {lb:e}",
                        d.ub
                    );
                    assert!(
                        d.ub <= c.ub + target,
                        "{file} {sources:?} {part:?} {u:?}: dual UB {:e} above Clarabel's {:e} by more than {target:e}",
                        d.ub,
                        c.ub
                    );
                    tally.widest = tally.widest.max((d.ub - lb) / scale);
                    tally.compared += 1;
                }
                tally.fallbacks += dual.fallbacks;
                tally.newton_steps += dual.dual_steps();
            }
        }
    }
}

#[test]
fn the_dedicated_support_bound_is_never_below_the_optimum_and_within_its_target_of_clarabel() {
    let mut rng = Rng(15);
    let mut tally = Tally::default();
    for (file, per) in [
        ("tolerances/irsbot2.yaml", 60),
        ("tolerances/five_bar.yaml", 24),
        ("tolerances/delta3.yaml", 12),
    ] {
        check_robot(file, per, &mut rng, &mut tally);
        eprintln!("after {file}: {tally:?}");
    }
    eprintln!("dual support against Clarabel: {tally:?}");
    assert!(tally.compared >= 1000, "{tally:?}");
    // The dedicated solver proves its target nearly everywhere (Clarabel is the exception).
    assert!(tally.fallbacks * 20 <= tally.compared, "{tally:?}");
}
