//! More closure candidates for `paratol init`: the SDF joints of a URDF's `<gazebo>`
//! blocks, the frame pairs asked for with `--close A~B`, and the leaf frames that nearly
//! meet at q = 0 (listed in the file as `--close` suggestions).

use nalgebra::{Isometry3, Unit, Vector3};

use super::detect::{can_move_apart, free_leaves, resolve, Candidate, Detection, KindHint};
use crate::kin::Data;
use crate::model::Tree;

/// The SDF joints of the URDF's `<gazebo>` blocks, each the closure its type gives (see
/// `model::gazebo`); one that paratol cannot close becomes a warning.
pub fn from_gazebo(tree: &Tree) -> (Vec<Candidate>, Vec<String>) {
    let mut out = Vec::new();
    let mut warnings = Vec::new();
    for g in &tree.gazebo_joints {
        match crate::model::gazebo::closure_of(tree, g) {
            Ok(c) => {
                let axis = Vector3::from(c.axis);
                out.push(Candidate {
                    a: tree.links[c.child].name.clone(),
                    b: tree.links[c.parent].name.clone(),
                    a_link: c.child,
                    b_link: c.parent,
                    offset_a: c.offset_a,
                    offset_b: c.offset_b,
                    hint: KindHint::Given(c.kind),
                    detection: Detection::Gazebo {
                        name: g.name.clone(),
                        line: g.line,
                    },
                    axis: Unit::try_new(axis, 1e-12).unwrap_or_else(Vector3::z_axis),
                })
            }
            Err(e) => warnings.push(format!("{e}; left out")),
        }
    }
    (out, warnings)
}

/// Leaf frames that could close a loop but do not meet at q = 0: pairs of leaf links (not
/// in `used`) that move relative to each other, farther apart than `tol_m`, nearest first,
/// each link in one pair, at most `count`: (a, b, distance m).
pub fn near_misses(
    tree: &Tree,
    data: &Data,
    used: &[usize],
    tol_m: f64,
    count: usize,
) -> Vec<(usize, usize, f64)> {
    let leaves = free_leaves(tree, used);
    let mut pairs = Vec::new();
    for (i, &a) in leaves.iter().enumerate() {
        for &b in &leaves[i + 1..] {
            let d =
                (data.t_0_link[a].translation.vector - data.t_0_link[b].translation.vector).norm();
            if d > tol_m && can_move_apart(tree, a, b) {
                pairs.push((a, b, d));
            }
        }
    }
    pairs.sort_by(|x, y| x.2.total_cmp(&y.2));
    let mut taken: Vec<usize> = Vec::new();
    let mut out = Vec::new();
    for (a, b, d) in pairs {
        if out.len() == count {
            break;
        }
        if !taken.contains(&a) && !taken.contains(&b) {
            taken.extend([a, b]);
            out.push((a, b, d));
        }
    }
    out
}

/// The closures asked for with `init --close A~B` (frames: link or joint names), their
/// kind decided from the geometry as for coincident frames; an unknown or ambiguous name,
/// or both on one link, is an error naming it.
pub fn asked(
    tree: &Tree,
    data: &Data,
    pairs: &[(String, String)],
) -> Result<Vec<Candidate>, String> {
    pairs
        .iter()
        .map(|(a, b)| {
            let link = |n: &str| {
                resolve(tree, n).ok_or_else(|| {
                    format!("--close {a}~{b}: no link or joint named `{n}` (or it is ambiguous)")
                })
            };
            let (a_link, b_link) = (link(a)?, link(b)?);
            if a_link == b_link {
                return Err(format!(
                    "--close {a}~{b}: both frames are on link `{}`",
                    tree.links[a_link].name
                ));
            }
            // A joint name's frame is its child link's frame.
            let distance = (data.t_0_link[a_link].translation.vector
                - data.t_0_link[b_link].translation.vector)
                .norm();
            Ok(Candidate {
                a: a.clone(),
                b: b.clone(),
                a_link,
                b_link,
                offset_a: Isometry3::identity(),
                offset_b: Isometry3::identity(),
                hint: KindHint::Either,
                detection: Detection::Asked { distance },
                axis: Vector3::z_axis(),
            })
        })
        .collect()
}
