//! The three analyses of Corradi et al. (ICRA 2014) as library calls, with the same
//! results as `paratol analyze`: a [`Robot`] (the model with its graph and variable
//! layout, derived once), a [`Pose`] (one nominal assembly and its linear model), and
//!
//! - [`assembly_margin`]: t*, the clearance scale needed to assemble rigidly;
//! - [`min_energy`]: the minimum assembly energy E* and the elastic state;
//! - [`max_error`]: the certified bound on the maximum orientation or position error;
//! - [`analyse_pose`]: all three, with the closure wrenches and link stresses;
//! - [`sweep`]: every pose of the workspace grid.
//!
//! The retries that make `analyze` certify (shorter interior-point steps and looser
//! tolerances for a stalled margin or energy solve, turned meshes for a branch and bound
//! stopped short of its gap) are part of these calls.
//!
//! ```
//! use paratol_core::analysis::{assembly_margin, max_error, min_energy, PoseSettings, Robot};
//! use paratol_core::problem::{ErrorPart, SourceSet};
//!
//! let robot = Robot::load("../../tolerances/five_bar.yaml".as_ref(), None)?;
//! let pose = robot.initial_pose();
//! assert!(pose.assembly.converged);
//! let settings = PoseSettings::new(SourceSet::All);
//! let margin = assembly_margin(&robot, &pose, &settings)?;
//! let state = min_energy(&robot, &pose, &margin, &settings)?;
//! let position = max_error(&robot, &pose, ErrorPart::Position, &margin, &state, &settings)?;
//! assert!(position.lb <= position.ub && position.ub - position.lb <= robot.model.gaps.position);
//! # Ok::<(), paratol_core::Error>(())
//! ```

// The analyses on the model's parts sit below the sweep; this facade sits above it.
pub use crate::pose::{cache, effectors, parts, worst};

use std::path::Path;

pub use parts::{
    ElasticState, ErrorBound, Margin, PoseAnalysis, PoseSettings, Timings, ASSEMBLY_TOLERANCE,
    SWEEP_MAX_SOCPS,
};

use crate::graph::Graph;
use crate::kin::{self, Assembly, Data, Grid, Prescribed};
use crate::linear::{linear_model, Layout, LinearModel};
use crate::model::Model;
use crate::problem::ErrorPart;
use crate::sweep::SweepResult;
use crate::Result;

/// A model with what every analysis derives from it once: the leg graph and the layout
/// of the error-source variables. Build it again after changing the model's tolerances.
#[derive(Debug, Clone)]
pub struct Robot {
    pub model: Model,
    pub graph: Graph,
    pub layout: Layout,
}

impl Robot {
    pub fn new(model: Model) -> Robot {
        let graph = crate::graph::build(&model);
        let layout = Layout::new(&model);
        Robot {
            model,
            graph,
            layout,
        }
    }

    /// Load a tolerance file and its robot (`urdf` overrides the file's `robot:`).
    pub fn load(sidecar: &Path, urdf: Option<&Path>) -> Result<Robot> {
        Ok(Robot::new(crate::model::load(sidecar, urdf)?))
    }

    /// The pose the tolerance file's `initial` describes, loops closed.
    pub fn initial_pose(&self) -> Pose {
        let mut data = Data::new(&self.model);
        let assembly = kin::assemble_initial(&self.model, &mut data);
        self.pose(assembly)
    }

    /// The pose with the prescribed values `target` (platform coordinates or actuated
    /// joints, SI), assembled by continuation from the initial pose.
    pub fn pose_at(&self, target: &[Prescribed]) -> Pose {
        let mut data = Data::new(&self.model);
        let assembly = kin::assemble_at(&self.model, &mut data, target);
        self.pose(assembly)
    }

    /// The pose of a nominal assembly (e.g. one of [`kin::assemble_grid`]'s).
    pub fn pose(&self, assembly: Assembly) -> Pose {
        let mut data = Data::new(&self.model);
        kin::forward_kinematics(&self.model, &mut data, &assembly.q);
        let clock = std::time::Instant::now();
        let lin = linear_model(&self.model, &data, &self.layout);
        Pose {
            data,
            assembly,
            lin,
            lin_seconds: clock.elapsed().as_secs_f64(),
        }
    }
}

