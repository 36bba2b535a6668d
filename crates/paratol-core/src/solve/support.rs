//! The support function h(u) = max_{x ∈ F} u·(Gx + g) of a [`NormProblem`], one SOCP
//! per direction (minimise cᵀx with c = −Gᵀu, P = 0), with a rigorous upper bound.
//!
//! # Why the upper bound is honest
//!
//! Let z be any vector in K* (Clarabel's dual iterate, projected onto K* to remove
//! rounding) and r = c + Aᵀz its dual residual. For every feasible x (Ax + s = b, s ∈ K):
//!
//! ```text
//! cᵀx = (r − Aᵀz)ᵀx = rᵀx − bᵀz + sᵀz ≥ −bᵀz − Σⱼ |rⱼ| Xⱼ      (sᵀz ≥ 0)
//! ```
//!
//! whenever |xⱼ| ≤ Xⱼ on F, hence h(u) = u·g − min cᵀx ≤ u·g + bᵀz + Σⱼ |rⱼ| Xⱼ. This
//! holds whatever Clarabel's status or gap (weak duality evaluated directly, so no gap
//! tolerance needs adding); a loose z only makes the bound loose. Xⱼ =
//! R · max(scaleⱼ, |x*ⱼ|) with R = [`SolveSettings::variable_bound`] is the one
//! assumption: the feasible set lies within R typical magnitudes of the origin. With
//! the default tolerances the whole slack ub − h(u) measures 4e-12 (box) and 2e-11
//! (ball) of h with R = 1e3 (tests/solve.rs `figures`), ≪ any useful gap. The bound is computed in the scaled units, where every term is O(1),
//! and a floating-point margin of 4ε times the sum of the absolute terms is added.
//!
//! The same evaluation with q = 0 checks a claim that F is empty
//! ([`SupportOracle::proves_empty`]): 0 ≤ sᵀz = bᵀz − rᵀx ≤ bᵀz + Σⱼ |rⱼ| Xⱼ for every
//! feasible x, so a negative right-hand side is a Farkas certificate. The solver's
//! `PrimalInfeasible` is only the reason to look: on a five-bar with a 6283 rad
//! clearance beside 20 µm ones it is returned for sets that hold the origin.

use super::check::check_norm_problem;
use super::dual::DualSolver;
use super::scaling::Scaling;
use super::{Session, Solution, SolveSettings, Status};
use crate::error::Result;
use crate::problem::{Cone, ConicProblem, NormProblem};

/// The relative accuracy floor of the dedicated solver when the caller sets an absolute
/// target: a few hundred roundings of the objective's magnitude, below which its Newton
/// steps are rounding.
const DUAL_FLOOR: f64 = 1e-13;

/// One support-function value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportValue {
    /// The SOCP's status.
    pub status: Status,
    /// A rigorous upper bound on h(u): +∞ if unbounded (or the bound failed), −∞ if F
    /// is empty.
    pub ub: f64,
    /// v = G x* + g at the SOCP's primal solution (NaN unless `status.is_solved()`).
    pub v: [f64; 3],
}

/// [`SupportValue`] with the maximiser x* (SI, length n).
#[derive(Debug, Clone, PartialEq)]
pub struct Support {
    pub value: SupportValue,
    pub x: Vec<f64>,
}

/// Repeated support evaluations on one Clarabel solver (only q changes).
pub struct SupportOracle {
    session: Session,
    /// G, 3 × n, SI.
    g: [Vec<f64>; 3],
    /// g, SI.
    offset: [f64; 3],
    variable_bound: f64,
    sol: Solution,
    q: Vec<f64>,
    z: Vec<f64>,
    /// Proven |y_j| bounds in scaled units (+∞ where none is known).
    bound_scaled: Vec<f64>,
    /// The dual correction that removes the residual of the unbounded variables:
    /// Δz on the zero-cone rows = −`correction` · r_free (dense, |rows| × |free|).
    correction: Option<(Vec<usize>, Vec<usize>, nalgebra::DMatrix<f64>)>,
    /// Support SOCPs solved so far.
    pub socps: usize,
    /// The feasible set and the settings, to rebuild the solver with iterative refinement.
    feasible: ConicProblem,
    settings: SolveSettings,
    refined: bool,
    /// The dedicated solver where the set is a product of simple sets ([`dual`](mod@super::dual)).
    /// Built on the first [`Self::set_target`] (nothing to pay when it is off).
    dual: Option<DualSolver>,
    /// [`Self::without_dual`]: never build it.
    dual_off: bool,
    /// Whether the dedicated solver has proven any evaluation on this set.
    dual_proved: bool,
    /// The dual solver's last primal point, and whether the last evaluation was its.
    dual_x: Vec<f64>,
    last_dual: bool,
    /// The absolute accuracy (SI) the caller needs of h; 0: Clarabel at
    /// [`SolveSettings::support_tol`], no dedicated solver.
    target: f64,
    /// Evaluations the dedicated solver could not prove to its target, solved by Clarabel.
    pub fallbacks: usize,
    /// The value of h above which the caller needs the full target ([`Self::set_level`]).
    level: Option<f64>,
}

