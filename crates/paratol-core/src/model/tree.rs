//! The URDF spanning tree, stored parents before children so that forward
//! kinematics is one flat loop. Built from `urdf-rs` plus the checks it does
//! not make (one root, one parent per link, names, axes, xacro left in).

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

pub(super) mod names;

use super::urdf::checks;
use super::urdf::lines::{at, UrdfLines};
use super::urdf::parse_errors::parse_error_line;
use crate::error::{suggestion, Error, Result};
use names::TreeNames;

/// What a joint lets move.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
}

impl JointKind {
    pub fn is_moving(self) -> bool {
        self != JointKind::Fixed
    }
    pub fn is_rotational(self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Continuous)
    }
    /// The SI unit of the joint's value: `rad`, or `m` for a prismatic joint.
    pub fn unit(self) -> &'static str {
        if self == JointKind::Prismatic {
            "m"
        } else {
            "rad"
        }
    }
}

/// One URDF joint. Its frame (the child side, at the joint origin) is the
/// child link's frame: `T_0_child = T_0_parent · origin · motion(axis, q)`.
#[derive(Debug, Clone)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Parent link index (always below `child`).
    pub parent: usize,
    /// Child link index.
    pub child: usize,
    /// Placement of the joint frame in the parent link frame at q = 0.
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame; +z for fixed joints (their axis is ignored).
    pub axis: Unit<Vector3<f64>>,
    /// Index of this joint's variable in q, for moving joints.
    pub q_index: Option<usize>,
    /// Lower and upper position limits, when the URDF gives a revolute/prismatic range.
    pub limits: Option<(f64, f64)>,
    /// Set when this joint is one axis of a multi-axis joint that the tolerance file's
    /// Extended-URDF `joint_type` made from one URDF joint (see [`super::ext_joints`]).
    pub group: Option<super::ext_joints::JointGroup>,
}

/// One URDF link; the root has no parent joint.
#[derive(Debug, Clone)]
pub struct Link {
    pub name: String,
    pub parent_joint: Option<usize>,
    pub child_joints: Vec<usize>,
}

/// The kinematic tree. `links[0]` is the root; every joint's parent link has
/// a smaller index than its child link, and joints are sorted by child link.
#[derive(Debug, Clone)]
pub struct Tree {
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    /// Number of joint variables (moving joints).
    pub n_q: usize,
    /// Joint index of each variable in q.
    pub q_joint: Vec<usize>,
    /// `<mimic>` couplings of the URDF (reported, not modelled).
    pub mimics: Vec<super::urdf::xml::Mimic>,
    /// SDF `<joint>` elements of the URDF's `<gazebo>` blocks (loop joints of simulation).
    pub gazebo_joints: Vec<super::urdf::extra::GazeboJoint>,
    /// Link and joint indices by name, for lookups in O(1).
    pub(crate) names: TreeNames,
}

impl Tree {
    /// Parse and check a URDF file. Mesh paths are never resolved.
    pub fn from_file(path: &Path) -> Result<Tree> {
        let text = super::text_input::read_text(path, super::text_input::Input::Urdf)?;
        Tree::from_urdf_str(&text, path)
    }

