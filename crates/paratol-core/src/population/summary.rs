//! The statistics of a population: per pose (the fraction that assembles, the quantiles)
//! and over the grid (the yield, the quantiles of each robot's worst figures, the
//! fraction meeting each requirement), with their 95 % intervals.

use super::curve;
use super::run::{EffectorFull, Full, PopulationResult, LEVELS};
use super::stats::{quantile, Fraction, Quantile};
use crate::model::Requirements;

/// The statistics at one reachable pose.
#[derive(Debug, Clone)]
pub struct PoseStats {
    /// Robots that assemble rigidly, of those whose t* is known.
    pub assembles: Option<Fraction>,
    /// Robots whose assembly is unknown (their solve failed).
    pub unknown: usize,
    pub margin: Vec<Quantile>,
    pub energy: Vec<Quantile>,
    /// Over the robots analysed in full (empty without error draws).
    pub orientation_ub: Vec<Quantile>,
    pub position_ub: Vec<Quantile>,
    pub stress: Vec<Quantile>,
    /// Robots analysed in full whose bounds are not certified here.
    pub not_certified: usize,
    /// Per end effector when `platform:` names several (`Model::platforms` order; empty
    /// for one frame or without error draws): the same quantiles of that frame's bounds.
    pub effectors: Vec<EffectorStats>,
}

/// One end effector's error quantiles at [`LEVELS`]: at a pose over the robots analysed
/// in full, or over the grid of each such robot's worst bound for that frame.
#[derive(Debug, Clone)]
pub struct EffectorStats {
    pub orientation_ub: Vec<Quantile>,
    pub position_ub: Vec<Quantile>,
}

/// One requirement over the robots: how many meet it, and the verdict.
#[derive(Debug, Clone)]
pub struct RequirementYield {
    /// The requirement's key (`assemble`, `max_position_error`, …, `yield`).
    pub name: String,
    pub limit: f64,
    /// The quantile level it reads (None: every robot).
    pub quantile: Option<f64>,
    /// Robots meeting it (of those analysed for it), with the interval.
    pub meeting: Option<Fraction>,
    /// The figure compared with the limit: the quantile's upper 95 % end, the fraction
    /// (`assemble`, `yield`: its lower 95 % end).
    pub value: Option<f64>,
    pub met: bool,
}

/// The grid statistics.
#[derive(Debug, Clone)]
pub struct GridStats {
    /// Robots that assemble at every reachable pose.
    pub yield_: Option<Fraction>,
    /// Robots whose worst t* is unknown (a needed solve failed): counted as not assembling.
    pub unknown: usize,
    /// Quantiles of each robot's worst t* over the grid.
    pub worst_margin: Vec<Quantile>,
    /// Over the robots analysed in full: quantiles of each robot's worst figures.
    pub worst_energy: Vec<Quantile>,
    pub worst_orientation_ub: Vec<Quantile>,
    pub worst_position_ub: Vec<Quantile>,
    pub worst_stress: Vec<Quantile>,
    /// Per end effector when `platform:` names several (empty for one): quantiles of
    /// each robot's worst bound for that frame, as `worst_orientation_ub` and
    /// `worst_position_ub` are for the maxima over the frames.
    pub worst_effectors: Vec<EffectorStats>,
    /// (pose, robot) pairs that assemble, over those known: the grid's mean fraction.
    pub assemble_fraction: Option<f64>,
    /// The largest uniform scale of the geometric bounds at which 99 % of the drawn
    /// robots assemble everywhere (a point estimate from the curve).
    pub scale_for_99: Option<f64>,
    pub requirements: Vec<RequirementYield>,
}

/// Quantiles at [`LEVELS`] of a plain sample (empty for an empty one).
fn levels(values: &[f64]) -> Vec<Quantile> {
    LEVELS.iter().filter_map(|&l| quantile(values, l)).collect()
}

/// Per-pose statistics, in grid order (None: not reachable).
pub fn pose_stats(result: &PopulationResult) -> Vec<Option<PoseStats>> {
    result
        .poses
        .iter()
        .map(|p| {
            let p = p.as_ref()?;
            let known: Vec<bool> = p.assembles.iter().filter_map(|a| *a).collect();
            let count = known.iter().filter(|&&a| a).count();
            let col = |f: fn(&Full) -> f64| p.full.iter().map(f).collect::<Vec<f64>>();
            Some(PoseStats {
                assembles: Fraction::of(count, known.len()),
                unknown: p.assembles.len() - known.len(),
                margin: p.margin_quantiles.clone(),
                energy: p.energy_quantiles.clone(),
                orientation_ub: levels(&col(|f| f.orientation_ub)),
                position_ub: levels(&col(|f| f.position_ub)),
                stress: levels(&col(|f| f.stress)),
                not_certified: p.full.iter().filter(|f| !f.status.is_certified()).count(),
                effectors: (0..frames(p.full.first()))
                    .map(|i| {
                        let col = |f: fn(&EffectorFull) -> f64| {
                            p.full
                                .iter()
                                .map(|r| of_frame(r, i, f))
                                .collect::<Vec<f64>>()
                        };
                        EffectorStats {
                            orientation_ub: levels(&col(|e| e.orientation_ub)),
                            position_ub: levels(&col(|e| e.position_ub)),
                        }
                    })
                    .collect(),
            })
        })
        .collect()
}

