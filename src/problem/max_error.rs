//! The maximum pose error (paper Eq. 27): maximise ‖δx_R‖ or ‖δx_T‖ of the
//! platform over (δc, δq) subject to the closures and clearance sets, with the
//! elastic deformations of the energy solution held fixed.

use nalgebra::{DMatrix, Vector6};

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

/// The max-error problem and what the caller needs to read its solution.
#[derive(Debug, Clone)]
pub struct MaxErrorProblem {
    pub problem: NormProblem,
    /// The problem's variables (without the held ones).
    pub columns: Columns,
    /// The feasible set is symmetric (x ↦ −x) and g = 0: half the sphere suffices.
    pub symmetric: bool,
    pub consistent: bool,
    /// Every variable of the pose, held ones included (the energy problem's columns
    /// when a state is held, else `columns`).
    pub all_names: Vec<String>,
    /// The held value of each of `all_names` (None: a variable of `problem`).
    held_values: Vec<Option<f64>>,
    /// A feasible point of `problem` when one is known: the energy solution's values of
    /// the variables that are not held.
    pub known_feasible: Option<Vec<f64>>,
}

impl MaxErrorProblem {
    /// The problem's variables out of a completed state (inverse of [`Self::complete`]).
    pub fn restrict(&self, full: &[f64]) -> Vec<f64> {
        full.iter()
            .zip(&self.held_values)
            .filter(|(_, h)| h.is_none())
            .map(|(x, _)| *x)
            .collect()
    }

    /// A state of the problem's variables (length `columns`) completed with the held
    /// values: one value per name of `all_names`.
    pub fn complete(&self, x: &[f64]) -> Vec<f64> {
        if x.len() != self.columns.names.len() {
            return Vec::new();
        }
        let mut free = x.iter();
        self.held_values
            .iter()
            .map(|h| h.unwrap_or_else(|| *free.next().unwrap_or(&f64::NAN)))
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
    let mut rhs = rhs_all;
    let mut new_index = vec![None; all.names.len()];
    let mut columns = Columns::default();
    for (j, v) in held_values.iter().enumerate() {
        match v {
            Some(x) => {
                rhs -= c_all.column(j) * *x;
                offset += g_all.column(j) * *x;
            }
            None => {
                new_index[j] = Some(columns.layout_col.len());
                columns.layout_col.push(all.layout_col[j]);
                columns.names.push(all.names[j].clone());
                columns.scale.push(all.scale[j]);
            }
        }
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
    let keep: Vec<usize> = (0..all.names.len())
        .filter(|&j| new_index[j].is_some())
        .collect();
    let c = c_all.select_columns(keep.iter());
    let eq = reduce(&c, &rhs);

    let n = columns.layout_col.len();
    let mut rows = Rows::new(n);
    rows.equalities(&eq.a, &eq.b);
    for b in &bounds {
        rows.clearance(b, None);
    }
    let feasible = rows.finish(
        Csc::zeros(n, n),
        vec![0.0; n],
        columns.names.clone(),
        columns.scale.clone(),
    );
    let g: DMatrix<f64> = g_all.select_columns(keep.iter());
    let norm_rows = (0..3)
        .map(|i| g.row(r0 + i).iter().copied().collect())
        .collect();
    let norm_offset: Vec<f64> = (0..3).map(|i| offset[r0 + i]).collect();
    let symmetric = eq.b.amax() == 0.0 && norm_offset.iter().all(|&v| v == 0.0);
    // Proven |x_j| bounds: a clearance component by its clearance; passive motions are
    // free.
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
        consistent: eq.inconsistency <= INCONSISTENT,
        known_feasible: held.map(|h| keep.iter().map(|&j| h.x[j]).collect()),
        all_names: all.names,
        held_values,
    }
}
