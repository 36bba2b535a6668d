//! Closure candidates of a bare URDF, for `paratol init`: frames paired by the
//! naming conventions of the tools that export parallel robots, the URDF+
//! `<constraint>` elements, and leaf frames that coincide at q = 0.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::kin::Data;
use crate::model::urdf::xml::UrdfConstraint;
use crate::model::{ClosureKind, Tree};

/// Why a pair of frames was proposed as a closure.
#[derive(Debug, Clone, PartialEq)]
pub enum Detection {
    /// Gepetto's Extended-URDF names `closedloop…A` / `closedloop…B`.
    Gepetto,
    /// onshape-to-robot / placo names `closing_<name>_1` / `closing_<name>_2`.
    Closing,
    /// A URDF+ `<constraint>` element (name, line).
    Constraint { name: String, line: usize },
    /// Two leaf frames at the same place at q = 0 (distance m, angle rad).
    Coincident { distance: f64, angle: f64 },
    /// An SDF `<joint>` of a `<gazebo>` block (name, line): written as `{gazebo: name}`.
    Gazebo { name: String, line: usize },
    /// Asked for with `init --close A~B` (distance at q = 0, m).
    Asked { distance: f64 },
}

/// What the convention says about the closure's kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KindHint {
    /// Origins coincide: `3D` in a Gepetto name, placo's position task, URDF+ `position`.
    Point,
    /// Frames coincide: `6D` in a Gepetto name, a URDF+ constraint other than `position`.
    Weld,
    /// Not said: decided from the geometry (see `choose`).
    Either,
    /// Said exactly (a Gazebo joint's type).
    Given(ClosureKind),
}

/// One proposed closure between frame `a` (on link `a_link`) and frame `b`.
#[derive(Debug, Clone)]
pub struct Candidate {
    pub a: String,
    pub b: String,
    pub a_link: usize,
    pub b_link: usize,
    /// Placement of the closure frame in its link's frame (URDF+ points; else identity).
    pub offset_a: Isometry3<f64>,
    pub offset_b: Isometry3<f64>,
    pub hint: KindHint,
    pub detection: Detection,
    /// The shared axis of a revolute or prismatic cut, in frame `a` (+z otherwise).
    pub axis: Unit<Vector3<f64>>,
}

/// The link a frame name resolves to (a link, or a joint's child link), None if
/// unknown or ambiguous (the loader would reject it).
pub(super) fn resolve(tree: &Tree, name: &str) -> Option<usize> {
    match (tree.link_index(name), tree.joint_index(name)) {
        (Some(l), Some(j)) if tree.joints[j].child != l => None,
        (Some(l), _) => Some(l),
        (None, Some(j)) => Some(tree.joints[j].child),
        (None, None) => None,
    }
}

/// `closedloop3D_1A` → (`closedloop3D_1?`, 'A'); the marker is the last `A`/`B`
/// that ends a `_`-separated token of a name containing `closedloop`.
fn gepetto_key(name: &str) -> Option<(String, char)> {
    if !name.to_lowercase().contains("closedloop") {
        return None;
    }
    let chars: Vec<char> = name.chars().collect();
    (0..chars.len()).rev().find_map(|i| {
        let c = chars[i];
        let after_ok = i + 1 == chars.len() || chars[i + 1] == '_';
        let before_ok = i > 0 && (chars[i - 1] == '_' || chars[i - 1].is_ascii_digit());
        ((c == 'A' || c == 'B') && after_ok && before_ok).then(|| {
            let mut key = chars.clone();
            key[i] = '?';
            (key.into_iter().collect(), c)
        })
    })
}

/// `closing_ring2_1` → (`closing_ring2_`, '1').
fn closing_key(name: &str) -> Option<(String, char)> {
    let stem = name.strip_prefix("closing_")?;
    let last = stem.chars().last()?;
    (stem.len() > 2 && (last == '1' || last == '2') && stem.ends_with(&format!("_{last}")))
        .then(|| (name[..name.len() - 1].to_string(), last))
}

/// Pairs by naming convention, each unordered link pair once (links before joints,
/// so `closedloop1_A` is written rather than its fixed joint `closedloop1_A_frame`).
pub fn by_name(tree: &Tree) -> Vec<Candidate> {
    let names = tree
        .links
        .iter()
        .map(|l| l.name.as_str())
        .chain(tree.joints.iter().map(|j| j.name.as_str()));
    let mut groups: BTreeMap<(String, bool), [Option<&str>; 2]> = BTreeMap::new();
    let mut order = Vec::new();
    for name in names {
        let (key, side, gepetto) = match (gepetto_key(name), closing_key(name)) {
            (Some((k, c)), _) => (k, usize::from(c == 'B'), true),
            (None, Some((k, c))) => (k, usize::from(c == '2'), false),
            _ => continue,
        };
        let slot = groups.entry((key.clone(), gepetto)).or_insert_with(|| {
            order.push((key, gepetto));
            [None, None]
        });
        slot[side].get_or_insert(name);
    }
    let mut out: Vec<Candidate> = Vec::new();
    for k in order {
        let [Some(a), Some(b)] = groups[&k] else {
            continue;
        };
        let (Some(a_link), Some(b_link)) = (resolve(tree, a), resolve(tree, b)) else {
            continue;
        };
        let same = |c: &Candidate| {
            (c.a_link, c.b_link) == (a_link, b_link) || (c.a_link, c.b_link) == (b_link, a_link)
        };
        if a_link == b_link || out.iter().any(same) {
            continue;
        }
        let upper = a.to_uppercase();
        let hint = match (k.1, upper.contains("3D"), upper.contains("6D")) {
            (false, _, _) => KindHint::Point,
            (true, true, false) => KindHint::Point,
            (true, false, true) => KindHint::Weld,
            _ => KindHint::Either,
        };
        out.push(Candidate {
            a: a.to_string(),
            b: b.to_string(),
            a_link,
            b_link,
            offset_a: Isometry3::identity(),
            offset_b: Isometry3::identity(),
            hint,
            detection: if k.1 {
                Detection::Gepetto
            } else {
                Detection::Closing
            },
            axis: Vector3::z_axis(),
        });
    }
    out
}

