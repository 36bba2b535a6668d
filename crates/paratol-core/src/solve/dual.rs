//! A dedicated support solver for a feasible set that is an affine slice of a product of
//! simple sets ([`Product`]): h(w) = max wᵀx subject to A x = b, x ∈ S₁ × … × S_k.
//!
//! # The dual and why its bound is a proof
//!
//! For any multipliers λ (one per equality row) and any feasible x,
//! wᵀx = (w − Aᵀλ)ᵀx + bᵀλ ≤ σ(w − Aᵀλ) + bᵀλ, σ the closed-form support function of the
//! product (a norm per ball, a vertex per interval). So φ(λ) = bᵀλ + σ(w − Aᵀλ) bounds
//! h(w) from above at every λ, whatever the accuracy of the method that chose λ: the
//! bound is evaluated directly in SI from the problem's own A and b, with a rounding
//! margin from the largest |xⱼ| each simple set allows (no assumed variable bound).
//!
//! # The method
//!
//! φ is a sum of norms of affine functions of λ (m variables, one per closure row left
//! after the passive elimination, 10 on the IRSbot-2). It is minimised by a barrier
//! method: each norm ‖pᵢ‖ becomes tᵢ ≥ ‖pᵢ‖ with the second-order cone's barrier
//! −log(tᵢ² − ‖pᵢ‖²), and tᵢ is eliminated in closed form, which leaves a
//! self-concordant function ψ_τ of λ alone whose damped Newton steps are m × m dense
//! solves. Along the path τ → ∞ the minimiser of ψ_τ carries a primal point strictly
//! inside every simple set and on the equalities up to the Newton residual, whose value
//! is within about k/τ of φ (k simple sets). The path is followed until that primal–dual
//! gap is below the target the branch and bound asks for, or, where the caller gives a
//! level its bound must be proven below, until the remaining gap is small against the
//! distance to that level; the caller repairs the primal point onto the equalities for
//! its lower bound ([`repair`](mod@super::repair)).
//!
//! Fewer Newton steps: a solve starts from the multipliers of the nearest objective
//! solved before on the same set, joined `WARM` back along that neighbour's path. At
//! each centre the path's tangent ẏ (one more solve with the Newton step's factor) gives
//! the predictor of the next centre and the extrapolated end y + τẏ (the path is
//! y* + c/τ to first order), whose dual value is often already within the target.
//! Variables are scaled by the problem's typical magnitudes and each simple set is
//! written as a unit ball, so the data are O(1) whatever the robot's size.

use nalgebra::{DMatrix, DVector};

use super::product::{Product, Simple};
use crate::problem::ConicProblem;

/// One simple set in the centred, scaled variables z: ‖zₖ / dₖ‖ ≤ 1 over its columns
/// (a ball's radius and coefficients, an interval's half-width, folded into d).
struct Block {
    cols: Vec<usize>,
}

/// The outcome of one dual solve.
#[derive(Debug, Clone, PartialEq)]
pub struct DualSupport {
    /// A rigorous upper bound on max wᵀx over the feasible set (SI).
    pub ub: f64,
    /// The primal point of the path (SI, length n): inside every simple set, on the
    /// equalities up to the Newton residual.
    pub x: Vec<f64>,
    /// Newton steps taken.
    pub steps: usize,
}

/// The solver for one feasible set; [`DualSolver::solve`] per objective.
pub struct DualSolver {
    product: Product,
    /// A (m × n) and b (m), SI, the problem's equality rows.
    a: DMatrix<f64>,
    b: DVector<f64>,
    /// Per variable: SI scale sⱼ, centre cⱼ (scaled), half-size dⱼ (scaled; 0 if fixed).
    scale: Vec<f64>,
    centre: Vec<f64>,
    half: Vec<f64>,
    /// The largest |xⱼ| the simple sets allow (SI), for the rounding margin.
    reach: Vec<f64>,
    /// Bt (n × m): row j = dⱼ sⱼ A[:, j]ᵀ / ρ, ρ the row norms (scaled rows).
    bt: DMatrix<f64>,
    /// β = (b − A x_c) / ρ, x_c the centre (SI).
    beta: DVector<f64>,
    row_norm: Vec<f64>,
    blocks: Vec<Block>,
    /// Recent solves, the warm starts of the next ones.
    history: Vec<Solved>,
    /// Where the next solve is kept once `history` is full.
    next_slot: usize,
    /// Newton steps of every solve so far.
    pub steps: usize,
}

