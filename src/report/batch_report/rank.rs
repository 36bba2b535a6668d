//! The order designs are shown in, best first.

use std::cmp::Ordering;

use super::text::utilisation;
use crate::batch::{DesignRow, DesignStatus};

/// Status first: a design that meets everything, then one that is certified but misses
/// a requirement, then one without a proof, then one that could not be analysed.
fn status_rank(s: DesignStatus) -> u8 {
    match s {
        DesignStatus::Ok => 0,
        DesignStatus::RequirementsFailed => 1,
        DesignStatus::NotCertified => 2,
        DesignStatus::InputError => 3,
    }
}

/// The largest share of its limit any requirement of the row uses (1 = just met); None
/// for a design without requirements.
pub fn worst_utilisation(row: &DesignRow) -> Option<f64> {
    row.requirements
        .iter()
        .map(utilisation)
        .max_by(|a, b| a.total_cmp(b))
}

/// Smaller first, a missing (or NaN) figure last.
fn ascending(a: Option<f64>, b: Option<f64>) -> Ordering {
    let key = |v: Option<f64>| v.filter(|v| !v.is_nan());
    match (key(a), key(b)) {
        (Some(x), Some(y)) => x.total_cmp(&y),
        (Some(_), None) => Ordering::Less,
        (None, Some(_)) => Ordering::Greater,
        (None, None) => Ordering::Equal,
    }
}

/// Compare two rows, better first: status; then the requirement closest to its limit
/// (the design with the most room left first); then the worst-case position error,
/// orientation error and assembly margin (smaller is better); ties keep the batch's
/// stable order.
fn better(a: &DesignRow, b: &DesignRow) -> Ordering {
    status_rank(a.status)
        .cmp(&status_rank(b.status))
        .then_with(|| ascending(worst_utilisation(a), worst_utilisation(b)))
        .then_with(|| ascending(a.max_position_error_ub_m, b.max_position_error_ub_m))
        .then_with(|| {
            ascending(
                a.max_orientation_error_ub_rad,
                b.max_orientation_error_ub_rad,
            )
        })
        .then_with(|| ascending(a.max_assembly_margin, b.max_assembly_margin))
}

/// The indices of `rows` best first (see the order above). The sort is stable, so the
/// ranking of one batch is the same whether it ran at once, in shards or resumed.
pub fn ranked(rows: &[DesignRow]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by(|&i, &j| better(&rows[i], &rows[j]));
    order
}
