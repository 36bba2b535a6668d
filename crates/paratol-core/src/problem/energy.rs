//! The minimum assembly energy (paper Eq. 22): minimise Σ ½δeᵀK_Eδe + ½δbᵀK_Bδb
//! over (δc, δq, δe, δb) subject to the closures and the clearance sets.

use nalgebra::{DMatrix, Matrix6};

use super::build::Rows;
use super::select::{
    closure_system, reduce, select, Bound, Columns, Equalities, SourceSet, Weights, INCONSISTENT,
};
use super::{ConicProblem, Csc};
use crate::linear::{Layout, LinearModel, SourceKind};
use crate::model::Model;

/// The energy problem at one pose. Its first rows are the reduced closure
/// equalities, whose duals (mapped back through `equalities.map`) are the
/// closure wrenches.
#[derive(Debug, Clone)]
pub struct EnergyProblem {
    pub problem: ConicProblem,
    pub columns: Columns,
    pub equalities: Equalities,
    /// The clearance bounds, in `select` order, and the first row of each (two rows
    /// `c ∓ x ≥ 0` for one component, a cone (c, x₁, x₂) for a pair).
    pub clearances: Vec<(Bound, usize)>,
    /// False when the closures cannot hold whatever the deformations.
    pub consistent: bool,
}

/// Problem-variable index of each linear-model column (None when not a variable).
pub fn column_index(columns: &Columns, n_layout: usize) -> Vec<Option<usize>> {
    let mut idx = vec![None; n_layout];
    for (k, &c) in columns.layout_col.iter().enumerate() {
        idx[c] = Some(k);
    }
    idx
}

/// The elastic variables' stiffness blocks: (first problem variable, 6 × 6 K) for every
/// link flexibility and joint elasticity that is a variable of `columns`.
pub fn elastic_blocks(
    model: &Model,
    layout: &Layout,
    columns: &Columns,
) -> Vec<(usize, Matrix6<f64>)> {
    let idx = column_index(columns, layout.n);
    layout
        .vars
        .iter()
        .zip(&layout.offsets)
        .filter_map(|(s, &off)| {
            let k = match s.kind {
                SourceKind::Flexibility => model.beams[s.at].as_ref().map(|b| b.stiffness),
                SourceKind::Elasticity => model.joint_stiffness[s.at],
                _ => None,
            }?;
            // K is symmetric by construction; average away rounding.
            Some((idx[off]?, 0.5 * (k + k.transpose())))
        })
        .collect()
}

pub fn energy(
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    sources: SourceSet,
) -> EnergyProblem {
    let (columns, bounds) = select(model, layout, sources == SourceSet::All);
    let (c, rhs) = closure_system(lin, &columns, sources);
    let eq = reduce(&c, &rhs, &Weights::closure(model, layout, &columns));
    let n = columns.layout_col.len();
    let mut p = DMatrix::zeros(n, n);
    for (first, k) in elastic_blocks(model, layout, &columns) {
        for i in 0..6 {
            for j in i..6 {
                // Upper triangle only (Clarabel's convention).
                p[(first + i, first + j)] = k[(i, j)];
            }
        }
    }
    let mut rows = Rows::new(n);
    rows.equalities(&eq.a, &eq.b);
    let mut clearances = Vec::with_capacity(bounds.len());
    for b in bounds {
        clearances.push((b.clone(), rows.len()));
        rows.clearance(&b, None);
    }
    let problem = rows.finish(
        Csc::from_dense(&p),
        vec![0.0; n],
        columns.names.clone(),
        columns.scale.clone(),
    );
    EnergyProblem {
        problem,
        columns,
        clearances,
        consistent: eq.inconsistency <= INCONSISTENT,
        equalities: eq,
    }
}