    /// Parse and check URDF text; `path` is only used in messages.
    pub fn from_urdf_str(text: &str, path: &Path) -> Result<Tree> {
        let fail = |message: String| Error::Urdf {
            path: path.to_path_buf(),
            message,
        };
        super::text_input::check_size(path, super::text_input::Input::Urdf, text.len() as u64)?;
        if let Some((line, what)) = find_xacro(text) {
            return Err(fail(format!(
                "line {line}: xacro left in the file (`{what}`); expand it first, \
                 e.g. `xacro robot.urdf.xacro > robot.urdf`"
            )));
        }
        checks::element_counts(&UrdfLines::new(text)).map_err(fail)?;
        let robot = urdf_rs::read_from_string(text).map_err(|e| {
            // urdf-rs parses a re-serialised copy: its positions are not the file's, so the
            // line comes from a scan of the text itself.
            let e = e.to_string();
            fail(match super::urdf::xml::first_error(text) {
                Some((line, what)) => format!("line {line}: not a readable URDF: {what}"),
                None => format!("{}not a readable URDF: {e}", at(parse_error_line(text, &e))),
            })
        })?;
        build(robot, text).map_err(fail)
    }

    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.names.link(name, &self.links, |l| &l.name)
    }

    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.names.joint(name, &self.joints, |j| &j.name)
    }

    /// Joints from the root down to `link`, root first.
    pub fn chain_to(&self, link: usize) -> Vec<usize> {
        let mut chain = Vec::new();
        let mut l = link;
        while let Some(j) = self.links[l].parent_joint {
            chain.push(j);
            l = self.joints[j].parent;
        }
        chain.reverse();
        chain
    }

    /// Is joint `j` on the chain from the root to `link`?
    pub fn is_ancestor_joint(&self, j: usize, link: usize) -> bool {
        let mut l = link;
        while let Some(pj) = self.links[l].parent_joint {
            if pj == j {
                return true;
            }
            l = self.joints[pj].parent;
        }
        false
    }

    /// An error message tail suggesting the nearest link name.
    pub fn suggest_link(&self, name: &str) -> String {
        suggestion(name, self.links.iter().map(|l| l.name.as_str()))
    }

    /// An error message tail suggesting the nearest joint name.
    pub fn suggest_joint(&self, name: &str) -> String {
        suggestion(name, self.joints.iter().map(|j| j.name.as_str()))
    }
}

/// First line holding xacro syntax, with the offending text.
/// XML comments are skipped: generated files often quote the xacro source there.
fn find_xacro(text: &str) -> Option<(usize, String)> {
    let mut in_comment = false;
    text.lines().enumerate().find_map(|(i, raw)| {
        let mut line = String::new();
        let mut rest = raw;
        loop {
            if in_comment {
                match rest.find("-->") {
                    Some(k) => {
                        rest = &rest[k + 3..];
                        in_comment = false;
                    }
                    None => break,
                }
            } else {
                match rest.find("<!--") {
                    Some(k) => {
                        line.push_str(&rest[..k]);
                        rest = &rest[k + 4..];
                        in_comment = true;
                    }
                    None => {
                        line.push_str(rest);
                        break;
                    }
                }
            }
        }
        let hit = ["${", "xacro:", "$(arg", "$(find"]
            .iter()
            .find(|pat| line.contains(*pat))?;
        Some((i + 1, hit.to_string()))
    })
}

