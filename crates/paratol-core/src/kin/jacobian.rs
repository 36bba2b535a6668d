//! Jacobians of the closure residuals and of the platform pose with respect to
//! the joint variables q, built from the same transported twists as the
//! linear error model.

use nalgebra::{DMatrix, DVector, Vector3};

use super::sources::{Source, SourceKind};
use super::{screw, Data};
use crate::model::{ClosureKind, Frame, Model};

/// 6 × n_q twist Jacobian of a frame on `link`: column i is the twist of joint
/// q_joint\[i\], base axes at `o_f` (zero when the joint does not move the link).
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

/// Closure residual, m_c, per closure [angular rows; linear rows] (see
/// [`crate::model::ClosureKind::rows`]): for a weld `pose_difference(T_0b, T_0a)`
/// (rotation vector, then o_a − o_b), for a point o_a − o_b; a revolute cut gives
/// u_i · (z_b × z_a) and o_a − o_b, a prismatic one the rotation vector and
/// u_i · (o_a − o_b), with z the shared axis of each frame and u_1, u_2 across
/// z_a (base axes). Zero exactly when the closure holds.
pub fn closure_residual(model: &Model, data: &Data) -> DVector<f64> {
    let rows: usize = model.closures.iter().map(|c| c.kind.rows()).sum();
    let mut r = DVector::zeros(rows);
    let mut k = 0;
    for c in &model.closures {
        let (t_0_a, t_0_b) = (data.frame(&c.a), data.frame(&c.b));
        let d = screw::pose_difference(&t_0_b, &t_0_a);
        let [u1, u2] = c.across(&t_0_a);
        let gap = d.fixed_rows::<3>(3).into_owned();
        let block: Vec<f64> = match c.kind {
            ClosureKind::Weld => d.iter().copied().collect(),
            ClosureKind::Point => gap.iter().copied().collect(),
            ClosureKind::Revolute => {
                let z_a = t_0_a.rotation * c.axis.into_inner();
                let z_b = t_0_b.rotation * c.axis.into_inner();
                let tilt = z_b.cross(&z_a);
                vec![u1.dot(&tilt), u2.dot(&tilt), gap.x, gap.y, gap.z]
            }
            ClosureKind::Prismatic => vec![d[0], d[1], d[2], u1.dot(&gap), u2.dot(&gap)],
            ClosureKind::Coupling => vec![c
                .coupling
                .as_ref()
                .map_or(0.0, |cp| super::coupling::residual(model, data, cp))],
        };
        r.rows_mut(k, block.len())
            .copy_from(&DVector::from_vec(block));
        k += c.kind.rows();
    }
    r
}

/// Closure Jacobian, m_c × n_q: d(residual)/dq = S (J_a − J_b), rows as in
/// [`closure_residual`], S the closure's selection at frame `a`
/// ([`crate::model::Closure::selection`]); exact where the closure holds (for a
/// prismatic cut the turn of u_i with frame `a` over the gap along the axis is added).
pub fn closure_jacobian(model: &Model, data: &Data) -> DMatrix<f64> {
    let rows: usize = model.closures.iter().map(|c| c.kind.rows()).sum();
    let mut jac = DMatrix::zeros(rows, model.tree.n_q);
    let mut k = 0;
    for c in &model.closures {
        if let Some(cp) = &c.coupling {
            jac.rows_mut(k, 1)
                .copy_from(&super::coupling::jacobian_row(model, cp));
            k += 1;
            continue;
        }
        let t_0_a = data.frame(&c.a);
        let o_a = t_0_a.translation.vector;
        let o_b = data.frame(&c.b).translation.vector;
        let j_a = frame_jacobian(model, data, c.a.link, &o_a);
        let diff = &j_a - frame_jacobian(model, data, c.b.link, &o_b);
        let mut block = c.selection(&t_0_a, &o_b) * &diff;
        if c.kind == ClosureKind::Prismatic {
            // The selection's (u_i × d) term is on δθ_a alone: J_b's rotation was
            // counted in it, taken back (its twist is at o_b, not o_a).
            let gap = o_a - o_b;
            for (i, u) in c.across(&t_0_a).iter().enumerate() {
                let w = u.cross(&gap);
                let back = w.transpose() * (&j_a - &diff).rows(0, 3);
                let mut row = block.row_mut(3 + i);
                row += back;
            }
        }
        jac.rows_mut(k, c.kind.rows()).copy_from(&block);
        k += c.kind.rows();
    }
    jac
}

/// Per closure, the translation (m) and rotation (rad) norms of its part of a residual
/// stacked as in [`closure_residual`] (each block: its angular rows, then its linear ones).
pub fn closure_mismatch(model: &Model, r: &DVector<f64>) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(model.closures.len());
    let mut k = 0;
    for c in &model.closures {
        // The block holds the closure's angular rows, then its linear ones.
        let na = c.kind.angular_rows();
        let (mut lin, mut ang) = (0.0, 0.0);
        for i in 0..c.kind.rows() {
            let v = r[k + i] * r[k + i];
            if i < na {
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
        let (na, nl) = (c.kind.angular_rows(), c.kind.linear_rows());
        ang = ang.max(r.rows(k, na).norm());
        lin = lin.max(r.rows(k + na, nl).norm());
        k += c.kind.rows();
    }
    (lin, ang)
}
