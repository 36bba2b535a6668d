//! Extended-URDF joint overrides: `joint_name` + `joint_type` in the tolerance
//! file replace a URDF joint's type, as Gepetto's `completeRobotLoader`
//! (example-parallel-robots, `loader_tools.py`) reads them:
//!
//! * `SPHERICAL` — a ball joint: three rotations about the joint origin. Modelled
//!   as a chain of three continuous joints about x, then y, then z of the URDF
//!   joint frame, with massless intermediate links; the chain is singular only
//!   when the middle rotation is at ±90°.
//! * `UJOINT_<a><b>` (a ≠ b in X, Y, Z) — a universal joint: a rotation about
//!   local axis a, then about local axis b, both at the joint origin.
//! * `FIXED` — the joint is frozen at q = 0 (Gepetto's loader keeps it in the
//!   tree and then locks it with `pin.buildReducedModel` at the neutral pose).
//!
//! The last joint of a chain keeps the URDF name and child link, so the joint's
//! frame (a closure or platform name) is unchanged; the others are named
//! `<name>_X`, `<name>_Y` (their axis), as are their intermediate links.

use nalgebra::{Isometry3, Unit, Vector3, Vector6};

use super::load::Ctx;
use super::sidecar::SidecarFile;
use super::tree::{Joint, JointKind, Link, Tree};
use super::{Clearance, JointRole};
use crate::error::{suggestion, Result};

/// What the tolerance file made of a URDF joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExtJointType {
    /// A ball joint: rotations about x, y, z of the URDF joint frame.
    Spherical,
    /// A universal joint: rotation about local axis `.0`, then `.1` (0 = x, 1 = y, 2 = z).
    Universal(usize, usize),
    /// Frozen at q = 0.
    Fixed,
    /// Not a `joint_type`: the fixed joint, made by the loader, that carries the
    /// clearance of a closure (the cut joint's play) on side `a`.
    Cut,
}

impl ExtJointType {
    /// Parse `SPHERICAL`, `FIXED`, `UJOINT_XY`, … (case-insensitive).
    pub fn parse(text: &str) -> Option<ExtJointType> {
        let t = text.trim().to_ascii_uppercase();
        match t.as_str() {
            "SPHERICAL" => return Some(ExtJointType::Spherical),
            "FIXED" => return Some(ExtJointType::Fixed),
            _ => {}
        }
        let axes = t.strip_prefix("UJOINT_")?.as_bytes();
        let axis = |c: u8| match c {
            b'X' => Some(0),
            b'Y' => Some(1),
            b'Z' => Some(2),
            _ => None,
        };
        match axes {
            [a, b] => {
                let (a, b) = (axis(*a)?, axis(*b)?);
                (a != b).then_some(ExtJointType::Universal(a, b))
            }
            _ => None,
        }
    }

    /// The name the tolerance file uses.
    pub fn label(self) -> String {
        match self {
            ExtJointType::Spherical => "SPHERICAL".into(),
            ExtJointType::Fixed => "FIXED".into(),
            ExtJointType::Universal(a, b) => format!("UJOINT_{}{}", AXES[a], AXES[b]),
            ExtJointType::Cut => "a closure's cut joint".into(),
        }
    }
}

const AXES: [&str; 3] = ["X", "Y", "Z"];

/// Tag of a joint that is one axis of a multi-axis joint made from one URDF joint.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JointGroup {
    /// The URDF joint's name (carried by the last joint of the chain).
    pub of: String,
    /// `Spherical` or `Universal`.
    pub kind: ExtJointType,
    /// Position in the chain, 0 = nearest the parent link.
    pub index: usize,
    /// Number of joints in the chain (3 or 2).
    pub len: usize,
}

impl JointGroup {
    /// The last joint of the chain: the one that carries the URDF name.
    pub fn is_last(&self) -> bool {
        self.index + 1 == self.len
    }

    /// Can the tolerance file name this joint under `joints:` / `actuated`?
    pub fn is_named(&self) -> bool {
        self.is_last() && self.kind != ExtJointType::Cut
    }
}

/// The tree with a fixed joint `name` (and a link of the same name) added under
/// `parent` at `origin`: the cut joint of closure `name`, which carries its clearance.
pub(super) fn add_cut(
    tree: &Tree,
    name: &str,
    parent: usize,
    origin: Isometry3<f64>,
) -> std::result::Result<Tree, String> {
    if tree.link_index(name).is_some() || tree.joint_index(name).is_some() {
        return Err(format!(
            "the cut joint of a closure with a clearance is named `{name}`, a name the URDF \
             already uses; give the closure another `name`"
        ));
    }
    let mut names: Vec<String> = tree.links.iter().map(|l| l.name.clone()).collect();
    names.push(name.to_string());
    let mut joints = tree.joints.clone();
    joints.push(Joint {
        name: name.to_string(),
        kind: JointKind::Fixed,
        parent,
        child: names.len() - 1,
        origin,
        axis: Vector3::z_axis(),
        q_index: None,
        limits: None,
        group: Some(JointGroup {
            of: name.to_string(),
            kind: ExtJointType::Cut,
            index: 0,
            len: 1,
        }),
    });
    Ok(order(tree, names, joints))
}

