//! Points offered to the branch and bound as feasible before any SOCP is solved, so
//! that its lower bound is finite whenever the set is known to be non-empty, whatever
//! the support SOCPs report (on badly scaled data they may end `PrimalInfeasible` on a
//! set that holds the origin).
//!
//! * The origin: every clearance set holds the zero clearance and, after the passive
//!   motions are eliminated, the closures read A y = b; with b = 0 (clearances only, or
//!   no geometric error reaching the loops) y = 0 is exactly feasible.
//! * The scaled least-norm solution of the equality rows, y = D w with w the least-norm
//!   solution of (A D) w = b (D = diag(scale), lengths and angles commensurate): the
//!   smallest clearance state that closes the loops, feasible whenever the geometric
//!   errors are small against the clearances (the assembly zone, t* ≪ 1).
//!
//! Neither is trusted: the caller keeps a point only if it meets every constraint to
//! [`FEASIBLE_TOL`](super::bnb::FEASIBLE_TOL) ([`check::violation`](super::check::violation)).

use nalgebra::{DMatrix, DVector};

use crate::kin::numeric_zero::ROUNDING;
use crate::problem::{Cone, ConicProblem};

/// The candidate points (SI, length n): the origin, then the scaled least-norm solution
/// of the equality rows when they have a non-zero right-hand side.
pub fn candidates(p: &ConicProblem) -> Vec<Vec<f64>> {
    let n = p.n();
    let mut out = vec![vec![0.0; n]];
    if let Some(y) = least_norm(p) {
        out.push(y);
    }
    out
}

/// y = D w, w the least-norm solution of (A_eq D) w = b_eq (A_eq: the zero-cone rows,
/// |rows| × n). None without equality rows, with b_eq = 0 (the origin is the answer) or
/// when the result is not finite.
fn least_norm(p: &ConicProblem) -> Option<Vec<f64>> {
    let n = p.n();
    let mut index = vec![None; p.m()];
    let mut rows = 0;
    let mut at = 0;
    for c in &p.cones {
        if let Cone::Zero(d) = c {
            for slot in &mut index[at..at + d] {
                *slot = Some(rows);
                rows += 1;
            }
        }
        at += c.dim();
    }
    let mut b = DVector::zeros(rows);
    for (i, slot) in index.iter().enumerate() {
        if let Some(r) = slot {
            b[*r] = p.b[i];
        }
    }
    if rows == 0 || b.amax() == 0.0 || n == 0 {
        return None;
    }
    // A_eq D: |rows| × n, columns in the scaled units of the variables.
    let mut a = DMatrix::zeros(rows, n);
    for j in 0..n {
        for k in p.a.colptr[j]..p.a.colptr[j + 1] {
            if let Some(r) = index[p.a.rowval[k]] {
                a[(r, j)] = p.a.nzval[k] * p.scale[j];
            }
        }
    }
    let tol = ROUNDING * a.amax();
    let w = a.svd(true, true).solve(&b, tol).ok()?;
    let y: Vec<f64> = (0..n).map(|j| w[j] * p.scale[j]).collect();
    y.iter().all(|v| v.is_finite()).then_some(y)
}
