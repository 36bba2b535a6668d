//! The maximum pose error (paper Eq. 27): maximise ‖δx_R‖ or ‖δx_T‖ of the
//! platform over (δc, δq) subject to the closures and clearance sets, with the
//! elastic deformations of the energy solution held fixed and every clearance free in
//! its set (the paper's set; no contact is held).

use nalgebra::{DMatrix, DVector, Vector6};

use super::build::Rows;
use super::eliminate::{eliminate_passive, onto_equalities};
use super::held::Held;
use super::select::{
    closure_system, reduce, select, Bound, Columns, SourceSet, Weights, INCONSISTENT,
};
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

/// How one variable of the pose is obtained from the problem's variables y.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Slot {
    /// Held at the energy solution.
    Held(f64),
    /// y[k].
    Var(usize),
    /// A passive motion eliminated through the closures: row k of q = q₀ + Q y.
    Passive(usize),
}

/// The max-error problem and what the caller needs to read its solution.
#[derive(Debug, Clone)]
pub struct MaxErrorProblem {
    pub problem: NormProblem,
    /// The problem's variables: the clearance components that range (held ones and
    /// passive motions eliminated).
    pub columns: Columns,
    /// The feasible set is symmetric (x ↦ −x) and g = 0: half the sphere suffices.
    pub symmetric: bool,
    pub consistent: bool,
    /// Every variable of the pose: held elastic deformations, clearances and the
    /// passive motions (the energy problem's columns when a state is held).
    pub all: Columns,
    slots: Vec<Slot>,
    /// q₀ (p) and Q (p × n): the eliminated passive motions as functions of y.
    passive: (DVector<f64>, DMatrix<f64>),
    /// A feasible point of `problem` when one is known: the energy solution's values of
    /// the problem's variables.
    pub known_feasible: Option<Vec<f64>>,
}

impl MaxErrorProblem {
    /// The problem's variables out of a completed state (inverse of [`Self::complete`]).
    pub fn restrict(&self, full: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.columns.names.len()];
        for (slot, x) in self.slots.iter().zip(full) {
            if let Slot::Var(k) = *slot {
                y[k] = *x;
            }
        }
        y
    }

    /// The held variables and their values (the elastic deformations).
    pub fn held_values(&self) -> Vec<(String, f64)> {
        self.slots
            .iter()
            .zip(&self.all.names)
            .filter_map(|(slot, name)| match *slot {
                Slot::Held(v) => Some((name.clone(), v)),
                _ => None,
            })
            .collect()
    }

    /// The passive motions eliminated through the closures: their names.
    pub fn eliminated(&self) -> Vec<String> {
        self.slots
            .iter()
            .zip(&self.all.names)
            .filter(|(slot, _)| matches!(slot, Slot::Passive(_)))
            .map(|(_, name)| name.clone())
            .collect()
    }

    /// A state of the problem's variables (length `columns`) completed with the held
    /// values and the passive motions: one value per variable of `all`. Empty when `y`
    /// has the wrong length (no solution).
    pub fn complete(&self, y: &[f64]) -> Vec<f64> {
        if y.len() != self.columns.names.len() {
            return Vec::new();
        }
        let (q0, q) = &self.passive;
        let qy = q0 + q * DVector::from_column_slice(y);
        self.slots
            .iter()
            .map(|slot| match *slot {
                Slot::Held(v) => v,
                Slot::Var(k) => y[k],
                Slot::Passive(k) => qy[k],
            })
            .collect()
    }
}

/// `held`: the elastic state of a pose that does not assemble rigidly, or None.
pub fn max_error(
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    sources: SourceSet,
    part: ErrorPart,
    held: Option<&Held>,
) -> MaxErrorProblem {
    let [me] = max_errors(model, layout, lin, sources, [part], held);
    me
}

/// [`max_error`] for several parts at once: the feasible set, the passive elimination and
/// the known point do not depend on the part, so they are built once (the problems are
/// the ones [`max_error`] builds, bit for bit).
pub fn max_errors<const K: usize>(
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    sources: SourceSet,
    parts: [ErrorPart; K],
    held: Option<&Held>,
) -> [MaxErrorProblem; K] {
    let held = held.filter(|_| sources == SourceSet::All);
    let (all, bounds) = select(model, layout, held.is_some());
    let (c, rhs) = closure_system(lin, &all, sources);
    let g = lin.platform.select_columns(all.layout_col.iter());
    let offset = match sources {
        SourceSet::All => lin.platform_geometric,
        SourceSet::Clearances => Vector6::zeros(),
    };
    let weights = Weights::closure(model, layout, &all);
    // Held values: the elastic variables only.
    let mut held_values = vec![None; all.names.len()];
    if let Some(h) = held {
        for (first, _) in super::energy::elastic_blocks(model, layout, &all) {
            for (v, x) in held_values[first..first + 6].iter_mut().zip(&h.x[first..]) {
                *v = Some(*x);
            }
        }
    }
    let set = Set {
        all,
        bounds,
        c,
        rhs,
        g,
        offset,
        weights,
    };
    over_set(set, &held_values, held, parts)
}

