//! The maximum pose error (paper Eq. 27): maximise ‖δx_R‖ or ‖δx_T‖ of the
//! platform over (δc, δq) subject to the closures and clearance sets, with the
//! elastic deformations of the energy solution held fixed.

use nalgebra::Vector6;

use super::build::Rows;
use super::select::{closure_system, reduce, select, Columns, SourceSet, INCONSISTENT};
use super::{Csc, NormProblem};
use crate::linear::{Layout, LinearModel};
use crate::model::Model;

/// Which part of the platform displacement is maximised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorPart {
    /// ‖δx_R‖, rad.
    Orientation,
    /// ‖δx_T‖ at the platform origin, m.
    Position,
}

impl ErrorPart {
    fn first_row(self) -> usize {
        match self {
            ErrorPart::Orientation => 0,
            ErrorPart::Position => 3,
        }
    }
}

/// The max-error problem and what the caller needs to read its solution.
#[derive(Debug, Clone)]
pub struct MaxErrorProblem {
    pub problem: NormProblem,
    pub columns: Columns,
    /// The feasible set is symmetric (x ↦ −x) and g = 0: half the sphere suffices.
    pub symmetric: bool,
    pub consistent: bool,
}

/// Outside the assembly zone the paper holds the elastic deformations at the energy
/// solution δe*, δb*. Since K is positive definite that is the same set as every
/// assembled state whose energy is at most E* — which is the form used here, with a
/// relative slack [`ENERGY_SLACK`]: the clearance set that exactly meets a fixed δe* only
/// touches the closure constraints (it has no interior), and an interior-point solver can
/// neither find it reliably nor certify a bound over it. The upper bound is therefore
/// certified for a set that contains the paper's; the lower bound is attained by a state
/// of energy ≤ E*(1 + ENERGY_SLACK).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Held {
    /// E*, J.
    pub energy: f64,
}

/// Relative energy slack of [`Held`]: 1 %. With 0.1 % most support SOCPs of the IRSbot-2
/// end AlmostSolved and few bounds certify (178 of 561 poses); with 1 % and the retries of
/// `sweep::pose`, 526 of 561.
pub const ENERGY_SLACK: f64 = 1e-2;

/// `held`: the minimum energy of a pose that does not assemble rigidly, or None.
pub fn max_error(
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    sources: SourceSet,
    part: ErrorPart,
    held: Option<Held>,
) -> MaxErrorProblem {
    let held = held.filter(|_| sources == SourceSet::All);
    let (mut columns, bounds) = select(model, layout, held.is_some());
    let blocks = super::energy::elastic_blocks(model, layout, &columns);
    if let Some(h) = held {
        // An elastic deformation of energy E in one direction has magnitude √(2E/K).
        for (first, k) in &blocks {
            for i in 0..6 {
                columns.scale[first + i] = (2.0 * h.energy * (1.0 + ENERGY_SLACK) / k[(i, i)])
                    .sqrt()
                    .max(1e-15);
            }
        }
    }
    let (c, rhs) = closure_system(lin, &columns, sources);
    let g6: Vector6<f64> = match sources {
        SourceSet::All => lin.platform_geometric,
        SourceSet::Clearances => Vector6::zeros(),
    };
    let eq = reduce(&c, &rhs);
    let n = columns.layout_col.len();
    let mut rows = Rows::new(n);
    rows.equalities(&eq.a, &eq.b);
    for b in &bounds {
        rows.clearance(b, None);
    }
    if let Some(h) = held {
        let limit = h.energy * (1.0 + ENERGY_SLACK);
        rows.energy_bound(limit, &blocks);
    }
    let feasible = rows.finish(
        Csc::zeros(n, n),
        vec![0.0; n],
        columns.names.clone(),
        columns.scale.clone(),
    );
    let r0 = part.first_row();
    let g_full = lin.platform.select_columns(columns.layout_col.iter());
    let norm_rows = (0..3)
        .map(|i| g_full.row(r0 + i).iter().copied().collect())
        .collect();
    let norm_offset: Vec<f64> = (0..3).map(|i| g6[r0 + i]).collect();
    let symmetric = eq.b.amax() == 0.0 && norm_offset.iter().all(|&v| v == 0.0);
    // Proven |x_j| bounds: a clearance component by its clearance, an elastic one by the
    // energy bound (max x_i s.t. ½xᵀKx ≤ E is √(2E (K⁻¹)_ii)); passive motions are free.
    let mut variable_bounds = vec![f64::INFINITY; n];
    for b in &bounds {
        for &c in &b.cols {
            variable_bounds[c] = b.bound;
        }
    }
    if let Some(h) = held {
        let limit = h.energy * (1.0 + ENERGY_SLACK);
        for (first, k) in &blocks {
            let kinv = k
                .try_inverse()
                .unwrap_or_else(|| nalgebra::Matrix6::from_element(f64::INFINITY));
            for i in 0..6 {
                variable_bounds[first + i] = (2.0 * limit * kinv[(i, i)].abs()).sqrt();
            }
        }
    }
    MaxErrorProblem {
        problem: NormProblem {
            feasible,
            norm_rows,
            norm_offset,
            variable_bounds,
        },
        columns,
        symmetric,
        consistent: eq.inconsistency <= INCONSISTENT,
    }
}
