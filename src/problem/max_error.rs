//! The maximum pose error (paper Eq. 27): maximise ‖δx_R‖ or ‖δx_T‖ of the
//! platform over (δc, δq) subject to the closures and clearance sets, with the
//! elastic deformations of the energy solution held fixed.

use nalgebra::{DMatrix, DVector, Vector6};

use super::build::Rows;
use super::energy::EnergyProblem;
use super::select::{closure_system, reduce, select, Bound, Columns, SourceSet, INCONSISTENT};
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
    /// Every variable of the pose: held elastic deformations and contacts, and the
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

    /// The held variables and their values (elastic deformations and loaded contacts).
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

/// The elastic state of a pose that does not assemble rigidly, held while the clearances
/// range (the paper's "δe, δb at the energy solution").
///
/// With δe = δe* fixed, every feasible clearance state is a minimiser of the energy, so
/// complementary slackness with the energy duals applies to all of them: a clearance
/// whose contact carries load (non-zero cone dual) sits at the one contact point the
/// load exposes, in every such state. Those clearances are held at the energy solution;
/// the unloaded ones range over their whole sets. This is the paper's set exactly, and
/// unlike the raw form (δe fixed, every clearance free) it has an interior for the
/// solver: the raw set only touches the loaded clearances' boundaries.
#[derive(Debug, Clone, PartialEq)]
pub struct Held {
    /// E*, J.
    pub energy: f64,
    /// The energy solution over the energy problem's variables (SI).
    pub x: Vec<f64>,
    /// Per clearance bound of the energy problem: its contact carries load.
    pub loaded: Vec<bool>,
}

/// A clearance contact is loaded when its dual, times the clearance (a work, J), exceeds
/// this fraction of the largest one. Over the IRSbot-2 grid (17 952 contacts) the ratios
/// fall in two clusters, solver noise at 1e-16 … 1e-13 and loads at 1e-9 … 1, with a
/// thin tail between. A contact wrongly left free only makes the set larger (the upper
/// bound stays valid, the SOCPs get harder), so the threshold sits at the top of the
/// valley: with 1e-10 instead, every bound of that grid moves by less than 2e-7 rad and
/// 2e-8 m, well inside the gaps.
pub const LOADED: f64 = 1e-8;

impl Held {
    /// From the energy problem's primal x and dual z (SI, Clarabel's convention).
    pub fn from_energy(en: &EnergyProblem, energy: f64, x: &[f64], z: &[f64]) -> Held {
        let work: Vec<f64> = en
            .clearances
            .iter()
            .map(|(b, row)| {
                let load = if b.cols.len() == 1 {
                    z[*row].abs().max(z[row + 1].abs())
                } else {
                    z[row + 1..row + 1 + b.cols.len()]
                        .iter()
                        .map(|v| v * v)
                        .sum::<f64>()
                        .sqrt()
                };
                load * b.bound
            })
            .collect();
        let largest = work.iter().copied().fold(0.0, f64::max);
        Held {
            energy,
            x: x.to_vec(),
            loaded: work
                .iter()
                .map(|&w| largest > 0.0 && w > LOADED * largest)
                .collect(),
        }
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
    let held = held.filter(|_| sources == SourceSet::All);
    let (all, all_bounds) = select(model, layout, held.is_some());
    let (c_all, rhs_all) = closure_system(lin, &all, sources);
    let r0 = part.first_row();
    let g_all = lin.platform.select_columns(all.layout_col.iter());
    let mut offset = match sources {
        SourceSet::All => lin.platform_geometric,
        SourceSet::Clearances => Vector6::zeros(),
    };

    // Held values: the elastic variables and the loaded clearances.
    let mut held_values = vec![None; all.names.len()];
    if let Some(h) = held {
        for (first, _) in super::energy::elastic_blocks(model, layout, &all) {
            for (v, x) in held_values[first..first + 6].iter_mut().zip(&h.x[first..]) {
                *v = Some(*x);
            }
        }
        for (b, &loaded) in all_bounds.iter().zip(&h.loaded) {
            if loaded {
                for &c in &b.cols {
                    held_values[c] = Some(h.x[c]);
                }
            }
        }
    }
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
    let eq = reduce(&c_all.select_columns(free.iter()), &rhs);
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
    let elimination = eliminate_passive(&a_pa, &a_cl, &eq.b);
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
    let norm_rows = (0..3)
        .map(|i| g.row(r0 + i).iter().copied().collect())
        .collect();
    let norm_offset: Vec<f64> = (0..3).map(|i| offset[r0 + i]).collect();
    let symmetric = b.amax() == 0.0 && norm_offset.iter().all(|&v| v == 0.0);
    // Proven |x_j| bounds: a clearance component by its clearance; passive motions (when
    // not eliminated) are free.
    let mut variable_bounds = vec![f64::INFINITY; n];
    for b in &bounds {
        for &c in &b.cols {
            variable_bounds[c] = b.bound;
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
        consistent,
        known_feasible: held.map(|h| onto_equalities(&a, &b, vars.iter().map(|&j| h.x[j]))),
        all,
        slots,
        passive,
    }
}

/// y moved onto {a y = b} by the least-squares correction: the energy solution meets the
/// closures to its solver's accuracy, which the elimination can amplify.
fn onto_equalities(a: &DMatrix<f64>, b: &DVector<f64>, y: impl Iterator<Item = f64>) -> Vec<f64> {
    let y = DVector::from_iterator(a.ncols(), y);
    if a.nrows() == 0 {
        return y.iter().copied().collect();
    }
    let r = b - a * &y;
    let fix = a
        .clone()
        .svd(true, true)
        .solve(&r, 1e-12 * a.amax())
        .unwrap_or_else(|_| DVector::zeros(a.ncols()));
    (y + fix).iter().copied().collect()
}

/// offset[0..6] += g_p q₀ (g_p: 6 × p).
fn offset_add(offset: &mut Vector6<f64>, g_p: &DMatrix<f64>, q0: &DVector<f64>) {
    let d = g_p * q0;
    for i in 0..6 {
        offset[i] += d[i];
    }
}

/// The closures `A_p q + A_c y = b` with q eliminated.
struct Elimination {
    /// q = q0 + Q y.
    q0: DVector<f64>,
    q: DMatrix<f64>,
    /// What is left: a y = b, independent rows.
    a: DMatrix<f64>,
    b: DVector<f64>,
}

/// None when there is no passive column or A_p is rank deficient (a passive motion the
/// closures leave free: the support SOCPs then keep q and may find it unbounded).
fn eliminate_passive(
    a_p: &DMatrix<f64>,
    a_c: &DMatrix<f64>,
    b: &DVector<f64>,
) -> Option<Elimination> {
    let p = a_p.ncols();
    if p == 0 || a_p.nrows() < p {
        return None;
    }
    let svd = a_p.clone().svd(true, true);
    let s = &svd.singular_values;
    if s.min() <= 1e-10 * s.max() {
        return None;
    }
    let pinv = svd.pseudo_inverse(0.0).ok()?;
    // M = I − A_p A_p⁺ projects onto the complement of range(A_p).
    let m = DMatrix::identity(a_p.nrows(), a_p.nrows()) - a_p * &pinv;
    let rest = reduce(&(&m * a_c), &(&m * b));
    Some(Elimination {
        q0: &pinv * b,
        q: -(&pinv * a_c),
        a: rest.a,
        b: rest.b,
    })
}
