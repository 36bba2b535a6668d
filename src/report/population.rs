//! The files of a population (`geometric_errors: {mode: draws}`): `population.csv` (one
//! row per grid pose), `yield_curve.csv`, `summary.json`, the maps and the curve's
//! picture. Columns and fields: docs/population.md.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::results::num;
use super::study_files::pretty;
use super::write_atomic;
use crate::model::Model;
use crate::population::curve::{yield_curve, CurvePoint};
use crate::population::run::{PopulationResult, LEVELS};
use crate::population::stats::{Fraction, Quantile};
use crate::population::summary::{grid_stats, pose_stats, GridStats, PoseStats};
use crate::Result;

/// The figures of population.csv, each with a quantile at every level.
const FIGURES: [&str; 5] = [
    "t_star",
    "energy_J",
    "orientation_error_ub_rad",
    "position_error_ub_m",
    "max_von_mises_Pa",
];

/// The per-end-effector figures of population.csv, each prefixed `ee_<frame>_` and with
/// a quantile at every level (written only when `platform:` names several frames).
const EFFECTOR_FIGURES: [&str; 2] = ["orientation_error_ub_rad", "position_error_ub_m"];

/// `q50`, `q90`, `q99`.
fn level_tag(level: f64) -> String {
    format!("q{}", (level * 100.0).round())
}

/// `f_q50`, `f_q50_lo`, `f_q50_hi`, … for figure `f`.
fn quantile_columns(h: &mut Vec<String>, f: &str) {
    for l in LEVELS {
        let t = level_tag(l);
        h.extend([
            format!("{f}_{t}"),
            format!("{f}_{t}_lo"),
            format!("{f}_{t}_hi"),
        ]);
    }
}

/// The header of population.csv; `frames` names the end effectors when there are several
/// (empty for one).
pub fn header(result: &PopulationResult, frames: &[String]) -> Vec<String> {
    let mut h = result.columns.clone();
    h.extend(
        [
            "reachable",
            "robots",
            "assemble_fraction",
            "assemble_fraction_lo",
            "assemble_fraction_hi",
            "assembly_unknown",
        ]
        .map(String::from),
    );
    for f in FIGURES {
        quantile_columns(&mut h, f);
    }
    for frame in frames {
        for f in EFFECTOR_FIGURES {
            quantile_columns(&mut h, &format!("ee_{}_{f}", super::results::safe(frame)));
        }
    }
    h.extend(
        [
            "error_robots",
            "error_not_certified",
            "margin_solves",
            "energy_solves",
        ]
        .map(String::from),
    );
    h
}

fn quantile_cells(out: &mut Vec<String>, q: &[Quantile]) {
    for l in 0..LEVELS.len() {
        match q.get(l) {
            Some(q) => out.extend([num(q.value), num(q.lo), num(q.hi)]),
            None => out.extend(std::iter::repeat_n(String::new(), 3)),
        }
    }
}