fn placement(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

/// URDF+ constraints whose links exist: `position` is a point closure, any other
/// type a weld. The rest is returned as warnings.
pub fn from_constraints(tree: &Tree, cs: &[UrdfConstraint]) -> (Vec<Candidate>, Vec<String>) {
    let mut out = Vec::new();
    let mut warnings = Vec::new();
    for c in cs {
        let (p, s) = (&c.predecessor, &c.successor);
        let (Some(a_link), Some(b_link)) = (tree.link_index(&p.0), tree.link_index(&s.0)) else {
            warnings.push(format!(
                "URDF line {}: <constraint name=\"{}\"> names a link that does not exist; ignored",
                c.line, c.name
            ));
            continue;
        };
        let hint = if c.kind == "position" {
            KindHint::Point
        } else {
            KindHint::Weld
        };
        out.push(Candidate {
            a: p.0.clone(),
            b: s.0.clone(),
            a_link,
            b_link,
            offset_a: placement(p.1, p.2),
            offset_b: placement(s.1, s.2),
            hint,
            detection: Detection::Constraint {
                name: c.name.clone(),
                line: c.line,
            },
            axis: Vector3::z_axis(),
        });
    }
    (out, warnings)
}

/// The leaf links (no child joint) that no closure uses yet: where an open loop's cut
/// frames sit.
pub(super) fn free_leaves(tree: &Tree, used: &[usize]) -> Vec<usize> {
    (1..tree.links.len())
        .filter(|&l| tree.links[l].child_joints.is_empty() && !used.contains(&l))
        .collect()
}

/// Do links `a` and `b` move relative to each other (a moving joint on the tree
/// path between them)?
pub(super) fn can_move_apart(tree: &Tree, a: usize, b: usize) -> bool {
    let (ca, cb) = (tree.chain_to(a), tree.chain_to(b));
    let common = ca.iter().zip(&cb).take_while(|(x, y)| x == y).count();
    ca[common..]
        .iter()
        .chain(&cb[common..])
        .any(|&j| tree.joints[j].kind.is_moving())
}

/// Leaf links (no child joint) at the same place at the pose `data` holds, within
/// `tol_m`; a weld candidate when their orientations also agree within `tol_rad`
/// (else a point closure). Each leaf
/// joins at most one pair (nearest first); links in `used` are skipped.
pub fn coincident(
    tree: &Tree,
    data: &Data,
    used: &[usize],
    tol_m: f64,
    tol_rad: f64,
) -> Vec<Candidate> {
    let leaves = free_leaves(tree, used);
    let mut pairs = Vec::new();
    for (i, &a) in leaves.iter().enumerate() {
        for &b in &leaves[i + 1..] {
            let (ta, tb) = (data.t_0_link[a], data.t_0_link[b]);
            let d = (ta.translation.vector - tb.translation.vector).norm();
            if d <= tol_m && can_move_apart(tree, a, b) {
                let angle = ta.rotation.angle_to(&tb.rotation);
                pairs.push((d, angle, a, b));
            }
        }
    }
    pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut taken: Vec<usize> = Vec::new();
    let mut out = Vec::new();
    for (distance, angle, a, b) in pairs {
        if taken.contains(&a) || taken.contains(&b) {
            continue;
        }
        taken.extend([a, b]);
        out.push(Candidate {
            a: tree.links[a].name.clone(),
            b: tree.links[b].name.clone(),
            a_link: a,
            b_link: b,
            offset_a: Isometry3::identity(),
            offset_b: Isometry3::identity(),
            // Agreeing orientations allow a weld; `choose::kinds` keeps it only if it
            // removes no platform motion (aligned frames at a pin or a ball are common).
            hint: if angle <= tol_rad {
                KindHint::Either
            } else {
                KindHint::Point
            },
            detection: Detection::Coincident { distance, angle },
            axis: Vector3::z_axis(),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn convention_keys() {
        assert_eq!(
            gepetto_key("closedloop3D_1A"),
            Some(("closedloop3D_1?".into(), 'A'))
        );
        assert_eq!(
            gepetto_key("closedloop0_B_3D"),
            Some(("closedloop0_?_3D".into(), 'B'))
        );
        assert_eq!(
            gepetto_key("closedloop_knee_left_B"),
            Some(("closedloop_knee_left_?".into(), 'B'))
        );
        assert_eq!(gepetto_key("closedloopAB"), None);
        assert_eq!(gepetto_key("link_A"), None);
        assert_eq!(
            closing_key("closing_ring2_br2_1"),
            Some(("closing_ring2_br2_".into(), '1'))
        );
        assert_eq!(closing_key("closing_2"), None);
        assert_eq!(closing_key("closing_x_3"), None);
    }
}
