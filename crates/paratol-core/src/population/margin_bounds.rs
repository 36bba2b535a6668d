//! Cheap two-sided bounds on t* for many right-hand sides at one pose (the robots of a
//! population share the pose's matrices; only the closure right-hand side changes).
//!
//! The assembly problem is min t s.t. A x = b, ‖x_B‖ ≤ t·β_B for each clearance bound B,
//! passive columns free (A: the reduced closure rows, r × n). With x_B = β_B·u_B, the
//! passives eliminated by an orthonormal basis Q of null(A_pᵀ) (k columns), and
//! M = Qᵀ A_c D (k × n_u), c = Qᵀ b:
//!
//! - any λ gives the dual point y = Qλ (A_pᵀ y = 0), so by weak duality
//!   t* ≥ λᵀc / Σ_B ‖(Mᵀλ)_B‖ — a lower bound;
//! - any u with M u = c is a primal point (the passives then close the rest), so
//!   t* ≤ max_B ‖u_B‖ — an upper bound.
//!
//! The minimum-norm pair λ = (MMᵀ)⁺c, u = Mᵀλ gives both from one small product, and
//! solved robots of the same pose (their duals, their primal points) tighten them.
//! These bounds decide which robots need a solve; they are not certificates (a figure
//! they decide is the solver's t* to its accuracy, see docs/population.md).

use nalgebra::{DMatrix, DVector};

use super::refine::Goal;
use crate::kin::numeric_zero::ROUNDING;
use crate::problem::select::Bound;

/// A solved robot of this pose, kept to tighten the bounds of the others.
#[derive(Debug, Clone)]
struct Reference {
    /// Dual direction λ (k) with σ(λ) = Σ_B ‖(Mᵀλ)_B‖ = 1.
    dual: DVector<f64>,
    /// c of the robot (k), its squared norm, and the primal correction d = u* − M⁺c
    /// (n_u): u* its solution in scaled clearance units.
    c: DVector<f64>,
    c2: f64,
    d: DVector<f64>,
    t: f64,
}

/// The bounds of one pose's assembly problem (see the module doc).
#[derive(Debug, Clone)]
pub struct MarginBounds {
    /// k × r: Qᵀ.
    qt: DMatrix<f64>,
    /// k × n_u.
    pub(super) m: DMatrix<f64>,
    /// k × k: (MMᵀ)⁺.
    pub(super) mmt_pinv: DMatrix<f64>,
    /// Per clearance bound: its first entry in u and its width (1 or 2).
    pub(super) groups: Vec<(usize, usize)>,
    /// Per problem column: its entry in u (clearance columns) with β, or None (passive).
    column_u: Vec<Option<(usize, f64)>>,
    refs: Vec<Reference>,
}

/// Relative width to which [`MarginBounds::bounds`] tightens a bracket with the dense
/// solver (`population::gauge`): narrow enough that an order statistic's candidates are a
/// handful of robots among a thousand (t* spreads over tens of percent at a pose), wide
/// enough to take a few Newton steps.
pub const COARSE: f64 = 1e-4;

/// Most references a pose keeps (the first solved robots): enough to follow the main
/// directions of the population's right-hand sides, few enough to stay cheap per draw.
pub const MAX_REFERENCES: usize = 24;

impl MarginBounds {
    /// From the reduced rows `a` (r × n, the assembly problem's columns without t) and
    /// the clearance bounds over those columns.
    pub fn new(a: &DMatrix<f64>, bounds: &[Bound]) -> MarginBounds {
        let (r, n) = a.shape();
        let mut column_u = vec![None; n];
        let mut groups = Vec::with_capacity(bounds.len());
        let mut n_u = 0;
        for b in bounds {
            groups.push((n_u, b.cols.len()));
            for &c in &b.cols {
                column_u[c] = Some((n_u, b.bound));
                n_u += 1;
            }
        }
        let passive: Vec<usize> = (0..n).filter(|&c| column_u[c].is_none()).collect();
        let q = null_of_transpose(a, &passive);
        let mut ac = DMatrix::zeros(r, n_u);
        for (c, u) in column_u.iter().enumerate() {
            if let Some((i, beta)) = *u {
                ac.set_column(i, &(a.column(c) * beta));
            }
        }
        let m = q.transpose() * ac;
        let mmt = &m * m.transpose();
        let mmt_pinv = pseudo_inverse(&mmt);
        MarginBounds {
            qt: q.transpose(),
            m,
            mmt_pinv,
            groups,
            column_u,
            refs: Vec::new(),
        }
    }

