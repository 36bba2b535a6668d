//! One certified evaluation of t*(b) = min { t : a x = b, x ∈ t·C } on the data of
//! [`GaugeData`], and of the cone problems of the branch and bound (a multiplier block
//! `k μ`, μ ≥ 0, added to the rows).
//!
//! Nothing rests on the solver's accuracy:
//! - **upper bound**: the solver's x, moved onto `a x = b − k μ⁺` exactly (least squares,
//!   `a` has full row rank) with μ⁺ = max(μ, 0), is a feasible point up to the rounding
//!   residual ρ; its scale max‖xₖ‖/βₖ plus t*(ρ) ≤ ‖ρ‖·R (R the radius of the polar set,
//!   [`GaugeData::polar_radius`]) bounds the optimum from above (sublinearity);
//! - **lower bound**: any y with h(aᵀy) > 0 (h the support function of C) gives
//!   ŷ = y / h(aᵀy) in the polar set P = { y : h(aᵀy) ≤ 1 }, and t*(b) ≥ ŷᵀb by weak
//!   duality (ŷᵀb = ŷᵀa x ≤ h(aᵀŷ)·t for every feasible (x, t)). y is the solver's
//!   multiplier of the equality rows.

use nalgebra::{DMatrix, DVector};

use crate::problem::worst::{affine_problem, gauge_problem, GaugeData};
use crate::solve::{self, SolveSettings, Status};
use crate::Result;

/// A certified evaluation.
#[derive(Debug, Clone)]
pub struct GaugeValue {
    /// The solve's status (the bounds below hold whatever it is).
    pub status: Status,
    /// A proven upper bound of the problem's optimum (+∞ when none could be proven).
    pub ub: f64,
    /// A proven lower bound of t*(b) (only for the problem without multipliers; 0 when
    /// none).
    pub lb: f64,
    /// The point of P from the solve's multipliers (r'; empty when none).
    pub y: DVector<f64>,
    /// Affine rule only: each direction's share of the binding clearance budgets,
    /// Σ over the bounds within 1 % of t of ‖x⁽ʲ⁾ₖ‖/βₖ (what fixing it can gain).
    pub shares: Vec<f64>,
}

impl GaugeValue {
    /// A solve that proves nothing (unbounded, infeasible or non-finite output): UB = +∞,
    /// LB = 0, no dual point.
    fn unproven(status: Status) -> GaugeValue {
        GaugeValue {
            status,
            ub: f64::INFINITY,
            lb: 0.0,
            y: DVector::zeros(0),
            shares: Vec::new(),
        }
    }
}

/// Evaluates `gauge_problem(data, b, k)` with certified bounds (module doc).
pub fn evaluate(
    data: &GaugeData,
    b: &DVector<f64>,
    k: Option<&DMatrix<f64>>,
    settings: &SolveSettings,
) -> Result<GaugeValue> {
    let (r, n) = data.a.shape();
    if r == 0 || b.iter().all(|&v| v == 0.0) && k.is_none() {
        // Nothing to close: x = 0, t = 0.
        return Ok(GaugeValue {
            status: Status::Solved,
            ub: 0.0,
            lb: 0.0,
            y: DVector::zeros(r),
            shares: Vec::new(),
        });
    }
    let problem = gauge_problem(data, b, k);
    let sol = solve::solve(&problem, settings)?;
    let finite = sol.x.iter().chain(&sol.z).all(|v| v.is_finite());
    if !finite || sol.status.is_primal_infeasible() || sol.status.is_dual_infeasible() {
        return Ok(GaugeValue::unproven(sol.status));
    }
    let ub = upper_bound(data, b, k, &sol.x[..n], &sol.x[n + 1..]);
    let y = DVector::from_iterator(r, sol.z[..r].iter().map(|z| -z));
    let h = data.clearance_support(&(data.a.transpose() * &y));
    let (y, lb) = if h > 0.0 && h.is_finite() {
        let y = y / h;
        let lb = if k.is_none() {
            y.dot(b).max(0.0) * (1.0 - 64.0 * f64::EPSILON)
        } else {
            0.0
        };
        (y, lb)
    } else {
        (DVector::zeros(0), 0.0)
    };
    Ok(GaugeValue {
        status: sol.status,
        ub,
        lb,
        y,
        shares: Vec::new(),
    })
}

