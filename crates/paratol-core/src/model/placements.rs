//! The nominal placements of a model's frames at one configuration, and the robot's
//! characteristic length L that every zero rule scales by (`kin::numeric_zero`). They
//! live with the model because the loader needs L (for the default closure tolerance and
//! the play warnings) before any kinematics exists; `kin::fk` is the same loop with
//! error screws injected, and uses [`joint_motion`] from here.

use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};

use super::{Frame, JointKind, Model};

/// The motion of a joint of `kind` about (along) `axis` at value `q` (rad or m), in its
/// own frame.
#[inline]
pub fn joint_motion(kind: JointKind, axis: &Vector3<f64>, q: f64) -> Isometry3<f64> {
    match kind {
        JointKind::Revolute | JointKind::Continuous => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_scaled_axis(axis * q),
        ),
        JointKind::Prismatic => {
            Isometry3::from_parts(Translation3::from(axis * q), UnitQuaternion::identity())
        }
        JointKind::Fixed => Isometry3::identity(),
    }
}

/// Nominal placements at configuration `q` (length `n_q`), relative to the base link:
/// T_0 of every link (indexed like `tree.links`) and of every joint frame before its
/// motion (parent · origin, indexed like `tree.joints`). The same products, in the same
/// order, as `kin::forward_kinematics`.
pub fn nominal_placements(
    model: &Model,
    q: &DVector<f64>,
) -> (Vec<Isometry3<f64>>, Vec<Isometry3<f64>>) {
    let tree = &model.tree;
    let mut t_0_link = vec![Isometry3::identity(); tree.links.len()];
    let mut t_0_pre = vec![Isometry3::identity(); tree.joints.len()];
    for (j, joint) in tree.joints.iter().enumerate() {
        let mut pre = t_0_link[joint.parent];
        pre *= joint.origin;
        let value = joint.q_index.map_or(0.0, |i| q[i]);
        t_0_link[joint.child] = pre * joint_motion(joint.kind, &joint.axis, value);
        t_0_pre[j] = pre;
    }
    if model.base != 0 {
        let inv = t_0_link[model.base].inverse();
        for t in t_0_link.iter_mut().chain(t_0_pre.iter_mut()) {
            *t = inv * *t;
        }
    }
    (t_0_link, t_0_pre)
}

/// The characteristic length L (m) of a robot: the diameter of the origins of its joint
/// frames, link frames, closure frames and platform at the initial configuration
/// (`workspace.initial`, other joints at 0). It is what a designer calls the size of the
/// robot, it needs no assembly, and it does not depend on where the base frame is. 1 m
/// when every frame sits at one point (no length to compare with).
pub fn characteristic_length(model: &Model) -> f64 {
    let mut q = DVector::zeros(model.tree.n_q);
    for &(j, v) in &model.workspace.initial {
        if let Some(i) = model.tree.joints[j].q_index {
            q[i] = v;
        }
    }
    let (t_0_link, t_0_pre) = nominal_placements(model, &q);
    let frame = |f: &Frame| (t_0_link[f.link] * f.offset).translation.vector;
    let mut points: Vec<Vector3<f64>> = t_0_pre
        .iter()
        .chain(&t_0_link)
        .map(|t| t.translation.vector)
        .collect();
    for c in &model.closures {
        points.push(frame(&c.a));
        points.push(frame(&c.b));
    }
    if let Some(p) = &model.platform {
        points.push(frame(p));
    }
    let mut d = 0.0f64;
    for (i, a) in points.iter().enumerate() {
        for b in &points[i + 1..] {
            d = d.max((a - b).norm());
        }
    }
    if d.is_finite() && d > 0.0 {
        d
    } else {
        1.0
    }
}
