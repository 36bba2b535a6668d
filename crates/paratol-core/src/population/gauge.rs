//! A dense certified solver for one robot's t* on a pose's shared matrices, so that most
//! (pose, robot) pairs need no interior-point solve (docs/population.md#speed).
//!
//! With M (k × n_u) and the clearance groups of [`MarginBounds`], t*(c) is the gauge
//! min { t : M u = c, ‖u_B‖ ≤ t } and its dual is 1 / min { σ(λ) : cᵀλ = 1 } with
//! σ(λ) = Σ_B ‖(Mᵀλ)_B‖. The dual is minimised by Newton's method on the smoothed
//! σ_μ(λ) = Σ_B √(‖(Mᵀλ)_B‖² + μ²), μ shrinking. Every iterate is checked, never trusted:
//!
//! - its λ gives the lower bound cᵀλ / σ(λ) (weak duality, σ exact);
//! - its gradient g_B = (Mᵀλ)_B / √(‖(Mᵀλ)_B‖² + μ²) (M g ∥ c at a smoothed optimum),
//!   scaled onto M u = c and corrected by the minimum-norm step, is a primal point: the
//!   upper bound max_B ‖u_B‖, kept only when M u = c holds to rounding.
//!
//! It stops once the two bounds are within the requested relative gap. The bracket is a
//! proof about the reduced problem the interior-point solver would solve, to rounding.

use nalgebra::{DMatrix, DVector};

use super::margin_bounds::MarginBounds;
use super::refine::Goal;
use crate::kin::numeric_zero::ROUNDING;

/// Newton steps one bracket may take before it gives up (the caller then solves).
pub const MAX_STEPS: usize = 60;

/// A certified bracket of t*, and the dual direction that gave its lower end.
#[derive(Debug, Clone)]
pub struct Tightened {
    pub lo: f64,
    pub hi: f64,
    /// λ with cᵀλ = 1 (k): the lower end is 1 / σ(λ).
    pub dual: DVector<f64>,
    /// The primal point of the upper end, u-space (n_u), when one was found.
    pub point: Option<DVector<f64>>,
    /// Newton steps taken.
    pub steps: usize,
}

impl MarginBounds {
    /// Σ_B ‖(Mᵀλ)_B‖ and the per-entry Mᵀλ (n_u).
    fn sigma(&self, lambda: &DVector<f64>) -> (f64, DVector<f64>) {
        let a = self.m.tr_mul(lambda);
        (self.norms(&a).0, a)
    }

    /// The smoothed objective σ_μ at Mᵀλ = `a`.
    fn smoothed(&self, a: &DVector<f64>, mu: f64) -> f64 {
        let mu2 = mu * mu;
        self.groups
            .iter()
            .map(|&(i, w)| (a.rows(i, w).norm_squared() + mu2).sqrt())
            .sum()
    }

    /// The primal point from a smoothed gradient g (n_u): α g + Mᵀ(MMᵀ)⁺(c − α M g) with
    /// α the least-squares fit of M g to c; None when M u = c does not hold to rounding.
    fn primal_from(&self, g: &DVector<f64>, c: &DVector<f64>) -> Option<DVector<f64>> {
        let mg = &self.m * g;
        let d = mg.norm_squared();
        if d <= 0.0 || !d.is_finite() {
            return None;
        }
        let mut u = g * (mg.dot(c) / d);
        let r = c - &self.m * &u;
        u += self.m.tr_mul(&(&self.mmt_pinv * r));
        let tol = ROUNDING * c.norm() * (c.len() as f64);
        ((&self.m * &u - c).norm() <= tol).then_some(u)
    }

