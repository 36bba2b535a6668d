//! Degrees of freedom, platform mobility and idle joints at an assembled pose,
//! from the null spaces of the closure Jacobian (DESIGN §7 `initial_pose`).

use nalgebra::DMatrix;

use super::jacobian::{closure_jacobian, platform_jacobian};
use super::Data;
use crate::model::{JointRole, Model};

/// Relative singular-value threshold for ranks and null spaces.
const RANK_TOL: f64 = 1e-9;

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
}

/// Rank of a matrix and an orthonormal basis (columns) of its null space.
pub fn rank_and_null(a: &DMatrix<f64>) -> (usize, DMatrix<f64>) {
    let n = a.ncols();
    if n == 0 {
        return (0, DMatrix::zeros(0, 0));
    }
    // Pad to at least n rows so the SVD returns the full right basis.
    let mut padded = DMatrix::zeros(a.nrows().max(n), n);
    padded.rows_mut(0, a.nrows()).copy_from(a);
    let svd = padded.svd(false, true);
    let vt = svd.v_t.expect("v_t requested");
    let s_max = svd.singular_values.max();
    let tol = RANK_TOL * s_max.max(1.0);
    let keep: Vec<usize> = (0..n).filter(|&i| svd.singular_values[i] <= tol).collect();
    let mut null = DMatrix::zeros(n, keep.len());
    for (k, &i) in keep.iter().enumerate() {
        null.column_mut(k).copy_from(&vt.row(i).transpose());
    }
    (n - keep.len(), null)
}

fn rank(a: &DMatrix<f64>) -> usize {
    if a.ncols() == 0 || a.nrows() == 0 {
        return 0;
    }
    let s = a.singular_values();
    let tol = RANK_TOL * s.max().max(1.0);
    s.iter().filter(|&&v| v > tol).count()
}

/// Analyse the pose whose forward kinematics `data` holds.
pub fn mobility(model: &Model, data: &Data) -> Mobility {
    let n = model.tree.n_q;
    let jc = closure_jacobian(model, data);
    let (rank_c, null_c) = rank_and_null(&jc);
    let dof = n - rank_c;
    let mut out = Mobility {
        rank: rank_c,
        redundant_rows: jc.nrows() - rank_c,
        dof,
        mobility: None,
        locked_mobility: None,
        idle_dof: None,
        idle_joints: Vec::new(),
    };
    let Some(p) = &model.platform else {
        return out;
    };
    let jp = platform_jacobian(model, data, p);
    out.mobility = Some(rank(&(&jp * &null_c)));
    let actuated: Vec<usize> = model
        .actuated()
        .iter()
        .filter_map(|&j| model.tree.joints[j].q_index)
        .collect();
    let mut locked = DMatrix::zeros(jc.nrows() + actuated.len(), n);
    locked.rows_mut(0, jc.nrows()).copy_from(&jc);
    for (k, &i) in actuated.iter().enumerate() {
        locked[(jc.nrows() + k, i)] = 1.0;
    }
    let (_, null_l) = rank_and_null(&locked);
    out.locked_mobility = Some(rank(&(&jp * &null_l)));
    let mut still = DMatrix::zeros(jc.nrows() + 6, n);
    still.rows_mut(0, jc.nrows()).copy_from(&jc);
    still.rows_mut(jc.nrows(), 6).copy_from(&jp);
    let (_, null_i) = rank_and_null(&still);
    out.idle_dof = Some(null_i.ncols());
    out.idle_joints = (0..n)
        .filter(|&i| null_i.row(i).norm() > 1e-6)
        .map(|i| model.tree.q_joint[i])
        .filter(|&j| model.roles[j] != JointRole::Fixed)
        .collect();
    out
}
