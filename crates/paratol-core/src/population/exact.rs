//! A slice of a population computed robot by robot, and the population rebuilt from its
//! slices (docs/population.md, "Shards"). A shard holds only some of the robots, so the
//! bounds of [`super::margin_bounds`] cannot tell it which of them the population's
//! order statistics need: it solves t\* of each of its robots at every reachable pose,
//! E\* wherever that robot does not assemble rigidly, and analyses its robots among the
//! first `error_draws` in full. Each value is the solver's for that robot's right-hand
//! side, which depends only on (seed, k) and the pose — the very value the unsharded run
//! solves when it needs it — so [`rebuild`] finds the same order statistics, fractions
//! and worst poses as [`super::run::population`].

use nalgebra::DVector;
use rayon::prelude::*;

use super::pose::PoseShared;
use super::refine::Bracket;
use super::robots::Robots;
use super::run::{assembles, quantiles, structural, Full, PopulationResult, PoseDraws, Sizes};
use crate::analysis::parts::{self, PoseSettings};
use crate::analysis::Robot;
use crate::kin::{forward_kinematics, Assembly, Data, Grid};
use crate::linear::linear_model;
use crate::Result;

/// The robots of a slice at one reachable pose, in the slice's robot order.
#[derive(Debug, Clone, PartialEq)]
pub struct SliceAt {
    /// t\* (∞: the closures cannot hold; NaN: the solve failed).
    pub margin: Vec<f64>,
    /// E\* where the robot does not assemble rigidly (NaN where it does, or on failure).
    pub energy: Vec<f64>,
    /// The slice's robots with index below `error_draws`, analysed in full.
    pub full: Vec<Full>,
    /// No closure mismatch here (the yield curve holds).
    pub mismatch_free: bool,
    /// Solves this slice needed here (t\*, E\*).
    pub margin_solves: usize,
    pub energy_solves: usize,
}

/// Robots `ks` (ascending) of the population of `robot`, per grid pose (None: not
/// reachable); `progress` is called once per pose.
pub fn slice(
    robot: &Robot,
    assemblies: &[Option<Assembly>],
    sizes: Sizes,
    ks: &[usize],
    settings: &PoseSettings,
    pool: &rayon::ThreadPool,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Option<SliceAt>>> {
    let robots = Robots::of(&robot.model, &robot.layout, sizes.draws);
    let draws: Vec<DVector<f64>> = ks.iter().map(|&k| robots.draw(k)).collect();
    let out: Vec<Result<Option<SliceAt>>> = pool.install(|| {
        assemblies
            .par_iter()
            .map(|a| {
                let r = match a {
                    Some(a) if a.converged => {
                        slice_at(robot, a, sizes, ks, &draws, settings).map(Some)
                    }
                    _ => Ok(None),
                };
                progress();
                r
            })
            .collect()
    });
    out.into_iter().collect()
}

/// One pose of [`slice`].
fn slice_at(
    robot: &Robot,
    assembly: &Assembly,
    sizes: Sizes,
    ks: &[usize],
    draws: &[DVector<f64>],
    settings: &PoseSettings,
) -> Result<SliceAt> {
    let (model, layout) = (&robot.model, &robot.layout);
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &assembly.q);
    let lin = linear_model(model, &data, layout);
    let shared = PoseShared::new(model, layout, lin);
    let mut at = SliceAt {
        margin: Vec::with_capacity(ks.len()),
        energy: Vec::with_capacity(ks.len()),
        full: Vec::new(),
        mismatch_free: shared.mismatch_free(),
        margin_solves: 0,
        energy_solves: 0,
    };
    for (&k, g) in ks.iter().zip(draws) {
        let column = nalgebra::DMatrix::from_column_slice(g.len(), 1, g.as_slice());
        let rhs = shared.right_hand_sides(&column);
        let b = shared.reduced(&rhs.column(0).into_owned());
        // As the unsharded run: t* = ∞ when the closures cannot hold, 0 for a zero
        // right-hand side, else the solver's.
        let t = match structural(b) {
            Ok(t) => t,
            Err(b) => {
                at.margin_solves += 1;
                shared.solve(&b, settings)?.0.value
            }
        };
        at.margin.push(t);
        let lin_k = shared.lin.with_geometric(g);
        let energy = if assembles(Bracket::exact(t)) == Some(true) {
            f64::NAN
        } else {
            at.energy_solves += 1;
            parts::elastic_state(model, layout, &lin_k, settings)?.energy
        };
        at.energy.push(energy);
        if k < sizes.error_draws.min(sizes.draws) {
            let a = parts::analyse_linear(model, &robot.graph, layout, &data, &lin_k, settings)?;
            at.full.push(Full::of(&a));
        }
    }
    Ok(at)
}

/// Every robot at one reachable pose, joined from the slices (robot order).
#[derive(Debug, Clone, PartialEq)]
pub struct Joined {
    pub margin: Vec<f64>,
    pub energy: Vec<f64>,
    /// Robots 0..error_draws.
    pub full: Vec<Full>,
    /// Solves the slices needed here (t\*, E\*).
    pub margin_solves: usize,
    pub energy_solves: usize,
}

/// The population from its joined poses (None: not reachable), as
/// [`super::run::population`] reports it; `elapsed_s` is the slices' figure.
pub fn rebuild(
    robots: Robots,
    sizes: Sizes,
    grid: &Grid,
    columns: Vec<String>,
    poses: Vec<Option<Joined>>,
    homogeneous: bool,
    elapsed_s: f64,
) -> PopulationResult {
    let worst = (0..sizes.draws)
        .map(|k| worst_of(poses.iter().flatten().map(|p| p.margin[k])))
        .collect();
    let poses = poses.into_iter().map(|p| p.map(pose_draws)).collect();
    PopulationResult {
        robots,
        sizes,
        columns,
        coords: grid.poses.iter().map(|p| p.coords.clone()).collect(),
        poses,
        worst,
        homogeneous,
        elapsed_s,
    }
}

/// A robot's largest t\* over the reachable poses: NaN when one is unknown or there is
/// none (as the unsharded run's second pass).
fn worst_of(values: impl Iterator<Item = f64>) -> f64 {
    let mut worst: Option<f64> = None;
    for v in values {
        if v.is_nan() {
            return f64::NAN;
        }
        worst = Some(worst.map_or(v, |w| w.max(v)));
    }
    worst.unwrap_or(f64::NAN)
}

/// One pose's statistics from exact values, with the brackets the unsharded run gives
/// the robots it does not solve (E\* of a robot of unknown assembly: [0, ∞], resolved
/// only where an order statistic needs it).
fn pose_draws(p: Joined) -> PoseDraws {
    let mut margin: Vec<Bracket> = p.margin.iter().map(|&t| Bracket::exact(t)).collect();
    let margin_quantiles = quantiles(&mut margin, &mut |k, _, _| Bracket::exact(p.margin[k]));
    let assembles: Vec<Option<bool>> = margin.iter().map(|b| assembles(*b)).collect();
    let mut energy: Vec<Bracket> = assembles
        .iter()
        .zip(&p.energy)
        .map(|(a, &e)| match a {
            Some(true) => Bracket::exact(0.0),
            Some(false) => Bracket::exact(e),
            None => Bracket::between(0.0, f64::INFINITY),
        })
        .collect();
    let energy_quantiles = quantiles(&mut energy, &mut |k, _, _| Bracket::exact(p.energy[k]));
    PoseDraws {
        margin,
        assembles,
        margin_quantiles,
        energy_quantiles,
        full: p.full,
        margin_solves: p.margin_solves,
        energy_solves: p.energy_solves,
    }
}
