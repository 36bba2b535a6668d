//! Forward kinematics in one flat loop over the tree, optionally with
//! first-order error sources injected where the model puts them (for the
//! finite-difference checks of the linear model and the nonlinear re-closure).

use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector6};

use super::screw;
use crate::model::{Frame, Model};

/// Configuration-dependent placements. Made by [`Data::new`]; one per worker.
#[derive(Debug, Clone)]
pub struct Data {
    /// T_0_L for every link, base frame.
    pub t_0_link: Vec<Isometry3<f64>>,
    /// T_0 of every joint frame before its motion (parent · origin), base frame.
    pub t_0_pre: Vec<Isometry3<f64>>,
}

impl Data {
    pub fn new(model: &Model) -> Data {
        Data {
            t_0_link: vec![Isometry3::identity(); model.tree.links.len()],
            t_0_pre: vec![Isometry3::identity(); model.tree.joints.len()],
        }
    }

    /// T_0 of a frame attached to a link.
    pub fn frame(&self, f: &Frame) -> Isometry3<f64> {
        self.t_0_link[f.link] * f.offset
    }
}

/// Error screws injected into the tree, each where docs/design.md §2 puts it.
/// All vectors are indexed like the model's joints / links; `None` = no error.
#[derive(Debug, Clone, Default)]
pub struct Perturbation {
    /// Geometric error δl at the joint origin, URDF joint axes, before the motion.
    pub geometric: Vec<Option<Vector6<f64>>>,
    /// Clearance + elasticity (δc + δb) after the motion, aligned joint axes.
    pub joint: Vec<Option<Vector6<f64>>>,
    /// Link flexibility δe at the beam tip, tip axes.
    pub beam: Vec<Option<Vector6<f64>>>,
}

impl Perturbation {
    pub fn none(model: &Model) -> Perturbation {
        Perturbation {
            geometric: vec![None; model.tree.joints.len()],
            joint: vec![None; model.tree.joints.len()],
            beam: vec![None; model.tree.links.len()],
        }
    }
}

// The joint motion is the model's (the loader's nominal placements use it too).
pub use crate::model::placements::joint_motion;

/// Nominal forward kinematics: fills `data` for configuration `q` (length `n_q`).
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &DVector<f64>) {
    forward_kinematics_perturbed(model, data, q, None);
}

/// Forward kinematics with error screws injected (exactly, through the SE(3)
/// exponential); `None` is the nominal model. Placements are relative to the base link.
pub fn forward_kinematics_perturbed(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    perturbation: Option<&Perturbation>,
) {
    let tree = &model.tree;
    data.t_0_link[0] = Isometry3::identity();
    for (j, joint) in tree.joints.iter().enumerate() {
        let parent = data.t_0_link[joint.parent];
        let mut pre = parent;
        if let Some(p) = perturbation {
            if let Some(beam) = model.beams[joint.parent].as_ref().filter(|b| b.to == j) {
                if let Some(e) = &p.beam[joint.parent] {
                    pre = pre * beam.tip * screw::exp(e) * beam.tip.inverse();
                }
            }
        }
        pre *= joint.origin;
        if let Some(Some(l)) = perturbation.map(|p| &p.geometric[j]) {
            pre *= screw::exp(l);
        }
        let value = joint.q_index.map_or(0.0, |i| q[i]);
        let mut child = pre * joint_motion(joint.kind, &joint.axis, value);
        if let Some(Some(c)) = perturbation.map(|p| &p.joint[j]) {
            let align = Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_rotation_matrix(&model.joint_alignment(j)),
            );
            child = child * align * screw::exp(c) * align.inverse();
        }
        data.t_0_pre[j] = pre;
        data.t_0_link[joint.child] = child;
    }
    if model.base != 0 {
        let inv = data.t_0_link[model.base].inverse();
        for t in data.t_0_link.iter_mut().chain(data.t_0_pre.iter_mut()) {
            *t = inv * *t;
        }
    }
}