impl SupportOracle {
    /// Checks the problem and builds its solver.
    pub fn new(problem: &NormProblem, settings: &SolveSettings) -> Result<SupportOracle> {
        check_norm_problem(problem)?;
        let f = &problem.feasible;
        let g = [0, 1, 2].map(|i| problem.norm_rows[i].clone());
        let q_magnitude = (0..f.n())
            .map(|j| f.scale[j] * (g[0][j].powi(2) + g[1][j].powi(2) + g[2][j].powi(2)).sqrt())
            .fold(0.0, f64::max);
        let scaling = Scaling::with_q_magnitude(f, q_magnitude);
        settings.validate()?;
        let session = Session::with_clarabel(f, scaling, settings.to_clarabel_support())?;
        let bound_scaled: Vec<f64> = if problem.variable_bounds.len() == f.n() {
            problem
                .variable_bounds
                .iter()
                .zip(&f.scale)
                .map(|(x, d)| x / d)
                .collect()
        } else {
            vec![f64::INFINITY; f.n()]
        };
        let correction = free_correction(&session, &bound_scaled);
        Ok(SupportOracle {
            session,
            bound_scaled,
            correction,
            g,
            offset: [0, 1, 2].map(|i| problem.norm_offset[i]),
            variable_bound: settings.variable_bound,
            sol: Solution::empty(f.n(), f.m()),
            q: vec![0.0; f.n()],
            z: vec![0.0; f.m()],
            socps: 0,
            feasible: f.clone(),
            settings: settings.clone(),
            refined: false,
            dual: None,
            dual_off: false,
            dual_proved: false,
            dual_x: Vec::new(),
            last_dual: false,
            target: 0.0,
            fallbacks: 0,
            level: None,
        })
    }

    /// The same oracle with Clarabel only (no dedicated solver): the reference the
    /// dedicated solver is checked against.
    pub fn without_dual(mut self) -> SupportOracle {
        self.dual = None;
        self.dual_off = true;
        self
    }

    /// Whether the last evaluation came from the dedicated solver.
    pub fn last_was_dual(&self) -> bool {
        self.last_dual
    }

    /// The absolute accuracy (SI) each later evaluation needs (the branch and bound's gap
    /// over a safety factor): the dedicated solver stops there, not at a fixed tolerance.
    pub fn set_target(&mut self, abs: f64) {
        self.target = abs;
        if self.dual.is_none() && !self.dual_off {
            self.dual = DualSolver::new(&self.feasible);
        }
    }

    /// The value of h (SI) below which an evaluation of the dedicated solver needs only a
    /// bound proven below it with room, not the full target (the branch and bound's
    /// incumbent plus gap: a vertex below it never holds a cell open); None: the full
    /// target everywhere.
    pub fn set_level(&mut self, level: Option<f64>) {
        self.level = level;
    }

    /// Newton steps of the dedicated solver so far (0 without one).
    pub fn dual_steps(&self) -> usize {
        self.dual.as_ref().map_or(0, |d| d.steps)
    }

    /// h(u) by the dedicated solver: None when there is none or it cannot prove the
    /// target (the caller falls back to Clarabel).
    fn eval_dual(&mut self, u: [f64; 3]) -> Option<SupportValue> {
        // Only a caller that states its accuracy and repairs the points it keeps (the
        // branch and bound) gets the dedicated solver: its point is on the equalities to
        // the Newton residual only, where Clarabel's meets them to its tolerance.
        if self.target <= 0.0 {
            return None;
        }
        let d = self.dual.as_mut()?;
        let w: Vec<f64> = (0..self.q.len())
            .map(|j| u[0] * self.g[0][j] + u[1] * self.g[1][j] + u[2] * self.g[2][j])
            .collect();
        let level = self.level.map(|l| l - dot(&u, &self.offset));
        let Some(s) = d.solve(&w, self.target, DUAL_FLOOR, level) else {
            self.fallbacks += 1;
            if !self.dual_proved {
                // A first evaluation that fails is the set's, not the direction's (a set
                // with no interior point leaves the barrier path no centre): Clarabel
                // for the rest, rather than the step cap at every direction.
                self.dual = None;
                self.dual_off = true;
            }
            return None;
        };
        self.dual_proved = true;
        let ug = dot(&u, &self.offset);
        let ub = ug + s.ub + 4.0 * f64::EPSILON * (ug.abs() + s.ub.abs());
        let v = [0, 1, 2].map(|i| dot(&self.g[i], &s.x) + self.offset[i]);
        self.dual_x = s.x;
        Some(SupportValue {
            status: Status::Solved,
            ub,
            v,
        })
    }

