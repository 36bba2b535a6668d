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
//! the touched boundaries, the shrink toward each known feasible point, the held sets);
//! the best proven value counts. Every candidate is in each simple set exactly and on the
//! equalities to rounding, its value charged as in [`repair`](mod@super::repair): the
//! lower bound stays attained. The upper bounds are untouched (weak duality, as before).
//!
//! It runs only where the search would otherwise stop `not_converged`, so a bound that
//! certified before is computed exactly as before.

use super::repair::{Repaired, Repairer};

/// The best proven point among every repair of `x` (None when none succeeds).
pub(crate) fn best_repair(r: &Repairer, x: &[f64]) -> Option<Repaired> {
    [r.repair_active(x), r.repair_shrunk(x), r.repair_held(x)]
        .into_iter()
        .flatten()
        .max_by(|a, b| a.value.total_cmp(&b.value))
}
