//! The rows of [`crate::model::ClosureKind::Coupling`] closures (URDF `<mimic>`):
//! residual (q_f − m · q_l − offset) / scale and its Jacobian, with each joint's value read
//! from the placements (the turn or slide of its child against its frame before the
//! motion), so that a perturbed forward kinematics (play, elasticity) is measured too.

use nalgebra::{DMatrix, UnitQuaternion};

use super::Data;
use crate::model::{Coupling, Model};

/// The value of joint `j` at the pose `data` holds: the rotation of its child about its
/// axis (rad, in (−π, π]) or the slide along it (m), against the frame before its motion.
pub fn joint_value(model: &Model, data: &Data, j: usize) -> f64 {
    let joint = &model.tree.joints[j];
    let rel = data.t_0_pre[j].inverse() * data.t_0_link[joint.child];
    let axis = joint.axis.into_inner();
    if joint.kind.is_rotational() {
        let q: &UnitQuaternion<f64> = &rel.rotation;
        2.0 * q.imag().dot(&axis).atan2(q.w)
    } else {
        rel.translation.vector.dot(&axis)
    }
}

/// (q_f − multiplier · q_l − offset) / scale; a turn is wrapped to (−π, π].
pub fn residual(model: &Model, data: &Data, c: &Coupling) -> f64 {
    let r = joint_value(model, data, c.follower)
        - c.multiplier * joint_value(model, data, c.leader)
        - c.offset;
    let r = if c.slide {
        r
    } else {
        let tau = std::f64::consts::TAU;
        (r + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI
    };
    r / c.scale
}

/// d residual / dq, 1 × n_q: (e_f − multiplier · e_l) / scale.
pub fn jacobian_row(model: &Model, c: &Coupling) -> DMatrix<f64> {
    let mut row = DMatrix::zeros(1, model.tree.n_q);
    let index = |j: usize| model.tree.joints[j].q_index.expect("coupled joints move");
    row[(0, index(c.follower))] += 1.0 / c.scale;
    row[(0, index(c.leader))] -= c.multiplier / c.scale;
    row
}