/// Most Newton steps of one solve before it gives up (the caller falls back).
const MAX_STEPS: usize = 120;

/// The relative violation (of a unit ball, of a unit-norm equality row) up to which a
/// snapped point's value estimates the support from below when the path stops: the
/// stop only ends the path, the bound stays weak duality's.
const FIT: f64 = 1e-9;

/// A set the path point fills to within this fraction is taken as touched.
const SNAP: f64 = 1e-3;

/// How far back along a neighbour's path a warm start joins it (a factor on the τ the
/// neighbour stopped at): its multipliers are centred there for a nearby objective only.
const WARM: f64 = 100.0;

/// A remembered solve is a warm start when its objective is within this cosine.
const NEIGHBOUR_COS: f64 = 0.8;

/// Solves remembered for warm starts.
const HISTORY: usize = 32;

/// The fraction of its distance below the caller's level that a bound's remaining gap
/// may be (see [`DualSolver::solve`]).
const ROOM: f64 = 0.25;

/// A finished solve: its normalised scaled objective ŵ (and ‖ŵ‖), the path's multipliers
/// and the τ it stopped at.
struct Solved {
    wd: Vec<f64>,
    norm: f64,
    y: DVector<f64>,
    tau: f64,
}

impl DualSolver {
    /// The solver for `p`'s feasible set, or None when it is not a product of simple sets.
    pub fn new(p: &ConicProblem) -> Option<DualSolver> {
        let product = Product::recognise(p)?;
        let n = p.n();
        let dense = p.a.to_dense();
        let m = product.eq_rows.len();
        let a = DMatrix::from_fn(m, n, |r, j| dense[(product.eq_rows[r], j)]);
        let b = DVector::from_iterator(m, product.eq_rows.iter().map(|&i| p.b[i]));
        let scale: Vec<f64> = p
            .scale
            .iter()
            .map(|s| if *s > 0.0 { *s } else { 1.0 })
            .collect();
        let (mut centre, mut half, mut reach) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut blocks = Vec::new();
        for set in &product.sets {
            match set {
                Simple::Ball { cols, coef, radius } => {
                    for (&c, k) in cols.iter().zip(coef) {
                        half[c] = radius / (k * scale[c]);
                        reach[c] = radius / k;
                    }
                    if *radius > 0.0 {
                        blocks.push(Block { cols: cols.clone() });
                    }
                }
                Simple::Interval { col, lo, hi } => {
                    centre[*col] = 0.5 * (lo + hi) / scale[*col];
                    half[*col] = 0.5 * (hi - lo) / scale[*col];
                    reach[*col] = lo.abs().max(hi.abs());
                    if hi > lo {
                        blocks.push(Block { cols: vec![*col] });
                    }
                }
            }
        }
        if half.iter().chain(&centre).any(|v| !v.is_finite()) {
            return None;
        }
        let row_norm: Vec<f64> = (0..m)
            .map(|r| {
                let s = (0..n).map(|j| (a[(r, j)] * scale[j]).powi(2)).sum::<f64>();
                if s > 0.0 {
                    s.sqrt()
                } else {
                    1.0
                }
            })
            .collect();
        let bt = DMatrix::from_fn(n, m, |j, r| half[j] * scale[j] * a[(r, j)] / row_norm[r]);
        let xc = DVector::from_fn(n, |j, _| centre[j] * scale[j]);
        let res = &b - &a * xc;
        let beta = DVector::from_fn(m, |r, _| res[r] / row_norm[r]);
        Some(DualSolver {
            product,
            a,
            b,
            scale,
            centre,
            half,
            reach,
            bt,
            beta,
            row_norm,
            blocks,
            history: Vec::new(),
            next_slot: 0,
            steps: 0,
        })
    }