/// One nominal assembly: its configuration, forward kinematics and linear error model.
/// The analyses are meaningful only when `assembly.converged`.
#[derive(Debug, Clone)]
pub struct Pose {
    pub assembly: Assembly,
    pub data: Data,
    pub lin: LinearModel,
    /// Seconds spent building `lin` (reported as the pose's `timings.model`).
    pub lin_seconds: f64,
}

/// t* of the pose (paper Eq. 18): rigid assembly within the clearances iff t* ≤ 1.
pub fn assembly_margin(robot: &Robot, pose: &Pose, settings: &PoseSettings) -> Result<Margin> {
    parts::assembly_margin(&robot.model, &robot.layout, &pose.lin, settings)
}

/// E* and the elastic state (paper Eq. 22): zero when `margin` assembles rigidly.
pub fn min_energy(
    robot: &Robot,
    pose: &Pose,
    margin: &Margin,
    settings: &PoseSettings,
) -> Result<ElasticState> {
    parts::min_energy(&robot.model, &robot.layout, &pose.lin, margin, settings)
}

/// The certified maximum orientation or position error (paper Eq. 27), the elastic
/// `state` held outside the assembly zone.
pub fn max_error(
    robot: &Robot,
    pose: &Pose,
    part: ErrorPart,
    margin: &Margin,
    state: &ElasticState,
    settings: &PoseSettings,
) -> Result<ErrorBound> {
    parts::max_error(
        &robot.model,
        &robot.layout,
        &pose.lin,
        part,
        margin,
        state,
        settings,
    )
}

/// Every figure of one pose.
pub fn analyse_pose(robot: &Robot, pose: &Pose, settings: &PoseSettings) -> Result<PoseAnalysis> {
    let mut analysis = parts::analyse_linear(
        &robot.model,
        &robot.graph,
        &robot.layout,
        &pose.data,
        &pose.lin,
        settings,
    )?;
    analysis.timings.model = pose.lin_seconds;
    Ok(analysis)
}

/// Every pose of the workspace grid: the nominal assembly ([`kin::assemble_grid`]), then
/// the analyses on `threads` workers; `progress` is called once per pose. The results do
/// not depend on the number of threads.
pub fn sweep(
    robot: &Robot,
    settings: &PoseSettings,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepResult> {
    let assemblies = kin::assemble_grid(&robot.model, &Grid::new(&robot.model)?);
    sweep_assembled(robot, &assemblies, settings, threads, progress)
}

/// [`sweep`] over nominal assemblies computed once (they depend on the geometry only:
/// several source sets or tolerance designs of one geometry share them).
pub fn sweep_assembled(
    robot: &Robot,
    assemblies: &[Option<Assembly>],
    settings: &PoseSettings,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepResult> {
    crate::sweep::sweep_with(
        &robot.model,
        &robot.graph,
        &robot.layout,
        assemblies,
        settings,
        threads,
        progress,
    )
}

/// The analysis of one assembled (or not) `pose` at grid coordinates `coords` as a
/// one-record sweep result: what `analyze --at` reports and writes (no analysis when
/// the assembly did not converge: the row is `unreachable`).
pub fn pose_result(
    robot: &Robot,
    pose: &Pose,
    coords: &[f64],
    settings: &PoseSettings,
) -> Result<SweepResult> {
    let clock = std::time::Instant::now();
    let analysis = if pose.assembly.converged {
        Some(analyse_pose(robot, pose, settings)?)
    } else {
        None
    };
    let record = crate::sweep::PoseRecord {
        coords: coords.to_vec(),
        reachable: pose.assembly.converged,
        assembly: Some(pose.assembly.clone()),
        analysis,
    };
    Ok(SweepResult {
        columns: crate::kin::grid::column_names(&robot.model),
        socps: record.analysis.as_ref().map_or(0, |a| a.socps),
        records: vec![record],
        elapsed_s: clock.elapsed().as_secs_f64(),
    })
}
