//! The minimum assembly energy (paper Eq. 22): minimise Σ ½δeᵀK_Eδe + ½δbᵀK_Bδb
//! over (δc, δq, δe, δb) subject to the closures and the clearance sets.

use nalgebra::DMatrix;

use super::build::Rows;
use super::select::{closure_system, reduce, select, Columns, Equalities, SourceSet, INCONSISTENT};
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

pub fn energy(model: &Model, layout: &Layout, lin: &LinearModel, sources: SourceSet) -> EnergyProblem {
    let (columns, bounds) = select(model, layout, sources == SourceSet::All);
    let (c, rhs) = closure_system(lin, &columns, sources);
    let eq = reduce(&c, &rhs);
    let n = columns.layout_col.len();
    let idx = column_index(&columns, layout.n);
    let mut p = DMatrix::zeros(n, n);
    for (s, &off) in layout.vars.iter().zip(&layout.offsets) {
        let k = match s.kind {
            SourceKind::Flexibility => model.beams[s.at].as_ref().map(|b| b.stiffness),
            SourceKind::Elasticity => model.joint_stiffness[s.at],
            _ => None,
        };
        let (Some(k), Some(first)) = (k, idx[off]) else { continue };
        for i in 0..6 {
            for j in i..6 {
                // Upper triangle only (Clarabel's convention); K is symmetric.
                p[(first + i, first + j)] = 0.5 * (k[(i, j)] + k[(j, i)]);
            }
        }
    }
    let mut rows = Rows::new(n);
    rows.equalities(&eq.a, &eq.b);
    for b in &bounds {
        rows.clearance(b, None);
    }
    let problem = rows.finish(Csc::from_dense(&p), vec![0.0; n], columns.names.clone(), columns.scale.clone());
    EnergyProblem {
        problem,
        columns,
        consistent: eq.inconsistency <= INCONSISTENT,
        equalities: eq,
    }
}
