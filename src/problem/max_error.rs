//! The maximum pose error (paper Eq. 27): maximise ‖δx_R‖ or ‖δx_T‖ of the
//! platform over (δc, δq) subject to the closures and clearance sets, with the
//! elastic deformations of the energy solution held fixed.

use nalgebra::{DVector, Vector6};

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

/// The elastic state held fixed while the clearances move: the energy solution.
#[derive(Debug, Clone, Copy)]
pub struct Held<'a> {
    /// Every linear-model column: δe and δb of the energy solution, zero elsewhere.
    pub elastic: &'a DVector<f64>,
    /// Every linear-model column of the energy solution (δc, δq, δe, δb).
    pub solution: &'a DVector<f64>,
}

/// `held`: the elastic deformations held fixed, or None for none.
///
/// With deformations held, the closures' right-hand side is taken as the one the energy
/// solution's own clearances and passive motions meet, `C_sel · x*_sel`. It differs from
/// `−geometric − C_el δe*` only by the energy solve's residual, and it keeps the
/// feasible set non-empty even when the energy solution pins every clearance at its
/// limit (a single point, which a solver tolerance would otherwise make empty).
pub fn max_error(
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    sources: SourceSet,
    part: ErrorPart,
    held: Option<Held<'_>>,
) -> MaxErrorProblem {
    let (columns, bounds) = select(model, layout, false);
    let (c, mut rhs) = closure_system(lin, &columns, sources);
    let mut g6: Vector6<f64> = match sources {
        SourceSet::All => lin.platform_geometric,
        SourceSet::Clearances => Vector6::zeros(),
    };
    if let Some(h) = held.filter(|_| sources == SourceSet::All) {
        let point = DVector::from_iterator(columns.layout_col.len(), columns.layout_col.iter().map(|&k| h.solution[k]));
        rhs = &c * point;
        g6 += &lin.platform * h.elastic;
    }
    let eq = reduce(&c, &rhs);
    let n = columns.layout_col.len();
    let mut rows = Rows::new(n);
    rows.equalities(&eq.a, &eq.b);
    for b in &bounds {
        rows.clearance(b, None);
    }
    let feasible = rows.finish(Csc::zeros(n, n), vec![0.0; n], columns.names.clone(), columns.scale.clone());
    let r0 = part.first_row();
    let g_full = lin.platform.select_columns(columns.layout_col.iter());
    let norm_rows = (0..3)
        .map(|i| g_full.row(r0 + i).iter().copied().collect())
        .collect();
    let norm_offset: Vec<f64> = (0..3).map(|i| g6[r0 + i]).collect();
    let symmetric = eq.b.amax() == 0.0 && norm_offset.iter().all(|&v| v == 0.0);
    MaxErrorProblem {
        problem: NormProblem { feasible, norm_rows, norm_offset },
        columns,
        symmetric,
        consistent: eq.inconsistency <= INCONSISTENT,
    }
}