    /// Minimises the dual for the objective `w` (SI, length n) until its bound is within
    /// `tol` (SI) of the path's primal value, or within `rel` of the objective's own
    /// magnitude (Σ of its terms' sizes) where that is larger; None when the path stalls
    /// first (rounding at a target below what the data allow, an empty set) — the caller
    /// then falls back.
    ///
    /// `level` (SI, a value of wᵀx): the caller needs the full accuracy only where h
    /// reaches it. A bound proven below it stops once the remaining gap is a fraction
    /// `ROOM` of its distance to the level (the branch and bound's incumbent plus
    /// gap: such a vertex never holds a cell open, however loose).
    pub fn solve(
        &mut self,
        w: &[f64],
        tol: f64,
        rel: f64,
        level: Option<f64>,
    ) -> Option<DualSupport> {
        let n = self.scale.len();
        let m = self.beta.len();
        // p = d∘(ŵ − ...): the objective in the centred unit-ball variables, normalised.
        let wd: Vec<f64> = (0..n)
            .map(|j| w[j] * self.scale[j] * self.half[j])
            .collect();
        let omega = wd.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if !(omega.is_finite() && tol >= 0.0 && rel >= 0.0) {
            return None;
        }
        if omega == 0.0 || m == 0 && self.blocks.is_empty() {
            return self.finish(w, &DVector::zeros(m), &vec![0.0; n], 0);
        }
        let wd: Vec<f64> = wd.iter().map(|v| v / omega).collect();
        // The level in the scaled, centred objective (wᵀx = wᵀx_c + ω ŵᵀz).
        let at_centre: f64 = (0..n).map(|j| w[j] * self.centre[j] * self.scale[j]).sum();
        let level = level
            .map(|l| (l - at_centre) / omega)
            .filter(|l| l.is_finite());
        let k = self.blocks.len().max(1) as f64;
        let neighbour = self.nearest(&wd);
        let mut y = neighbour.map_or_else(|| DVector::zeros(m), |i| self.history[i].y.clone());
        let mut p = vec![0.0; n];
        let mut z = vec![0.0; n];
        let magnitude = self.residual(&wd, &y, &mut p).max(1.0);
        let scale_free: f64 = self.blocks.iter().map(|b| block_norm(b, &wd)).sum();
        let target = (tol / omega).max(rel * scale_free.max(1.0));
        if target.is_nan() || target <= 0.0 {
            return None;
        }
        // From a neighbouring direction's multipliers the path is joined further along:
        // its start is already near this optimum.
        let mut tau = match neighbour {
            Some(i) => (self.history[i].tau / WARM).max(k / magnitude),
            None => k / magnitude,
        };
        let mut steps = 0;
        let (best_y, path_tau) = loop {
            let before = steps;
            let (centred, tangent) = self.centre_at(&wd, &mut y, tau, &mut p, &mut steps)?;
            let (phi, lower) = self.primal(&wd, &y, tau, &mut p, &mut z);
            // The path's end, extrapolated: y(τ) ≈ y* + c/τ, so y* ≈ y + τ ẏ. Any
            // multipliers bound h, so where that end is lower it is the bound taken.
            let mut best = (phi, None);
            if let Some(t) = &tangent {
                let end = &y + t * tau;
                let v = self.residual(&wd, &end, &mut p) + self.beta.dot(&end);
                if v < phi {
                    best = (v, Some(end));
                }
            }
            let gap = best.0 - lower;
            let room = level.map_or(0.0, |l| ROOM * (l - best.0));
            // Half the target: the primal point is on the equalities only to the Newton
            // residual, and the certificate adds its rounding margin.
            if centred && (gap <= 0.5 * target || gap <= room) {
                break (best.1.unwrap_or_else(|| y.clone()), tau);
            }
            if steps >= MAX_STEPS || tau > 1e20 {
                return None;
            }
            // Longer steps along the path while centring stays cheap.
            let mu: f64 = if steps - before <= 2 { 30.0 } else { 8.0 };
            let mu = mu.min((2.0 * gap / target).max(2.0));
            // The predictor: the next centre is about y + τ ẏ (1 − 1/μ) (y ≈ y* + c/τ),
            // taken where it lowers the next barrier function.
            if let Some(t) = tangent {
                let next = &y + t * (tau * (1.0 - 1.0 / mu));
                if self.psi(&wd, &next, mu * tau, &mut p) < self.psi(&wd, &y, mu * tau, &mut p) {
                    y = next;
                }
            }
            tau *= mu;
        };
        self.steps += steps;
        self.remember(&wd, &y, path_tau);
        let mut x: Vec<f64> = (0..n)
            .map(|j| (self.centre[j] + z[j]) * self.scale[j])
            .collect();
        // The equality step may push a set a few roundings out: back inside, so the
        // point is in every set and on the equalities to that rounding.
        self.product.pull_inside(&mut x);
        self.finish(w, &best_y, &x, steps)
    }

