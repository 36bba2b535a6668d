//! The `check` report (docs/design.md §7 `check --json`): structure, assembled initial
//! pose, mobility, and the verdict with the reasons. The binary prints it as
//! JSON or as text; nothing here prints.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::graph::Graph;
use crate::kin::jacobian::{closure_mismatches, ClosureMismatch};
use crate::kin::{Assembly, Data, Mobility};
use crate::linear::{Layout, SourceKind};
use crate::model::{JointRole, Model};

/// Why a check fails (exit 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Failure {
    /// With the actuators locked the platform can still move.
    NotControllable,
    /// An actuated joint moves while every closure holds and every end effector stays still.
    IdleActuator,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LegReport {
    pub name: String,
    pub roots: Vec<String>,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ClosureReport {
    pub name: String,
    pub a: String,
    pub b: String,
    #[serde(rename = "type")]
    pub kind: &'static str,
    pub role: String,
    pub path_a: Vec<String>,
    pub path_b: Vec<String>,
}

/// Counts of error-source blocks (and passive motions) in the linear model.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Eq)]
pub struct ErrorSources {
    pub geometric: usize,
    pub clearance: usize,
    pub flexibility: usize,
    pub elasticity: usize,
    pub passive: usize,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct InitialPose {
    pub closure_residual_m: f64,
    pub closure_residual_rad: f64,
    pub iterations: usize,
    pub dof: usize,
    pub mobility: Option<usize>,
    pub locked_mobility: Option<usize>,
    pub redundant_rows: usize,
    pub idle_dof: Option<usize>,
    pub idle_joints: Vec<String>,
    /// Actuators beyond those the platform motion needs (locked mobility 0; not a failure).
    pub redundant_actuators: Option<usize>,
    /// Actuated joints that move no end effector (a failure).
    pub idle_actuated: Vec<String>,
    /// Per closure, what the assembly left within `closure_tolerance` (a CAD export's
    /// mismatch, carried into the analyses as a measured error at the cut).
    pub closure_mismatch: Vec<ClosureMismatch>,
    pub closure_tolerance: ToleranceReport,
    /// The robot's characteristic length L, m: lengths and angles are made
    /// commensurate by it in every rank decision.
    pub characteristic_length_m: f64,
    /// Joint values (rad, or m for prismatic joints), by name.
    pub q: BTreeMap<String, f64>,
}

/// `closure_tolerance` in SI.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ToleranceReport {
    pub length_m: f64,
    pub angle_rad: f64,
}

/// The whole report.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CheckReport {
    pub robot: String,
    pub urdf: String,
    pub sidecar: String,
    pub links: Vec<String>,
    pub joints: Vec<String>,
    pub actuated: Vec<String>,
    pub passive: Vec<String>,
    pub compliant: Vec<String>,
    pub fixed: Vec<String>,
    pub legs: Vec<LegReport>,
    pub closures: Vec<ClosureReport>,
    /// The first end effector (the frame of `workspace.prescribe`).
    pub platform: Option<String>,
    /// Every end effector of `platform:`, in file order (the first is `platform`).
    pub platforms: Vec<String>,
    pub platform_path: Vec<String>,
    pub error_sources: ErrorSources,
    pub initial_pose: InitialPose,
    /// Empty when the check passes.
    pub failures: Vec<Failure>,
    pub warnings: Vec<String>,
    pub elapsed_s: f64,
}

/// Joint names of `joints` (indices into `tree.joints`).
pub fn names(model: &Model, joints: &[usize]) -> Vec<String> {
    joints
        .iter()
        .map(|&j| model.tree.joints[j].name.clone())
        .collect()
}

/// Counts of each source kind in the model's linear layout.
pub fn error_sources(model: &Model) -> ErrorSources {
    let layout = Layout::new(model);
    let count = |k: SourceKind| layout.count(k);
    ErrorSources {
        geometric: count(SourceKind::Geometric),
        clearance: count(SourceKind::Clearance),
        flexibility: count(SourceKind::Flexibility),
        elasticity: count(SourceKind::Elasticity),
        passive: count(SourceKind::Passive),
    }
}

/// The failures of a mobility analysis and the warnings that explain them, after
/// the model's own warnings.
fn verdict(model: &Model, mob: &Mobility, idle_actuated: &[usize]) -> (Vec<Failure>, Vec<String>) {
    let mut failures = Vec::new();
    let mut warnings = model.warnings.clone();
    warnings.extend(mob.warnings.iter().map(|w| w.describe(model)));
    if let Some(m) = mob.locked_mobility.filter(|&m| m > 0) {
        failures.push(Failure::NotControllable);
        warnings.push(format!(
            "with the actuators locked the platform can still move ({m} directions): the robot is not controllable here"
        ));
    }
    if !idle_actuated.is_empty() {
        failures.push(Failure::IdleActuator);
        let list: Vec<String> = names(model, idle_actuated)
            .iter()
            .map(|n| format!("`{n}`"))
            .collect();
        warnings.push(idle_message(model, &list.join(", ")));
    }
    if model.platform.is_none() {
        warnings
            .push("no `platform:` in the tolerance file: `analyze` and `export` need one".into());
    }
    (failures, warnings)
}

