//! The choices of `paratol init` that need the kinematics: closure kinds, the
//! platform, the actuated set and the prescribed coordinates, each from the
//! mobility analysis at the assembled initial pose.

use nalgebra::{DMatrix, DVector};

use super::detect::{Candidate, KindHint};
use crate::kin::jacobian::{frame_jacobian, platform_jacobian};
use crate::kin::mobility::{closure_motions, motion_rank};
use crate::kin::numeric_zero::{weighted, Zero};
use crate::kin::{assemble_initial, mobility, Assembly, Data, Mobility};
use crate::model::placements::characteristic_length;
use crate::model::{
    Closure, ClosureKind, ClosureTolerance, Frame, JointRole, Model, PlatformCoord, Tree,
};

/// Why the platform link was chosen.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PlatformReason {
    /// Its name reads as an end effector (`platform`, `effector`, `tool`, …).
    Named,
    /// The rigid body on which this many closure frames meet.
    ClosureTarget(usize),
    /// The leaf link farthest from the base (in joints).
    DeepestLeaf,
}

/// Name tokens that mark an end effector.
const EFFECTOR_WORDS: [&str; 10] = [
    "platform",
    "effector",
    "endeffector",
    "ee",
    "eef",
    "eff",
    "tcp",
    "tool",
    "flange",
    "nacelle",
];

fn depth(tree: &Tree, link: usize) -> usize {
    tree.chain_to(link).len()
}

/// Does `link` move relative to the base at all?
fn moves(tree: &Tree, link: usize) -> bool {
    tree.chain_to(link)
        .iter()
        .any(|&j| tree.joints[j].kind.is_moving())
}

/// The first link of the rigid body `link` belongs to (up through fixed joints).
fn body_of(tree: &Tree, link: usize) -> usize {
    let mut l = link;
    while let Some(j) = tree.links[l].parent_joint {
        if tree.joints[j].kind.is_moving() {
            break;
        }
        l = tree.joints[j].parent;
    }
    l
}

/// The platform: a link named like an end effector (the deepest), else the rigid
/// body where most closure frames meet (at least two), else the deepest leaf that
/// is not itself a closure frame (else the deepest leaf).
pub fn platform(tree: &Tree, closures: &[Candidate]) -> Option<(usize, PlatformReason)> {
    let deepest = |it: &mut dyn Iterator<Item = usize>| {
        it.filter(|&l| moves(tree, l))
            .max_by_key(|&l| (depth(tree, l), std::cmp::Reverse(l)))
    };
    let named = deepest(&mut (0..tree.links.len()).filter(|&l| {
        let lower = tree.links[l].name.to_lowercase();
        lower
            .split(|c: char| !c.is_ascii_alphabetic())
            .any(|t| EFFECTOR_WORDS.contains(&t))
            || lower.contains("end_effector")
    }));
    if let Some(l) = named {
        return Some((l, PlatformReason::Named));
    }
    let mut counts: Vec<(usize, usize)> = Vec::new();
    for c in closures {
        for l in [c.a_link, c.b_link] {
            let body = body_of(tree, l);
            match counts.iter_mut().find(|(b, _)| *b == body) {
                Some(e) => e.1 += 1,
                None => counts.push((body, 1)),
            }
        }
    }
    let best = counts
        .iter()
        .filter(|(b, n)| *n >= 2 && moves(tree, *b))
        .max_by_key(|(b, n)| (*n, std::cmp::Reverse(*b)));
    if let Some(&(b, n)) = best {
        return Some((b, PlatformReason::ClosureTarget(n)));
    }
    let leaf = |l: &usize| tree.links[*l].child_joints.is_empty();
    let frame = |l: &usize| closures.iter().any(|c| c.a_link == *l || c.b_link == *l);
    deepest(&mut (0..tree.links.len()).filter(|l| leaf(l) && !frame(l)))
        .or_else(|| deepest(&mut (0..tree.links.len()).filter(leaf)))
        .map(|l| (l, PlatformReason::DeepestLeaf))
}