    /// The remembered solve whose (normalised, scaled) objective is nearest `wd`, if any
    /// is within [`NEIGHBOUR_COS`] of it.
    fn nearest(&self, wd: &[f64]) -> Option<usize> {
        let norm = wd.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut best = None;
        let mut best_cos = NEIGHBOUR_COS;
        for (i, h) in self.history.iter().enumerate() {
            let dot: f64 = h.wd.iter().zip(wd).map(|(a, b)| a * b).sum();
            let cos = dot / (norm * h.norm);
            if cos > best_cos {
                best_cos = cos;
                best = Some(i);
            }
        }
        best
    }

    /// Keeps a finished solve for the warm starts of the next ones (the oldest goes
    /// once [`HISTORY`] are kept).
    fn remember(&mut self, wd: &[f64], y: &DVector<f64>, tau: f64) {
        let entry = Solved {
            wd: wd.to_vec(),
            norm: wd.iter().map(|v| v * v).sum::<f64>().sqrt(),
            y: y.clone(),
            tau,
        };
        if self.history.len() < HISTORY {
            self.history.push(entry);
        } else {
            self.history[self.next_slot] = entry;
            self.next_slot = (self.next_slot + 1) % HISTORY;
        }
    }

    /// p = d∘(ŵ − Btᵀ-part) per variable at y, and Σ‖p_block‖ (the norms' total).
    fn residual(&self, wd: &[f64], y: &DVector<f64>, p: &mut [f64]) -> f64 {
        let by = &self.bt * y;
        for j in 0..p.len() {
            p[j] = wd[j] - by[j];
        }
        self.blocks.iter().map(|b| block_norm(b, p)).sum()
    }

    /// Damped Newton steps on ψ_τ from y until the Newton decrement is small, with the
    /// path's tangent dy/dτ there; (false, None) when the step cap is reached, None when
    /// the Hessian fails.
    fn centre_at(
        &self,
        wd: &[f64],
        y: &mut DVector<f64>,
        tau: f64,
        p: &mut [f64],
        steps: &mut usize,
    ) -> Option<(bool, Option<DVector<f64>>)> {
        let m = y.len();
        let mut h = DMatrix::zeros(m, m);
        let mut g = DVector::zeros(m);
        let mut gt = DVector::zeros(m);
        let mut gb = DVector::zeros(m);
        while *steps < MAX_STEPS {
            self.residual(wd, y, p);
            h.fill(0.0);
            g.copy_from(&self.beta);
            g *= tau;
            // ∂∇ψ/∂τ at fixed y, for the tangent.
            gt.copy_from(&self.beta);
            for block in &self.blocks {
                let s = block_norm(block, p);
                let ts = tau * s;
                let q = (1.0 + ts * ts).sqrt();
                let alpha = tau * tau / (1.0 + q);
                let gamma = alpha * tau * tau / (q * (1.0 + q));
                let dalpha = (2.0 * tau * (1.0 + q) - tau * ts * ts / q) / (1.0 + q).powi(2);
                gb.fill(0.0);
                for &j in &block.cols {
                    let row = self.bt.row(j);
                    for r in 0..m {
                        gb[r] += p[j] * row[r];
                    }
                    for r in 0..m {
                        for c in 0..m {
                            h[(r, c)] += alpha * row[r] * row[c];
                        }
                    }
                }
                // ∇ψ = τβ − Σ Btᵀ α p; Hess = Σ Btᵀ (αI − γ ppᵀ) Bt.
                g.axpy(-alpha, &gb, 1.0);
                gt.axpy(-dalpha, &gb, 1.0);
                h.ger(-gamma, &gb, &gb, 1.0);
            }
            let chol = h.clone().cholesky()?;
            let dy = chol.solve(&(-&g));
            let lambda2 = -g.dot(&dy);
            *steps += 1;
            if !lambda2.is_finite() || lambda2 < 0.0 {
                return None;
            }
            // ψ_τ is finite everywhere (t is eliminated), so a full step is tried first
            // and halved until it decreases ψ enough (Armijo); the damped step
            // 1/(1 + λ) of self-concordance theory is the floor.
            let floor = 1.0 / (1.0 + lambda2.sqrt());
            let psi0 = self.psi(wd, y, tau, p);
            let mut t = 1.0;
            while t > floor {
                let trial = &*y + &dy * t;
                if self.psi(wd, &trial, tau, p) <= psi0 - 0.25 * t * lambda2 {
                    break;
                }
                t *= 0.5;
            }
            y.axpy(t.max(floor), &dy, 1.0);
            // Near the path (λ ≤ 0.1) the path's primal point is within a few per cent
            // of k/τ of the dual value: close enough to test the gap and move on.
            if lambda2 < 1e-2 {
                // H ẏ = −∂∇ψ/∂τ (at the last Hessian: the step was within the decrement).
                return Some((true, Some(-chol.solve(&gt))));
            }
        }
        Some((false, None))
    }