/// population.csv as text; `frames` as for [`header`].
pub fn population_csv(
    result: &PopulationResult,
    stats: &[Option<PoseStats>],
    frames: &[String],
) -> Result<String> {
    let to_err = |e: csv::Error| crate::Error::Usage(format!("cannot format population.csv: {e}"));
    let mut w = csv::Writer::from_writer(Vec::new());
    let header = header(result, frames);
    w.write_record(&header).map_err(to_err)?;
    for (p, coords) in result.coords.iter().enumerate() {
        let mut row: Vec<String> = coords.iter().map(|&v| num(v)).collect();
        match (&stats[p], &result.poses[p]) {
            (Some(s), Some(d)) => {
                row.push("true".into());
                row.push(d.assembles.len().to_string());
                match s.assembles {
                    Some(f) => row.extend([num(f.value), num(f.lo), num(f.hi)]),
                    None => row.extend(std::iter::repeat_n(String::new(), 3)),
                }
                row.push(s.unknown.to_string());
                for q in [
                    &s.margin,
                    &s.energy,
                    &s.orientation_ub,
                    &s.position_ub,
                    &s.stress,
                ] {
                    quantile_cells(&mut row, q);
                }
                // Without robots analysed in full the frames have no quantiles.
                for i in 0..frames.len() {
                    let e = s.effectors.get(i);
                    quantile_cells(&mut row, e.map_or(&[], |e| &e.orientation_ub));
                    quantile_cells(&mut row, e.map_or(&[], |e| &e.position_ub));
                }
                row.push(d.full.len().to_string());
                row.push(s.not_certified.to_string());
                row.push(d.margin_solves.to_string());
                row.push(d.energy_solves.to_string());
            }
            _ => {
                row.push("false".into());
                row.resize(header.len(), String::new());
            }
        }
        w.write_record(&row).map_err(to_err)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| crate::Error::Usage(format!("cannot format population.csv: {e}")))?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// yield_curve.csv as text: `scale, yield, yield_lo, yield_hi, robots_assembling, robots`.
pub fn curve_csv(curve: &[CurvePoint]) -> String {
    let mut s = String::from("scale,yield,yield_lo,yield_hi,robots_assembling,robots\n");
    for p in curve {
        let y = p.yield_;
        s.push_str(&format!(
            "{},{},{},{},{},{}\n",
            num(p.scale),
            num(y.value),
            num(y.lo),
            num(y.hi),
            y.count,
            y.n
        ));
    }
    s
}

/// A fraction with its 95 % interval, as JSON.
#[derive(Debug, Clone, Serialize)]
pub struct FractionJson {
    pub count: usize,
    pub n: usize,
    pub value: f64,
    pub lo: f64,
    pub hi: f64,
}

impl From<Fraction> for FractionJson {
    fn from(f: Fraction) -> Self {
        FractionJson {
            count: f.count,
            n: f.n,
            value: f.value,
            lo: f.lo,
            hi: f.hi,
        }
    }
}

/// A quantile as JSON: null where it is unknown or unbounded (the interval's open end).
#[derive(Debug, Clone, Serialize)]
pub struct QuantileJson {
    pub level: f64,
    pub value: Option<f64>,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

fn quantiles_json(q: &[Quantile]) -> Vec<QuantileJson> {
    q.iter()
        .map(|q| QuantileJson {
            level: q.level,
            value: finite(q.value),
            lo: finite(q.lo),
            hi: finite(q.hi),
        })
        .collect()
}

/// One requirement over the population, as JSON.
#[derive(Debug, Clone, Serialize)]
pub struct RequirementJson {
    pub name: String,
    pub limit: f64,
    pub quantile: Option<f64>,
    pub meeting: Option<FractionJson>,
    pub value: Option<f64>,
    pub met: bool,
}

/// One end effector's quantiles of each robot's worst error bounds over the grid.
#[derive(Debug, Clone, Serialize)]
pub struct EffectorJson {
    /// The frame's name as the tolerance file wrote it.
    pub name: String,
    pub worst_orientation_error_ub_rad: Vec<QuantileJson>,
    pub worst_position_error_ub_m: Vec<QuantileJson>,
}

/// summary.json of a population.
#[derive(Debug, Clone, Serialize)]
pub struct PopulationSummary {
    /// `draws`.
    pub geometric_errors: &'static str,
    pub seed: u64,
    pub draws: usize,
    pub error_draws: usize,
    /// Geometric components drawn (the others are fixed `value:` errors).
    pub drawn_components: usize,
    pub poses: usize,
    pub reachable: usize,
    /// Robots that assemble at every reachable pose.
    #[serde(rename = "yield")]
    pub yield_: Option<FractionJson>,
    pub unknown_robots: usize,
    /// Assembling (pose, robot) pairs over the known ones.
    pub assemble_fraction: Option<f64>,
    /// The smallest per-pose assembly fraction.
    pub min_pose_assemble_fraction: Option<f64>,
    pub worst_t_star: Vec<QuantileJson>,
    #[serde(rename = "worst_energy_J")]
    pub worst_energy_j: Vec<QuantileJson>,
    pub worst_orientation_error_ub_rad: Vec<QuantileJson>,
    pub worst_position_error_ub_m: Vec<QuantileJson>,
    #[serde(rename = "worst_max_von_mises_Pa")]
    pub worst_max_von_mises_pa: Vec<QuantileJson>,
    /// Per end effector when `platform:` names several (absent for one).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub end_effectors: Vec<EffectorJson>,
    /// The yield curve holds (no closure mismatch enters the right-hand sides).
    pub yield_curve: bool,
    /// The largest geometric-tolerance scale at which 99 % of the drawn robots assemble
    /// everywhere (null: none, or no curve).
    pub scale_for_99_percent_yield: Option<f64>,
    pub margin_solves: usize,
    pub energy_solves: usize,
    /// Wall time of the run; absent in a batch's design folder, whose bytes do not
    /// depend on the run (its time is in the batch's timings.csv).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elapsed_s: Option<f64>,
    pub requirements: Vec<RequirementJson>,
}

/// The summary of `result` with its grid statistics; `frames` as for [`header`].
pub fn summary(
    result: &PopulationResult,
    grid: &GridStats,
    stats: &[Option<PoseStats>],
    frames: &[String],
) -> PopulationSummary {
    let reachable = result.poses.iter().flatten().count();
    let min_fraction = stats
        .iter()
        .flatten()
        .filter_map(|s| s.assembles.map(|f| f.value))
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))));
    PopulationSummary {
        geometric_errors: "draws",
        seed: result.robots.seed,
        draws: result.sizes.draws,
        error_draws: result.sizes.error_draws.min(result.sizes.draws),
        drawn_components: result.robots.bounded(),
        poses: result.poses.len(),
        reachable,
        yield_: grid.yield_.map(Into::into),
        unknown_robots: grid.unknown,
        assemble_fraction: grid.assemble_fraction,
        min_pose_assemble_fraction: min_fraction,
        worst_t_star: quantiles_json(&grid.worst_margin),
        worst_energy_j: quantiles_json(&grid.worst_energy),
        worst_orientation_error_ub_rad: quantiles_json(&grid.worst_orientation_ub),
        worst_position_error_ub_m: quantiles_json(&grid.worst_position_ub),
        worst_max_von_mises_pa: quantiles_json(&grid.worst_stress),
        end_effectors: frames
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let e = grid.worst_effectors.get(i);
                EffectorJson {
                    name: name.clone(),
                    worst_orientation_error_ub_rad: quantiles_json(
                        e.map_or(&[], |e| &e.orientation_ub),
                    ),
                    worst_position_error_ub_m: quantiles_json(e.map_or(&[], |e| &e.position_ub)),
                }
            })
            .collect(),
        yield_curve: result.homogeneous,
        scale_for_99_percent_yield: if result.homogeneous {
            grid.scale_for_99.filter(|s| s.is_finite())
        } else {
            None
        },
        margin_solves: result.poses.iter().flatten().map(|p| p.margin_solves).sum(),
        energy_solves: result.poses.iter().flatten().map(|p| p.energy_solves).sum(),
        elapsed_s: Some(result.elapsed_s),
        requirements: grid
            .requirements
            .iter()
            .map(|r| RequirementJson {
                name: r.name.clone(),
                limit: r.limit,
                quantile: r.quantile,
                meeting: r.meeting.map(Into::into),
                value: r.value.filter(|v| v.is_finite()),
                met: r.met,
            })
            .collect(),
    }
}

