//! Finite-difference versions of the linear model, from the nonlinear forward
//! kinematics with the error screws injected exactly. Used by the tests and by
//! `check` to prove the M blocks (docs/design.md §6).

use nalgebra::{DMatrix, DVector, Isometry3, Matrix6xX, Vector6};

use super::{Source, SourceKind};
use crate::kin::{forward_kinematics_perturbed, jacobian, screw, Data, Perturbation};
use crate::model::{Frame, Model};

/// The perturbation that puts screw (or joint step) `value` on source `s`.
pub fn perturbation_of(model: &Model, s: &Source, value: &Vector6<f64>) -> (Perturbation, f64) {
    let mut p = Perturbation::none(model);
    let mut dq = 0.0;
    match s.kind {
        SourceKind::Geometric => p.geometric[s.at] = Some(*value),
        SourceKind::Clearance | SourceKind::Elasticity => p.joint[s.at] = Some(*value),
        SourceKind::Flexibility => p.beam[s.at] = Some(*value),
        SourceKind::Passive => dq = value[0],
    }
    (p, dq)
}

fn placed(
    model: &Model,
    q: &DVector<f64>,
    s: &Source,
    value: &Vector6<f64>,
    frame: &Frame,
) -> Isometry3<f64> {
    let (p, dq) = perturbation_of(model, s, value);
    let mut q = q.clone();
    if s.kind == SourceKind::Passive {
        let i = model.tree.joints[s.at]
            .q_index
            .expect("passive joints move");
        q[i] += dq;
    }
    let mut data = Data::new(model);
    forward_kinematics_perturbed(model, &mut data, &q, Some(&p));
    data.frame(frame)
}

/// Central-difference M_{F←S}, 6 × width: column i is the displacement of `frame`
/// (base axes at its origin) per unit of component i of the source.
pub fn fd_block(
    model: &Model,
    q: &DVector<f64>,
    s: &Source,
    frame: &Frame,
    h: f64,
) -> Matrix6xX<f64> {
    let mut m = Matrix6xX::zeros(s.width());
    for i in 0..s.width() {
        let mut e = Vector6::zeros();
        e[i] = h;
        let plus = placed(model, q, s, &e, frame);
        let minus = placed(model, q, s, &(-e), frame);
        m.set_column(i, &(screw::pose_difference(&minus, &plus) / (2.0 * h)));
    }
    m
}

/// Central-difference closure rows, m_c × width: the change of the closure
/// residual per unit of component i of the source.
pub fn fd_closure_rows(model: &Model, q: &DVector<f64>, s: &Source, h: f64) -> DMatrix<f64> {
    let residual = |sign: f64, i: usize| {
        let mut e = Vector6::zeros();
        e[i] = sign * h;
        let (p, dq) = perturbation_of(model, s, &e);
        let mut q = q.clone();
        if s.kind == SourceKind::Passive {
            q[model.tree.joints[s.at].q_index.expect("moves")] += dq;
        }
        let mut data = Data::new(model);
        forward_kinematics_perturbed(model, &mut data, &q, Some(&p));
        jacobian::closure_residual(model, &data)
    };
    let rows: usize = model.closures.iter().map(|c| c.kind.rows()).sum();
    let mut out = DMatrix::zeros(rows, s.width());
    for i in 0..s.width() {
        out.set_column(i, &((residual(1.0, i) - residual(-1.0, i)) / (2.0 * h)));
    }
    out
}