/// What a max-error problem is built from: the variables, their clearance bounds, the
/// closure rows over them (m_c × n) with their right-hand side, the platform rows
/// (6 × n) with their constant, and the rank weights of the columns.
pub(crate) struct Set {
    pub all: Columns,
    pub bounds: Vec<Bound>,
    pub c: DMatrix<f64>,
    pub rhs: DVector<f64>,
    pub g: DMatrix<f64>,
    pub offset: Vector6<f64>,
    pub weights: Weights,
}

/// The max-error problems over `set`, the variables with a `held_values` entry fixed at it.
pub(crate) fn over_set<const K: usize>(
    set: Set,
    held_values: &[Option<f64>],
    held: Option<&Held>,
    parts: [ErrorPart; K],
) -> [MaxErrorProblem; K] {
    let Set {
        all,
        bounds: all_bounds,
        c: c_all,
        rhs: rhs_all,
        g: g_all,
        mut offset,
        weights,
    } = set;
    // The size of what was moved to the right-hand side: once the held terms cancel the
    // geometric ones, what is left of rhs is rounding, and consistency is judged against
    // the terms, not against that remainder.
    let mut magnitude = rhs_all.norm();
    let mut rhs = rhs_all;
    for (j, v) in held_values.iter().enumerate() {
        if let Some(x) = v {
            let term = c_all.column(j) * *x;
            magnitude = magnitude.max(term.norm());
            rhs -= term;
            offset += g_all.column(j) * *x;
        }
    }
    let free: Vec<usize> = (0..all.names.len())
        .filter(|&j| held_values[j].is_none())
        .collect();
    let w_free = weights.select(&free);
    let eq = reduce(&c_all.select_columns(free.iter()), &rhs, &w_free);
    let consistent = eq.inconsistency * rhs.norm() <= INCONSISTENT * magnitude.max(rhs.norm());
    // Free columns split into clearance components (bounded) and passive motions.
    let mut bounded = vec![false; all.names.len()];
    for b in &all_bounds {
        for &c in &b.cols {
            bounded[c] = true;
        }
    }
    let (cl, pa): (Vec<usize>, Vec<usize>) = (0..free.len()).partition(|&k| bounded[free[k]]);
    let a_cl = eq.a.select_columns(cl.iter());
    let a_pa = eq.a.select_columns(pa.iter());
    let g_free = g_all.select_columns(free.iter());
    let (g_cl, g_pa) = (
        g_free.select_columns(cl.iter()),
        g_free.select_columns(pa.iter()),
    );
    // The closures fix the passive motions given the clearances (full column rank: no
    // free motion with the actuators held): q = A_p⁺(b − A_c y), and what is left of
    // the closures is their part outside the range of A_p. Fewer variables and no
    // unbounded ones for the support SOCPs.
    let elimination = eliminate_passive(
        &a_pa,
        &a_cl,
        &eq.b,
        (&w_free.select(&pa).cols, &w_free.select(&cl).cols),
        eq.reference,
        w_free.relative,
    );
    let (vars, a, b, g, passive) = match &elimination {
        Some(e) => {
            offset_add(&mut offset, &g_pa, &e.q0);
            let vars: Vec<usize> = cl.iter().map(|&k| free[k]).collect();
            (
                vars,
                e.a.clone(),
                e.b.clone(),
                &g_cl + &g_pa * &e.q,
                (e.q0.clone(), e.q.clone()),
            )
        }
        None => (
            free.clone(),
            eq.a.clone(),
            eq.b.clone(),
            g_free.clone(),
            (DVector::zeros(0), DMatrix::zeros(0, free.len())),
        ),
    };
    let mut slots: Vec<Slot> = held_values
        .iter()
        .map(|v| Slot::Held(v.unwrap_or(f64::NAN)))
        .collect();
    for (k, &j) in vars.iter().enumerate() {
        slots[j] = Slot::Var(k);
    }
    if elimination.is_some() {
        for (k, &p) in pa.iter().enumerate() {
            slots[free[p]] = Slot::Passive(k);
        }
    }
    let mut new_index = vec![None; all.names.len()];
    let mut columns = Columns::default();
    for (k, &j) in vars.iter().enumerate() {
        new_index[j] = Some(k);
        columns.layout_col.push(all.layout_col[j]);
        columns.names.push(all.names[j].clone());
        columns.scale.push(all.scale[j]);
    }
    let bounds: Vec<Bound> = all_bounds
        .iter()
        .filter_map(|b| {
            let cols: Option<Vec<usize>> = b.cols.iter().map(|&c| new_index[c]).collect();
            cols.map(|cols| Bound {
                cols,
                bound: b.bound,
            })
        })
        .collect();

    let n = columns.layout_col.len();
    let mut rows = Rows::new(n);
    rows.equalities(&a, &b);
    for b in &bounds {
        rows.clearance(b, None);
    }
    let feasible = rows.finish(
        Csc::zeros(n, n),
        vec![0.0; n],
        columns.names.clone(),
        columns.scale.clone(),
    );
    // Proven |x_j| bounds: a clearance component by its clearance; passive motions (when
    // not eliminated) are free.
    let mut variable_bounds = vec![f64::INFINITY; n];
    for b in &bounds {
        for &c in &b.cols {
            variable_bounds[c] = b.bound;
        }
    }
    let known_feasible = held.map(|h| onto_equalities(&a, &b, vars.iter().map(|&j| h.x[j])));
    parts.map(|part| {
        let r0 = part.first_row();
        let norm_rows = (0..3)
            .map(|i| g.row(r0 + i).iter().copied().collect())
            .collect();
        let norm_offset: Vec<f64> = (0..3).map(|i| offset[r0 + i]).collect();
        let symmetric = b.amax() == 0.0 && norm_offset.iter().all(|&v| v == 0.0);
        MaxErrorProblem {
            problem: NormProblem {
                feasible: feasible.clone(),
                norm_rows,
                norm_offset,
                variable_bounds: variable_bounds.clone(),
            },
            columns: columns.clone(),
            symmetric,
            consistent,
            known_feasible: known_feasible.clone(),
            all: all.clone(),
            slots: slots.clone(),
            passive: passive.clone(),
        }
    })
}

