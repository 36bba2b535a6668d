//! How far a computed minimum-energy state can be from the exact one: a bound proven
//! from weak duality and the strong convexity of the energy in the elastic variables.
//!
//! # The bound
//!
//! The energy problem is min ½eᵀKe subject to Ax + s = b, s ∈ K, over x = (e, y): e the
//! elastic deformations (K ≻ 0, block-diagonal 6 × 6), y the clearance components and
//! passive motions. Its minimiser e₀ is unique (the objective is strictly convex in e).
//! For any z ∈ K* write Aᵀz = (a_e, a_y) and ê = −K⁻¹a_e. Every feasible x has
//! zᵀ(Ax − b) = −zᵀs ≤ 0, so
//!
//! ```text
//! ½eᵀKe ≥ ½eᵀKe + zᵀ(Ax − b) = ½‖e − ê‖²_K + D(z) + a_yᵀy,   D(z) = −½êᵀKê − bᵀz,
//! ```
//!
//! and at the exact minimiser, with |yⱼ| ≤ Yⱼ on the feasible set and E_ub ≥ E_min:
//!
//! ```text
//! ½‖e₀ − ê‖²_K ≤ E_ub − D(z) + Σⱼ |a_y,ⱼ| Yⱼ =: ρ,
//! ‖e* − e₀‖_K ≤ ‖e* − ê‖_K + √(2ρ).
//! ```
//!
//! E_ub is the energy of a feasible point built from the solution: its clearance
//! components pulled into their sets, then its elastic and passive components corrected
//! (least squares) until the closures hold to rounding. z is Clarabel's dual projected
//! onto K*, moved along the equality rows so that the passive motions (unbounded) keep
//! no residual; Yⱼ is the clearance for a clearance component and, for what rounding
//! leaves on a passive motion, R·max(scaleⱼ, |x*ⱼ|) with R =
//! [`SolveSettings::variable_bound`](super::SolveSettings::variable_bound), the same
//! assumption as the support bounds. The bound holds whatever the solver's status; a
//! loose solution only makes it loose. It scales as the square root of the gap: an
//! energy solved to 1e-13 relative pins the state to ~3e-7 of its energy norm.

use nalgebra::{DMatrix, DVector, Matrix6, Vector6};

use super::support::project_dual;
use crate::problem::{Cone, EnergyProblem};

/// Relative equality residual up to which the corrected point counts as feasible (the
/// closures hold to rounding: the residual of a dense least-squares solve is ~1e-16 of
/// the terms; 1e-12 leaves room for the conditioning of the closure rows).
pub const ROUNDING: f64 = 1e-12;

/// A clearance block counts as in contact (for the candidates below) when its slack is
/// below this fraction of its clearance. The choice only selects candidate points and
/// multipliers; each candidate's bound is valid, and the smallest is kept.
const CONTACT: f64 = 1e-4;

/// A state to hold, x̃ (SI, the energy problem's variables): the solution made feasible,
/// and the proven bound, in J, on ½(ẽ − e₀)ᵀK(ẽ − e₀) for its elastic part; None when no
/// feasible point could be built or a stiffness block is not positive definite.
/// `blocks`: (first variable, K) of every elastic block, as
/// [`elastic_blocks`](crate::problem::energy::elastic_blocks) gives them.
///
/// Candidates: the solution as returned, and the solution with its contacts snapped onto
/// their clearance boundaries (the interior-point iterate stops a little inside, which
/// costs energy); the dual as returned, and with the duals of the clearances out of
/// contact set to zero (an interior-point dual keeps them at μ/s > 0, which costs bᵀz).
pub fn state_error(
    en: &EnergyProblem,
    blocks: &[(usize, Matrix6<f64>)],
    x: &[f64],
    z: &[f64],
    variable_bound: f64,
) -> Option<(Vec<f64>, f64)> {
    let p = &en.problem;
    let n = p.n();
    let mut elastic = vec![false; n];
    for (first, _) in blocks {
        elastic[*first..first + 6]
            .iter_mut()
            .for_each(|e| *e = true);
    }
    let mut y_bound = vec![f64::INFINITY; n];
    for (b, _) in &en.clearances {
        for &c in &b.cols {
            y_bound[c] = b.bound;
        }
    }
    let slack =
        p.b.iter()
            .zip(p.a.mul_vec(x))
            .map(|(b, a)| b - a)
            .collect::<Vec<_>>();
    // Each matrix below is factored once for all the candidates it serves.
    let correction = Correction::new(en, &elastic);
    let (e_ub, xt) = [x.to_vec(), snapped(en, x, &slack)]
        .iter()
        .filter_map(|xc| feasible_energy(en, blocks, &correction, xc))
        .min_by(|a, b| a.0.total_cmp(&b.0))?;
    let mut best = f64::INFINITY;
    let from_primal = primal_dual(en, blocks, &xt, &slack);
    let a_dense = p.a.to_dense();
    let a_t = a_dense.transpose();
    let dual_fix = DualFix::new(p, &a_dense, &elastic);
    for zc in [z.to_vec(), cleaned(en, z, &slack), from_primal] {
        let z = dual_fix.corrected(p, &zc);
        let c = Candidate {
            x: &xt,
            z: &z,
            e_ub,
        };
        if let Some(d) = distance(p, &a_t, blocks, &elastic, &y_bound, &c, variable_bound) {
            best = best.min(d);
        }
    }
    best.is_finite().then_some((xt, 0.5 * best * best))
}