    /// h(u) for a unit vector u (any non-zero u works: h is positively homogeneous).
    pub fn eval(&mut self, u: [f64; 3]) -> Result<SupportValue> {
        if let Some(value) = self.eval_dual(u) {
            self.socps += 1;
            self.last_dual = true;
            return Ok(value);
        }
        self.last_dual = false;
        for (j, q) in self.q.iter_mut().enumerate() {
            *q = -(u[0] * self.g[0][j] + u[1] * self.g[1][j] + u[2] * self.g[2][j]);
        }
        self.session.set_q(&self.q)?;
        self.session.solve_into(&mut self.sol);
        self.socps += 1;
        if self.sol.status != Status::Solved && !self.refined {
            // Without refinement the KKT solves are less accurate; a solve that does not
            // end `Solved` is repeated, and every later one made, with it.
            let scaling = self.session.scaling().clone();
            self.session = Session::with_clarabel(
                &self.feasible,
                scaling,
                self.settings.to_clarabel_support_refined(),
            )?;
            self.refined = true;
            self.session.set_q(&self.q)?;
            self.session.solve_into(&mut self.sol);
            self.socps += 1;
        }
        let status = self.sol.status;
        let ug = dot(&u, &self.offset);
        let ub = if status.is_primal_infeasible() {
            f64::NEG_INFINITY
        } else if status.is_dual_infeasible() {
            f64::INFINITY
        } else {
            let b = ug + self.dual_bound_scaled(true) / self.session.scaling().alpha;
            if b.is_finite() {
                b
            } else {
                f64::INFINITY
            }
        };
        let v = if status.is_solved() {
            let x = &self.sol.x;
            [0, 1, 2].map(|i| dot(&self.g[i], x) + self.offset[i])
        } else {
            [f64::NAN; 3]
        };
        Ok(SupportValue { status, ub, v })
    }

    /// The last SOCP's primal solution x* (SI, length n).
    pub fn last_x(&self) -> &[f64] {
        if self.last_dual {
            &self.dual_x
        } else {
            &self.sol.x
        }
    }

    /// Whether the last SOCP's dual proves F empty (a Farkas certificate checked by weak
    /// duality, whatever the solver's status): with z ∈ K* (projected) and r = Aᵀz, every
    /// feasible x obeys 0 ≤ sᵀz = bᵀz − rᵀx ≤ bᵀz + Σⱼ|rⱼ|Xⱼ, so a negative right-hand
    /// side (rounding margin included) leaves no feasible x. Xⱼ as for the upper bound:
    /// the proven bound, else R typical magnitudes (the one assumption of the module doc);
    /// the residual of the unbounded variables is removed first. A status alone
    /// (`PrimalInfeasible` on badly scaled data) proves nothing.
    pub fn proves_empty(&mut self) -> bool {
        self.dual_bound_scaled(false) < 0.0
    }

    /// b'ᵀz + Σ|r'ⱼ|X'ⱼ + rounding margin, in scaled units (see the module doc), with
    /// r' = q' + A'ᵀz (`with_q`, the support's bound) or r' = A'ᵀz (a Farkas check, where
    /// no primal point exists to size X'ⱼ). X'ⱼ is the proven bound of the problem where
    /// there is one; the residual of the unbounded variables is first removed by moving z
    /// along the zero-cone rows (free in K*), so the assumed size R only multiplies what
    /// rounding leaves of it.
    fn dual_bound_scaled(&mut self, with_q: bool) -> f64 {
        let raw = self.session.scaled_solution();
        self.z.copy_from_slice(&raw.z);
        let (_, _, cones) = self.session.scaled_constraints();
        project_dual(cones, &mut self.z);
        if let Some((rows, free, c)) = &self.correction {
            let r = self.residual(with_q);
            let r_free = nalgebra::DVector::from_iterator(free.len(), free.iter().map(|&j| r[j]));
            let dz = c * r_free;
            for (k, &i) in rows.iter().enumerate() {
                self.z[i] -= dz[k];
            }
        }
        let (a, b, _) = self.session.scaled_constraints();
        let raw = self.session.scaled_solution();
        let q = self.session.scaled_q();
        let (mut bound, mut abs_sum) = (0.0, 0.0);
        for (bi, zi) in b.iter().zip(&self.z) {
            bound += bi * zi;
            abs_sum += (bi * zi).abs();
        }
        for (j, (&qj, yj)) in q.iter().zip(&raw.x).enumerate() {
            let qj = if with_q { qj } else { 0.0 };
            let (mut r, mut r_abs) = (qj, qj.abs());
            for k in a.colptr[j]..a.colptr[j + 1] {
                let t = a.nzval[k] * self.z[a.rowval[k]];
                r += t;
                r_abs += t.abs();
            }
            let y = if with_q { yj.abs() } else { 1.0 };
            let assumed = self.variable_bound * if y.is_finite() { y.max(1.0) } else { 1.0 };
            let x_bound = if self.bound_scaled[j].is_finite() {
                self.bound_scaled[j]
            } else {
                assumed
            };
            bound += r.abs() * x_bound;
            abs_sum += r_abs * x_bound;
        }
        bound + 4.0 * f64::EPSILON * abs_sum
    }

