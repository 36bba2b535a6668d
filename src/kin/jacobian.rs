//! Jacobians of the closure residuals and of the platform pose with respect to
//! the joint variables q, built from the same transported twists as the
//! linear error model.

use nalgebra::{DMatrix, DVector, Vector3};

use super::{screw, Data};
use crate::linear::{Source, SourceKind};
use crate::model::{ClosureKind, Frame, Model};

/// 6 × n_q twist Jacobian of a frame on `link`: column i is the twist of joint
/// q_joint[i], base axes at `o_f` (zero when the joint does not move the link).
pub fn frame_jacobian(model: &Model, data: &Data, link: usize, o_f: &Vector3<f64>) -> DMatrix<f64> {
    let tree = &model.tree;
    let mut jac = DMatrix::zeros(6, tree.n_q);
    for (i, &j) in tree.q_joint.iter().enumerate() {
        if tree.is_ancestor_joint(j, link) {
            let s = Source {
                kind: SourceKind::Passive,
                at: j,
            };
            jac.column_mut(i)
                .copy_from(&s.block(model, data, o_f).column(0));
        }
    }
    jac
}

/// Platform twist Jacobian, 6 × n_q, base axes at the frame origin.
pub fn platform_jacobian(model: &Model, data: &Data, frame: &Frame) -> DMatrix<f64> {
    let o = data.frame(frame).translation.vector;
    frame_jacobian(model, data, frame.link, &o)
}

/// Closure residual, m_c: per closure `pose_difference(T_0b, T_0a)` — rotation
/// vector and o_a − o_b for a weld, the translation alone for a point closure.
pub fn closure_residual(model: &Model, data: &Data) -> DVector<f64> {
    let rows: usize = model.closures.iter().map(|c| c.kind.rows()).sum();
    let mut r = DVector::zeros(rows);
    let mut k = 0;
    for c in &model.closures {
        let d = screw::pose_difference(&data.frame(&c.b), &data.frame(&c.a));
        let first = c.kind.first_row();
        r.rows_mut(k, c.kind.rows())
            .copy_from(&d.rows(first, c.kind.rows()));
        k += c.kind.rows();
    }
    r
}

/// Closure Jacobian, m_c × n_q: d(residual)/dq = J_a − J_b, rows as in
/// [`closure_residual`]; exact where the two frames coincide.
pub fn closure_jacobian(model: &Model, data: &Data) -> DMatrix<f64> {
    let rows: usize = model.closures.iter().map(|c| c.kind.rows()).sum();
    let mut jac = DMatrix::zeros(rows, model.tree.n_q);
    let mut k = 0;
    for c in &model.closures {
        let o_a = data.frame(&c.a).translation.vector;
        let o_b = data.frame(&c.b).translation.vector;
        let diff = frame_jacobian(model, data, c.a.link, &o_a)
            - frame_jacobian(model, data, c.b.link, &o_b);
        let first = c.kind.first_row();
        jac.rows_mut(k, c.kind.rows())
            .copy_from(&diff.rows(first, c.kind.rows()));
        k += c.kind.rows();
    }
    jac
}

/// Per closure, the translation (m) and rotation (rad) norms of its part of a residual
/// stacked as in [`closure_residual`] (component k ≥ 3 of the screw is a translation).
pub fn closure_mismatch(model: &Model, r: &DVector<f64>) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(model.closures.len());
    let mut k = 0;
    for c in &model.closures {
        let first = c.kind.first_row();
        let (mut lin, mut ang) = (0.0, 0.0);
        for i in 0..c.kind.rows() {
            let v = r[k + i] * r[k + i];
            if first + i < 3 {
                ang += v;
            } else {
                lin += v;
            }
        }
        out.push((f64::sqrt(lin), f64::sqrt(ang)));
        k += c.kind.rows();
    }
    out
}

/// One closure's mismatch at an assembled pose, for reports.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ClosureMismatch {
    pub closure: String,
    /// ‖o_a − o_b‖ (its closed components), m.
    pub residual_m: f64,
    /// Rotation left, rad.
    pub residual_rad: f64,
    /// Within `closure_tolerance`.
    pub within_tolerance: bool,
}

/// The mismatch of every closure at the pose `data` holds.
pub fn closure_mismatches(model: &Model, data: &Data) -> Vec<ClosureMismatch> {
    let t = &model.closure_tolerance;
    closure_mismatch(model, &closure_residual(model, data))
        .into_iter()
        .zip(&model.closures)
        .map(|((m, rad), c)| ClosureMismatch {
            closure: c.name.clone(),
            residual_m: m,
            residual_rad: rad,
            within_tolerance: m <= t.length && rad <= t.angle,
        })
        .collect()
}

/// Split a residual into its largest translation (m) and rotation (rad) parts.
pub fn residual_norms(model: &Model, r: &DVector<f64>) -> (f64, f64) {
    let (mut lin, mut ang) = (0.0f64, 0.0f64);
    let mut k = 0;
    for c in &model.closures {
        if c.kind == ClosureKind::Weld {
            ang = ang.max(r.rows(k, 3).norm());
            lin = lin.max(r.rows(k + 3, 3).norm());
        } else {
            lin = lin.max(r.rows(k, 3).norm());
        }
        k += c.kind.rows();
    }
    (lin, ang)
}
