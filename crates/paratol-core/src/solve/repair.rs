//! Points that set the branch and bound's lower bound, made feasible before they count.
//!
//! A support SOCP's solution meets the constraints only to the solver's tolerance. On a
//! thin set (outside the assembly zone the loaded contacts lie on their cones' boundaries)
//! a point a relative 4e-10 outside a translation clearance reaches an orientation error
//! 2e-7 (relative) above anything the set holds: the five-bar at (0.05, 0.45) m gave
//! LB = 1.0078981989e-3 rad against a proven UB of 1.0078979755e-3 rad. So a point only
//! counts once it is moved into the set: each simple set it leaves is pulled back onto
//! it (and held there), the equality rows are restored with the remaining variables
//! (least-norm in the scaled units, lengths and angles commensurate), and this repeats
//! until every simple set holds the point exactly. What the equalities keep of rounding,
//! e = A_eq y − b_eq (at most 1e-12 of each row's terms, or the point is refused), is charged
//! to the value: one more correction Δ (A_F Δ = −e over the variables not held) would
//! make them exact, and the value counted is ‖G y + g‖ − ‖G Δ‖ − a rounding margin. The
//! point is then in every simple set exactly and on the equalities to rounding: the
//! lower bound is attained to the rounding of the data, never to a solver's tolerance.

use nalgebra::{DMatrix, DVector};

use super::product::{Product, Simple};
use crate::kin::numeric_zero::ROUNDING;
use crate::problem::NormProblem;

/// A set counts as touched by a point within this fraction of its size of its boundary.
const NEAR: f64 = 1e-6;

/// Corrections tried before a point is given up.
const ROUNDS: usize = 8;

/// The largest equality residual, relative to its row's terms, a point may keep when
/// the corrections stall above rounding (ill-conditioned rows): what it may hide is
/// charged to the value by the last correction.
const ACCEPT: f64 = 1e-12;

/// The data of one problem that a repair needs.
#[derive(Debug, Clone)]
pub struct Repairer {
    product: Product,
    /// A_eq, |eq| × n, SI.
    a_eq: DMatrix<f64>,
    b_eq: DVector<f64>,
    scale: Vec<f64>,
    /// G (3 × n) and g.
    g: DMatrix<f64>,
    offset: [f64; 3],
    /// Points in every simple set and on the equalities to rounding (the origin, the
    /// known state, the seeds that pass): a point is shrunk toward them.
    references: Vec<Vec<f64>>,
}

/// One equation of the Gauss–Newton system: its entries (column, ∂/∂x), residual and
/// the rounding it is allowed.
type Equation = (Vec<(usize, f64)>, f64, f64);

/// A repaired point and the lower bound of the norm it proves.
#[derive(Debug, Clone, PartialEq)]
pub struct Repaired {
    pub x: Vec<f64>,
    /// G x + g.
    pub v: [f64; 3],
    /// ‖v‖ less what the equalities' rounding may hide: a lower bound of max ‖Gx + g‖.
    pub value: f64,
}

impl Repairer {
    /// None when the set is not a product of simple sets ([`Product::recognise`]).
    pub fn new(problem: &NormProblem) -> Option<Repairer> {
        let f = &problem.feasible;
        let product = Product::recognise(f)?;
        let dense = f.a.to_dense();
        let n = f.n();
        let rows = &product.eq_rows;
        let a_eq = DMatrix::from_fn(rows.len(), n, |r, j| dense[(rows[r], j)]);
        let b_eq = DVector::from_iterator(rows.len(), rows.iter().map(|&i| f.b[i]));
        let g = DMatrix::from_fn(3, n, |i, j| problem.norm_rows[i][j]);
        let offset = [0, 1, 2].map(|i| problem.norm_offset[i]);
        Some(Repairer {
            product,
            a_eq,
            b_eq,
            scale: f.scale.clone(),
            g,
            offset,
            references: Vec::new(),
        })
    }