/// A feasible point x̃, a dual z ∈ K* and E_ub, the energy of x̃.
struct Candidate<'a> {
    x: &'a [f64],
    z: &'a DVector<f64>,
    e_ub: f64,
}

/// ‖e* − e₀‖_K ≤ ‖e* − ê‖_K + √(2ρ) for one dual z (see the module doc); None when a
/// stiffness block is not positive definite. `a_t`: Aᵀ, dense (n × m).
fn distance(
    p: &crate::problem::ConicProblem,
    a_t: &DMatrix<f64>,
    blocks: &[(usize, Matrix6<f64>)],
    elastic: &[bool],
    y_bound: &[f64],
    c: &Candidate,
    variable_bound: f64,
) -> Option<f64> {
    let (x, z, e_ub) = (c.x, c.z, c.e_ub);
    let a = a_t * z;
    let (mut dual, mut abs_sum) = (0.0, e_ub.abs());
    for (bi, zi) in p.b.iter().zip(z.iter()) {
        dual -= bi * zi;
        abs_sum += (bi * zi).abs();
    }
    let mut dist_center = 0.0;
    for (first, k) in blocks {
        let chol = k.cholesky()?;
        let a_b = Vector6::from_iterator((0..6).map(|i| a[first + i]));
        let e_hat = -chol.solve(&a_b);
        let half = 0.5 * e_hat.dot(&(k * e_hat));
        dual -= half;
        abs_sum += half;
        let d = Vector6::from_iterator((0..6).map(|i| x[first + i])) - e_hat;
        dist_center += d.dot(&(k * d));
    }
    let mut slack = 0.0;
    for j in (0..p.n()).filter(|&j| !elastic[j]) {
        let y = if y_bound[j].is_finite() {
            y_bound[j]
        } else {
            let typical = p.scale[j].max(x[j].abs());
            variable_bound * if typical > 0.0 { typical } else { 1.0 }
        };
        slack += a[j].abs() * y;
    }
    let rho = (e_ub - dual + slack + 4.0 * f64::EPSILON * (abs_sum + slack)).max(0.0);
    let dist = dist_center.sqrt() + (2.0 * rho).sqrt();
    dist.is_finite().then_some(dist)
}

/// How far a clearance block is from its boundary (its cone's slack), SI.
fn contact_gap(b: &crate::problem::select::Bound, row: usize, slack: &[f64]) -> f64 {
    if b.cols.len() == 1 {
        slack[row].min(slack[row + 1])
    } else {
        let tail = slack[row + 1..row + 1 + b.cols.len()]
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt();
        slack[row] - tail
    }
}

