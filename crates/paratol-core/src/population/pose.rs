//! One pose of a population: what every robot shares there (the nominal assembly, the
//! linear model, the reduced assembly problem and the bounds on t*), built once, and
//! each robot's figures from its right-hand side only.

use nalgebra::{DMatrix, DVector};

use super::energy_bounds::EnergyBounds;
use super::margin_bounds::MarginBounds;
use super::refine::Goal;
use crate::analysis::parts::{self, PoseSettings};
use crate::analysis::ASSEMBLY_TOLERANCE;
use crate::linear::{Layout, LinearModel};
use crate::model::Model;
use crate::problem::select::{self, INCONSISTENT};
use crate::problem::{self, AssemblyProblem};
use crate::Result;

/// Relative margin by which the bounds of [`MarginBounds`] must clear the assembly
/// threshold to decide a robot without a solve: 10× the solver's accuracy on t*
/// ([`ASSEMBLY_TOLERANCE`]), so a decided robot is one the solver decides the same way.
pub const DECIDE_MARGIN: f64 = 10.0 * ASSEMBLY_TOLERANCE;

/// What the robots of one pose share.
#[derive(Debug, Clone)]
pub struct PoseShared {
    /// The pose's linear model (any robot's: its matrices do not depend on the draw).
    pub lin: LinearModel,
    asm: AssemblyProblem,
    /// m_c × r': the kept left singular vectors of the weighted closure rows and the row
    /// weights D_r (the consistency test of `problem::select::reduce`).
    kept: DMatrix<f64>,
    row_weights: DVector<f64>,
    pub bounds: MarginBounds,
    /// Bounds on E* (None without elastic columns).
    pub energy: Option<EnergyBounds>,
}

/// t* of one robot at one pose, exact (solved or decided without a closure) or bounded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarginOf {
    pub lo: f64,
    pub hi: f64,
    /// The reduced right-hand side was solved (lo = hi = the solver's t*, NaN on failure).
    pub solved: bool,
}

impl PoseShared {
    pub fn new(model: &Model, layout: &Layout, lin: LinearModel) -> PoseShared {
        let sources = problem::SourceSet::All;
        let asm = problem::assembly(model, layout, &lin, sources);
        let (_, clearances) = select::select(model, layout, false);
        let bounds = MarginBounds::new(&asm.equalities.a, &clearances);
        let w = select::Weights::closure(model, layout, &asm.columns);
        let unit = w.rows.iter().copied().fold(0.0f64, f64::max);
        let unit = if unit > 0.0 { unit } else { 1.0 };
        let map = &asm.equalities.map;
        // map = D_r U_r / unit (see `reduce`): U_r back from it.
        let kept = DMatrix::from_fn(map.nrows(), map.ncols(), |r, k| {
            map[(r, k)] * unit / w.rows[r]
        });
        let energy = EnergyBounds::new(model, layout, &lin);
        PoseShared {
            energy,
            lin,
            asm,
            kept,
            row_weights: DVector::from_vec(w.rows),
            bounds,
        }
    }

    /// No closure mismatch enters the right-hand sides: t* is then homogeneous of degree
    /// 1 in the geometric errors (the yield curve holds).
    pub fn mismatch_free(&self) -> bool {
        self.lin.closure_mismatch.iter().all(|&v| v == 0.0)
    }

    /// Closure right-hand sides −(G g + mismatch) of the robots `g` (columns), m_c × n.
    pub fn right_hand_sides(&self, g: &DMatrix<f64>) -> DMatrix<f64> {
        // Column by column: robot k's right-hand side is then the same bits whichever
        // robots it is computed with (the population's, or a shard's: docs/population.md,
        // "Shards"), so every pass and every shard solves the same problem for it.
        let gm = &self.lin.closure_geometric_matrix;
        let mut rhs = DMatrix::zeros(gm.nrows(), g.ncols());
        for (k, gk) in g.column_iter().enumerate() {
            let mut col = gm * gk;
            col += &self.lin.closure_mismatch;
            col.neg_mut();
            rhs.set_column(k, &col);
        }
        rhs
    }