    /// Keeps `x` as a reference point if it lies in every simple set (after a pull of a
    /// few roundings) and on the equalities to rounding.
    pub fn add_reference(&mut self, x: &[f64]) {
        if x.len() != self.scale.len() || x.iter().any(|v| !v.is_finite()) {
            return;
        }
        let mut y = x.to_vec();
        self.product.pull_inside(&mut y);
        if self.product.inside(&y) && self.within(&y, ACCEPT) {
            self.references.push(y);
        }
    }

    /// [`Self::repair_active`]; where it fails, the best, for each reference point c, of
    /// c + λ(y − c) with y the projection of `x` onto the equalities and λ ≤ 1 the
    /// largest that keeps every simple set (both ends on the equalities, so is the
    /// point); where that fails too, [`Self::repair_held`].
    pub fn repair(&self, x: &[f64]) -> Option<Repaired> {
        // The projection onto the touched boundaries first: it moves a solver's point by
        // what its tolerance put it outside, so nothing else can do much better, and each
        // candidate costs a few small SVDs (it runs for every point that raises LB).
        if let Some(r) = self.repair_active(x) {
            return Some(r);
        }
        // A projection that fails gives up on the point (as it always has: the figures
        // of every robot that certifies stay the same).
        self.shrunk(x)?.or_else(|| self.repair_held(x))
    }

    /// The best, for each reference point c, of c + λ(y − c) with y the projection of
    /// `x` onto the equalities and λ ≤ 1 the largest that keeps every simple set; None
    /// when no reference gives a point.
    pub fn repair_shrunk(&self, x: &[f64]) -> Option<Repaired> {
        if x.len() != self.scale.len() || x.iter().any(|v| !v.is_finite()) {
            return None;
        }
        self.shrunk(x).flatten()
    }

    /// [`Self::repair_shrunk`]; the outer None when the projection onto the equalities
    /// fails.
    fn shrunk(&self, x: &[f64]) -> Option<Option<Repaired>> {
        let mut best: Option<Repaired> = None;
        let all = vec![false; self.product.sets.len()];
        let mut y = x.to_vec();
        for _ in 0..3 {
            if self.settled(&y) {
                break;
            }
            let step = self.correction(&y, &all)?;
            y.iter_mut().zip(&step).for_each(|(a, d)| *a += d);
        }
        for c in &self.references {
            let d: Vec<f64> = y.iter().zip(c).map(|(a, b)| a - b).collect();
            let lambda = self.product.reach(c, &d) * (1.0 - 8.0 * f64::EPSILON);
            if lambda.is_nan() || lambda <= 0.0 {
                continue;
            }
            let z: Vec<f64> = c
                .iter()
                .zip(&d)
                .map(|(a, b)| a + lambda.min(1.0) * b)
                .collect();
            let mut z = z;
            self.product.pull_inside(&mut z);
            if let Some(r) = self.valued(z, &all) {
                if best.as_ref().is_none_or(|b| r.value > b.value) {
                    best = Some(r);
                }
            }
        }
        Some(best)
    }

    /// `x` moved into the set with its proven value (see the module doc): the sets it
    /// leaves held on their boundaries, the others restoring the equalities; None when
    /// they cannot.
    pub fn repair_held(&self, x: &[f64]) -> Option<Repaired> {
        let n = self.scale.len();
        if x.len() != n || x.iter().any(|v| !v.is_finite()) {
            return None;
        }
        self.held_from(x.to_vec(), vec![false; self.product.sets.len()])
    }

    /// For each reference point c: `x` with the sets c touches (within 1e-6 of their
    /// size of their boundary) set to c's values and held there, then as
    /// [`Self::repair_held`]. On a thin set the loaded contacts' slice of the set is
    /// their tangency point, the same for every feasible point, which a known feasible
    /// point holds exactly and a solver's point only to its tolerance. The best value.
    pub fn repair_anchored(&self, x: &[f64]) -> Option<Repaired> {
        let n = self.scale.len();
        if x.len() != n || x.iter().any(|v| !v.is_finite()) {
            return None;
        }
        self.references
            .iter()
            .filter_map(|c| {
                let held = self.product.near_boundary(c, NEAR);
                let mut y = x.to_vec();
                for (j, yj) in y.iter_mut().enumerate() {
                    if held[self.product.set_of[j]] {
                        *yj = c[j];
                    }
                }
                self.held_from(y, held)
            })
            .max_by(|a, b| a.value.total_cmp(&b.value))
    }

