//! `paratol init`: a starter tolerance file for a bare URDF. The proposal
//! ([`propose`]) is a value — closures with the reason each was found, the
//! platform and why, the actuated set, the mobility at the assembled initial
//! pose — and [`yaml::render`] writes it as a tolerance file that `check` loads
//! as written. Nothing here touches the file system.

pub mod choose;
pub mod detect;
pub mod hints;
pub mod yaml;

use nalgebra::{DVector, Isometry3};

use crate::kin::{forward_kinematics, Data, Mobility};
use crate::model::{ClosureKind, Frame, Model, PlatformCoord, Tree};
pub use choose::PlatformReason;
pub use detect::{Candidate, Detection, KindHint};

/// Coincidence tolerance of `init`'s geometric pairing, relative to the robot's
/// characteristic length (and in rad for orientations): 10 µm on a 1 m robot.
/// CAD exports place mating frames within ~1e-9 L; distinct parts of a design
/// rarely share a point to 1e-5 L by accident.
pub const COINCIDENCE: f64 = 1e-5;

/// One proposed closure with its kind.
#[derive(Debug, Clone)]
pub struct ProposedClosure {
    pub candidate: Candidate,
    pub kind: ClosureKind,
}

/// Everything `init` found, in SI.
#[derive(Debug, Clone)]
pub struct Proposal {
    pub robot: String,
    /// The model the proposal describes (closures, platform, actuated roles set).
    pub model: Model,
    pub closures: Vec<ProposedClosure>,
    pub platform: Option<(usize, PlatformReason)>,
    /// Actuated joints (indices into `tree.joints`), nearest the root first.
    pub actuated: Vec<usize>,
    /// Did the loops close from q = 0? (iterations, residual m, residual rad)
    pub converged: bool,
    pub iterations: usize,
    pub residual_m: f64,
    pub residual_rad: f64,
    /// The assembled initial configuration.
    pub q: DVector<f64>,
    /// Mobility with the proposed actuators.
    pub mobility: Mobility,
    /// Platform placement in the base frame at the assembled pose.
    pub platform_pose: Option<Isometry3<f64>>,
    /// Coordinates proposed for `workspace.prescribe`.
    pub prescribe: Vec<PlatformCoord>,
    /// The characteristic length L of the proposed model at the assembled initial pose
    /// (m; `model::placements::characteristic_length`): the `model.length` that `check`
    /// loads from the written file. Before the loops close, L at q = 0.
    pub length: f64,
    /// Remarks for the file's header (mimic joints, ignored constraints, …).
    pub warnings: Vec<String>,
    /// Leaf frames that could close a loop but are apart at q = 0: (a, b, distance m),
    /// nearest first (see [`hints::near_misses`]); `init --close A~B` closes them.
    pub near_misses: Vec<(String, String, f64)>,
}

/// How many near misses `init` lists.
pub const NEAR_MISSES: usize = 5;

/// Propose a tolerance file for `tree`, whose URDF text is `text`.
pub fn propose(tree: Tree, text: &str) -> Proposal {
    proposal(tree, text, &[])
}

/// [`propose`], with the closures `close` (frame pairs, `init --close A~B`) added to the
/// ones found; an unknown frame is an error naming it.
pub fn propose_closing(
    tree: Tree,
    text: &str,
    close: &[(String, String)],
) -> Result<Proposal, String> {
    let data = Data::new(&Model::from_tree(tree.clone()));
    hints::asked(&tree, &data, close)?;
    Ok(proposal(tree, text, close))
}

fn proposal(tree: Tree, text: &str, close: &[(String, String)]) -> Proposal {
    let mut model = Model::from_tree(tree);
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &DVector::zeros(model.tree.n_q));
    let mut warnings: Vec<String> = model
        .tree
        .mimics
        .iter()
        .map(|m| {
            format!(
                "joint `{}` mimics `{}` in the URDF (q = {} · q_{} + {}): a coupling of the \
                 model, so `{}` drives both",
                m.joint, m.leader, m.multiplier, m.leader, m.offset, m.leader
            )
        })
        .collect();
    if let Err(e) = crate::model::couplings::of_tree(&model) {
        warnings.push(format!("{e}: the `<mimic>` couplings are left out"));
    }
    let (mut cands, w) =
        detect::from_constraints(&model.tree, &crate::model::urdf::xml::constraints(text));
    warnings.extend(w);
    let (gazebo, w) = hints::from_gazebo(&model.tree);
    cands.extend(gazebo);
    warnings.extend(w);
    cands.extend(detect::by_name(&model.tree));
    // Checked by `propose_closing`.
    cands.extend(hints::asked(&model.tree, &data, close).unwrap_or_default());
    // The size that pairs frames: the model's L at q = 0 with the closures found so far
    // (their points off the links' origins, URDF+ offsets, belong to the robot's size).
    // Frames paired by coincidence sit at link origins, which L already spans.
    choose::set_closures(&mut model, &cands, &vec![ClosureKind::Point; cands.len()]);
    choose::measure(&mut model);
    let length = model.length;
    let used: Vec<usize> = cands.iter().flat_map(|c| [c.a_link, c.b_link]).collect();
    cands.extend(detect::coincident(
        &model.tree,
        &data,
        &used,
        COINCIDENCE * length,
        COINCIDENCE,
    ));
    let used: Vec<usize> = cands.iter().flat_map(|c| [c.a_link, c.b_link]).collect();
    let near_misses =
        hints::near_misses(&model.tree, &data, &used, COINCIDENCE * length, NEAR_MISSES)
            .into_iter()
            .map(|(a, b, d)| {
                (
                    model.tree.links[a].name.clone(),
                    model.tree.links[b].name.clone(),
                    d,
                )
            })
            .collect();
    let platform = choose::platform(&model.tree, &cands);
    model.platform = platform.as_ref().map(|&(l, _)| model.link_frame(l));
    // From here on L and the zero rule are the model's at the assembled pose (`close`).
    let (kinds, asm) = choose::kinds(&mut model, &mut data, &cands);
    let (actuated, mobility) = if asm.converged {
        choose::actuated(
            &mut model,
            &data,
            &crate::model::urdf::extra::transmission_joints(text),
        )
    } else {
        (Vec::new(), crate::kin::mobility(&model, &data))
    };
    let platform_pose = model.platform.as_ref().map(|p: &Frame| data.frame(p));
    let prescribe = match (&model.platform, asm.converged) {
        (Some(p), true) => choose::prescribed(&model, &data, p),
        _ => Vec::new(),
    };
    Proposal {
        near_misses,
        robot: model.tree.name.clone(),
        closures: cands
            .into_iter()
            .zip(kinds)
            .map(|(candidate, kind)| ProposedClosure { candidate, kind })
            .collect(),
        platform,
        actuated,
        converged: asm.converged,
        iterations: asm.iterations,
        residual_m: asm.residual_m,
        residual_rad: asm.residual_rad,
        q: asm.q,
        mobility,
        platform_pose,
        prescribe,
        length: model.length,
        warnings,
        model,
    }
}
