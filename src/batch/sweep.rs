//! A design's sweep on the batch's one worker pool: the analyses of every assembled grid
//! pose (as `sweep::sweep_assembled` does, which makes a pool per call), so several
//! designs in flight share the `--jobs` threads instead of each starting its own.
//! Each pose's analysis reads only its own configuration: the results do not depend on
//! the threads or on which designs run beside it.

use std::time::Instant;

use rayon::prelude::*;

use crate::analysis::parts::{analyse_pose, PoseAnalysis, PoseSettings};
use crate::graph::Graph;
use crate::kin::Grid;
use crate::kin::{forward_kinematics, Assembly, Data};
use crate::linear::Layout;
use crate::model::Model;
use crate::sweep::{PoseRecord, SweepResult};
use crate::Result;

/// What one design's sweeps share: the model's graph and layout, its grid and the grid's
/// nominal assemblies.
pub struct Prepared<'a> {
    pub model: &'a Model,
    pub graph: Graph,
    pub layout: Layout,
    pub grid: Grid,
    pub assemblies: &'a [Option<Assembly>],
}

/// Analyse every reachable pose on `pool`; `tick` is called once per finished pose.
pub fn sweep_in(
    pool: &rayon::ThreadPool,
    p: &Prepared<'_>,
    settings: &PoseSettings,
    tick: &(dyn Fn() + Sync),
) -> Result<SweepResult> {
    let clock = Instant::now();
    let model = p.model;
    let analyses: Vec<Result<Option<PoseAnalysis>>> = pool.install(|| {
        p.assemblies
            .par_iter()
            .map_init(
                || Data::new(model),
                |data, a| {
                    let out = match a {
                        Some(a) if a.converged => {
                            forward_kinematics(model, data, &a.q);
                            analyse_pose(model, &p.graph, &p.layout, data, settings).map(Some)
                        }
                        _ => Ok(None),
                    };
                    tick();
                    out
                },
            )
            .collect()
    });
    let mut records = Vec::with_capacity(p.grid.poses.len());
    let mut socps = 0;
    for ((pose, assembly), analysis) in p.grid.poses.iter().zip(p.assemblies).zip(analyses) {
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
        columns: p.grid.column_names(model),
        records,
        elapsed_s: clock.elapsed().as_secs_f64(),
        socps,
    })
}