/// Robot k's worst value of `f` over the reachable poses analysed in full; NaN when a
/// value is unknown (NaN) or, for the error bounds, not certified.
fn worst_full(result: &PopulationResult, k: usize, f: fn(&Full) -> f64, proof: bool) -> f64 {
    let mut worst = f64::NEG_INFINITY;
    for p in result.poses.iter().flatten() {
        let full = &p.full[k];
        let v = f(full);
        if v.is_nan() || (proof && !full.status.is_certified()) {
            return f64::NAN;
        }
        worst = worst.max(v);
    }
    worst
}

/// The end effectors a robot analysed in full reports separately (0 for one frame).
fn frames(full: Option<&Full>) -> usize {
    full.map_or(0, |f| f.effectors.len())
}

/// Frame `i`'s figure `f` of a robot analysed in full (NaN, unknown, when a merged
/// record holds fewer frames).
fn of_frame(full: &Full, i: usize, f: fn(&EffectorFull) -> f64) -> f64 {
    full.effectors.get(i).map_or(f64::NAN, f)
}

/// Robot k's worst bound of frame `i` (`f` picks orientation or position) over the
/// reachable poses; NaN when a bound is unknown or that frame is not certified at a pose.
fn worst_effector(
    result: &PopulationResult,
    k: usize,
    i: usize,
    f: fn(&EffectorFull) -> f64,
) -> f64 {
    let mut worst = f64::NEG_INFINITY;
    for p in result.poses.iter().flatten() {
        let full = &p.full[k];
        let v = of_frame(full, i, f);
        if v.is_nan() || !full.effectors[i].certified {
            return f64::NAN;
        }
        worst = worst.max(v);
    }
    worst
}

/// Per end effector, the quantiles of each analysed-in-full robot's worst bounds.
fn worst_effectors(result: &PopulationResult) -> Vec<EffectorStats> {
    let n = result.sizes.error_draws.min(result.sizes.draws);
    let first = result.poses.iter().flatten().find_map(|p| p.full.first());
    (0..frames(first))
        .map(|i| {
            let col = |f: fn(&EffectorFull) -> f64| {
                (0..n)
                    .map(|k| worst_effector(result, k, i, f))
                    .collect::<Vec<f64>>()
            };
            EffectorStats {
                orientation_ub: levels(&col(|e| e.orientation_ub)),
                position_ub: levels(&col(|e| e.position_ub)),
            }
        })
        .collect()
}

/// Each analysed-in-full robot's worst (energy, orientation UB, position UB, stress).
fn worst_figures(result: &PopulationResult) -> Vec<[f64; 4]> {
    let n = result.sizes.error_draws.min(result.sizes.draws);
    (0..n)
        .map(|k| {
            [
                worst_full(result, k, |f| f.energy, false),
                worst_full(result, k, |f| f.orientation_ub, true),
                worst_full(result, k, |f| f.position_ub, true),
                worst_full(result, k, |f| f.stress, false),
            ]
        })
        .collect()
}

/// The grid statistics and the requirement verdicts.
pub fn grid_stats(result: &PopulationResult, req: &Requirements) -> GridStats {
    let worst = &result.worst;
    let assembling = worst
        .iter()
        .filter(|&&r| curve::assembles_at(r, 1.0))
        .count();
    let figures = worst_figures(result);
    let column = |i: usize| figures.iter().map(|f| f[i]).collect::<Vec<f64>>();
    let (mut pairs, mut known) = (0usize, 0usize);
    for p in result.poses.iter().flatten() {
        for a in p.assembles.iter().flatten() {
            known += 1;
            pairs += usize::from(*a);
        }
    }
    GridStats {
        yield_: Fraction::of(assembling, worst.len()),
        unknown: worst.iter().filter(|r| r.is_nan()).count(),
        worst_margin: levels(worst),
        worst_energy: levels(&column(0)),
        worst_orientation_ub: levels(&column(1)),
        worst_position_ub: levels(&column(2)),
        worst_stress: levels(&column(3)),
        worst_effectors: worst_effectors(result),
        assemble_fraction: (known > 0).then(|| pairs as f64 / known as f64),
        scale_for_99: curve::scale_for_yield(worst, 0.99),
        requirements: super::verdicts::verdicts(result, req, &figures),
    }
}
