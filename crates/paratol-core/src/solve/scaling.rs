//! Scaling an SI problem to unit magnitudes before Clarabel, whose tolerances are
//! partly absolute (a clearance of 2.9e-5 m would otherwise be "zero").
//!
//! With D = diag(`scale`) and positive scalars α (objective) and β (constraints), the
//! solver sees, in y = D⁻¹x,
//!
//! ```text
//! minimise ½ yᵀ(αDPD)y + (αDq)ᵀy   s.t.  (βAD) y + s' = βb,  s' ∈ K.
//! ```
//!
//! Multiplying every row by the same β > 0 maps each cone onto itself, so s' = βs. Its
//! KKT condition αDPDy + αDq + βDAᵀz' = 0 is DPx + q + Aᵀ(β/α)z' = 0 after dividing by
//! αD, hence the SI quantities are
//!
//! ```text
//! x = D y,   s = s'/β,   z = (β/α) z',   objectives = (scaled objectives)/α.
//! ```
//!
//! α makes the largest |αDq| or |αDPD| entry 1; β makes the largest |βb| or |βAD|
//! entry 1 (either is 1 when everything it would divide is zero).

use super::{Solution, Status};
use crate::problem::{ConicProblem, Csc};

/// The scaling of one problem (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Scaling {
    /// D: one typical magnitude per variable (the problem's `scale`).
    pub d: Vec<f64>,
    /// Objective factor α > 0.
    pub alpha: f64,
    /// Constraint factor β > 0.
    pub beta: f64,
}

fn recip_or_one(magnitude: f64) -> f64 {
    if magnitude > 0.0 && magnitude.is_finite() {
        1.0 / magnitude
    } else {
        1.0
    }
}

fn max_abs(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// The entries of c·M·D (or c·D·M·D when `left`), same sparsity.
fn scaled_csc(m: &Csc, d: &[f64], c: f64, left: bool) -> Csc {
    let mut out = m.clone();
    for j in 0..m.n {
        for k in m.colptr[j]..m.colptr[j + 1] {
            let dl = if left { d[m.rowval[k]] } else { 1.0 };
            out.nzval[k] = c * dl * m.nzval[k] * d[j];
        }
    }
    out
}

impl Scaling {
    /// The scaling of a problem whose objective will be `q` of the given magnitude
    /// max |D q| (use this when q changes between solves); P is taken from `p`.
    pub fn with_q_magnitude(p: &ConicProblem, q_magnitude: f64) -> Scaling {
        let d = p.scale.clone();
        let dpd = scaled_csc(&p.p, &d, 1.0, true);
        let ad = scaled_csc(&p.a, &d, 1.0, false);
        let alpha = recip_or_one(q_magnitude.max(max_abs(dpd.nzval.iter().copied())));
        let beta = recip_or_one(max_abs(p.b.iter().copied()).max(max_abs(ad.nzval)));
        Scaling { d, alpha, beta }
    }

    /// The scaling of `p` with its own q.
    pub fn new(p: &ConicProblem) -> Scaling {
        let q_magnitude = max_abs(p.q.iter().zip(&p.scale).map(|(q, d)| q * d));
        Scaling::with_q_magnitude(p, q_magnitude)
    }

    /// The scaled data (αDPD, βAD, βb) for Clarabel; αDq comes from [`Self::scale_q`].
    pub fn scale_data(&self, p: &ConicProblem) -> (Csc, Csc, Vec<f64>) {
        let pp = scaled_csc(&p.p, &self.d, self.alpha, true);
        let aa = scaled_csc(&p.a, &self.d, self.beta, false);
        let bb = p.b.iter().map(|b| self.beta * b).collect();
        (pp, aa, bb)
    }

    /// out = α D q (length n), without allocating.
    pub fn scale_q(&self, q: &[f64], out: &mut [f64]) {
        for ((o, q), d) in out.iter_mut().zip(q).zip(&self.d) {
            *o = self.alpha * d * q;
        }
    }

    /// Writes Clarabel's scaled solution back in SI units into `out`.
    pub fn unscale_into(&self, sol: &clarabel::solver::DefaultSolution<f64>, out: &mut Solution) {
        for ((x, y), d) in out.x.iter_mut().zip(&sol.x).zip(&self.d) {
            *x = d * y;
        }
        let z_factor = self.beta / self.alpha;
        for (z, zs) in out.z.iter_mut().zip(&sol.z) {
            *z = z_factor * zs;
        }
        for (s, ss) in out.s.iter_mut().zip(&sol.s) {
            *s = ss / self.beta;
        }
        out.status = status_of(sol.status);
        out.primal_objective = sol.obj_val / self.alpha;
        out.dual_objective = sol.obj_val_dual / self.alpha;
        out.primal_residual = sol.r_prim;
        out.dual_residual = sol.r_dual;
        out.iterations = sol.iterations;
        out.solve_time_s = sol.solve_time;
    }
}

/// Our status for Clarabel's; `Unsolved` and `CallbackTerminated` (which our calls
/// never produce) become `NumericalError`.
pub fn status_of(s: clarabel::solver::SolverStatus) -> Status {
    use clarabel::solver::SolverStatus as C;
    match s {
        C::Solved => Status::Solved,
        C::AlmostSolved => Status::AlmostSolved,
        C::PrimalInfeasible => Status::PrimalInfeasible,
        C::AlmostPrimalInfeasible => Status::AlmostPrimalInfeasible,
        C::DualInfeasible => Status::DualInfeasible,
        C::AlmostDualInfeasible => Status::AlmostDualInfeasible,
        C::MaxIterations => Status::MaxIterations,
        C::MaxTime => Status::MaxTime,
        C::InsufficientProgress => Status::InsufficientProgress,
        _ => Status::NumericalError,
    }
}