    /// The loop of [`Self::repair_held`] from `y` with the sets `held` already held.
    fn held_from(&self, mut y: Vec<f64>, mut held: Vec<bool>) -> Option<Repaired> {
        for _ in 0..ROUNDS {
            for (h, moved) in held.iter_mut().zip(self.product.pull_inside(&mut y)) {
                *h |= moved;
            }
            if self.settled(&y) {
                break;
            }
            let step = self.correction(&y, &held)?;
            y.iter_mut().zip(&step).for_each(|(a, d)| *a += d);
        }
        self.valued(y, &held)
    }

    /// `x` moved onto the boundaries it touches: the sets it leaves or nearly touches
    /// (within 1e-6 of their size) are held on their boundaries by Gauss–Newton
    /// steps on the equalities and those boundary equations together (least-norm in the
    /// scaled units), which converge from a solver's point where holding the sets fixed
    /// leaves too few variables for the equalities (a thin set, every loaded contact on
    /// its boundary).
    pub fn repair_active(&self, x: &[f64]) -> Option<Repaired> {
        let n = self.scale.len();
        if x.len() != n || x.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let mut active = self.product.near_boundary(x, NEAR);
        let mut y = x.to_vec();
        for _ in 0..4 {
            self.newton(&mut y, &active)?;
            // A set the steps pushed out joins the held ones.
            let out = self.product.near_boundary(&y, 0.0);
            let grew = out.iter().zip(&active).any(|(o, a)| *o && !*a);
            if !grew {
                break;
            }
            active.iter_mut().zip(&out).for_each(|(a, o)| *a |= *o);
        }
        self.product.pull_inside(&mut y);
        self.valued(y, &active)
    }

    /// Gauss–Newton steps on [`Self::active_system`] until its residuals are rounding.
    fn newton(&self, y: &mut [f64], active: &[bool]) -> Option<()> {
        let n = y.len();
        let mut last = f64::INFINITY;
        for _ in 0..ROUNDS {
            let (jac, res, tol) = self.active_system(y, active);
            let worst = res
                .iter()
                .zip(&tol)
                .map(|(r, t)| r.abs() / t)
                .fold(0.0, f64::max);
            // Done at rounding, or once a step no longer halves the residual (rounding
            // of the steps themselves).
            if worst <= 1.0 || worst > 0.5 * last {
                break;
            }
            last = worst;
            let scaled = DMatrix::from_fn(jac.nrows(), n, |r, j| jac[(r, j)] * self.scale[j]);
            let cut = ROUNDING * scaled.amax();
            let w = scaled.svd(true, true).solve(&(-res), cut).ok()?;
            for j in 0..n {
                y[j] += w[j] * self.scale[j];
            }
        }
        Some(())
    }

    /// The equalities and the boundary equations of the `active` sets at `y`: Jacobian
    /// (rows × n, SI), residuals, and the rounding each residual is allowed.
    fn active_system(&self, y: &[f64], active: &[bool]) -> (DMatrix<f64>, DVector<f64>, Vec<f64>) {
        let n = y.len();
        let mut rows: Vec<Equation> = Vec::new();
        for r in 0..self.a_eq.nrows() {
            let (mut s, mut mag) = (-self.b_eq[r], self.b_eq[r].abs());
            let entries: Vec<(usize, f64)> = (0..n).map(|j| (j, self.a_eq[(r, j)])).collect();
            for &(j, a) in &entries {
                s += a * y[j];
                mag += (a * y[j]).abs();
            }
            rows.push((entries, s, 64.0 * f64::EPSILON * mag));
        }
        for (set, _) in self.product.sets.iter().zip(active).filter(|(_, a)| **a) {
            match set {
                Simple::Ball { cols, coef, radius } => {
                    // (‖a∘y‖² − r²) / 2r: a length, its gradient (a²∘y) / r.
                    let q: f64 = cols
                        .iter()
                        .zip(coef)
                        .map(|(&c, a)| (a * y[c]).powi(2))
                        .sum();
                    let entries = cols
                        .iter()
                        .zip(coef)
                        .map(|(&c, a)| (c, a * a * y[c] / radius))
                        .collect();
                    let res = (q - radius * radius) / (2.0 * radius);
                    rows.push((entries, res, 64.0 * f64::EPSILON * radius));
                }
                Simple::Interval { col, lo, hi } => {
                    let bound = if (y[*col] - lo).abs() < (y[*col] - hi).abs() {
                        lo
                    } else {
                        hi
                    };
                    let tol = 64.0 * f64::EPSILON * bound.abs().max(hi - lo);
                    rows.push((vec![(*col, 1.0)], y[*col] - bound, tol));
                }
            }
        }
        let mut jac = DMatrix::zeros(rows.len(), n);
        let mut res = DVector::zeros(rows.len());
        let mut tol = Vec::with_capacity(rows.len());
        for (i, (entries, r, t)) in rows.into_iter().enumerate() {
            for (j, v) in entries {
                jac[(i, j)] = v;
            }
            res[i] = r;
            tol.push(t);
        }
        (jac, res, tol)
    }