    /// Σ_B ‖v_B‖ and max_B ‖v_B‖ over the clearance groups of u-space vector `v`.
    pub(super) fn norms(&self, v: &DVector<f64>) -> (f64, f64) {
        let (mut sum, mut max) = (0.0f64, 0.0f64);
        for &(i, w) in &self.groups {
            let e = v.rows(i, w).norm();
            sum += e;
            max = max.max(e);
        }
        (sum, max)
    }

    /// c = Qᵀb (k) of the reduced right-hand side `b` (r): what t* is the gauge of.
    pub fn c_of(&self, b: &DVector<f64>) -> DVector<f64> {
        &self.qt * b
    }

    /// [lower, upper] bounds on t* for the reduced right-hand side `b` (r), from the
    /// minimum-norm pair and the references. The upper bound is +∞ when no primal point
    /// was found (the clearances may not reach b).
    pub fn bounds(&self, b: &DVector<f64>) -> (f64, f64) {
        let (lo, hi, _) = self.cheap(b);
        (lo, hi)
    }

    /// The bounds of [`MarginBounds::bounds`] tightened by the dense solver
    /// (`population::gauge`) to relative width [`COARSE`], or until `goal` decides them
    /// (its tightest bracket where it falls short).
    pub fn tightened(&self, b: &DVector<f64>, goal: Goal) -> (f64, f64) {
        let (mut lo, mut hi, start) = self.cheap(b);
        if hi - lo > COARSE * hi && lo > 0.0 && !goal.decides(lo, hi) {
            let c = &self.qt * b;
            let mut best = None;
            let t = self.tighten(&c, start.as_ref(), COARSE, goal, &mut best);
            if let Some(t) = t.or(best) {
                lo = lo.max(t.lo);
                hi = hi.min(t.hi);
            }
        }
        (lo, hi.max(lo))
    }

    /// The cheap bounds and the dual that gave the lower one (the dense solver's start).
    fn cheap(&self, b: &DVector<f64>) -> (f64, f64, Option<DVector<f64>>) {
        let c = &self.qt * b;
        let scale = c.norm();
        if scale == 0.0 {
            // Only the passives are needed (or nothing): t* = 0 (the solver's answer
            // to rounding) is decided by a solve.
            return (0.0, f64::INFINITY, None);
        }
        let lambda = &self.mmt_pinv * &c;
        let u = self.m.transpose() * &lambda;
        let (sigma, _) = self.norms(&u);
        let mut lo = if sigma > 0.0 {
            lambda.dot(&c) / sigma
        } else {
            0.0
        };
        // The reference whose dual bounds c best starts the dense solver.
        let mut start = None;
        for r in &self.refs {
            let l = r.dual.dot(&c);
            if l > lo {
                lo = l;
                start = Some(&r.dual);
            }
        }
        let start = start.cloned().unwrap_or(lambda);
        // M u = c to rounding makes u a primal point; else its upper bound is unknown.
        let reached = (&self.m * &u - &c).norm() <= ROUNDING * scale * (c.len() as f64);
        let mut hi = if reached {
            self.norms(&u).1
        } else {
            f64::INFINITY
        };
        if reached {
            for r in &self.refs {
                let alpha = r.c.dot(&c) / r.c2;
                hi = hi.min(self.norms(&(&u + &r.d * alpha)).1);
            }
        }
        (lo.max(0.0), hi.max(lo.max(0.0)), Some(start))
    }

