//! Sets the equalities fix: the one point, no SOCP (a forced assembly whose loaded
//! contacts and elastic state are held is often one).

use super::bnb::{BoundStatus, NormBound, FEASIBLE_TOL};
use crate::problem::NormProblem;

/// The one point of F when its equality rows alone fix every variable (rank n), e.g. a
/// forced assembly whose loaded contacts and elastic state are held: no SOCP can do
/// better than solving them, and an interior-point solver would face a set without
/// interior.
///
/// The rows come from `problem::select::reduce` (and the passive elimination), which keep
/// only directions above the zero line of the *unprojected* closure rows: rounding left by
/// a projection never reaches here. So the rank is the number of rows, and this decides
/// nothing on the rows' own scale. It only refuses rows too ill-conditioned to solve to the rounding level
/// (σ_min ≤ ROUNDING σ_max); the point is then checked against every constraint.
pub fn single_point(problem: &NormProblem) -> Option<Vec<f64>> {
    let f = &problem.feasible;
    let n = f.n();
    let mut rows = Vec::new();
    let mut at = 0;
    for c in &f.cones {
        if let crate::problem::Cone::Zero(d) = c {
            rows.extend(at..at + d);
        }
        at += c.dim();
    }
    if n == 0 {
        // No variable at all (everything held or fixed by the closures): the set is the
        // empty vector, if its constant rows hold.
        return Some(Vec::new());
    }
    if rows.len() < n {
        return None;
    }
    let mut a = nalgebra::DMatrix::zeros(rows.len(), n);
    for j in 0..n {
        for k in f.a.colptr[j]..f.a.colptr[j + 1] {
            if let Some(r) = rows.iter().position(|&r| r == f.a.rowval[k]) {
                a[(r, j)] = f.a.nzval[k];
            }
        }
    }
    let b = nalgebra::DVector::from_iterator(rows.len(), rows.iter().map(|&r| f.b[r]));
    let svd = a.svd(true, true);
    let s = &svd.singular_values;
    if s.min() <= crate::kin::numeric_zero::ROUNDING * s.max() {
        return None;
    }
    let x = svd.solve(&b, 0.0).ok()?;
    Some(x.iter().copied().collect())
}

/// The bound over a one-point set: LB = UB = ‖Gx + g‖ if x meets every constraint to
/// [`FEASIBLE_TOL`], else the set is empty.
pub fn at_single_point(problem: &NormProblem, x: Vec<f64>) -> NormBound {
    let (v, norm) = super::bnb::image(problem, &x);
    if super::check::violation(&problem.feasible, &x) <= FEASIBLE_TOL {
        NormBound {
            status: BoundStatus::Certified,
            lb: norm,
            ub: norm,
            x_at_lb: x,
            v_at_lb: v,
            socps: 0,
            cells: 0,
            fallbacks: 0,
            newton_steps: 0,
        }
    } else {
        NormBound {
            status: BoundStatus::Infeasible,
            lb: f64::NAN,
            ub: f64::NAN,
            x_at_lb: Vec::new(),
            v_at_lb: [f64::NAN; 3],
            socps: 0,
            cells: 0,
            fallbacks: 0,
            newton_steps: 0,
        }
    }
}
