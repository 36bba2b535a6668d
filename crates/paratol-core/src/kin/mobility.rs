//! Degrees of freedom, platform mobility and idle joints at an assembled pose,
//! from the null spaces of the closure Jacobian (docs/design.md §7 `initial_pose`).
//!
//! Every rank is decided by [`super::numeric_zero`] on the weighted closure Jacobian
//! D_r J D_c (translation rows / L, prismatic columns × L), against its own largest singular
//! value: never against a block already projected.

use nalgebra::DMatrix;

use super::jacobian::{closure_jacobian, platform_jacobian};
use super::numeric_zero::{main_components, svd_full, weighted, Spectrum, Zero, ROUNDING};
use super::Data;
use crate::model::{JointRole, Model};

/// The mobility analysis of one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Mobility {
    /// Rank of the closure Jacobian.
    pub rank: usize,
    /// Closure rows that are linear combinations of others.
    pub redundant_rows: usize,
    /// Dimension of the joint motions that keep every closure.
    pub dof: usize,
    /// Dimension of the platform twist space with the actuators free (None without platform).
    pub mobility: Option<usize>,
    /// The same with the actuators locked (0 for a controllable robot).
    pub locked_mobility: Option<usize>,
    /// Dimension of the closure-keeping motions that leave the platform still.
    pub idle_dof: Option<usize>,
    /// Joints (indices) that take part in those motions.
    pub idle_joints: Vec<usize>,
    /// Actuated joints that move no end effector: with every other actuator locked they
    /// still move while every closure holds and the platform stays still.
    pub idle_actuators: Vec<usize>,
    /// Actuators beyond those the platform motion needs, when the locked mobility is 0:
    /// (actuators that are not idle) − (mobility − locked mobility). A redundantly
    /// actuated robot (more motors than degrees of freedom) has some; 0 otherwise.
    pub redundant_actuators: Option<usize>,
    /// Singular values of the closure Jacobian that were neither noise nor signal.
    pub warnings: Vec<RankWarning>,
}

/// A closure-Jacobian singular value between rounding noise and clear signal.
#[derive(Debug, Clone, PartialEq)]
pub struct RankWarning {
    /// σ / σ_max of the weighted closure Jacobian.
    pub relative: f64,
    /// The zero line, relative.
    pub line: f64,
    /// Counted as a free motion (at or below the line) or as a constraint.
    pub counted_free: bool,
    /// Joints that make up the motion (indices into `tree.joints`).
    pub joints: Vec<usize>,
    /// Closures whose rows it involves (indices into `model.closures`).
    pub closures: Vec<usize>,
}

impl RankWarning {
    /// The sentence `check` prints.
    pub fn describe(&self, model: &Model) -> String {
        let joints: Vec<&str> = self
            .joints
            .iter()
            .map(|&j| model.tree.joints[j].name.as_str())
            .collect();
        let closures: Vec<&str> = self
            .closures
            .iter()
            .map(|&c| model.closures[c].name.as_str())
            .collect();
        let how = if self.counted_free {
            "counted as a free motion: the closures block it only within the closure \
             tolerance (the geometry is taken as the ideal mechanism)"
        } else {
            "counted as blocked, but it is within 10× of the zero line: the pose is close to \
             a singularity, or the closure tolerance is too loose for this geometry"
        };
        format!(
            "the motion of {} is blocked by closure rows of {} only at σ/σ_max = {:.1e} \
             (zero line {:.1e}): {how}",
            joints.join(", "),
            closures.join(", "),
            self.relative,
            self.line
        )
    }
}

/// Rank of a matrix and an orthonormal basis (columns) of its null space, singular
/// values at or below `line` counting as zero.
pub fn rank_and_null_at(a: &DMatrix<f64>, line: f64) -> (usize, DMatrix<f64>) {
    let n = a.ncols();
    if n == 0 {
        return (0, DMatrix::zeros(0, 0));
    }
    let (s, _, v) = svd_full(a);
    let rank = s.iter().filter(|&&x| x > line).count();
    (rank, v.columns(rank, n - rank).into_owned())
}

/// [`rank_and_null_at`] at the rounding level of `a` (a matrix whose rows and columns are
/// already commensurate).
pub fn rank_and_null(a: &DMatrix<f64>) -> (usize, DMatrix<f64>) {
    rank_and_null_at(a, ROUNDING * largest_singular(a))
}

