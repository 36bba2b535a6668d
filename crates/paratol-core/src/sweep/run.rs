//! The whole sweep: nominal assembly of every grid pose ([`crate::kin::assemble_grid`]),
//! then the analyses spread over threads. The results do not depend on the
//! number of threads: each pose's analysis reads only its own configuration.

use std::time::Instant;

use rayon::prelude::*;

use crate::graph::Graph;
use crate::kin::{assemble_grid, forward_kinematics, Assembly, Data, Grid};
use crate::linear::Layout;
use crate::model::Model;
use crate::pose::parts::{analyse_pose, PoseAnalysis, PoseSettings};
use crate::Result;

/// One row of the results.
#[derive(Debug, Clone)]
pub struct PoseRecord {
    pub coords: Vec<f64>,
    /// The nominal assembly (None when the pose was never tried).
    pub assembly: Option<Assembly>,
    pub reachable: bool,
    pub analysis: Option<PoseAnalysis>,
}

/// The sweep's output, rows in grid order.
#[derive(Debug, Clone)]
pub struct SweepResult {
    pub columns: Vec<String>,
    pub records: Vec<PoseRecord>,
    pub elapsed_s: f64,
    pub socps: usize,
}

/// A pool of `threads` workers (at least one).
pub fn worker_pool(threads: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| crate::Error::Usage(format!("cannot start {threads} threads: {e}")))
}

/// Analyse every reachable pose; `progress` is called once per finished pose.
pub fn sweep(
    model: &Model,
    settings: &PoseSettings,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepResult> {
    let assemblies = assemble_grid(model, &Grid::new(model)?);
    sweep_assembled(model, &assemblies, settings, threads, progress)
}

/// [`sweep`] over the grid's nominal assemblies, computed once by [`assemble_grid`]. They
/// depend on the geometry only, so several source sets or tolerance scales of one robot
/// share them.
pub fn sweep_assembled(
    model: &Model,
    assemblies: &[Option<Assembly>],
    settings: &PoseSettings,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepResult> {
    let graph = crate::graph::build(model);
    let layout = Layout::new(model);
    sweep_with(
        model, &graph, &layout, assemblies, settings, threads, progress,
    )
}

/// [`sweep_assembled`] with the graph and layout already derived from `model`
/// (an `analysis::Robot` keeps them).
pub fn sweep_with(
    model: &Model,
    graph: &Graph,
    layout: &Layout,
    assemblies: &[Option<Assembly>],
    settings: &PoseSettings,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepResult> {
    let grid = Grid::new(model)?;
    let pool = worker_pool(threads)?;
    let parts = Parts {
        model,
        graph,
        layout,
        grid: &grid,
    };
    sweep_on(&pool, &parts, assemblies, settings, progress, &|| false)
}

/// What one sweep reads besides the assemblies: the model, its graph and layout, and
/// the grid the assemblies follow.
pub struct Parts<'a> {
    pub model: &'a Model,
    pub graph: &'a Graph,
    pub layout: &'a Layout,
    pub grid: &'a Grid,
}

/// The sweep on a given pool (several sweeps in flight, e.g. a batch's designs, share
/// its threads). `progress` is called once per analysed pose; once `stop` says so, the
/// poses not started are skipped (left without analysis: the caller drops the result).
pub fn sweep_on(
    pool: &rayon::ThreadPool,
    p: &Parts<'_>,
    assemblies: &[Option<Assembly>],
    settings: &PoseSettings,
    progress: &(dyn Fn() + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<SweepResult> {
    let clock = Instant::now();
    let (model, graph, layout, grid) = (p.model, p.graph, p.layout, p.grid);
    let analyses: Vec<Result<Option<PoseAnalysis>>> = pool.install(|| {
        assemblies
            .par_iter()
            .map_init(
                || Data::new(model),
                |data, a| {
                    let out = match a {
                        _ if stop() => return Ok(None),
                        Some(a) if a.converged => {
                            forward_kinematics(model, data, &a.q);
                            analyse_pose(model, graph, layout, data, settings).map(Some)
                        }
                        _ => Ok(None),
                    };
                    progress();
                    out
                },
            )
            .collect()
    });
    let mut records = Vec::with_capacity(grid.poses.len());
    let mut socps = 0;
    for ((pose, assembly), analysis) in grid.poses.iter().zip(assemblies).zip(analyses) {
        let analysis = analysis?;
        socps += analysis.as_ref().map_or(0, |a| a.socps);
        records.push(PoseRecord {
            coords: pose.coords.clone(),
            reachable: assembly.as_ref().is_some_and(|a| a.converged),
            assembly: assembly.clone(),
            analysis,
        });
    }
    Ok(SweepResult {
        columns: grid.column_names(model),
        records,
        elapsed_s: clock.elapsed().as_secs_f64(),
        socps,
    })
}