/// The tree with the file's `joint_name` / `joint_type` overrides applied, or
/// `None` when the file has none. Errors name the list entry. A name that is not
/// a joint of the URDF is skipped with a warning, as Gepetto's loader skips it
/// (one of its own sidecars, `disney_robot`, names a joint the URDF misspells).
pub(super) fn expand(
    cx: &Ctx,
    file: &SidecarFile,
    warnings: &mut Vec<String>,
) -> Result<Option<Tree>> {
    if file.joint_name.is_empty() && file.joint_type.is_empty() {
        return Ok(None);
    }
    if file.joint_name.len() != file.joint_type.len() {
        return Err(cx.err(
            &["joint_type"],
            format!(
                "`joint_type` lists {} types but `joint_name` has {} joints; give one type per joint \
                 (SPHERICAL, FIXED or UJOINT_<a><b>)",
                file.joint_type.len(),
                file.joint_name.len()
            ),
        ));
    }
    let tree = cx.tree;
    let mut overrides: Vec<Option<ExtJointType>> = vec![None; tree.joints.len()];
    for (name, kind) in file.joint_name.iter().zip(&file.joint_type) {
        let keys = ["joint_name", name.as_str()];
        let parsed = ExtJointType::parse(kind);
        let Some(j) = tree.joint_index(name) else {
            let what = parsed.map_or(kind.clone(), |t| t.label());
            warnings.push(format!(
                "joint_name: `{name}` is not a joint of the URDF, so its joint_type {what} is \
                 ignored, as Gepetto's loader ignores it{}",
                tree.suggest_joint(name)
            ));
            continue;
        };
        let Some(t) = parsed else {
            return Err(cx.err(
                &["joint_type", kind.as_str()],
                format!(
                    "joint_type of `{name}`: unknown type `{kind}`, expected SPHERICAL, FIXED or \
                     UJOINT_<a><b> with a ≠ b in X, Y, Z (e.g. UJOINT_XY){}",
                    suggestion(
                        kind,
                        ["SPHERICAL", "FIXED", "UJOINT_XY", "UJOINT_YZ", "UJOINT_ZX"]
                    )
                ),
            ));
        };
        if overrides[j].replace(t).is_some() {
            return Err(cx.err(&keys, format!("joint_name: joint `{name}` is listed twice")));
        }
    }
    rebuild(tree, &overrides)
        .map(Some)
        .map_err(|m| cx.err(&["joint_name"], m))
}

/// Give each multi-axis chain what the file said about its URDF name (which the
/// chain's last axis carries): `compliant` to every axis; the geometric error to
/// the first axis, since it is a mounting error before any of the motions. The
/// clearance stays on the last axis (child side, z along the last axis); a ball
/// joint turns freely about every axis, so its clearance may hold translations only.
pub(super) fn spread(
    cx: &Ctx,
    roles: &mut [JointRole],
    clearance: &[Option<Clearance>],
    geometric: &mut [Option<Vector6<f64>>],
    bounds: &mut [Option<super::GeomBounds>],
) -> Result<()> {
    let tree = cx.tree;
    for (j, joint) in tree.joints.iter().enumerate() {
        let Some(g) = joint.group.as_ref().filter(|g| g.is_last()) else {
            continue;
        };
        let mut chain = vec![j];
        while chain.len() < g.len {
            let up = chain[chain.len() - 1];
            let pj = tree.links[tree.joints[up].parent].parent_joint;
            chain.push(pj.expect("a chain's inner axes have parent joints"));
        }
        if roles[j] == JointRole::Compliant {
            chain.iter().for_each(|&k| roles[k] = JointRole::Compliant);
        }
        let first = chain[chain.len() - 1];
        if first != j {
            geometric[first] = geometric[j].take();
            bounds[first] = bounds[j].take();
        }
        let turns = match clearance[j] {
            Some(Clearance::Axisymmetric {
                radial_rotation,
                axial_rotation,
                ..
            })
            | Some(Clearance::Ball {
                radial_rotation,
                axial_rotation,
                ..
            }) => radial_rotation > 0.0 || axial_rotation > 0.0,
            Some(Clearance::Box(b)) => b[..3].iter().any(|&v| v > 0.0),
            None => false,
        };
        if g.kind == ExtJointType::Spherical && turns {
            return Err(cx.err(
                &["joints", &g.of, "clearance"],
                format!(
                    "joints: `{}` is SPHERICAL (`joint_type`): it turns freely about every axis, so \
                     its clearance takes translations only (radial_translation, axial_translation; \
                     axial = z of the URDF joint frame)",
                    g.of
                ),
            ));
        }
    }
    Ok(())
}

