//! The kinematic graph: for every closure the two tree paths from the base to
//! its frames (shared prefix dropped), the platform's path, and the legs.

pub mod dot;

use crate::model::{JointKind, Model};

/// How a closure sits in the mechanism.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopRole {
    /// Both ends in one leg and neither on the platform body (e.g. a parallelogram).
    InLeg(usize),
    /// One end on the platform body; the other end's leg.
    LegToPlatform(usize),
    /// Between two different legs, away from the platform.
    BetweenLegs(usize, usize),
    /// One end in a leg, the other on the base side (the base, or a link that no leg
    /// reaches: above the base or hung from above it), away from the platform.
    LegToBase(usize),
    /// One end on the platform body, the other on the base side; or both on the
    /// platform body, which no leg reaches.
    PlatformToBase,
    /// Both ends on the base side, away from the platform.
    OnBase,
}

/// The paths of one closure. Joint indices, root side first.
#[derive(Debug, Clone)]
pub struct ClosurePaths {
    /// Joints on both paths (they cancel in the closure rows).
    pub common: Vec<usize>,
    /// From the divergence point to frame a.
    pub path_a: Vec<usize>,
    /// From the divergence point to frame b.
    pub path_b: Vec<usize>,
    pub role: LoopRole,
}

/// A leg: the base branches joined by closures that do not touch the platform.
#[derive(Debug, Clone)]
pub struct Leg {
    /// `leg 1`, `leg 2`, … in tree order.
    pub name: String,
    /// The joints leaving the base that start this leg's branches.
    pub roots: Vec<usize>,
}

/// The kinematic graph of a model.
#[derive(Debug, Clone)]
pub struct Graph {
    pub legs: Vec<Leg>,
    pub closures: Vec<ClosurePaths>,
    /// Joints from the base to the platform frame (when there is one).
    pub platform_path: Vec<usize>,
    /// Leg index of every link (None for the base and links above it).
    pub leg_of_link: Vec<Option<usize>>,
}

/// Joints from the base down to `link` (joints above the base excluded).
pub fn path_from_base(model: &Model, link: usize) -> Vec<usize> {
    let chain = model.tree.chain_to(link);
    match chain
        .iter()
        .position(|&j| model.tree.joints[j].parent == model.base)
    {
        Some(k) => chain[k..].to_vec(),
        None => chain,
    }
}

/// Links rigidly attached to `link` through fixed joints (including itself).
pub fn rigid_body(model: &Model, link: usize) -> Vec<bool> {
    let tree = &model.tree;
    let mut on = vec![false; tree.links.len()];
    on[link] = true;
    let mut changed = true;
    while changed {
        changed = false;
        for j in &tree.joints {
            if j.kind == JointKind::Fixed && on[j.parent] != on[j.child] {
                on[j.parent] = true;
                on[j.child] = true;
                changed = true;
            }
        }
    }
    on
}

fn find(parent: &mut [usize], i: usize) -> usize {
    let mut r = i;
    while parent[r] != r {
        r = parent[r];
    }
    parent[i] = r;
    r
}

pub fn build(model: &Model) -> Graph {
    let tree = &model.tree;
    let branch_of = |link: usize| path_from_base(model, link).first().copied();
    let roots: Vec<usize> = tree.links[model.base].child_joints.clone();
    let slot = |j: usize| roots.iter().position(|&r| r == j);
    let platform_body = model
        .platform
        .as_ref()
        .map(|p| rigid_body(model, p.link))
        .unwrap_or_else(|| vec![false; tree.links.len()]);
    let on_platform = |link: usize| platform_body[link];
    // Union base branches joined by closures away from the platform.
    let mut parent: Vec<usize> = (0..roots.len()).collect();
    for c in &model.closures {
        if on_platform(c.a.link) || on_platform(c.b.link) {
            continue;
        }
        if let (Some(a), Some(b)) = (
            branch_of(c.a.link).and_then(slot),
            branch_of(c.b.link).and_then(slot),
        ) {
            let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
            parent[ra.max(rb)] = ra.min(rb);
        }
    }
    let mut leg_index = vec![usize::MAX; roots.len()];
    let mut legs: Vec<Leg> = Vec::new();
    for i in 0..roots.len() {
        let r = find(&mut parent, i);
        if leg_index[r] == usize::MAX {
            leg_index[r] = legs.len();
            legs.push(Leg {
                name: format!("leg {}", legs.len() + 1),
                roots: Vec::new(),
            });
        }
        leg_index[i] = leg_index[r];
        legs[leg_index[i]].roots.push(roots[i]);
    }
    let leg_of_link: Vec<Option<usize>> = (0..tree.links.len())
        .map(|l| branch_of(l).and_then(slot).map(|s| leg_index[s]))
        .collect();
    let closures = model
        .closures
        .iter()
        .map(|c| {
            let pa = path_from_base(model, c.a.link);
            let pb = path_from_base(model, c.b.link);
            let shared = pa.iter().zip(&pb).take_while(|(x, y)| x == y).count();
            let (la, lb) = (leg_of_link[c.a.link], leg_of_link[c.b.link]);
            let role = role(on_platform(c.a.link), on_platform(c.b.link), la, lb);
            ClosurePaths {
                common: pa[..shared].to_vec(),
                path_a: pa[shared..].to_vec(),
                path_b: pb[shared..].to_vec(),
                role,
            }
        })
        .collect();
    let platform_path = model
        .platform
        .as_ref()
        .map(|p| path_from_base(model, p.link))
        .unwrap_or_default();
    Graph {
        legs,
        closures,
        platform_path,
        leg_of_link,
    }
}

/// The role of a closure from where its ends are: on the platform body or not, and the
/// leg of each (None on the base side). Only legs that exist are named, so a mechanism
/// without legs (every link on the base side) has a role for every closure too.
fn role(plat_a: bool, plat_b: bool, la: Option<usize>, lb: Option<usize>) -> LoopRole {
    // The leg of the end that is not on the platform (a's when both are).
    let other = match (plat_a, plat_b) {
        (true, false) => Some(lb),
        (false, true) | (true, true) => Some(la),
        (false, false) => None,
    };
    match (other, la, lb) {
        (Some(Some(l)), _, _) => LoopRole::LegToPlatform(l),
        (Some(None), _, _) => LoopRole::PlatformToBase,
        (None, Some(a), Some(b)) if a == b => LoopRole::InLeg(a),
        (None, Some(a), Some(b)) => LoopRole::BetweenLegs(a, b),
        (None, Some(l), None) | (None, None, Some(l)) => LoopRole::LegToBase(l),
        (None, None, None) => LoopRole::OnBase,
    }
}

impl LoopRole {
    /// Readable description using the graph's leg names.
    pub fn describe(&self, graph: &Graph) -> String {
        match *self {
            LoopRole::InLeg(l) => format!("loop in {}", graph.legs[l].name),
            LoopRole::LegToPlatform(l) => format!("{} to platform", graph.legs[l].name),
            LoopRole::BetweenLegs(a, b) => {
                format!("between {} and {}", graph.legs[a].name, graph.legs[b].name)
            }
            LoopRole::LegToBase(l) => format!("{} to base", graph.legs[l].name),
            LoopRole::PlatformToBase => "platform to base".into(),
            LoopRole::OnBase => "on the base".into(),
        }
    }
}