/// The model's closures from candidates and their kinds, then the URDF's `<mimic>`
/// couplings (which need nothing in the file: the loader adds them too).
pub fn set_closures(model: &mut Model, cands: &[Candidate], kinds: &[ClosureKind]) {
    let couplings = crate::model::couplings::of_tree(model).unwrap_or_default();
    model.closures = cands
        .iter()
        .zip(kinds)
        .map(|(c, &kind)| Closure {
            name: format!("{}~{}", c.a, c.b),
            a: Frame {
                name: c.a.clone(),
                link: c.a_link,
                offset: c.offset_a,
            },
            b: Frame {
                name: c.b.clone(),
                link: c.b_link,
                offset: c.offset_b,
            },
            kind,
            axis: c.axis,
            coupling: None,
        })
        .chain(couplings)
        .collect();
}

/// Assemble the initial pose as `check` does ([`assemble_initial`]: the direct solve, then
/// the closure-frame continuation and the nudged starts), from `q` when given (every joint
/// variable as the file's `workspace.initial`), else from the model's own initial values.
/// The assembled configuration, as the file writes it ([`super::yaml::as_written`]),
/// becomes `workspace.initial`, and the characteristic length and closure tolerance are
/// those of the model there ([`measure`]): what `check` computes from the written file.
/// `data` holds the (unrounded) assembled pose on return.
pub fn close(model: &mut Model, data: &mut Data, q: Option<&DVector<f64>>) -> Assembly {
    if let Some(q) = q {
        set_initial(model, q);
    }
    let asm = assemble_initial(model, data);
    if asm.converged {
        // L at the values as the file writes them (rounded to the closure tolerance); the
        // rounding's resolution is that of L at the assembled values, which moves it by
        // about 1e-6 L: the same decimals unless L sits that close to a power of ten.
        set_initial(model, &asm.q);
        measure(model);
        let tol = model.closure_tolerance;
        let written = DVector::from_fn(asm.q.len(), |i, _| {
            let rotational = model.tree.joints[model.tree.q_joint[i]]
                .kind
                .is_rotational();
            super::yaml::as_written(&tol, rotational, asm.q[i])
        });
        set_initial(model, &written);
        measure(model);
    }
    asm
}

/// `workspace.initial` from a full configuration `q` (length `n_q`).
fn set_initial(model: &mut Model, q: &DVector<f64>) {
    model.workspace.initial = model
        .tree
        .q_joint
        .iter()
        .enumerate()
        .map(|(i, &j)| (j, q[i]))
        .collect();
}

/// The characteristic length of the model as it stands (its closures, platform and
/// `workspace.initial`) and the default closure tolerance for it: what the loader sets for
/// a file that gives no `closure_tolerance` (`init` writes none).
pub fn measure(model: &mut Model) {
    model.length = characteristic_length(model);
    model.closure_tolerance = ClosureTolerance::default_for(model.length);
}

/// Rank of the motions of every link that is not a closure frame (6 rows per link,
/// weighted by the zero rule of `model`), over the closure-keeping joint motions: the
/// mechanism's mobility as its bodies see it, blind to the frames at the cuts.
fn body_mobility(model: &Model, data: &Data, cands: &[Candidate]) -> usize {
    let zero = Zero::of(model);
    let cols = zero.joint_columns(model);
    let rows6: Vec<f64> = (0..6).map(|k| zero.screw_row(k)).collect();
    let links: Vec<usize> = (1..model.tree.links.len())
        .filter(|&l| !cands.iter().any(|c| c.a_link == l || c.b_link == l))
        .collect();
    let mut m = DMatrix::zeros(6 * links.len(), model.tree.n_q);
    for (k, &l) in links.iter().enumerate() {
        let o = data.t_0_link[l].translation.vector;
        let jl = weighted(&frame_jacobian(model, data, l, &o), &rows6, &cols);
        m.rows_mut(6 * k, 6).copy_from(&jl);
    }
    motion_rank(&m, &closure_motions(model, data), &zero)
}