/// x with each clearance in contact moved onto its boundary (1D: to ±c on the side it
/// touches; a pair: radially out to c).
fn snapped(en: &EnergyProblem, x: &[f64], slack: &[f64]) -> Vec<f64> {
    let mut x = x.to_vec();
    for (b, row) in &en.clearances {
        if contact_gap(b, *row, slack) > CONTACT * b.bound {
            continue;
        }
        let norm = b.cols.iter().map(|&c| x[c] * x[c]).sum::<f64>().sqrt();
        if norm > 0.0 {
            b.cols.iter().for_each(|&c| x[c] *= b.bound / norm);
        }
    }
    x
}

/// The multipliers the feasible point x̃ implies: the closure rows' from the elastic
/// stationarity K ẽ + A_eᵀ z = 0 (least squares), each clearance in contact carrying what
/// its columns then need (A_yᵀz = 0), the others zero. Interior-point duals are accurate
/// only to ~√gap; these inherit the accuracy of x̃.
fn primal_dual(
    en: &EnergyProblem,
    blocks: &[(usize, Matrix6<f64>)],
    xt: &[f64],
    slack: &[f64],
) -> Vec<f64> {
    let a = &en.equalities.a;
    let mut z = vec![0.0; en.problem.m()];
    let r = a.nrows();
    let cols: Vec<usize> = blocks.iter().flat_map(|(f, _)| *f..f + 6).collect();
    if r == 0 || cols.is_empty() {
        return z;
    }
    let mut ke = DVector::zeros(cols.len());
    for (bi, (first, k)) in blocks.iter().enumerate() {
        let e = Vector6::from_iterator((0..6).map(|i| xt[first + i]));
        ke.rows_mut(6 * bi, 6).copy_from(&(k * e));
    }
    let ae_t = a.select_columns(cols.iter()).transpose();
    let Ok(z_eq) = ae_t.svd(true, true).solve(&(-ke), 0.0) else {
        return z;
    };
    z[..r].copy_from_slice(z_eq.as_slice());
    for (b, row) in &en.clearances {
        if contact_gap(b, *row, slack) > CONTACT * b.bound {
            continue;
        }
        let w: Vec<f64> = b.cols.iter().map(|&c| a.column(c).dot(&z_eq)).collect();
        if b.cols.len() == 1 {
            // Rows x ≤ c (z₁, +1) and −x ≤ c (z₂, −1): w + z₁ − z₂ = 0.
            if w[0] < 0.0 {
                z[*row] = -w[0];
            } else {
                z[row + 1] = w[0];
            }
        } else {
            // Rows (c; x) with A = (0; −I): w − z_w = 0, z_t = ‖z_w‖.
            z[*row] = w.iter().map(|v| v * v).sum::<f64>().sqrt();
            z[row + 1..row + 1 + w.len()].copy_from_slice(&w);
        }
    }
    z
}

/// z with the duals of the clearance blocks out of contact set to zero.
fn cleaned(en: &EnergyProblem, z: &[f64], slack: &[f64]) -> Vec<f64> {
    let mut z = z.to_vec();
    for (b, row) in &en.clearances {
        let dim = if b.cols.len() == 1 {
            2
        } else {
            1 + b.cols.len()
        };
        if contact_gap(b, *row, slack) > CONTACT * b.bound {
            z[*row..row + dim].iter_mut().for_each(|v| *v = 0.0);
        } else if b.cols.len() == 1 {
            // In contact on one side: the other side's row is far from active.
            let (lo, hi) = (*row, row + 1);
            let off = if slack[lo] > slack[hi] { lo } else { hi };
            z[off] = 0.0;
        }
    }
    z
}

/// The least-squares correction of [`feasible_energy`]: the columns it may move (elastic
/// and passive) and the SVD of the closure rows over them, in scaled units so that the
/// step does not depend on units; None without closure rows.
struct Correction {
    movable: Vec<usize>,
    svd: Option<nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>>,
}

impl Correction {
    fn new(en: &EnergyProblem, elastic: &[bool]) -> Correction {
        let p = &en.problem;
        let movable: Vec<usize> = (0..p.n())
            .filter(|&j| elastic[j] || !en.clearances.iter().any(|(bd, _)| bd.cols.contains(&j)))
            .collect();
        let a = &en.equalities.a;
        let svd = (a.nrows() > 0).then(|| {
            let mut am = a.select_columns(movable.iter());
            for (k, &j) in movable.iter().enumerate() {
                am.column_mut(k).scale_mut(p.scale[j]);
            }
            am.svd(true, true)
        });
        Correction { movable, svd }
    }
}