    /// `y` with its value if it is in every simple set and on the equalities to rounding.
    fn valued(&self, y: Vec<f64>, held: &[bool]) -> Option<Repaired> {
        let n = y.len();
        if !self.product.inside(&y) || !self.within(&y, ACCEPT) {
            return None;
        }
        // The last correction, not applied: what the equalities' rounding may hide.
        let step = self.correction(&y, held).unwrap_or_else(|| vec![0.0; n]);
        let yv = DVector::from_column_slice(&y);
        let gy = &self.g * &yv;
        let v = [0, 1, 2].map(|i| gy[i] + self.offset[i]);
        let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let shift = (&self.g * DVector::from_column_slice(&step)).norm();
        // Rounding of v: each component is a sum of n + 1 terms.
        let terms: f64 = (0..3)
            .map(|i| {
                (0..n).map(|j| (self.g[(i, j)] * y[j]).abs()).sum::<f64>() + self.offset[i].abs()
            })
            .sum();
        let margin = (n as f64 + 4.0) * f64::EPSILON * (terms + norm);
        Some(Repaired {
            x: y,
            v,
            value: norm - shift - margin,
        })
    }

    /// Whether every equality row holds to its own rounding (a few ε of its terms).
    fn settled(&self, y: &[f64]) -> bool {
        self.within(y, 64.0 * f64::EPSILON)
    }

    /// Whether every equality row holds to `tol` of its terms.
    fn within(&self, y: &[f64], tol: f64) -> bool {
        (0..self.a_eq.nrows()).all(|r| {
            let (mut s, mut mag) = (-self.b_eq[r], self.b_eq[r].abs());
            for (j, yj) in y.iter().enumerate() {
                let t = self.a_eq[(r, j)] * yj;
                s += t;
                mag += t.abs();
            }
            s.abs() <= tol * mag
        })
    }

    /// The least-norm step (scaled units) over the variables of the sets not `held` that
    /// cancels the equality residual at `y`; None when those variables cannot.
    fn correction(&self, y: &[f64], held: &[bool]) -> Option<Vec<f64>> {
        let n = y.len();
        let mut step = vec![0.0; n];
        if self.a_eq.nrows() == 0 {
            return Some(step);
        }
        let e = &self.a_eq * DVector::from_column_slice(y) - &self.b_eq;
        let free: Vec<usize> = (0..n).filter(|&j| !held[self.product.set_of[j]]).collect();
        if free.is_empty() {
            return (e.amax() == 0.0).then_some(step);
        }
        let a = DMatrix::from_fn(self.a_eq.nrows(), free.len(), |r, k| {
            self.a_eq[(r, free[k])] * self.scale[free[k]]
        });
        let tol = ROUNDING * a.amax();
        let w = a.svd(true, true).solve(&(-e), tol).ok()?;
        for (k, &j) in free.iter().enumerate() {
            step[j] = w[k] * self.scale[j];
        }
        step.iter().all(|v| v.is_finite()).then_some(step)
    }
}