/// What [`write_population`] wrote.
#[derive(Debug, Clone)]
pub struct Written {
    pub summary: PopulationSummary,
    pub files: Vec<PathBuf>,
    /// Every requirement met and every robot analysed in full certified.
    pub met: bool,
}

/// Write population.csv, summary.json and (when the curve holds) yield_curve.csv into
/// `dir`, each atomically.
pub fn write_population(model: &Model, result: &PopulationResult, dir: &Path) -> Result<Written> {
    write_population_timed(model, result, dir, true)
}

/// [`write_population`], with the wall time in summary.json only when `timed`.
pub fn write_population_timed(
    model: &Model,
    result: &PopulationResult,
    dir: &Path,
    timed: bool,
) -> Result<Written> {
    let stats = pose_stats(result);
    let grid = grid_stats(result, &model.requirements);
    let frames = super::results_effectors::frames(model);
    let mut files = vec![dir.join("population.csv"), dir.join("summary.json")];
    write_atomic(
        &files[0],
        population_csv(result, &stats, &frames)?.as_bytes(),
    )?;
    let mut summary = summary(result, &grid, &stats, &frames);
    if !timed {
        summary.elapsed_s = None;
    }
    write_atomic(&files[1], &pretty(&summary)?)?;
    if result.homogeneous {
        let curve = yield_curve(&result.worst, &[]);
        let path = dir.join("yield_curve.csv");
        write_atomic(&path, curve_csv(&curve).as_bytes())?;
        files.push(path);
    }
    let certified = stats.iter().flatten().all(|s| s.not_certified == 0);
    let met = certified && summary.requirements.iter().all(|r| r.met);
    Ok(Written {
        summary,
        files,
        met,
    })
}

/// The population's files in `root`: population.csv, summary.json, yield_curve.csv and,
/// with `plots`, the maps and the curve (`panels/`, `yield_curve.svg`, `.png`); what was
/// written. `analyze --draws` and a population design of `batch` write the same set (the
/// batch untimed).
pub fn write_set(
    model: &Model,
    result: &PopulationResult,
    root: &Path,
    plots: bool,
    timed: bool,
) -> Result<(Written, Vec<PathBuf>)> {
    let written = write_population_timed(model, result, root, timed)?;
    #[allow(unused_mut)]
    let mut files = written.files.clone();
    #[cfg(feature = "plots")]
    if plots {
        let stats = pose_stats(result);
        files.extend(super::population_plots::write_maps(model, &stats, root)?);
        if result.homogeneous {
            let curve = yield_curve(&result.worst, &[]);
            files.extend(super::population_plots::write_curve(
                &curve,
                &root.join("yield_curve"),
            )?);
        }
    }
    #[cfg(not(feature = "plots"))]
    if plots {
        return Err(crate::Error::Usage(
            "pictures asked for, but paratol was built without its `plots` feature".into(),
        ));
    }
    Ok((written, files))
}