    /// ψ_τ(y) up to a constant: τβᵀy + Σ (qᵢ − log(1 + qᵢ)), qᵢ = √(1 + τ²‖pᵢ‖²)
    /// (the cone barrier with tᵢ eliminated).
    fn psi(&self, wd: &[f64], y: &DVector<f64>, tau: f64, p: &mut [f64]) -> f64 {
        self.residual(wd, y, p);
        let mut v = tau * self.beta.dot(y);
        for block in &self.blocks {
            let ts = tau * block_norm(block, p);
            let q = (1.0 + ts * ts).sqrt();
            v += q - q.ln_1p();
        }
        v
    }

    /// The path's primal point z at (y, τ), the dual value φ̂(y) and an estimate of the
    /// primal value below it (scaled): the larger of the path point's value moved onto
    /// the equalities to first order and that of the snapped point where it is in every
    /// set and on the equalities.
    fn primal(
        &self,
        wd: &[f64],
        y: &DVector<f64>,
        tau: f64,
        p: &mut [f64],
        z: &mut [f64],
    ) -> (f64, f64) {
        let phi = self.residual(wd, y, p) + self.beta.dot(y);
        z.iter_mut().for_each(|v| *v = 0.0);
        for block in &self.blocks {
            let ts = tau * block_norm(block, p);
            let f = tau / (1.0 + (1.0 + ts * ts).sqrt());
            for &j in &block.cols {
                // z in the unit ball: u = α p / τ, x̃ − c = d u.
                z[j] = f * p[j];
            }
        }
        let primal: f64 = wd.iter().zip(z.iter()).map(|(a, b)| a * b).sum();
        // z misses the equalities by r = β − Btᵀz; the nearest point on them is worth
        // about yᵀr more (ŵ = p + Bt y), so that is counted before the gap is judged.
        let mut r = self.beta.clone();
        for (j, zj) in z.iter().enumerate() {
            if *zj != 0.0 {
                r.axpy(-zj, &self.bt.row(j).transpose(), 1.0);
            }
        }
        let mut lower = primal + y.dot(&r);
        // A set the path point nearly fills is where the maximiser touches it: the point
        // returned sits on its boundary, so the repair of the lower bound holds it there
        // and restores the equalities with the others (the path point itself sits about
        // 1/(τ‖p‖) inside every set, which on a vertex-like maximum is all of the gap).
        let mut snapped = vec![false; z.len()];
        for block in &self.blocks {
            let s = block_norm(block, p);
            let f = tau / (1.0 + (1.0 + (tau * s).powi(2)).sqrt());
            if f * s > 1.0 - SNAP && s > 0.0 {
                for &j in &block.cols {
                    z[j] = p[j] / s * (1.0 - 4.0 * f64::EPSILON);
                    snapped[j] = true;
                }
            }
        }
        self.onto_equalities(z, &snapped);
        if self.fits(z) {
            lower = lower.max(wd.iter().zip(z.iter()).map(|(a, b)| a * b).sum());
        }
        // z is in unit-ball units; its SI value is rebuilt by the caller via `half`.
        for (j, v) in z.iter_mut().enumerate() {
            *v *= self.half[j];
        }
        (phi, lower)
    }