/// (platform mobility, body mobility) at the pose `data` holds.
fn mobilities(model: &Model, data: &Data, cands: &[Candidate]) -> (Option<usize>, usize) {
    (
        mobility(model, data).mobility,
        body_mobility(model, data, cands),
    )
}

/// Kinds: a convention's hint, and for `Either` a weld when the two frames can be
/// brought to coincide in orientation too (the weld assembles from the point-closed
/// pose) and welding keeps either the platform mobility or the mobility of the
/// bodies other than the cut frames (so the cut is not a pin or a ball: the weld
/// only ties motions such as the spins of Gepetto's half joints at the cut, or of
/// a platform frame that is itself one side of the cut).
pub fn kinds(
    model: &mut Model,
    data: &mut Data,
    cands: &[Candidate],
) -> (Vec<ClosureKind>, Assembly) {
    let mut kinds: Vec<ClosureKind> = cands
        .iter()
        .map(|c| match c.hint {
            KindHint::Weld => ClosureKind::Weld,
            KindHint::Point | KindHint::Either => ClosureKind::Point,
            KindHint::Given(k) => k,
        })
        .collect();
    set_closures(model, cands, &kinds);
    let mut asm = close(model, data, None);
    if !asm.converged {
        return (kinds, asm);
    }
    for (i, c) in cands.iter().enumerate() {
        if c.hint != KindHint::Either {
            continue;
        }
        let before = mobilities(model, data, cands);
        let mut trial = model.clone();
        let mut trial_kinds = kinds.clone();
        trial_kinds[i] = ClosureKind::Weld;
        set_closures(&mut trial, cands, &trial_kinds);
        let welded = close(&mut trial, data, Some(&asm.q));
        // A weld that does not assemble is not judged by the mobility of an open pose.
        if welded.converged {
            let after = mobilities(&trial, data, cands);
            if after.0 == before.0 || after.1 == before.1 {
                *model = trial;
                kinds = trial_kinds;
                asm = welded;
                continue;
            }
        }
        crate::kin::forward_kinematics(model, data, &asm.q);
    }
    (kinds, asm)
}

/// Actuated joints. Joints that look like motors (named `mot…`, `act…`, `drive…`,
/// `servo…`, or driven by a `<transmission>` of the URDF, listed in `motors`) are all
/// locked first, so a redundantly actuated robot (seven motors for six degrees of
/// freedom) keeps all its motors. Then the other moving joints,
/// nearest the root first, each kept when locking it lowers the platform mobility, until
/// the locked mobility is 0. Passes repeat: a joint whose locking changed nothing may lower
/// the mobility once others are locked. When a pass adds nothing (a joint that a free
/// redundant one backs up, such as a body yaw and a platform yaw on the same axis), the
/// first pair whose locking together lowers it is kept. Last, an actuator that moves no
/// end effector (see [`Mobility::idle_actuators`]) is dropped. `data` holds the pose.
pub fn actuated(model: &mut Model, data: &Data, motors: &[String]) -> (Vec<usize>, Mobility) {
    let tree = &model.tree;
    let looks_driven =
        |j: usize| named_as_driven(&tree.joints[j].name) || motors.contains(&tree.joints[j].name);
    let mut order: Vec<usize> = tree.q_joint.clone();
    order.sort_by_key(|&j| (!looks_driven(j), depth(tree, tree.joints[j].child), j));
    let driven: Vec<usize> = order.iter().copied().filter(|&j| looks_driven(j)).collect();
    let mut chosen = Vec::new();
    for &j in &driven {
        model.roles[j] = JointRole::Actuated;
        chosen.push(j);
    }
    let mut current = mobility(model, data);
    let done = |m: &Mobility| m.locked_mobility.is_none_or(|v| v == 0);
    while !done(&current) {
        let before = chosen.len();
        for &j in &order {
            if done(&current) || chosen.contains(&j) {
                continue;
            }
            if let Some(m) = lock_if_lower(model, data, &[j], &current) {
                chosen.push(j);
                current = m;
            }
        }
        if chosen.len() == before {
            let free: Vec<usize> = order
                .iter()
                .copied()
                .filter(|j| !chosen.contains(j))
                .collect();
            let pair = (0..free.len())
                .flat_map(|a| (a + 1..free.len()).map(move |b| (a, b)))
                .find_map(|(a, b)| {
                    let pair = [free[a], free[b]];
                    lock_if_lower(model, data, &pair, &current).map(|m| (pair, m))
                });
            let Some((pair, m)) = pair else { break };
            chosen.extend(pair);
            current = m;
        }
    }
    // An actuator that moves no end effector with the others locked (a motor of an open
    // leg, a spin the greedy locked early) would fail `check`: it is not kept.
    while let Some(&j) = current.idle_actuators.first() {
        model.roles[j] = JointRole::Passive;
        chosen.retain(|&k| k != j);
        current = mobility(model, data);
    }
    chosen.sort_by_key(|&j| order.iter().position(|&o| o == j));
    (chosen, current)
}