    /// The primal point of the dual's active set at Mᵀλ = `a`: groups with
    /// ‖a_B‖ > 100 μ sit on the largest norm, u_B = t a_B/‖a_B‖ (complementary
    /// slackness), the others are free; t and the free entries solve M u = c in least
    /// squares, then the minimum-norm step closes it. None when M u = c does not hold.
    fn primal_active(&self, a: &DVector<f64>, c: &DVector<f64>, mu: f64) -> Option<DVector<f64>> {
        let k = self.m.nrows();
        let mut on = DVector::zeros(k);
        let mut free = Vec::new();
        for &(i, w) in &self.groups {
            let ab = a.rows(i, w);
            let n = ab.norm();
            if n > 100.0 * mu {
                for j in 0..w {
                    on += self.m.column(i + j) * (ab[j] / n);
                }
            } else {
                free.extend(i..i + w);
            }
        }
        let mut sys = DMatrix::zeros(k, 1 + free.len());
        sys.set_column(0, &on);
        for (j, &e) in free.iter().enumerate() {
            sys.set_column(1 + j, &self.m.column(e));
        }
        let z = sys.svd(true, true).solve(c, ROUNDING).ok()?;
        let t = z[0];
        let mut u = DVector::zeros(a.len());
        for &(i, w) in &self.groups {
            let n = a.rows(i, w).norm();
            if n > 100.0 * mu {
                for j in 0..w {
                    u[i + j] = t * a[i + j] / n;
                }
            }
        }
        for (j, &e) in free.iter().enumerate() {
            u[e] = z[1 + j];
        }
        let r = c - &self.m * &u;
        u += self.m.tr_mul(&(&self.mmt_pinv * r));
        let tol = ROUNDING * c.norm() * (c.len() as f64);
        ((&self.m * &u - c).norm() <= tol).then_some(u)
    }

    /// A certified bracket of t*(c) within relative gap `rel` (hi − lo ≤ rel·hi), or one
    /// that `goal` decides (wholly outside the range the caller needs), from the dual
    /// `start` (any λ with cᵀλ > 0; the minimum-norm one when None). None when c = 0 or
    /// neither was reached in [`MAX_STEPS`] Newton steps; `best` then holds the tightest
    /// bracket found.
    pub fn tighten(
        &self,
        c: &DVector<f64>,
        start: Option<&DVector<f64>>,
        rel: f64,
        goal: Goal,
        best: &mut Option<Tightened>,
    ) -> Option<Tightened> {
        let k = c.len();
        if k == 0 || c.norm() == 0.0 {
            return None;
        }
        let mut lambda = match start {
            Some(l) if l.dot(c) > 0.0 => l / l.dot(c),
            _ => {
                let l = &self.mmt_pinv * c;
                let s = l.dot(c);
                if s <= 0.0 || !s.is_finite() {
                    return None;
                }
                l / s
            }
        };
        let (mut sigma, mut a) = self.sigma(&lambda);
        let groups = self.groups.len().max(1) as f64;
        // The smoothing error of σ_μ is at most n·μ: start at a tenth of σ's scale per group.
        let mut mu = 0.1 * sigma / groups;
        let mut out = Tightened {
            lo: if sigma > 0.0 { 1.0 / sigma } else { 0.0 },
            hi: f64::INFINITY,
            dual: lambda.clone(),
            point: None,
            steps: 0,
        };
        for step in 0..MAX_STEPS {
            out.steps = step;
            let (grad, hess, g) = self.derivatives(&lambda, &a, mu);
            // The gradient's primal point alone tells when this μ's optimum is reached.
            let mut at_mu = f64::INFINITY;
            if let Some(u) = self.primal_from(&g, c) {
                at_mu = self.norms(&u).1;
                if at_mu < out.hi {
                    out.hi = at_mu;
                    out.point = Some(u);
                }
            }
            let stage_end = at_mu - out.lo <= 2.0 * groups * mu * out.lo * at_mu;
            // The active set's point (an SVD) where the gradient's is not enough: at the
            // end of each μ stage, and every few steps when a stage drags on.
            let active = (out.hi - out.lo > rel * out.hi && (stage_end || step % 4 == 3))
                .then(|| self.primal_active(&a, c, mu));
            if let Some(u) = active.flatten() {
                let hi = self.norms(&u).1;
                if hi < out.hi {
                    out.hi = hi;
                    out.point = Some(u);
                }
            }
            if out.hi - out.lo <= rel * out.hi || goal.decides(out.lo, out.hi) {
                return Some(out);
            }
            let Some(delta) = newton_step(&hess, &grad, c) else {
                break;
            };
            let decrement = -grad.dot(&delta);
            // Backtracking on σ_μ (Armijo, a quarter of the predicted decrease).
            let f0 = self.smoothed(&a, mu);
            let mut t = 1.0;
            let mut moved = false;
            for _ in 0..40 {
                let trial = &lambda + &delta * t;
                let at = self.m.tr_mul(&trial);
                if self.smoothed(&at, mu) <= f0 - 0.25 * t * decrement {
                    lambda = trial;
                    a = at;
                    moved = true;
                    break;
                }
                t *= 0.5;
            }
            // Keep cᵀλ = 1 against rounding drift; λ's lower bound is scale-free.
            let s = lambda.dot(c);
            lambda /= s;
            a /= s;
            sigma = self.norms(&a).0;
            if sigma > 0.0 && 1.0 / sigma > out.lo {
                out.lo = 1.0 / sigma;
                out.dual = lambda.clone();
            }
            // At this μ's optimum the gradient's primal point is within the smoothing
            // error n·μ/σ (relative) of the dual's bound: then, or when stuck, smooth less.
            if !moved || stage_end {
                if mu <= f64::EPSILON * sigma {
                    break;
                }
                mu *= 0.2;
            }
        }
        let tight = out.hi - out.lo <= rel * out.hi || goal.decides(out.lo, out.hi);
        let better = best.as_ref().is_none_or(|b| out.hi - out.lo < b.hi - b.lo);
        if tight {
            return Some(out);
        }
        if better {
            *best = Some(out);
        }
        None
    }