    /// Whether z (unit-ball units) is in every set and on the equalities, to [`FIT`].
    fn fits(&self, z: &[f64]) -> bool {
        if self.blocks.iter().any(|b| block_norm(b, z) > 1.0 + FIT) {
            return false;
        }
        let mut r = self.beta.clone();
        for (j, zj) in z.iter().enumerate() {
            if *zj != 0.0 {
                r.axpy(-zj, &self.bt.row(j).transpose(), 1.0);
            }
        }
        r.amax() <= FIT * (1.0 + self.beta.amax())
    }

    /// Moves the variables not `snapped` (unit-ball units) by the least-norm step that
    /// cancels the equality residual β − Btᵀz; leaves z as it is when they cannot.
    fn onto_equalities(&self, z: &mut [f64], snapped: &[bool]) {
        let m = self.beta.len();
        if m == 0 {
            return;
        }
        let mut r = self.beta.clone();
        let mut mm = DMatrix::zeros(m, m);
        for (j, zj) in z.iter().enumerate() {
            let row = self.bt.row(j).transpose();
            r.axpy(-zj, &row, 1.0);
            if !snapped[j] {
                mm.ger(1.0, &row, &row, 1.0);
            }
        }
        // A relative ridge keeps a rank-deficient set of free variables solvable.
        let ridge = 1e-14 * mm.diagonal().amax();
        for i in 0..m {
            mm[(i, i)] += ridge;
        }
        let Some(chol) = mm.cholesky() else { return };
        let eta = chol.solve(&r);
        for (j, zj) in z.iter_mut().enumerate() {
            if !snapped[j] {
                *zj += self.bt.row(j).transpose().dot(&eta);
            }
        }
    }

    /// The rigorous bound at scaled multipliers y (see the module doc), in SI.
    fn finish(&self, w: &[f64], y: &DVector<f64>, x: &[f64], steps: usize) -> Option<DualSupport> {
        let n = self.scale.len();
        let m = y.len();
        // λ = ω y / ρ in SI: any λ gives a bound; ω only rescales y.
        let wd_scale = (0..n)
            .map(|j| (w[j] * self.scale[j] * self.half[j]).abs())
            .fold(0.0f64, f64::max);
        let lambda: Vec<f64> = (0..m).map(|r| wd_scale * y[r] / self.row_norm[r]).collect();
        let gamma = (m as f64 + 4.0) * f64::EPSILON;
        let mut r = vec![0.0; n];
        let mut margin = 0.0;
        for j in 0..n {
            let (mut v, mut abs) = (w[j], w[j].abs());
            for (i, l) in lambda.iter().enumerate() {
                let t = self.a[(i, j)] * l;
                v -= t;
                abs += t.abs();
            }
            r[j] = v;
            margin += gamma * abs * self.reach[j];
        }
        let (sigma, sigma_abs) = self.product.support(&r);
        let (mut bl, mut bl_abs) = (0.0, 0.0);
        for (bi, l) in self.b.iter().zip(&lambda) {
            bl += bi * l;
            bl_abs += (bi * l).abs();
        }
        let ub = sigma + bl + margin + gamma * (sigma_abs + bl_abs + sigma.abs() + bl.abs());
        ub.is_finite().then(|| DualSupport {
            ub,
            x: x.to_vec(),
            steps,
        })
    }
}

/// ‖p‖ over a block's columns.
fn block_norm(b: &Block, p: &[f64]) -> f64 {
    b.cols.iter().map(|&j| p[j] * p[j]).sum::<f64>().sqrt()
}