/// E_ub: the energy of the solution made feasible (clearances into their sets, then the
/// elastic and passive components corrected onto the closures); None when the
/// correction leaves more than [`ROUNDING`] of the closures' terms.
fn feasible_energy(
    en: &EnergyProblem,
    blocks: &[(usize, Matrix6<f64>)],
    correction: &Correction,
    x: &[f64],
) -> Option<(f64, Vec<f64>)> {
    let p = &en.problem;
    let mut xt = DVector::from_column_slice(x);
    for (b, _) in &en.clearances {
        let norm = b.cols.iter().map(|&c| xt[c] * xt[c]).sum::<f64>().sqrt();
        if norm > b.bound {
            let f = b.bound / norm * (1.0 - 4.0 * f64::EPSILON);
            b.cols.iter().for_each(|&c| xt[c] *= f);
        }
    }
    let (a, b) = (&en.equalities.a, &en.equalities.b);
    if let Some(svd) = &correction.svd {
        let r = b - a * &xt;
        let step = svd.solve(&r, 0.0).ok()?;
        for (k, &j) in correction.movable.iter().enumerate() {
            xt[j] += step[k] * p.scale[j];
        }
        let terms: f64 = b.amax()
            + a.abs()
                .column_iter()
                .zip(xt.iter())
                .map(|(c, v)| c.amax() * v.abs())
                .sum::<f64>();
        let left = (b - a * &xt).amax();
        if left.is_nan() || left > ROUNDING * terms {
            return None;
        }
    }
    let energy: f64 = blocks
        .iter()
        .map(|(first, k)| {
            let e = Vector6::from_iterator((0..6).map(|i| xt[first + i]));
            0.5 * e.dot(&(k * e))
        })
        .sum();
    energy.is_finite().then(|| {
        (
            energy * (1.0 + 4.0 * f64::EPSILON),
            xt.iter().copied().collect(),
        )
    })
}

/// The move of z along the equality rows (free in K*) that leaves the columns that are
/// not elastic (clearances, passive motions) without dual residual: the elastic columns
/// absorb theirs exactly through ê. The SVD of Aᵀ over (free columns × equality rows) is
/// taken once for every candidate dual.
struct DualFix {
    free: Vec<usize>,
    rows: Vec<usize>,
    /// Columns of A (dense) of the free variables, and the SVD with its tolerance.
    columns: Vec<DVector<f64>>,
    svd: Option<(nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>, f64)>,
}

impl DualFix {
    fn new(p: &crate::problem::ConicProblem, a: &DMatrix<f64>, elastic: &[bool]) -> DualFix {
        let free: Vec<usize> = (0..p.n()).filter(|&j| !elastic[j]).collect();
        let mut rows = Vec::new();
        let mut at = 0;
        for c in &p.cones {
            if let Cone::Zero(d) = c {
                rows.extend(at..at + d);
            }
            at += c.dim();
        }
        let columns = free.iter().map(|&j| a.column(j).into_owned()).collect();
        let svd = (!free.is_empty() && !rows.is_empty()).then(|| {
            // Aᵀ_{rows, free} Δz = residual on the free columns.
            let m = DMatrix::from_fn(free.len(), rows.len(), |i, k| a[(rows[k], free[i])]);
            (m.svd(true, true), 1e-12 * a.amax())
        });
        DualFix {
            free,
            rows,
            columns,
            svd,
        }
    }

    /// z projected onto K*, then moved along the equality rows.
    fn corrected(&self, p: &crate::problem::ConicProblem, z: &[f64]) -> DVector<f64> {
        let mut z = z.to_vec();
        project_dual(&p.cones, &mut z);
        let mut z = DVector::from_vec(z);
        let Some((svd, eps)) = &self.svd else {
            return z;
        };
        let r = DVector::from_iterator(self.free.len(), self.columns.iter().map(|c| c.dot(&z)));
        if let Ok(dz) = svd.solve(&r, *eps) {
            for (k, &i) in self.rows.iter().enumerate() {
                z[i] -= dz[k];
            }
        }
        z
    }
}