fn build(robot: urdf_rs::Robot, text: &str) -> std::result::Result<Tree, String> {
    let lines = UrdfLines::new(text);
    let mut link_ids: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        checks::name_length("link", &l.name, lines.link(&l.name, 0))?;
        if link_ids.insert(l.name.as_str(), i).is_some() {
            let at = at(lines.link(&l.name, 1));
            return Err(format!("{at}link name `{}` is used twice", l.name));
        }
    }
    let mut seen_joint: HashMap<&str, ()> = HashMap::new();
    let mut parent_of: Vec<Option<usize>> = vec![None; robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        checks::name_length("joint", &j.name, lines.joint(&j.name, 0))?;
        let at = at(lines.joint(&j.name, 0));
        if seen_joint.insert(j.name.as_str(), ()).is_some() {
            let at = super::urdf::lines::at(lines.joint(&j.name, 1));
            return Err(format!("{at}joint name `{}` is used twice", j.name));
        }
        for (role, name) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !link_ids.contains_key(name.as_str()) {
                let hint = suggestion(name, robot.links.iter().map(|l| l.name.as_str()));
                return Err(format!(
                    "{at}joint `{}` names {role} link `{name}`, which does not exist{hint}",
                    j.name
                ));
            }
        }
        let c = link_ids[j.child.link.as_str()];
        if let Some(other) = parent_of[c] {
            return Err(format!(
                "{at}link `{}` has two parent joints, `{}` and `{}`; a URDF is a tree: \
                 cut the loop and name the cut in the tolerance file's `closures`",
                j.child.link, robot.joints[other].name, j.name
            ));
        }
        parent_of[c] = Some(ji);
    }
    let joint_parent: Vec<usize> = robot
        .joints
        .iter()
        .map(|j| link_ids[j.parent.link.as_str()])
        .collect();
    let tree_error = || {
        let links: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        let joints: Vec<&str> = robot.joints.iter().map(|j| j.name.as_str()).collect();
        checks::root_error((&links, &joints), &parent_of, &joint_parent, &lines)
    };
    let mut roots = (0..robot.links.len()).filter(|&i| parent_of[i].is_none());
    let (Some(root), None) = (roots.next(), roots.next()) else {
        return Err(tree_error());
    };

    // Breadth-first from the root: parents get smaller indices than children.
    // Children by parent link, so the walk is linear in links + joints.
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, &p) in joint_parent.iter().enumerate() {
        children[p].push(ji);
    }
    let mut order = vec![root];
    let mut new_index = vec![usize::MAX; robot.links.len()];
    new_index[root] = 0;
    let mut k = 0;
    while k < order.len() {
        for &ji in &children[order[k]] {
            let c = link_ids[robot.joints[ji].child.link.as_str()];
            if new_index[c] == usize::MAX {
                new_index[c] = order.len();
                order.push(c);
            }
        }
        k += 1;
    }
    if order.len() != robot.links.len() {
        return Err(tree_error());
    }
    let mut links: Vec<Link> = order
        .iter()
        .map(|&i| Link {
            name: robot.links[i].name.clone(),
            parent_joint: None,
            child_joints: Vec::new(),
        })
        .collect();
    let mut by_child: Vec<usize> = (0..robot.joints.len()).collect();
    by_child.sort_by_key(|&ji| new_index[link_ids[robot.joints[ji].child.link.as_str()]]);
    let mut joints = Vec::with_capacity(by_child.len());
    let mut q_joint = Vec::new();
    for ji in by_child {
        let j = &robot.joints[ji];
        let at = at(lines.joint(&j.name, 0));
        let kind = match &j.joint_type {
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            other => {
                return Err(format!(
                    "{at}joint `{}` has type {other:?}; supported: revolute, continuous, \
                     prismatic, fixed (model a spherical joint as a `point` closure)",
                    j.name
                ))
            }
        };
        let xyz = j.origin.xyz.0;
        let rpy = j.origin.rpy.0;
        if xyz.iter().chain(rpy.iter()).any(|v| !v.is_finite()) {
            return Err(format!("{at}joint `{}` has a non-finite origin", j.name));
        }
        let origin = Isometry3::from_parts(
            Translation3::new(xyz[0], xyz[1], xyz[2]),
            UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
        );
        let axis = if kind.is_moving() {
            let a = Vector3::from(j.axis.xyz.0);
            let n = a.norm();
            if !(n.is_finite() && n > 1e-12) {
                return Err(format!(
                    "{at}joint `{}` is {} but its axis is {:?}; a moving joint needs a non-zero axis",
                    j.name,
                    format!("{kind:?}").to_lowercase(),
                    j.axis.xyz.0
                ));
            }
            Unit::new_normalize(a)
        } else {
            Vector3::z_axis()
        };
        let limits = match kind {
            JointKind::Revolute | JointKind::Prismatic => checks::limits(
                &j.name,
                j.limit.lower,
                j.limit.upper,
                lines.joint(&j.name, 0),
            )?,
            _ => None,
        };
        let index = joints.len();
        let q_index = kind.is_moving().then(|| {
            q_joint.push(index);
            q_joint.len() - 1
        });
        let parent = new_index[link_ids[j.parent.link.as_str()]];
        let child = new_index[link_ids[j.child.link.as_str()]];
        links[child].parent_joint = Some(index);
        links[parent].child_joints.push(index);
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            parent,
            child,
            origin,
            axis,
            q_index,
            limits,
            group: None,
        });
    }
    let mimics = robot
        .joints
        .iter()
        .filter_map(|j| {
            let m = j.mimic.as_ref()?;
            Some(super::urdf::xml::Mimic {
                joint: j.name.clone(),
                leader: m.joint.clone(),
                multiplier: m.multiplier.unwrap_or(1.0),
                offset: m.offset.unwrap_or(0.0),
            })
        })
        .collect();
    Ok(Tree {
        names: TreeNames::new(&links, &joints),
        name: robot.name,
        mimics,
        gazebo_joints: super::urdf::extra::gazebo_joints(text),
        links,
        n_q: q_joint.len(),
        q_joint,
        joints,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(text: &str) -> std::result::Result<Tree, String> {
        Tree::from_urdf_str(text, Path::new("t.urdf")).map_err(|e| e.to_string())
    }

    const CHAIN: &str = r#"<robot name="r">
      <link name="b"/><link name="l1"/><link name="l2"/>
      <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
        <origin xyz="1 0 0"/><axis xyz="0 0 2"/><limit lower="-1" upper="1" effort="0" velocity="0"/></joint>
      <joint name="j1" type="continuous"><parent link="b"/><child link="l1"/><axis xyz="0 0 1"/></joint>
    </robot>"#;

    #[test]
    fn tree_is_parents_first_and_axes_normalised() {
        let t = load(CHAIN).unwrap();
        assert_eq!(t.links[0].name, "b");
        assert_eq!(t.joints[0].name, "j1");
        assert_eq!(t.joints[1].name, "j2");
        assert!(t.joints.iter().all(|j| j.parent < j.child));
        assert!((t.joints[1].axis.z - 1.0).abs() < 1e-15);
        assert_eq!(t.n_q, 2);
        assert_eq!(t.chain_to(2), vec![0, 1]);
    }

    #[test]
    fn zero_axis_on_moving_joint_is_rejected() {
        let bad = CHAIN.replace("0 0 2", "0 0 0");
        let e = load(&bad).unwrap_err();
        assert!(e.contains("j2") && e.contains("non-zero axis"), "{e}");
    }

    #[test]
    fn two_parents_and_two_roots_are_rejected() {
        let two_parents = CHAIN.replace(
            r#"<parent link="l1"/><child link="l2"/>"#,
            r#"<parent link="b"/><child link="l1"/>"#,
        );
        let e = load(&two_parents).unwrap_err();
        assert!(e.contains("two parent joints") && e.contains("l1"), "{e}");
        let two_roots = CHAIN.replace(
            r#"<link name="l2"/>"#,
            r#"<link name="l2"/><link name="stray"/>"#,
        );
        let e = load(&two_roots).unwrap_err();
        assert!(e.contains("2 root links") && e.contains("stray"), "{e}");
    }

    #[test]
    fn unknown_link_and_xacro_are_named() {
        let e = load(&CHAIN.replace(r#"<child link="l2"/>"#, r#"<child link="l3"/>"#)).unwrap_err();
        assert!(e.contains("`l3`") && e.contains("did you mean"), "{e}");
        let e = load(&CHAIN.replace("1 0 0", "${len} 0 0")).unwrap_err();
        assert!(e.contains("xacro") && e.contains("line 4"), "{e}");
        // Generated files quote their xacro source in comments: those are fine.
        let commented = CHAIN.replace(
            "<link name=\"b\"/>",
            "<!-- from ${file} \n xacro:macro --><link name=\"b\"/>",
        );
        assert!(load(&commented).is_ok());
    }
}
