//! The assembly problem (paper Eq. 21 with a margin): the smallest clearance
//! scale t such that the closures hold with rigid links and joints.

use super::build::Rows;
use super::select::{
    closure_system, reduce, select, Columns, Equalities, SourceSet, Weights, INCONSISTENT,
};
use super::{ConicProblem, Csc};
use crate::linear::{Layout, LinearModel};
use crate::model::Model;

/// The assembly problem at one pose: minimise t over (δc, δq, t) subject to
/// the closures, every clearance bound scaled by t, and t ≥ 0. The last
/// variable is t.
#[derive(Debug, Clone)]
pub struct AssemblyProblem {
    pub problem: ConicProblem,
    pub columns: Columns,
    pub equalities: Equalities,
    /// False when no clearance or passive motion can meet the closures at any
    /// scale (then t* = ∞ without solving).
    pub consistent: bool,
}

pub fn assembly(
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    sources: SourceSet,
) -> AssemblyProblem {
    let (mut columns, bounds) = select(model, layout, false);
    let (c, rhs) = closure_system(lin, &columns, sources);
    let eq = reduce(&c, &rhs, &Weights::closure(model, layout, &columns));
    let n = columns.layout_col.len() + 1;
    let t = n - 1;
    let mut rows = Rows::new(n);
    let mut a = nalgebra::DMatrix::zeros(eq.a.nrows(), n);
    a.columns_mut(0, n - 1).copy_from(&eq.a);
    rows.equalities(&a, &eq.b);
    rows.nonneg(t);
    for b in &bounds {
        rows.clearance(b, Some(t));
    }
    columns.names.push("clearance_scale".into());
    columns.scale.push(1.0);
    let mut q = vec![0.0; n];
    q[t] = 1.0;
    let problem = rows.finish(
        Csc::zeros(n, n),
        q,
        columns.names.clone(),
        columns.scale.clone(),
    );
    AssemblyProblem {
        problem,
        columns,
        consistent: eq.inconsistency <= INCONSISTENT,
        equalities: eq,
    }
}