/// Lock `joints`; keep them locked (and return the new mobility) when that lowers the
/// locked platform mobility, else undo.
fn lock_if_lower(
    model: &mut Model,
    data: &Data,
    joints: &[usize],
    current: &Mobility,
) -> Option<Mobility> {
    joints
        .iter()
        .for_each(|&j| model.roles[j] = JointRole::Actuated);
    let m = mobility(model, data);
    if m.locked_mobility < current.locked_mobility {
        return Some(m);
    }
    joints
        .iter()
        .for_each(|&j| model.roles[j] = JointRole::Passive);
    None
}

/// Whether a joint's name reads as a driven joint.
fn named_as_driven(name: &str) -> bool {
    let n = name.to_ascii_lowercase();
    ["mot", "act", "drive", "servo"].iter().any(|k| {
        n.split(|c: char| !c.is_ascii_alphanumeric())
            .any(|w| w.starts_with(k))
    })
}

/// Platform coordinates to prescribe: as many as the platform mobility, chosen
/// in the order x y z roll pitch yaw when each adds a direction of the platform's
/// twist space. Rows weighted and ranked by the zero rule of `model`, against the
/// scale of the whole platform Jacobian: the rule of [`mobility()`], so the count is its
/// platform mobility.
pub fn prescribed(model: &Model, data: &Data, frame: &Frame) -> Vec<PlatformCoord> {
    let zero = Zero::of(model);
    let rows6: Vec<f64> = (0..6).map(|k| zero.screw_row(k)).collect();
    let jp = weighted(
        &platform_jacobian(model, data, frame),
        &rows6,
        &zero.joint_columns(model),
    );
    let motions = closure_motions(model, data);
    let row = |c: PlatformCoord| -> usize {
        match c {
            PlatformCoord::Roll => 0,
            PlatformCoord::Pitch => 1,
            PlatformCoord::Yaw => 2,
            PlatformCoord::X => 3,
            PlatformCoord::Y => 4,
            PlatformCoord::Z => 5,
        }
    };
    // The line of the whole Jacobian: a subset of rows is judged on the same scale.
    let line = zero.line(jp.singular_values().max(), 1.0);
    let mut chosen: Vec<PlatformCoord> = Vec::new();
    let mut rank = 0;
    for c in PlatformCoord::ALL {
        let mut rows: Vec<PlatformCoord> = chosen.clone();
        rows.push(c);
        let mut m = DMatrix::zeros(rows.len(), jp.ncols());
        for (k, &r) in rows.iter().enumerate() {
            m.row_mut(k).copy_from(&jp.row(row(r)));
        }
        let projected = m * &motions;
        let r = if projected.is_empty() {
            0
        } else {
            projected
                .singular_values()
                .iter()
                .filter(|&&v| v > line)
                .count()
        };
        if r > rank {
            rank = r;
            chosen = rows;
        }
    }
    chosen
}
