//! A design's sweep on the batch's one worker pool ([`crate::sweep::sweep_on`]), so
//! several designs in flight share the `--jobs` threads instead of each starting its own.
//! Each pose's analysis reads only its own configuration: the results do not depend on
//! the threads or on which designs run beside it.

use crate::analysis::parts::PoseSettings;
use crate::analysis::Robot;
use crate::kin::{Assembly, Grid};
use crate::sweep::{sweep_on, Parts, SweepResult};
use crate::Result;

/// What one design's sweeps share: the robot (model, graph and layout), its grid and the
/// grid's nominal assemblies.
pub struct Prepared<'a> {
    pub robot: &'a Robot,
    pub grid: Grid,
    pub assemblies: &'a [Option<Assembly>],
}

/// Analyse every reachable pose on `pool`; `tick` is called once per finished pose. Once
/// `stop` says so, the poses not started are skipped (the caller then drops the result).
pub fn sweep_in(
    pool: &rayon::ThreadPool,
    p: &Prepared<'_>,
    settings: &PoseSettings,
    tick: &(dyn Fn() + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<SweepResult> {
    let parts = Parts {
        model: &p.robot.model,
        graph: &p.robot.graph,
        layout: &p.robot.layout,
        grid: &p.grid,
    };
    sweep_on(pool, &parts, p.assemblies, settings, tick, stop)
}
