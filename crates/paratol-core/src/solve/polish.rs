//! The last step of a branch and bound that the support SOCPs' accuracy stops: a cell
//! too small to split still bounds more than LB + gap (docs/design.md §4).
//!
//! On a thin set (outside the assembly zone, the loaded clearances on their
//! boundaries) the upper bounds are right and the lower bound is what falls short: the
//! first way [`Repairer::repair`] finds to move a solver's point into the set is kept,
//! and on such a set it is often the projection onto the touched boundaries, whose value
//! is charged with the correction the equalities' rounding would need, which on the
//! ill-conditioned rows of a thin set can exceed the norm itself (LB < 0). Here, at the
//! vertices of the cell that stops the search, the support SOCPs are solved again and
//! each point is moved into the set by every route the repairer has (the projection onto
//! the touched boundaries, the shrink toward each known feasible point, the held sets,
//! the sets a known feasible point touches anchored at its values);
//! the best proven value counts. The dedicated dual solver's path point at each vertex
//! ([`dual`](mod@super::dual)) is a candidate too: it lies strictly inside every simple
//! set, so the equalities can be restored without holding a set on its boundary, where
//! the solver's point of a thin set leaves the repair too few variables. Every candidate is in each simple set exactly and on the
//! equalities to rounding, its value charged as in [`repair`](mod@super::repair): the
//! lower bound stays attained. The upper bounds are untouched (weak duality, as before).
//!
//! It runs only where the search would otherwise stop `not_converged`, so a bound that
//! certified before is computed exactly as before.

use super::dual::DualSolver;
use super::repair::{Repaired, Repairer};
use crate::problem::NormProblem;

/// What the polish of one problem keeps between calls: G and the dual solver (built on
/// first use; None when the set is not a product of simple sets).
pub(crate) struct Polisher {
    /// G, 3 × n, SI.
    rows: [Vec<f64>; 3],
    dual: Option<Option<DualSolver>>,
    feasible: crate::problem::ConicProblem,
}

impl Polisher {
    pub(crate) fn new(problem: &NormProblem) -> Polisher {
        Polisher {
            rows: [0, 1, 2].map(|i| problem.norm_rows[i].clone()),
            dual: None,
            feasible: problem.feasible.clone(),
        }
    }

    /// The dual solver's path point for the direction u (unit, base axes), to `tol`
    /// (SI) of h(u); None when it stalls or the set is not a product.
    pub(crate) fn dual_point(&mut self, u: [f64; 3], tol: f64) -> Option<Vec<f64>> {
        let feasible = &self.feasible;
        let dual = self
            .dual
            .get_or_insert_with(|| DualSolver::new(feasible))
            .as_mut()?;
        let w: Vec<f64> = (0..self.rows[0].len())
            .map(|j| u[0] * self.rows[0][j] + u[1] * self.rows[1][j] + u[2] * self.rows[2][j])
            .collect();
        // The floor of the support oracle's use of it: a few hundred roundings.
        dual.solve(&w, tol, 1e-13, None).map(|s| s.x)
    }
}

/// The best proven point among every repair of `x` (None when none succeeds).
pub(crate) fn best_repair(r: &Repairer, x: &[f64]) -> Option<Repaired> {
    [
        r.repair_active(x),
        r.repair_shrunk(x),
        r.repair_held(x),
        r.repair_anchored(x),
    ]
    .into_iter()
    .flatten()
    .max_by(|a, b| a.value.total_cmp(&b.value))
}