fn largest_singular(a: &DMatrix<f64>) -> f64 {
    if a.is_empty() {
        0.0
    } else {
        a.singular_values().max()
    }
}

/// Rank of `a` against the zero line of a reference scale.
fn rank_at(a: &DMatrix<f64>, line: f64) -> usize {
    if a.is_empty() {
        return 0;
    }
    a.singular_values().iter().filter(|&&v| v > line).count()
}

/// The closure Jacobian at the pose `data` holds, weighted by the zero rule `zero`
/// (rows × closure rows, n_q columns; translation rows / L, prismatic columns × L).
fn weighted_closure(model: &Model, data: &Data, zero: &Zero) -> DMatrix<f64> {
    weighted(
        &closure_jacobian(model, data),
        &zero.closure_rows(model),
        &zero.joint_columns(model),
    )
}

/// The joint motions that keep every closure at the pose `data` holds, decided by the zero
/// rule of `model` ([`Zero::of`]): an orthonormal basis (n_q × dof, one motion a column) of
/// the null space of the weighted closure Jacobian, in weighted joint coordinates (rad for
/// a rotation, m / L for a slide), so that `weighted(J, rows, zero.joint_columns(model))`
/// times it is the motion of whatever J describes. The `dof` of [`mobility`].
pub fn closure_motions(model: &Model, data: &Data) -> DMatrix<f64> {
    let n = model.tree.n_q;
    let zero = Zero::of(model);
    let (s, _, v) = svd_full(&weighted_closure(model, data, &zero));
    let s_ref = s.first().copied().unwrap_or(0.0);
    let rank = Spectrum::new(&s, zero.line(s_ref, 1.0)).rank;
    v.columns(rank, n - rank).into_owned()
}

/// Rank of the motions that rows `rows` (weighted, over q) give over the closure-keeping
/// motions `motions` (from [`closure_motions`]): the rows are judged against their own
/// unprojected scale, as the platform rows of [`mobility`] are.
pub fn motion_rank(rows: &DMatrix<f64>, motions: &DMatrix<f64>, zero: &Zero) -> usize {
    rank_at(&(rows * motions), zero.line(largest_singular(rows), 1.0))
}

/// Analyse the pose whose forward kinematics `data` holds.
pub fn mobility(model: &Model, data: &Data) -> Mobility {
    let n = model.tree.n_q;
    let zero = Zero::of(model);
    let cols = zero.joint_columns(model);
    let jc = weighted_closure(model, data, &zero);
    let (s, u, v) = svd_full(&jc);
    let s_ref = s.first().copied().unwrap_or(0.0);
    let spectrum = Spectrum::new(&s, zero.line(s_ref, 1.0));
    let rank_c = spectrum.rank;
    let null_c = v.columns(rank_c, n - rank_c).into_owned();
    let warnings = spectrum
        .between(&s, s_ref)
        .into_iter()
        .map(|i| {
            warning(
                model,
                &u,
                &v,
                i,
                s[i] / s_ref,
                spectrum.line / s_ref,
                i >= rank_c,
            )
        })
        .collect();
    let mut out = Mobility {
        rank: rank_c,
        redundant_rows: jc.nrows() - rank_c,
        dof: n - rank_c,
        mobility: None,
        locked_mobility: None,
        idle_dof: None,
        idle_joints: Vec::new(),
        idle_actuators: Vec::new(),
        redundant_actuators: None,
        warnings,
    };
    let platforms = model.platforms();
    if platforms.is_empty() {
        return out;
    }
    // Every end effector's rows stacked (6 per frame): the mobility is the dimension of
    // their joint motion, and an idle joint moves none of them.
    let rows6: Vec<f64> = (0..6).map(|k| zero.screw_row(k)).collect();
    let mut jp = DMatrix::zeros(6 * platforms.len(), n);
    for (k, p) in platforms.iter().enumerate() {
        let rows = weighted(&platform_jacobian(model, data, p), &rows6, &cols);
        jp.rows_mut(6 * k, 6).copy_from(&rows);
    }
    // The platform rows are judged against their own unprojected scale.
    let p_line = zero.line(largest_singular(&jp), 1.0);
    out.mobility = Some(motion_rank(&jp, &null_c, &zero));
    // Actuators locked: unit rows at the closure scale.
    let actuated: Vec<usize> = model
        .actuated()
        .iter()
        .filter_map(|&j| model.tree.joints[j].q_index)
        .collect();
    let scale = s_ref.max(1.0);
    let mut locked = DMatrix::zeros(jc.nrows() + actuated.len(), n);
    locked.rows_mut(0, jc.nrows()).copy_from(&jc);
    for (k, &i) in actuated.iter().enumerate() {
        locked[(jc.nrows() + k, i)] = scale;
    }
    let (_, null_l) = rank_and_null_at(&locked, zero.line(scale, 1.0));
    out.locked_mobility = Some(rank_at(&(&jp * &null_l), p_line));
    // Closures kept and the platform still: the platform rows brought to the closure scale.
    let jp_scale = largest_singular(&jp);
    let mut still = DMatrix::zeros(jc.nrows() + jp.nrows(), n);
    still.rows_mut(0, jc.nrows()).copy_from(&jc);
    if jp_scale > 0.0 {
        still
            .rows_mut(jc.nrows(), jp.nrows())
            .copy_from(&(&jp * (scale / jp_scale)));
    }
    let (_, null_i) = rank_and_null_at(&still, zero.line(scale, 1.0));
    out.idle_dof = Some(null_i.ncols());
    // A joint takes part when its share of an idle motion is above √relative: noise puts
    // O(relative / gap) there, a real participant O(1/√n).
    let share = zero.relative.sqrt();
    out.idle_joints = (0..n)
        .filter(|&i| null_i.row(i).norm() > share)
        .map(|i| model.tree.q_joint[i])
        .filter(|&j| model.roles[j] != JointRole::Fixed)
        .collect();
    out.idle_actuators = idle_actuators(model, &still, &actuated, scale, &zero);
    out.redundant_actuators = out.locked_mobility.filter(|&l| l == 0).map(|_| {
        let driving = actuated.len() - out.idle_actuators.len();
        driving.saturating_sub(out.mobility.unwrap_or(0))
    });
    out
}