/// The scale of the solver's x made feasible for `a x = b − k μ⁺` (module doc).
fn upper_bound(
    data: &GaugeData,
    b: &DVector<f64>,
    k: Option<&DMatrix<f64>>,
    x: &[f64],
    mu: &[f64],
) -> f64 {
    let mut rhs = b.clone();
    if let Some(k) = k {
        let mu = DVector::from_iterator(mu.len(), mu.iter().map(|m| m.max(0.0)));
        rhs -= k * mu;
    }
    let x = DVector::from_vec(crate::problem::eliminate::onto_equalities(
        &data.a,
        &rhs,
        x.iter().copied(),
    ));
    let residual = (&data.a * &x - &rhs).norm();
    let ub = (data.scale_of(&x) + residual * data.polar_radius) * (1.0 + 64.0 * f64::EPSILON);
    if ub.is_finite() {
        ub
    } else {
        f64::INFINITY
    }
}

/// Evaluates [`affine_problem`] with a certified upper bound: each block moved onto its
/// rows exactly (residual ρⱼ), the bound max over clearance bounds of Σⱼ‖x⁽ʲ⁾ₖ‖/βₖ plus
/// R·Σⱼ‖ρⱼ‖ (every robot's x(s) is within that of closing it; sublinearity). `y`: the
/// multipliers of block 0's rows scaled into P.
pub fn evaluate_affine(
    data: &GaugeData,
    b0: &DVector<f64>,
    dirs: &DMatrix<f64>,
    k: Option<&DMatrix<f64>>,
    settings: &SolveSettings,
) -> Result<GaugeValue> {
    let (r, n) = data.a.shape();
    let (problem, lay) = affine_problem(data, b0, dirs, k);
    let sol = solve::solve(&problem, settings)?;
    let finite = sol.x.iter().chain(&sol.z).all(|v| v.is_finite());
    if !finite || sol.status.is_primal_infeasible() || sol.status.is_dual_infeasible() {
        return Ok(GaugeValue::unproven(sol.status));
    }
    let mut use_k = vec![0.0; data.bounds.len()];
    // ‖x⁽ʲ⁾ₖ‖/βₖ per block (rows) and bound (columns).
    let mut usage = DMatrix::zeros(lay.blocks, data.bounds.len());
    let mut slack = 0.0;
    for j in 0..lay.blocks {
        let mut rhs = if j == 0 {
            b0.clone()
        } else {
            dirs.column(j - 1).into_owned()
        };
        if let (0, Some(k)) = (j, k) {
            let p = k.ncols();
            let mu = DVector::from_iterator(p, (0..p).map(|m| sol.x[lay.mu(m)].max(0.0)));
            rhs -= k * mu;
        }
        let x = DVector::from_vec(crate::problem::eliminate::onto_equalities(
            &data.a,
            &rhs,
            (0..n).map(|c| sol.x[lay.x(j, c)]),
        ));
        slack += (&data.a * &x - &rhs).norm();
        for (kb, (u, b)) in use_k.iter_mut().zip(&data.bounds).enumerate() {
            let norm = b.cols.iter().map(|&c| x[c] * x[c]).sum::<f64>().sqrt();
            *u += norm;
            usage[(j, kb)] = norm / b.bound;
        }
    }
    let scale = use_k
        .iter()
        .zip(&data.bounds)
        .map(|(u, b)| u / b.bound)
        .fold(0.0, f64::max);
    let ub = (scale + slack * data.polar_radius) * (1.0 + 64.0 * f64::EPSILON * lay.blocks as f64);
    let binding: Vec<usize> = (0..data.bounds.len())
        .filter(|&kb| use_k[kb] / data.bounds[kb].bound >= 0.99 * scale)
        .collect();
    let shares = (1..lay.blocks)
        .map(|j| binding.iter().map(|&kb| usage[(j, kb)]).sum())
        .collect();
    let y = DVector::from_iterator(r, sol.z[..r].iter().map(|z| -z));
    let h = data.clearance_support(&(data.a.transpose() * &y));
    let y = if h > 0.0 && h.is_finite() {
        y / h
    } else {
        DVector::zeros(0)
    };
    Ok(GaugeValue {
        status: sol.status,
        ub: if ub.is_finite() { ub } else { f64::INFINITY },
        lb: 0.0,
        y,
        shares,
    })
}
