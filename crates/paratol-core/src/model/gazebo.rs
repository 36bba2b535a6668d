//! Gazebo loop joints as closures (docs/tolerance-file.md, "Gazebo loop joints"): an SDF
//! `<joint type="revolute|ball|fixed|prismatic">` inside a URDF's `<gazebo>` block joins
//! `<parent>` to `<child>` at `<pose>`, the joint frame in the child link's frame (SDF's
//! convention), with `<axis><xyz>` in the joint frame. As a closure: frame `a` is that
//! frame on the child, frame `b` the same place on the parent at q = 0 (where Gazebo
//! attaches the joint when it loads the model), and the kind is a revolute cut, a point,
//! a weld or a prismatic cut.

use nalgebra::Isometry3;

use super::load::keys::glob_match;
use super::load::Ctx;
use super::sidecar::{ClosureSpec, ClosureType, OffsetSpec};
use super::urdf::extra::GazeboJoint;
use super::{ClosureKind, Tree};
use crate::error::Result;

/// T_0_link of `link` with every joint at 0 (the product of the joint origins).
pub fn zero_placement(tree: &Tree, link: usize) -> Isometry3<f64> {
    tree.chain_to(link)
        .iter()
        .fold(Isometry3::identity(), |t, &j| t * tree.joints[j].origin)
}

/// The closure kind of an SDF joint type, None for a type paratol cannot cut.
pub fn kind_of(sdf_type: &str) -> Option<ClosureKind> {
    match sdf_type {
        "revolute" | "continuous" => Some(ClosureKind::Revolute),
        "ball" => Some(ClosureKind::Point),
        "fixed" => Some(ClosureKind::Weld),
        "prismatic" => Some(ClosureKind::Prismatic),
        _ => None,
    }
}

/// The closure of one Gazebo joint: (child link, parent link, kind, offset on the child,
/// offset on the parent, axis in the joint frame), or what is wrong with it.
pub struct GazeboClosure {
    pub child: usize,
    pub parent: usize,
    pub kind: ClosureKind,
    pub offset_a: Isometry3<f64>,
    pub offset_b: Isometry3<f64>,
    pub axis: [f64; 3],
}

/// The closure a Gazebo joint stands for.
pub fn closure_of(tree: &Tree, g: &GazeboJoint) -> std::result::Result<GazeboClosure, String> {
    let at = format!("<gazebo> joint `{}` (URDF line {})", g.name, g.line);
    let kind = kind_of(&g.kind).ok_or_else(|| {
        format!(
            "{at}: type `{}` is not one paratol closes (revolute, continuous, ball, fixed, \
             prismatic)",
            g.kind
        )
    })?;
    let link = |name: &str| {
        tree.link_index(name)
            .ok_or_else(|| format!("{at}: no link named `{name}`{}", tree.suggest_link(name)))
    };
    let (child, parent) = (link(&g.child)?, link(&g.parent)?);
    if child == parent {
        return Err(format!("{at}: parent and child are the same link"));
    }
    let offset_a = super::urdf::extra::placement(g.xyz, g.rpy);
    let offset_b = zero_placement(tree, parent).inverse() * zero_placement(tree, child) * offset_a;
    Ok(GazeboClosure {
        child,
        parent,
        kind,
        offset_a,
        offset_b,
        axis: g.axis,
    })
}

fn offset_spec(t: &Isometry3<f64>) -> OffsetSpec {
    let (r, p, y) = t.rotation.euler_angles();
    let v = t.translation.vector;
    OffsetSpec {
        xyz: [v.x, v.y, v.z],
        rpy: [r, p, y],
    }
}

/// A `closures:` entry `{gazebo: NAME}` (NAME may be a pattern) as the entries it stands
/// for, in the URDF's order; its `clearance` (and `name`, for one joint) apply.
pub(super) fn expand(cx: &Ctx, spec: &ClosureSpec) -> Result<Vec<ClosureSpec>> {
    let pattern = spec.gazebo.as_deref().unwrap_or_default();
    let keys = ["closures", "gazebo", pattern];
    if !spec.a.is_empty() || !spec.b.is_empty() || spec.offset_a.is_some() || spec.axis.is_some() {
        return Err(cx.err(
            &keys,
            "closures: `gazebo: NAME` gives the frames, the type and the axis; give only \
             `clearance` (and `name`) beside it",
        ));
    }
    let found: Vec<&GazeboJoint> = cx
        .tree
        .gazebo_joints
        .iter()
        .filter(|g| glob_match(pattern, &g.name))
        .collect();
    if found.is_empty() {
        let names: Vec<&str> = cx
            .tree
            .gazebo_joints
            .iter()
            .map(|g| g.name.as_str())
            .collect();
        return Err(cx.err(
            &keys,
            format!(
                "closures: no <gazebo> joint of the URDF matches `{pattern}` (it has {})",
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            ),
        ));
    }
    let mut out = Vec::new();
    for g in &found {
        let c = closure_of(cx.tree, g).map_err(|m| cx.err(&keys, format!("closures: {m}")))?;
        let kind = match c.kind {
            ClosureKind::Revolute => ClosureType::Revolute,
            ClosureKind::Point => ClosureType::Point,
            ClosureKind::Prismatic => ClosureType::Prismatic,
            _ => ClosureType::Weld,
        };
        let axial = matches!(c.kind, ClosureKind::Revolute | ClosureKind::Prismatic);
        out.push(ClosureSpec {
            a: cx.tree.links[c.child].name.clone(),
            b: cx.tree.links[c.parent].name.clone(),
            gazebo: None,
            kind,
            offset_a: Some(offset_spec(&c.offset_a)),
            offset_b: Some(offset_spec(&c.offset_b)),
            name: Some(match (&spec.name, found.len()) {
                (Some(n), 1) => n.clone(),
                _ => g.name.clone(),
            }),
            axis: axial.then_some(c.axis),
            clearance: spec.clearance,
        });
    }
    Ok(out)
}