/// Actuated joints (of `actuated`, q indices) that move no end effector: locking every
/// other actuator leaves a motion of this one that keeps the closures and the platform
/// still. `still` holds the weighted closure rows over the platform rows at scale `scale`.
/// An actuator of a redundantly actuated robot (a body yaw that the platform's yaw also
/// moves) takes part in a closure-keeping motion with the platform still, but only with
/// other actuators moving: it is not idle.
fn idle_actuators(
    model: &Model,
    still: &DMatrix<f64>,
    actuated: &[usize],
    scale: f64,
    zero: &Zero,
) -> Vec<usize> {
    let n = still.ncols();
    let share = zero.relative.sqrt();
    actuated
        .iter()
        .filter(|&&i| {
            let others: Vec<usize> = actuated.iter().copied().filter(|&k| k != i).collect();
            let mut m = DMatrix::zeros(still.nrows() + others.len(), n);
            m.rows_mut(0, still.nrows()).copy_from(still);
            for (r, &k) in others.iter().enumerate() {
                m[(still.nrows() + r, k)] = scale;
            }
            let (_, null) = rank_and_null_at(&m, zero.line(scale, 1.0));
            null.row(i).norm() > share
        })
        .map(|&i| model.tree.q_joint[i])
        .collect()
}

/// The warning for singular value i: the joints of its right vector, the closures of its
/// left vector.
fn warning(
    model: &Model,
    u: &DMatrix<f64>,
    v: &DMatrix<f64>,
    i: usize,
    relative: f64,
    line: f64,
    counted_free: bool,
) -> RankWarning {
    let vi: Vec<f64> = v.column(i).iter().copied().collect();
    let joints = main_components(&vi)
        .into_iter()
        .map(|k| model.tree.q_joint[k])
        .collect();
    let ui: Vec<f64> = u.column(i).iter().copied().collect();
    let mut closures = Vec::new();
    let mut row = 0;
    let rows = main_components(&ui);
    for (c, cl) in model.closures.iter().enumerate() {
        let k = cl.kind.rows();
        if rows.iter().any(|&r| (row..row + k).contains(&r)) {
            closures.push(c);
        }
        row += k;
    }
    RankWarning {
        relative,
        line,
        counted_free,
        joints,
        closures,
    }
}
