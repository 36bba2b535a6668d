//! URDF `<mimic>` joints as couplings of the model: q_f = multiplier · q_l + offset is one
//! more closure row (kind [`ClosureKind::Coupling`]), so one motor drives every joint
//! that mimics it (docs/tolerance-file.md, "`<mimic>` couplings").

use super::load::Ctx;
use super::{Closure, ClosureKind, Coupling, JointRole, Model};
use crate::error::Result;

/// The coupling closures of the tree's `<mimic>` joints, to append to `model.closures`
/// (after the file's own) once `model.length` is known. A follower cannot be actuated
/// (its leader is): that is an error at the `actuated:` entry.
pub(super) fn closures(cx: &Ctx, model: &Model) -> Result<Vec<Closure>> {
    let out = of_tree(model).map_err(|message| crate::Error::Urdf {
        path: model.sources.urdf.clone(),
        message,
    })?;
    for c in out.iter().filter_map(|c| c.coupling.as_ref()) {
        if model.roles[c.follower] == JointRole::Actuated {
            let (f, l) = (
                &model.tree.joints[c.follower].name,
                &model.tree.joints[c.leader].name,
            );
            return Err(cx.err(
                &["actuated", f],
                format!(
                    "actuated: joint `{f}` follows `{l}` through its `<mimic>`; actuate the \
                     leader `{l}` (it drives both)"
                ),
            ));
        }
    }
    Ok(out)
}

/// The coupling closures of `model.tree`'s `<mimic>` joints; an error names a mimic whose
/// leader is missing or fixed, or that couples a turn with a slide.
pub fn of_tree(model: &Model) -> std::result::Result<Vec<Closure>, String> {
    let tree = &model.tree;
    let mut out = Vec::new();
    for m in &tree.mimics {
        let Some(f) = tree.joint_index(&m.joint) else {
            return Err(format!("`<mimic>` of an unknown joint `{}`", m.joint));
        };
        let Some(l) = tree.joint_index(&m.leader) else {
            return Err(format!(
                "joint `{}` mimics `{}`, which is not a joint of the URDF",
                m.joint, m.leader
            ));
        };
        let (jf, jl) = (&tree.joints[f], &tree.joints[l]);
        if !jf.kind.is_moving() || !jl.kind.is_moving() || f == l {
            return Err(format!(
                "joint `{}` mimics `{}`: both must be moving joints, and different",
                m.joint, m.leader
            ));
        }
        if jf.kind.is_rotational() != jl.kind.is_rotational() {
            return Err(format!(
                "joint `{}` mimics `{}`: one turns and the other slides; paratol couples joints \
                 of the same kind (both revolute/continuous or both prismatic)",
                m.joint, m.leader
            ));
        }
        let slide = !jf.kind.is_rotational();
        out.push(Closure {
            name: format!("mimic:{}", m.joint),
            a: model.link_frame(jf.child),
            b: model.link_frame(jl.child),
            kind: ClosureKind::Coupling,
            axis: jf.axis,
            coupling: Some(Coupling {
                follower: f,
                leader: l,
                multiplier: m.multiplier,
                offset: m.offset,
                slide,
                scale: if slide { model.length } else { 1.0 },
            }),
        });
    }
    Ok(out)
}

/// The couplings' values in a start configuration: each follower at
/// multiplier · leader + offset, leaders first (a chain of mimics follows its head).
pub fn apply(model: &Model, q: &mut nalgebra::DVector<f64>) {
    for c in model.closures.iter().filter_map(|c| c.coupling.as_ref()) {
        let index = |j: usize| model.tree.joints[j].q_index;
        if let (Some(f), Some(l)) = (index(c.follower), index(c.leader)) {
            q[f] = c.multiplier * q[l] + c.offset;
        }
    }
}