/// One joint of the rebuilt tree, with parent and child as indices into `names`.
fn axis_joint(name: String, origin: Isometry3<f64>, axis: usize, group: JointGroup) -> Joint {
    let mut a = Vector3::zeros();
    a[axis] = 1.0;
    Joint {
        name,
        kind: JointKind::Continuous,
        parent: 0,
        child: 0,
        origin,
        axis: Unit::new_normalize(a),
        q_index: None,
        limits: None,
        group: Some(group),
    }
}

/// Apply the overrides: replace each multi-axis joint by its chain, freeze the
/// `FIXED` ones, then order the links parents first again.
fn rebuild(tree: &Tree, overrides: &[Option<ExtJointType>]) -> std::result::Result<Tree, String> {
    let mut names: Vec<String> = tree.links.iter().map(|l| l.name.clone()).collect();
    let mut joints: Vec<Joint> = Vec::new();
    for (j, joint) in tree.joints.iter().enumerate() {
        let axes: Vec<usize> = match overrides[j] {
            None | Some(ExtJointType::Cut) => {
                joints.push(joint.clone());
                continue;
            }
            Some(ExtJointType::Fixed) => {
                let mut frozen = joint.clone();
                frozen.kind = JointKind::Fixed;
                frozen.axis = Vector3::z_axis();
                frozen.limits = None;
                joints.push(frozen);
                continue;
            }
            Some(ExtJointType::Spherical) => vec![0, 1, 2],
            Some(ExtJointType::Universal(a, b)) => vec![a, b],
        };
        let kind = overrides[j].expect("matched above");
        let len = axes.len();
        let mut parent = joint.parent;
        for (index, &axis) in axes.iter().enumerate() {
            let group = JointGroup {
                of: joint.name.clone(),
                kind,
                index,
                len,
            };
            let last = index + 1 == len;
            let name = if last {
                joint.name.clone()
            } else {
                let n = format!("{}_{}", joint.name, AXES[axis]);
                let taken = names.contains(&n) || tree.joint_index(&n).is_some();
                if taken {
                    return Err(format!(
                        "joint `{}` becomes {}, whose intermediate frame would be named `{n}`, \
                         a name the URDF already uses",
                        joint.name,
                        kind.label()
                    ));
                }
                names.push(n.clone());
                n
            };
            let origin = if index == 0 {
                joint.origin
            } else {
                Isometry3::identity()
            };
            let mut sub = axis_joint(name, origin, axis, group);
            sub.parent = parent;
            sub.child = if last { joint.child } else { names.len() - 1 };
            parent = sub.child;
            joints.push(sub);
        }
    }
    Ok(order(tree, names, joints))
}

/// A tree from link names and joints (parent/child indexing `names`, link 0 the
/// root): links breadth-first from the root, joints sorted by child, q renumbered.
fn order(tree: &Tree, names: Vec<String>, mut joints: Vec<Joint>) -> Tree {
    let mut new_index = vec![usize::MAX; names.len()];
    let mut bfs = vec![0];
    new_index[0] = 0;
    let mut k = 0;
    while k < bfs.len() {
        let at = bfs[k];
        for j in joints.iter().filter(|j| j.parent == at) {
            if new_index[j.child] == usize::MAX {
                new_index[j.child] = bfs.len();
                bfs.push(j.child);
            }
        }
        k += 1;
    }
    let mut links: Vec<Link> = bfs
        .iter()
        .map(|&l| Link {
            name: names[l].clone(),
            parent_joint: None,
            child_joints: Vec::new(),
        })
        .collect();
    for j in joints.iter_mut() {
        j.parent = new_index[j.parent];
        j.child = new_index[j.child];
    }
    joints.sort_by_key(|j| j.child);
    let mut q_joint = Vec::new();
    for (index, j) in joints.iter_mut().enumerate() {
        j.q_index = j.kind.is_moving().then(|| {
            q_joint.push(index);
            q_joint.len() - 1
        });
        links[j.child].parent_joint = Some(index);
        links[j.parent].child_joints.push(index);
    }
    Tree {
        names: super::tree::names::TreeNames::new(&links, &joints),
        name: tree.name.clone(),
        links,
        n_q: q_joint.len(),
        q_joint,
        joints,
        mimics: tree.mimics.clone(),
        gazebo_joints: tree.gazebo_joints.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn types_parse_like_the_gepetto_loader() {
        assert_eq!(
            ExtJointType::parse("SPHERICAL"),
            Some(ExtJointType::Spherical)
        );
        assert_eq!(ExtJointType::parse("FIXED"), Some(ExtJointType::Fixed));
        assert_eq!(
            ExtJointType::parse("UJOINT_ZY"),
            Some(ExtJointType::Universal(2, 1))
        );
        assert_eq!(
            ExtJointType::parse("ujoint_xy"),
            Some(ExtJointType::Universal(0, 1))
        );
        for bad in ["UJOINT_XX", "UJOINT_X", "UJOINT_XYZ", "BALL", ""] {
            assert_eq!(ExtJointType::parse(bad), None, "{bad}");
        }
        assert_eq!(ExtJointType::Universal(1, 2).label(), "UJOINT_YZ");
    }
}