    /// Keep a solved robot: its reduced right-hand side `b`, the equality rows' duals
    /// `z_eq` (Clarabel's sign: t* = −bᵀz) and the solution `x` (the problem's columns,
    /// t last). Ignored once [`MAX_REFERENCES`] are kept.
    pub fn add_reference(&mut self, b: &DVector<f64>, z_eq: &[f64], x: &[f64]) {
        if self.refs.len() >= MAX_REFERENCES {
            return;
        }
        let c = &self.qt * b;
        let c2 = c.norm_squared();
        let y = DVector::from_iterator(z_eq.len(), z_eq.iter().map(|z| -z));
        let lambda = &self.qt * y;
        let (sigma, _) = self.norms(&(self.m.transpose() * &lambda));
        if c2 == 0.0 || sigma <= 0.0 || !sigma.is_finite() {
            return;
        }
        // The solution in u-space, corrected onto M u = c (the solver meets the rows to
        // its tolerance only; the correction is of that size).
        let mut u = DVector::zeros(self.m.ncols());
        for (col, e) in self.column_u.iter().enumerate() {
            if let Some((i, beta)) = *e {
                u[i] = x[col] / beta;
            }
        }
        let residual = &c - &self.m * &u;
        u += self.m.transpose() * (&self.mmt_pinv * residual);
        let minimum = self.m.transpose() * (&self.mmt_pinv * &c);
        let t = self.norms(&u).1;
        self.refs.push(Reference {
            dual: lambda / sigma,
            c,
            c2,
            d: u - minimum,
            t,
        });
    }

    /// Robots kept as references.
    pub fn references(&self) -> usize {
        self.refs.len()
    }

    /// The largest t* of the references (0 when none): a scale for the bounds' gaps.
    pub fn reference_scale(&self) -> f64 {
        self.refs.iter().map(|r| r.t).fold(0.0, f64::max)
    }
}

/// An orthonormal basis (r × k) of {y : A_pᵀ y = 0}, A_p the `passive` columns of `a`
/// (each normalised: the null space does not depend on the columns' units). Singular
/// values at the rounding level of the largest count as zero: a direction the passives
/// barely move stays out of the basis, which keeps every dual point of it exact.
pub(super) fn null_of_transpose(a: &DMatrix<f64>, passive: &[usize]) -> DMatrix<f64> {
    let r = a.nrows();
    if passive.is_empty() {
        return DMatrix::identity(r, r);
    }
    let mut ap = DMatrix::zeros(r, passive.len().max(r));
    for (k, &c) in passive.iter().enumerate() {
        let col = a.column(c);
        let norm = col.norm();
        if norm > 0.0 {
            ap.set_column(k, &(col / norm));
        }
    }
    let svd = ap.svd(true, false);
    let u = svd.u.expect("u requested");
    let s = &svd.singular_values;
    let top = s.max();
    let line = ROUNDING * top.max(f64::MIN_POSITIVE);
    // Singular values of a padded square matrix: one per column of U.
    let keep: Vec<usize> = (0..r).filter(|&i| s[i] <= line).collect();
    DMatrix::from_fn(r, keep.len(), |i, j| u[(i, keep[j])])
}

/// The pseudo-inverse of a symmetric positive semi-definite matrix, singular values at
/// the rounding level of the largest dropped.
fn pseudo_inverse(a: &DMatrix<f64>) -> DMatrix<f64> {
    let k = a.nrows();
    if k == 0 {
        return DMatrix::zeros(0, 0);
    }
    let svd = a.clone().svd(true, true);
    let top = svd.singular_values.max();
    svd.pseudo_inverse(ROUNDING * top.max(f64::MIN_POSITIVE))
        .unwrap_or_else(|_| DMatrix::zeros(k, k))
}

#[cfg(test)]
mod tests;