    /// The reduced right-hand side, or None when the closures cannot hold (t* = ∞), as
    /// `reduce` decides it.
    pub fn reduced(&self, rhs: &DVector<f64>) -> Option<DVector<f64>> {
        let rhs_w = rhs.component_mul(&self.row_weights);
        let norm = rhs_w.norm();
        if norm > 0.0 {
            let inside = &self.kept * (self.kept.transpose() * &rhs_w);
            if (rhs_w - inside).norm() / norm > INCONSISTENT {
                return None;
            }
        }
        Some(self.asm.equalities.map.transpose() * rhs)
    }

    /// Bounds on t* of a robot, from its reduced right-hand side (None: t* = ∞).
    pub fn bounds_of(&self, b: Option<&DVector<f64>>) -> MarginOf {
        self.bounds_with(b, None)
    }

    /// [`PoseShared::bounds_of`] tightened by the dense solver (`population::gauge`),
    /// until `goal` decides it or to its relative width.
    pub fn tightened_of(&self, b: Option<&DVector<f64>>, goal: Goal) -> MarginOf {
        self.bounds_with(b, Some(goal))
    }

    fn bounds_with(&self, b: Option<&DVector<f64>>, tight: Option<Goal>) -> MarginOf {
        match b {
            None => MarginOf {
                lo: f64::INFINITY,
                hi: f64::INFINITY,
                solved: false,
            },
            Some(b) if b.iter().all(|&v| v == 0.0) => MarginOf {
                lo: 0.0,
                hi: 0.0,
                solved: false,
            },
            Some(b) => {
                let (lo, hi) = if let Some(goal) = tight {
                    self.bounds.tightened(b, goal)
                } else {
                    self.bounds.bounds(b)
                };
                MarginOf {
                    lo,
                    hi,
                    solved: false,
                }
            }
        }
    }

    /// The solver's t* for reduced right-hand side `b` (what `analysis::assembly_margin`
    /// gives that robot), with the closure duals when it is verified.
    pub fn solve(
        &self,
        b: &DVector<f64>,
        settings: &PoseSettings,
    ) -> Result<(parts::Margin, Option<Vec<f64>>)> {
        let mut asm = self.asm.clone();
        asm.problem.b[..b.len()].copy_from_slice(b.as_slice());
        parts::solve_margin_with_duals(&asm, settings)
    }

    /// Solve `b` and keep it as a reference of the bounds when verified: t* (NaN when
    /// the solve failed).
    pub fn solve_and_learn(&mut self, b: &DVector<f64>, settings: &PoseSettings) -> Result<f64> {
        let (margin, duals) = self.solve(b, settings)?;
        if let Some(z) = duals {
            self.bounds.add_reference(b, &z, &margin.point);
        }
        Ok(margin.value)
    }
}

/// The range a robot's t* bracket is tightened towards to decide its assembly: once
/// wholly below or above it, [`decided`] decides.
pub fn assembly_goal() -> Goal {
    let threshold = 1.0 + ASSEMBLY_TOLERANCE;
    Goal {
        below: threshold / (1.0 + DECIDE_MARGIN),
        above: threshold * (1.0 + DECIDE_MARGIN),
        slack: 0.0,
    }
}

/// Whether bounds [lo, hi] on t* decide assembly: Some(true) when even hi assembles,
/// Some(false) when even lo does not, None when a solve must decide.
pub fn decided(lo: f64, hi: f64) -> Option<bool> {
    let threshold = 1.0 + ASSEMBLY_TOLERANCE;
    if hi * (1.0 + DECIDE_MARGIN) <= threshold {
        Some(true)
    } else if lo > threshold * (1.0 + DECIDE_MARGIN) {
        Some(false)
    } else {
        None
    }
}