/// Why actuators are idle, judged against every end effector of `platform:`: with one
/// frame, the hint that a robot with several (feet, fingers) lists them all.
fn idle_message(model: &Model, list: &str) -> String {
    let frames = model.platforms();
    let judged = match frames.len() {
        0 | 1 => "the platform stays still".to_string(),
        n => format!("all {n} end effectors of `platform:` stay still"),
    };
    let mut text = format!(
        "actuated joint(s) {list} idle: they move no end effector at all; with every other \
         actuator locked they still move while every closure holds and {judged} (a closure \
         between the wrong frames, or a missing one, leaves a leg open; or the joint is not \
         an actuator)"
    );
    if frames.len() == 1 {
        text.push_str(
            "; if the robot has several end effectors (the feet of a legged robot, the \
             fingers of a gripper), list them all in `platform:`",
        );
    }
    text
}

/// The report of an assembled initial pose `init` (its placements in `data`) with
/// mobility `mob`.
pub fn check_report(
    model: &Model,
    g: &Graph,
    data: &Data,
    init: &Assembly,
    mob: &Mobility,
    elapsed_s: f64,
) -> CheckReport {
    let idle_actuated = mob.idle_actuators.clone();
    let (failures, mut warnings) = verdict(model, mob, &idle_actuated);
    for (j, v) in crate::kin::poses::moved_actuators(model, &init.q) {
        warnings.push(format!(
            "actuator `{}` is at {v:.6e} in the initial assembly, not at its nominal {:.6e}: \
             held there the loops do not close, so it was left free; give it an `initial:` value \
             near an assembled pose",
            model.tree.joints[j].name,
            crate::kin::assemble::nominal(model, j)
        ));
    }
    let closures = model
        .closures
        .iter()
        .zip(&g.closures)
        .map(|(c, p)| ClosureReport {
            name: c.name.clone(),
            a: c.a.name.clone(),
            b: c.b.name.clone(),
            kind: c.kind.name(),
            role: p.role.describe(g),
            path_a: names(model, &p.path_a),
            path_b: names(model, &p.path_b),
        })
        .collect();
    let t = &model.tree;
    let q = t
        .q_joint
        .iter()
        .enumerate()
        .map(|(i, &j)| (t.joints[j].name.clone(), init.q[i]))
        .collect();
    CheckReport {
        robot: t.name.clone(),
        urdf: model.sources.urdf.display().to_string(),
        sidecar: model.sources.sidecar.display().to_string(),
        links: t.links.iter().map(|l| l.name.clone()).collect(),
        joints: t.joints.iter().map(|j| j.name.clone()).collect(),
        actuated: names(model, &model.joints_with(JointRole::Actuated)),
        passive: names(model, &model.joints_with(JointRole::Passive)),
        compliant: names(model, &model.joints_with(JointRole::Compliant)),
        fixed: names(model, &model.joints_with(JointRole::Fixed)),
        legs: g
            .legs
            .iter()
            .map(|l| LegReport {
                name: l.name.clone(),
                roots: names(model, &l.roots),
            })
            .collect(),
        closures,
        platform: model.platform.as_ref().map(|p| p.name.clone()),
        platforms: model.platforms().iter().map(|p| p.name.clone()).collect(),
        platform_path: names(model, &g.platform_path),
        error_sources: error_sources(model),
        initial_pose: InitialPose {
            closure_residual_m: init.residual_m,
            closure_residual_rad: init.residual_rad,
            iterations: init.iterations,
            dof: mob.dof,
            mobility: mob.mobility,
            locked_mobility: mob.locked_mobility,
            redundant_rows: mob.redundant_rows,
            idle_dof: mob.idle_dof,
            idle_joints: names(model, &mob.idle_joints),
            redundant_actuators: mob.redundant_actuators,
            idle_actuated: names(model, &idle_actuated),
            closure_mismatch: closure_mismatches(model, data),
            closure_tolerance: ToleranceReport {
                length_m: model.closure_tolerance.length,
                angle_rad: model.closure_tolerance.angle,
            },
            characteristic_length_m: model.length,
            q,
        },
        failures,
        warnings,
        elapsed_s,
    }
}
