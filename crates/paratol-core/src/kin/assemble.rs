//! The assembly solve: damped least squares (Levenberg–Marquardt through an
//! SVD, so rank-deficient closure Jacobians converge) on all joint variables,
//! with the closures plus the prescribed platform coordinates or actuators.

use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, UnitQuaternion, Vector3};

use super::jacobian::{closure_jacobian, closure_residual, platform_jacobian, residual_norms};
use super::numeric_zero::{weighted, Zero, ROUNDING};
use super::{forward_kinematics, Data};
use crate::model::{Model, PlatformCoord};

/// One prescribed value of the assembly solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Prescribed {
    /// A platform coordinate in the base frame (m, or rad for roll/pitch/yaw, ZYX).
    Platform(PlatformCoord, f64),
    /// A joint value (joint index), m or rad.
    Joint(usize, f64),
}

/// Settings of the solve.
#[derive(Debug, Clone, Copy)]
pub struct AssemblyOptions {
    pub max_iterations: usize,
    /// Convergence: every target residual below this (m and rad), and every closure either
    /// below it or within the model's `closure_tolerance` (the mismatch of a CAD export).
    pub tolerance: f64,
    /// The iterations go on while they improve, down to this residual: the joint values
    /// then come out to machine precision even where the Jacobian is badly conditioned.
    pub polish: f64,
    /// Largest change of any joint variable in one step (rad or m): keeps the
    /// solve in the assembly mode it starts in.
    pub max_step: f64,
}

impl Default for AssemblyOptions {
    fn default() -> Self {
        AssemblyOptions {
            max_iterations: 200,
            tolerance: 1e-10,
            polish: 1e-15,
            max_step: 0.3,
        }
    }
}

/// Outcome of the solve. Not converging is an outcome (an unreachable pose).
#[derive(Debug, Clone)]
pub struct Assembly {
    pub q: DVector<f64>,
    pub converged: bool,
    pub iterations: usize,
    /// Largest closure translation residual (m) and rotation residual (rad).
    pub residual_m: f64,
    pub residual_rad: f64,
    /// Largest residual of the prescribed values.
    pub target_residual: f64,
}

/// Roll, pitch, yaw (URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)).
pub fn rpy(r: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (roll, pitch, yaw) = r.euler_angles();
    Vector3::new(roll, pitch, yaw)
}