/// offset[0..6] += g_p q₀ (g_p: 6 × p).
fn offset_add(offset: &mut Vector6<f64>, g_p: &DMatrix<f64>, q0: &DVector<f64>) {
    let d = g_p * q0;
    for i in 0..6 {
        offset[i] += d[i];
    }
}

/// [`max_errors`] over every robot of the geometric-error box that assembles with rigid
/// links (docs/tolerance-file.md, "The worst case over the geometric-error box"): the
/// bounded geometric components become variables uᵢ, |uᵢ| ≤ radiusᵢ about the box's
/// centre, beside the clearances (at scale 1) and passive motions; no elastic term. The
/// variables' names are the layout's and `gbox.names`; [`MaxErrorProblem::complete`]
/// returns uᵢ (add `gbox.centre` for the robot).
pub fn max_errors_box<const K: usize>(
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    gbox: &super::worst::GeometricBox,
    parts: [ErrorPart; K],
) -> [MaxErrorProblem; K] {
    let (mut all, mut bounds) = select(model, layout, false);
    let n0 = all.names.len();
    let nb = gbox.components.len();
    let mut c = lin
        .closure
        .select_columns(all.layout_col.iter())
        .resize_horizontally(n0 + nb, 0.0);
    let mut g = lin
        .platform
        .select_columns(all.layout_col.iter())
        .resize_horizontally(n0 + nb, 0.0);
    let rhs = -(&lin.closure_geometric_matrix * &gbox.centre + &lin.closure_mismatch);
    let centre = &lin.platform_geometric_matrix * &gbox.centre;
    let offset = Vector6::from_iterator(centre.iter().copied());
    let mut weights = Weights::closure(model, layout, &all);
    let length = crate::kin::numeric_zero::Zero::of(model).length;
    for (k, (&comp, &r)) in gbox.components.iter().zip(&gbox.radius).enumerate() {
        c.set_column(n0 + k, &lin.closure_geometric_matrix.column(comp));
        g.set_column(n0 + k, &lin.platform_geometric_matrix.column(comp));
        // Past the layout's columns: a geometric component, not a layout variable.
        all.layout_col.push(layout.n + comp);
        all.names.push(gbox.names[comp].clone());
        all.scale.push(r);
        weights.cols.push(if comp % 6 < 3 { 1.0 } else { length });
        bounds.push(Bound {
            cols: vec![n0 + k],
            bound: r,
        });
    }
    let set = Set {
        all,
        bounds,
        c,
        rhs,
        g,
        offset,
        weights,
    };
    over_set(set, &vec![None; n0 + nb], None, parts)
}