    /// Gradient (k), Hessian (k × k) of σ_μ at λ with Mᵀλ = `a`, and the per-entry
    /// gradient g (n_u) with ∇σ_μ = M g.
    fn derivatives(
        &self,
        _lambda: &DVector<f64>,
        a: &DVector<f64>,
        mu: f64,
    ) -> (DVector<f64>, DMatrix<f64>, DVector<f64>) {
        let k = self.m.nrows();
        let mu2 = mu * mu;
        let mut g = DVector::zeros(a.len());
        let mut hess = DMatrix::zeros(k, k);
        let mut ma = DVector::zeros(k);
        for &(i, w) in &self.groups {
            let ab = a.rows(i, w);
            let s = (ab.norm_squared() + mu2).sqrt();
            // M_B (I/s − a aᵀ/s³) M_Bᵀ as rank-one updates (no allocation per group).
            ma.fill(0.0);
            for j in 0..w {
                g[i + j] = ab[j] / s;
                let col = self.m.column(i + j);
                hess.ger(1.0 / s, &col, &col, 1.0);
                ma.axpy(ab[j], &col, 1.0);
            }
            hess.ger(-1.0 / (s * s * s), &ma, &ma, 1.0);
        }
        (&self.m * &g, hess, g)
    }
}

/// The Newton step Δ of min σ_μ s.t. cᵀΔ = 0: Δ = −H⁻¹(∇ + ν c), ν from cᵀΔ = 0. A
/// ridge at rounding of H's scale keeps the directions σ_μ is flat in solvable.
fn newton_step(hess: &DMatrix<f64>, grad: &DVector<f64>, c: &DVector<f64>) -> Option<DVector<f64>> {
    let k = hess.nrows();
    let ridge = ROUNDING * hess.diagonal().amax().max(f64::MIN_POSITIVE);
    let h = hess + DMatrix::identity(k, k) * ridge;
    let chol = h.cholesky()?;
    let x1 = chol.solve(grad);
    let x2 = chol.solve(c);
    let d = c.dot(&x2);
    if d <= 0.0 || !d.is_finite() {
        return None;
    }
    let nu = -c.dot(&x1) / d;
    let delta = -(x1 + x2 * nu);
    delta.iter().all(|v| v.is_finite()).then_some(delta)
}