    /// r = q' + A'ᵀz (scaled) at the current z (A'ᵀz without `with_q`).
    fn residual(&self, with_q: bool) -> Vec<f64> {
        let (a, _, _) = self.session.scaled_constraints();
        let q = self.session.scaled_q();
        (0..q.len())
            .map(|j| {
                let qj = if with_q { q[j] } else { 0.0 };
                qj + (a.colptr[j]..a.colptr[j + 1])
                    .map(|k| a.nzval[k] * self.z[a.rowval[k]])
                    .sum::<f64>()
            })
            .collect()
    }
}

/// The least-norm dual correction on the zero-cone rows that cancels the residual of the
/// variables without a proven bound; None when every variable is bounded or no zero
/// rows exist.
fn free_correction(
    session: &Session,
    bound_scaled: &[f64],
) -> Option<(Vec<usize>, Vec<usize>, nalgebra::DMatrix<f64>)> {
    let free: Vec<usize> = (0..bound_scaled.len())
        .filter(|&j| !bound_scaled[j].is_finite())
        .collect();
    let (a, _, cones) = session.scaled_constraints();
    let mut rows = Vec::new();
    let mut at = 0;
    for c in cones {
        if let Cone::Zero(d) = c {
            rows.extend(at..at + d);
        }
        at += c.dim();
    }
    if free.is_empty() || rows.is_empty() {
        return None;
    }
    // M = A_{rows, free}ᵀ: |free| × |rows|; M Δz = r_free.
    let mut m = nalgebra::DMatrix::zeros(free.len(), rows.len());
    for (fj, &j) in free.iter().enumerate() {
        for k in a.colptr[j]..a.colptr[j + 1] {
            if let Some(ri) = rows.iter().position(|&r| r == a.rowval[k]) {
                m[(fj, ri)] = a.nzval[k];
            }
        }
    }
    let pinv = m.pseudo_inverse(1e-12).ok()?;
    Some((rows, free, pinv))
}

/// h(u) at one direction, with its maximiser: builds a solver for one SOCP.
pub fn support(problem: &NormProblem, u: [f64; 3], settings: &SolveSettings) -> Result<Support> {
    let mut oracle = SupportOracle::new(problem, settings)?;
    let value = oracle.eval(u)?;
    Ok(Support {
        value,
        x: oracle.last_x().to_vec(),
    })
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Projects z onto K* block by block: free on zero cones, z ≥ 0 on non-negative
/// cones, the (self-dual) second-order cone on SOC blocks.
pub fn project_dual(cones: &[Cone], z: &mut [f64]) {
    let mut at = 0;
    for cone in cones {
        let block = &mut z[at..at + cone.dim()];
        at += cone.dim();
        match cone {
            Cone::Zero(_) => {}
            Cone::Nonneg(_) => block.iter_mut().for_each(|v| *v = v.max(0.0)),
            Cone::Soc(_) => {
                let (t, w) = block.split_at_mut(1);
                let nw = w.iter().map(|v| v * v).sum::<f64>().sqrt();
                if nw <= t[0] {
                    continue;
                }
                if nw <= -t[0] {
                    t[0] = 0.0;
                    w.iter_mut().for_each(|v| *v = 0.0);
                    continue;
                }
                // The factor keeps the rounded result inside the cone.
                let a = 0.5 * (t[0] + nw);
                t[0] = a * (1.0 + 4.0 * f64::EPSILON);
                w.iter_mut().for_each(|v| *v *= a / nw);
            }
        }
    }
}