fn wrap(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    (a + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI
}

/// d rpy / dω (3 × 3) for an angular velocity ω in base axes, by central differences
/// of the exact map (exact enough for a Newton step; singular at pitch = ±90°).
fn rpy_rate(r: &UnitQuaternion<f64>) -> Matrix3<f64> {
    let h = 1e-7;
    let mut e = Matrix3::zeros();
    for i in 0..3 {
        let mut w = Vector3::zeros();
        w[i] = h;
        let plus = rpy(&(UnitQuaternion::from_scaled_axis(w) * r));
        let minus = rpy(&(UnitQuaternion::from_scaled_axis(-w) * r));
        for k in 0..3 {
            e[(k, i)] = wrap(plus[k] - minus[k]) / (2.0 * h);
        }
    }
    e
}

/// Residual and Jacobian of the prescribed values, appended below the closures.
fn targets(
    model: &Model,
    data: &Data,
    q: &DVector<f64>,
    prescribed: &[Prescribed],
) -> (DVector<f64>, DMatrix<f64>) {
    let n = model.tree.n_q;
    let mut r = DVector::zeros(prescribed.len());
    let mut jac = DMatrix::zeros(prescribed.len(), n);
    let platform = model
        .platform
        .as_ref()
        .map(|p| (data.frame(p), platform_jacobian(model, data, p)));
    for (k, t) in prescribed.iter().enumerate() {
        match *t {
            Prescribed::Joint(j, v) => {
                let i = model.tree.joints[j]
                    .q_index
                    .expect("prescribed joints move");
                r[k] = q[i] - v;
                jac[(k, i)] = 1.0;
            }
            Prescribed::Platform(c, v) => {
                let (t_0_p, jp) = platform
                    .as_ref()
                    .expect("prescribed platform needs a platform frame");
                let idx = PlatformCoord::ALL
                    .iter()
                    .position(|&x| x == c)
                    .expect("known coordinate");
                if idx < 3 {
                    r[k] = t_0_p.translation.vector[idx] - v;
                    jac.row_mut(k).copy_from(&jp.row(3 + idx));
                } else {
                    let e = rpy_rate(&t_0_p.rotation);
                    r[k] = wrap(rpy(&t_0_p.rotation)[idx - 3] - v);
                    let rows = e * jp.rows(0, 3);
                    jac.row_mut(k).copy_from(&rows.row(idx - 3));
                }
            }
        }
    }
    (r, jac)
}

/// Row and column weights of the solve: closure rows as in [`Zero::closure_rows`], target
/// rows by their unit (lengths / L) times `w_t`, columns by [`Zero::joint_columns`]; the
/// least squares then weighs metres against radians through L, and its SVD decides which
/// directions are free with the same zero line as the mobility analysis.
struct Weighting {
    rows: Vec<f64>,
    cols: Vec<f64>,
    closure_rows: usize,
}

impl Weighting {
    fn new(model: &Model, prescribed: &[Prescribed], w_t: f64) -> Weighting {
        let zero = Zero::of(model);
        let mut rows = zero.closure_rows(model);
        let closure_rows = rows.len();
        for p in prescribed {
            let length = match *p {
                Prescribed::Platform(c, _) => !c.is_angle(),
                Prescribed::Joint(j, _) => !model.tree.joints[j].kind.is_rotational(),
            };
            rows.push(w_t * if length { 1.0 / zero.length } else { 1.0 });
        }
        Weighting {
            rows,
            cols: zero.joint_columns(model),
            closure_rows,
        }
    }
}

/// The weighted residual `r` unweighted: closures within tolerance and targets met.
fn within(model: &Model, w: &Weighting, r: &DVector<f64>, exact: f64) -> bool {
    let rc = DVector::from_fn(w.closure_rows, |i, _| r[i] / w.rows[i]);
    let targets_met = (w.closure_rows..r.len()).all(|i| (r[i] / w.rows[i]).abs() <= exact);
    targets_met && closures_within(model, &rc, exact)
}

/// Weighted residual and Jacobian (closures then targets), D_r r and D_r J D_c.
fn system(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    prescribed: &[Prescribed],
    w: &Weighting,
) -> (DVector<f64>, DMatrix<f64>) {
    forward_kinematics(model, data, q);
    let rc = closure_residual(model, data);
    let jc = closure_jacobian(model, data);
    let (rt, jt) = targets(model, data, q, prescribed);
    let m = rc.len() + rt.len();
    let mut r = DVector::zeros(m);
    r.rows_mut(0, rc.len()).copy_from(&rc);
    r.rows_mut(rc.len(), rt.len()).copy_from(&rt);
    let mut jac = DMatrix::zeros(m, model.tree.n_q);
    jac.rows_mut(0, rc.len()).copy_from(&jc);
    jac.rows_mut(rc.len(), rt.len()).copy_from(&jt);
    for i in 0..m {
        r[i] *= w.rows[i];
    }
    (r, weighted(&jac, &w.rows, &w.cols))
}

/// Weight of the prescribed rows. Where the closures cannot meet exactly (a CAD export
/// within `closure_tolerance`), least squares trades the prescribed values against the
/// mismatch left, by about mismatch / w²: w² = 10 · tolerance.length / options.tolerance
/// keeps that trade ten times below the target tolerance.
fn target_weight(model: &Model, options: &AssemblyOptions) -> f64 {
    (10.0 * model.closure_tolerance.length / options.tolerance)
        .sqrt()
        .max(1.0)
}

/// Every closure within the model's closure tolerance (or `exact`, m and rad).
pub fn closures_within(model: &Model, rc: &DVector<f64>, exact: f64) -> bool {
    let t = &model.closure_tolerance;
    super::jacobian::closure_mismatch(model, rc)
        .iter()
        .all(|&(m, rad)| m <= t.length.max(exact) && rad <= t.angle.max(exact))
}

/// Levenberg–Marquardt on the weighted system from `q0`, the targets weighted by `w_t`:
/// the final q and the iterations used.
fn solve(
    model: &Model,
    data: &mut Data,
    q0: &DVector<f64>,
    prescribed: &[Prescribed],
    options: &AssemblyOptions,
    w_t: f64,
) -> (DVector<f64>, usize) {
    let mut q = q0.clone();
    let w = Weighting::new(model, prescribed, w_t);
    let mut slow_steps = 0;
    let (mut r, mut jac) = system(model, data, &q, prescribed, &w);
    let mut cost = r.norm_squared();
    let mut mu = 1e-8;
    let mut iterations = 0;
    while !q.is_empty() && iterations < options.max_iterations && r.amax() > options.polish {
        iterations += 1;
        let svd = jac.clone().svd(true, true);
        let (u, vt) = (svd.u.as_ref().expect("u"), svd.v_t.as_ref().expect("v_t"));
        let s_max = svd.singular_values.max().max(1e-300);
        let ur = u.transpose() * &r;
        let cut = ROUNDING * s_max;
        // Stationary: the Gauss–Newton step would lower ‖r‖² by no more than rounding (a
        // mismatch no joint motion reduces): stop instead of damping on.
        let predicted: f64 = (0..svd.singular_values.len())
            .filter(|&i| svd.singular_values[i] > cut)
            .map(|i| ur[i] * ur[i])
            .sum();
        if predicted <= ROUNDING * cost {
            break;
        }
        let mut accepted = false;
        let mut slow = false;
        for _ in 0..40 {
            let damp = mu * s_max * s_max;
            let mut step = DVector::zeros(q.len());
            for (i, &s) in svd.singular_values.iter().enumerate() {
                if s > cut {
                    step -= vt.row(i).transpose() * (s / (s * s + damp) * ur[i]);
                }
            }
            for (x, c) in step.iter_mut().zip(&w.cols) {
                *x *= c;
            }
            let big = step.amax();
            if big > options.max_step {
                step *= options.max_step / big;
            }
            let trial = &q + &step;
            let (rt, jt) = system(model, data, &trial, prescribed, &w);
            let c = rt.norm_squared();
            if c.is_finite() && c < cost {
                slow = c > 1e-2 * cost;
                q = trial;
                r = rt;
                jac = jt;
                cost = c;
                mu = (mu / 10.0).max(1e-12);
                accepted = true;
                break;
            }
            mu *= 10.0;
        }
        // Within the closure tolerance and no longer converging fast (‖r‖ down by less than
        // 10× in two steps running, where Gauss–Newton near a solution gains orders of
        // magnitude): the mismatch left is the geometry's (a CAD export), not the solve's;
        // polishing on would only let least squares drift along the motions the closures
        // barely block.
        slow_steps = if slow { slow_steps + 1 } else { 0 };
        if !accepted || (slow_steps >= 2 && within(model, &w, &r, options.tolerance)) {
            break;
        }
    }
    (q, iterations)
}

/// Solve the closures and prescribed values from `q0` (warm start).
/// `data` holds the final pose's placements on return.
///
/// The prescribed rows weigh as the closures. When the closures then meet only within the
/// tolerance and least squares traded the prescribed values against that mismatch, the
/// solve goes on from there with the prescribed rows weighted by `target_weight`, which
/// meets them to the tolerance.
pub fn assemble(
    model: &Model,
    data: &mut Data,
    q0: &DVector<f64>,
    prescribed: &[Prescribed],
    options: &AssemblyOptions,
) -> Assembly {
    let (mut q, mut iterations) = solve(model, data, q0, prescribed, options, 1.0);
    forward_kinematics(model, data, &q);
    let (rt, _) = targets(model, data, &q, prescribed);
    if !prescribed.is_empty() && rt.amax() > options.tolerance {
        let rc = closure_residual(model, data);
        if closures_within(model, &rc, options.tolerance) {
            let w_t = target_weight(model, options);
            let (q2, more) = solve(model, data, &q, prescribed, options, w_t);
            q = q2;
            iterations += more;
        }
    }
    forward_kinematics(model, data, &q);
    let rc = closure_residual(model, data);
    let (residual_m, residual_rad) = residual_norms(model, &rc);
    let (rt, _) = targets(model, data, &q, prescribed);
    let target_residual = rt.amax();
    let closed = rc.amax() <= options.tolerance || closures_within(model, &rc, options.tolerance);
    Assembly {
        converged: closed && target_residual <= options.tolerance,
        q,
        iterations,
        residual_m,
        residual_rad,
        target_residual,
    }
}

/// Every actuated joint held at its nominal value (its `workspace.initial` value, else 0):
/// the initial assembly moves only the passive joints, so an actuator the file does not
/// name stays at 0 rather than drifting with the solve (docs/tolerance-file.md,
/// `workspace`).
pub fn held_actuators(model: &Model) -> Vec<Prescribed> {
    model
        .actuated()
        .into_iter()
        .map(|j| Prescribed::Joint(j, nominal(model, j)))
        .collect()
}

/// The actuators `workspace.initial` names, held at their values (the fallback of the
/// initial assembly when holding every actuator at its nominal value does not close).
pub fn named_actuators(model: &Model) -> Vec<Prescribed> {
    model
        .workspace
        .initial
        .iter()
        .filter(|(j, _)| model.roles[*j] == crate::model::JointRole::Actuated)
        .map(|&(j, v)| Prescribed::Joint(j, v))
        .collect()
}

/// A joint's nominal value: its `workspace.initial` value, else 0.
pub fn nominal(model: &Model, j: usize) -> f64 {
    model
        .workspace
        .initial
        .iter()
        .find(|(k, _)| *k == j)
        .map_or(0.0, |&(_, v)| v)
}

/// Rotation matrix of roll, pitch, yaw (for tests and reports).
pub fn rotation_rpy(v: &Vector3<f64>) -> Rotation3<f64> {
    Rotation3::from_euler_angles(v.x, v.y, v.z)
}
