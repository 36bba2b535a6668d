//! The error sources of a model (docs/design.md §2) and where each one sits on the tree.

use nalgebra::{Isometry3, Matrix6xX, Translation3, UnitQuaternion, Vector6};

use crate::kin::{screw, Data};
use crate::model::{JointKind, JointRole, Model};

/// The kinds of error source, in the order the variable layout uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SourceKind {
    /// Joint clearance δc (variable in the clearance set), aligned joint frame.
    Clearance,
    /// Passive joint motion δq along the joint twist (free variable, 1 column).
    Passive,
    /// Link flexibility δe at the beam tip (variable, energy ½δeᵀK_Eδe).
    Flexibility,
    /// Joint elasticity δb, aligned joint frame (variable, energy ½δbᵀK_Bδb).
    Elasticity,
    /// Geometric error δl, URDF joint frame before the motion (data).
    Geometric,
}

impl SourceKind {
    pub fn name(self) -> &'static str {
        match self {
            SourceKind::Clearance => "clearance",
            SourceKind::Passive => "passive",
            SourceKind::Flexibility => "flexibility",
            SourceKind::Elasticity => "elasticity",
            SourceKind::Geometric => "geometric",
        }
    }
}

/// One error source: its kind and the joint (or, for flexibility, the link) it belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Source {
    pub kind: SourceKind,
    /// Joint index, or link index for `Flexibility`.
    pub at: usize,
}

impl Source {
    /// Columns of its M block: 1 for a passive motion, else 6.
    pub fn width(&self) -> usize {
        if self.kind == SourceKind::Passive {
            1
        } else {
            6
        }
    }

    /// Readable name: `clearance:leg1_inner_e1`.
    pub fn label(&self, model: &Model) -> String {
        let owner = if self.kind == SourceKind::Flexibility {
            &model.tree.links[self.at].name
        } else {
            &model.tree.joints[self.at].name
        };
        format!("{}:{}", self.kind.name(), owner)
    }

    /// Does this source move frames attached to `link`?
    pub fn moves(&self, model: &Model, link: usize) -> bool {
        let joint = match self.kind {
            SourceKind::Flexibility => match &model.beams[self.at] {
                Some(beam) => beam.to,
                None => return false,
            },
            _ => self.at,
        };
        model.tree.is_ancestor_joint(joint, link)
    }

    /// T_0S: the frame the source's screw is expressed in, at the current pose.
    pub fn frame(&self, model: &Model, data: &Data) -> Isometry3<f64> {
        match self.kind {
            SourceKind::Geometric => data.t_0_pre[self.at],
            SourceKind::Passive => data.t_0_link[model.tree.joints[self.at].child],
            SourceKind::Clearance | SourceKind::Elasticity => {
                let child = model.tree.joints[self.at].child;
                let align = UnitQuaternion::from_rotation_matrix(&model.joint_alignment(self.at));
                data.t_0_link[child] * Isometry3::from_parts(Translation3::identity(), align)
            }
            SourceKind::Flexibility => {
                let beam = model.beams[self.at]
                    .as_ref()
                    .expect("flexibility source has a beam");
                data.t_0_link[self.at] * beam.tip
            }
        }
    }

    /// M_{F←S} for frame origin `o_f` (base axes at o_F): 6 × width.
    /// For a passive joint, the joint twist ξ transported to o_F.
    pub fn block(
        &self,
        model: &Model,
        data: &Data,
        o_f: &nalgebra::Vector3<f64>,
    ) -> Matrix6xX<f64> {
        let m = screw::transport(&self.frame(model, data), o_f);
        if self.kind != SourceKind::Passive {
            return Matrix6xX::from_column_slice(m.as_slice());
        }
        let joint = &model.tree.joints[self.at];
        let a = joint.axis.into_inner();
        let xi = if joint.kind == JointKind::Prismatic {
            Vector6::new(0.0, 0.0, 0.0, a.x, a.y, a.z)
        } else {
            Vector6::new(a.x, a.y, a.z, 0.0, 0.0, 0.0)
        };
        Matrix6xX::from_column_slice((m * xi).as_slice())
    }
}

/// Every source of the model: variables in layout order (clearance, passive,
/// flexibility, elasticity; each in tree order), then the geometric errors.
pub fn sources(model: &Model) -> Vec<Source> {
    let nj = model.tree.joints.len();
    let mut out = Vec::new();
    let joint_sources = |kind, keep: &dyn Fn(usize) -> bool, out: &mut Vec<Source>| {
        out.extend((0..nj).filter(|&j| keep(j)).map(|at| Source { kind, at }));
    };
    joint_sources(
        SourceKind::Clearance,
        &|j| model.clearance[j].is_some(),
        &mut out,
    );
    joint_sources(
        SourceKind::Passive,
        &|j| model.roles[j] == JointRole::Passive,
        &mut out,
    );
    out.extend(
        (0..model.tree.links.len())
            .filter(|&l| model.beams[l].is_some())
            .map(|at| Source {
                kind: SourceKind::Flexibility,
                at,
            }),
    );
    joint_sources(
        SourceKind::Elasticity,
        &|j| model.joint_stiffness[j].is_some(),
        &mut out,
    );
    joint_sources(
        SourceKind::Geometric,
        &|j| model.geometric_error[j].is_some(),
        &mut out,
    );
    out
}
