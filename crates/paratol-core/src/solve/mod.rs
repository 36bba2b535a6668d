//! Solving conic problems: the only module that imports clarabel.
//!
//! * [`solve`] solves one [`ConicProblem`](crate::problem::ConicProblem) with Clarabel,
//!   after scaling it to unit magnitudes ([`scaling`]), and returns a [`Solution`] in SI
//!   units. Not converging is a [`Status`], never an `Err`; `Err` is for malformed input.
//! * [`max_norm`] bounds max ‖G x + g‖ over a conic feasible set with a certified branch
//!   and bound over directions ([`bnb`]), one SOCP (a support function value, [`support`](mod@support))
//!   per vertex of a spherical triangulation ([`sphere`]).
//!
//! # Sign convention of the duals
//!
//! Clarabel (and therefore [`Solution`]) solves
//!
//! ```text
//! minimise ½ xᵀPx + qᵀx   subject to   A x + s = b,  s ∈ K,
//! ```
//!
//! and its KKT conditions, checked in its residuals (`rx = −Px − q − Aᵀz`,
//! `rz = Ax + s − b`), are
//!
//! ```text
//! P x + q + Aᵀ z = 0,   A x + s = b,   s ∈ K,   z ∈ K*,   sᵀz = 0,
//! ```
//!
//! with dual objective −bᵀz − ½xᵀPx. For an equality row (zero cone) z is free; it is the
//! multiplier λ of the Lagrangian ½xᵀPx + qᵀx + zᵀ(Ax − b), i.e. ∂(optimal value)/∂b = −z.
//! For an inequality row aᵀx ≤ b (non-negative cone) z ≥ 0.

pub mod bnb;
pub mod cache;
pub mod check;
pub mod clarabel_backend;
pub mod dual;
pub mod energy_state;
pub mod point;
pub mod polish;
pub mod product;
pub mod repair;
pub mod scaling;
pub mod seed;
pub mod settings;
pub mod sphere;
pub mod status;
pub mod support;

pub use bnb::{max_norm, max_norm_from, max_norm_seeded, NormBound};
pub use clarabel_backend::{solve, Session};
pub use settings::SolveSettings;
pub use status::{BoundStatus, NotCertifiedReason};
pub use support::{support, Support, SupportOracle};

use serde::Serialize;

/// The outcome of one solve, mirroring Clarabel's `SolverStatus`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Converged to the requested tolerances.
    Solved,
    /// Converged to Clarabel's reduced ("almost") tolerances only.
    AlmostSolved,
    /// The feasible set is empty; `z` is a certificate (Aᵀz = 0, bᵀz < 0, z ∈ K*).
    PrimalInfeasible,
    /// As `PrimalInfeasible`, to reduced tolerances.
    AlmostPrimalInfeasible,
    /// The objective is unbounded below; `x` is a certificate ray.
    DualInfeasible,
    /// As `DualInfeasible`, to reduced tolerances.
    AlmostDualInfeasible,
    /// The iteration limit was reached.
    MaxIterations,
    /// The time limit was reached.
    MaxTime,
    /// The linear algebra failed (or Clarabel ended in a state we do not know).
    NumericalError,
    /// The iterates stopped improving.
    InsufficientProgress,
}

impl Status {
    /// `Solved` or `AlmostSolved`: `x`, `z`, `s` are an (approximate) optimum.
    pub fn is_solved(self) -> bool {
        matches!(self, Status::Solved | Status::AlmostSolved)
    }

    /// The feasible set is empty (to full or reduced tolerance).
    pub fn is_primal_infeasible(self) -> bool {
        matches!(
            self,
            Status::PrimalInfeasible | Status::AlmostPrimalInfeasible
        )
    }

    /// The objective is unbounded below (to full or reduced tolerance).
    pub fn is_dual_infeasible(self) -> bool {
        matches!(self, Status::DualInfeasible | Status::AlmostDualInfeasible)
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = match self {
            Status::Solved => "solved",
            Status::AlmostSolved => "almost_solved",
            Status::PrimalInfeasible => "primal_infeasible",
            Status::AlmostPrimalInfeasible => "almost_primal_infeasible",
            Status::DualInfeasible => "dual_infeasible",
            Status::AlmostDualInfeasible => "almost_dual_infeasible",
            Status::MaxIterations => "max_iterations",
            Status::MaxTime => "max_time",
            Status::NumericalError => "numerical_error",
            Status::InsufficientProgress => "insufficient_progress",
        };
        f.write_str(s)
    }
}

/// A solve's result, in the SI units of the problem (see the module doc for the signs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Solution {
    pub status: Status,
    /// Primal variables, length n (a certificate ray when `DualInfeasible`).
    pub x: Vec<f64>,
    /// Dual variables, one per row of A, length m (a certificate when `PrimalInfeasible`).
    pub z: Vec<f64>,
    /// Slacks s = b − Ax ∈ K, length m.
    pub s: Vec<f64>,
    /// ½xᵀPx + qᵀx (NaN when infeasible).
    pub primal_objective: f64,
    /// −bᵀz − ½xᵀPx (NaN when infeasible).
    pub dual_objective: f64,
    /// Clarabel's relative primal residual on the scaled problem.
    pub primal_residual: f64,
    /// Clarabel's relative dual residual on the scaled problem.
    pub dual_residual: f64,
    pub iterations: u32,
    pub solve_time_s: f64,
}

impl Solution {
    /// An unsolved solution of the given dimensions (a buffer for [`Session::solve_into`]).
    pub fn empty(n: usize, m: usize) -> Solution {
        Solution {
            status: Status::NumericalError,
            x: vec![0.0; n],
            z: vec![0.0; m],
            s: vec![0.0; m],
            primal_objective: f64::NAN,
            dual_objective: f64::NAN,
            primal_residual: f64::NAN,
            dual_residual: f64::NAN,
            iterations: 0,
            solve_time_s: 0.0,
        }
    }
}
