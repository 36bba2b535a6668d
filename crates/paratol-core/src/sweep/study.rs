//! The tolerance study: how far the geometric errors must shrink for the robot to
//! assemble everywhere, and how far the clearances must shrink to meet an accuracy
//! target — from the analyses themselves, exactly rather than by bisection.
//!
//! Both answers follow from homogeneity of the linear model. The assembly problem is
//! min t s.t. C x = −s·g, ‖x_j‖ ≤ t c_j: scaling the geometric errors g by s scales every
//! feasible (x, t) by s, so t*(s) = s·t*(1) and the largest scale that assembles
//! everywhere is 1 / max t*(1). With clearances only, the feasible set {C x = 0,
//! ‖x_j‖ ≤ k c_j} is k times the set at k = 1, so every max error — and every certified
//! upper bound — scales by k: k = target / max UB(1) meets the target at every pose,
//! proven by the bounds. Both are then checked by running the analyses again at the
//! scales found.
//!
//! The two scales do not combine as they stand. With the geometric errors × s and the
//! clearances × k, every feasible (x, t) of the assembly problem maps to (x/s, t·k/s) at
//! s = k = 1, so t*(s, k) = (s/k)·t*(1, 1): shrinking the clearances alone makes the
//! assembly *harder*, and the two study scales together give max t* = 1/k. The geometric
//! scale that assembles everywhere once the clearances are × k is s·k. The combined run
//! uses [`INSIDE_LIMIT`] × s·k: at s·k itself the worst pose is on the assembly limit,
//! where its feasible set has no interior and no finite bound is found.

use rayon::prelude::*;
use serde::Serialize;

use super::{assemble_grid, assembly_margin, sweep_assembled, Grid, PoseSettings, SweepResult};
use crate::kin::Assembly;
use crate::kin::{forward_kinematics, Data};
use crate::linear::{linear_model, Layout, LinearModel};
use crate::model::Model;
use crate::problem::SourceSet;
use crate::Result;

/// The combined run's geometric scale as a fraction of the assembly limit s·k: 1 %
/// inside, the bracket `tests/study.rs` checks each scale with.
pub const INSIDE_LIMIT: f64 = 0.99;

/// A largest value over the grid and where it is.
#[derive(Debug, Clone, Serialize)]
pub struct Worst {
    pub value: f64,
    /// Grid coordinates (SI), empty when no pose was reachable.
    pub at: Vec<f64>,
}

/// Which robots the geometric half of a study is about: the tolerance file's
/// `geometric_errors:` mode ([`crate::sweep::study_modes`] computes the other two).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Basis {
    /// One robot: the seeded draw of the bounds, or the file's `value:` errors.
    SingleDraw,
    /// Every robot of the geometric-error box: t*_max with certified bounds.
    WorstCase,
    /// The drawn robots of a population: a statistic with its interval.
    Population,
}

/// The geometric figure the study inverts, from one run over the grid: for a single
/// draw max t*; for the worst case max UB of t*_max (its LB beside it); for a population
/// the worst t* of the robot at the yield target's rank, so that 1 / value is the
/// largest scale at which that share of the drawn robots assembles everywhere.
#[derive(Debug, Clone, Serialize)]
pub struct MarginFigure {
    pub value: f64,
    /// Worst case: max LB of t*_max (1 / it: the scale above which some robot of the box
    /// provably does not assemble).
    pub lb: Option<f64>,
    /// Where (grid coordinates, SI); empty for a population or no reachable pose.
    pub at: Vec<f64>,
    /// Poses that assemble (single draw, every robot of the box), or robots that assemble
    /// everywhere (population), out of `of`.
    pub assembled: usize,
    pub of: usize,
    /// Every bound behind `value` proven (always for a single draw's t*).
    pub certified: bool,
    /// Population: the fraction of the robots assembling everywhere, with its 95 %
    /// interval.
    #[serde(rename = "yield")]
    pub yield_: Option<crate::sweep::study_modes::YieldJson>,
    /// Population: the share of the robots the figure is for (the `yield:` target).
    pub target: Option<f64>,
}

/// How the study computes its geometric figure at a scale of the model's tolerances.
pub trait Geometric: Sync {
    fn basis(&self) -> Basis;
    fn figure(
        &self,
        model: &Model,
        assemblies: &[Option<Assembly>],
        threads: usize,
    ) -> Result<MarginFigure>;
}

/// The single draw's figure: t* at every pose.
pub struct SingleDraw;

impl Geometric for SingleDraw {
    fn basis(&self) -> Basis {
        Basis::SingleDraw
    }
    fn figure(
        &self,
        model: &Model,
        assemblies: &[Option<Assembly>],
        threads: usize,
    ) -> Result<MarginFigure> {
        let t = margins(model, assemblies, threads)?;
        let w = worst(t.iter().filter_map(|(c, v)| Some((c.as_slice(), (*v)?))));
        let reachable: Vec<f64> = t.iter().filter_map(|(_, v)| *v).collect();
        let assembled = reachable
            .iter()
            .filter(|t| **t <= 1.0 + crate::pose::parts::ASSEMBLY_TOLERANCE)
            .count();
        Ok(MarginFigure {
            value: w.value,
            lb: None,
            at: w.at,
            assembled,
            of: reachable.len(),
            certified: true,
            yield_: None,
            target: None,
        })
    }
}

/// What the study found; lengths in m, angles in rad.
#[derive(Debug, Clone, Serialize)]
pub struct StudyResult {
    /// Which robots the geometric figures are of (the file's `geometric_errors:` mode).
    pub geometric_errors: Basis,
    /// The geometric figure with the tolerance file's geometric errors ([`MarginFigure`]:
    /// max t* of a single draw, max t*_max UB over the box, or a population's).
    pub max_margin: Worst,
    /// The whole figure (bracket, counts, yield).
    pub margin_figure: MarginFigure,
    /// 1 / max t*: the largest uniform scale of the geometric errors at which every
    /// reachable pose assembles with rigid links (∞ when there are none, 0 when no
    /// clearance scale can close the loops).
    pub geometric_scale: f64,
    /// The figure re-computed with the geometric errors × `geometric_scale` (≤ 1).
    pub max_margin_at_scale: f64,
    /// The whole figure at that scale (for a population: the yield there).
    pub margin_figure_at_scale: MarginFigure,
    /// The accuracy target on the position error.
    pub target_position_error_m: f64,
    /// Clearances only, the tolerance file's clearances: max certified UBs.
    pub max_position_error: Worst,
    pub max_orientation_error: Worst,
    /// target / max position UB: the clearance scale that meets the target everywhere.
    pub clearance_scale: f64,
    /// Clearances only, clearances × `clearance_scale` (gaps × the same scale when it is
    /// below 1): max certified UBs, re-computed, and the largest position LB.
    pub max_position_error_at_scale: f64,
    pub max_position_error_lb_at_scale: f64,
    pub max_orientation_error_at_scale: f64,
    /// The geometric-error scale of the combined run: [`INSIDE_LIMIT`] ×
    /// `geometric_scale` × `clearance_scale`; without the first factor the largest that
    /// assembles everywhere with the clearances × `clearance_scale` (t* scales as
    /// geometric / clearance scale).
    pub combined_geometric_scale: f64,
    /// All sources, geometric errors × `combined_geometric_scale`, clearances ×
    /// `clearance_scale`: max t* ([`INSIDE_LIMIT`] to the solver's accuracy), how many
    /// poses assemble,
    /// max certified UBs, and how many poses certified of how many reachable.
    pub combined_max_margin: f64,
    /// Poses (robots, for a population) that assemble in the combined run, out of
    /// `combined_of`.
    pub combined_assembled: usize,
    pub combined_of: usize,
    pub combined_max_position_error: f64,
    pub combined_max_orientation_error: f64,
    pub combined_certified: usize,
    pub reachable: usize,
    pub elapsed_s: f64,
}

/// The assembly margin t* at every reachable pose (all sources), in grid order, from the
/// grid's nominal assemblies ([`assemble_grid`]).
pub fn margins(
    model: &Model,
    assemblies: &[Option<Assembly>],
    threads: usize,
) -> Result<Vec<(Vec<f64>, Option<f64>)>> {
    let settings = PoseSettings::new(SourceSet::All);
    at_assembled_poses(model, assemblies, threads, |layout, lin| {
        assembly_margin(model, layout, lin, &settings).map(|m| m.value)
    })
}

/// `figure` at every pose of the grid whose nominal assembly converged (None elsewhere),
/// in grid order with the pose's coordinates, on `threads` workers: the per-pose driver of
/// the study's single-draw and worst-case figures.
pub(crate) fn at_assembled_poses<T: Send>(
    model: &Model,
    assemblies: &[Option<Assembly>],
    threads: usize,
    figure: impl Fn(&Layout, &LinearModel) -> Result<T> + Sync,
) -> Result<Vec<(Vec<f64>, Option<T>)>> {
    let grid = Grid::new(model)?;
    let layout = Layout::new(model);
    let pool = super::run::worker_pool(threads)?;
    let values: Vec<Result<Option<T>>> = pool.install(|| {
        assemblies
            .par_iter()
            .map_init(
                || Data::new(model),
                |data, a| match a {
                    Some(a) if a.converged => {
                        forward_kinematics(model, data, &a.q);
                        figure(&layout, &linear_model(model, data, &layout)).map(Some)
                    }
                    _ => Ok(None),
                },
            )
            .collect()
    });
    grid.poses
        .iter()
        .zip(values)
        .map(|(p, v)| Ok((p.coords.clone(), v?)))
        .collect()
}

/// The largest of `values` (NaN counts as +∞: an unknown value is not a pass).
fn worst<'a>(values: impl Iterator<Item = (&'a [f64], f64)>) -> Worst {
    let mut w = Worst {
        value: f64::NEG_INFINITY,
        at: Vec::new(),
    };
    for (at, v) in values {
        let v = if v.is_nan() { f64::INFINITY } else { v };
        if v > w.value {
            w = Worst {
                value: v,
                at: at.to_vec(),
            };
        }
    }
    w
}

fn max_ub(result: &SweepResult, position: bool) -> Worst {
    worst(result.records.iter().filter_map(|r| {
        let a = r.analysis.as_ref()?;
        let b = if position {
            &a.position
        } else {
            &a.orientation
        };
        Some((r.coords.as_slice(), b.ub))
    }))
}

/// The largest position-error lower bound of a sweep.
fn max_lb(result: &SweepResult) -> f64 {
    result
        .records
        .iter()
        .filter_map(|r| r.analysis.as_ref())
        .map(|a| a.position.lb)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Runs the study (see the module doc) for an accuracy target on the position error,
/// on the single draw.
pub fn study(model: &Model, target: f64, threads: usize) -> Result<StudyResult> {
    study_with(model, target, threads, &SingleDraw)
}

/// [`study`] with the geometric figure of `geometric` (a single draw, the worst case over
/// the box, a population: each is homogeneous of degree 1 in the geometric errors and −1
/// in the clearances, so the same scales follow).
pub fn study_with(
    model: &Model,
    target: f64,
    threads: usize,
    geometric: &dyn Geometric,
) -> Result<StudyResult> {
    let clock = std::time::Instant::now();
    let quiet = &|| {};
    // The nominal assemblies depend on the geometry only: one for every run below.
    let asm = assemble_grid(model, &Grid::new(model)?);
    let first = geometric.figure(model, &asm, threads)?;
    let max_margin = Worst {
        value: first.value,
        at: first.at.clone(),
    };
    let geometric_scale = if max_margin.value > 0.0 {
        1.0 / max_margin.value
    } else {
        f64::INFINITY
    };
    let s_g = if geometric_scale.is_finite() {
        geometric_scale
    } else {
        1.0
    };
    let at_scale = geometric.figure(&model.with_tolerance_scales(s_g, 1.0), &asm, threads)?;
    let max_margin_at_scale = at_scale.value;

    let clearances = PoseSettings::new(SourceSet::Clearances);
    let base = sweep_assembled(model, &asm, &clearances, threads, quiet)?;
    let max_position_error = max_ub(&base, true);
    let max_orientation_error = max_ub(&base, false);
    let clearance_scale = target / max_position_error.value;
    let k = if clearance_scale.is_finite() && clearance_scale > 0.0 {
        clearance_scale
    } else {
        1.0
    };
    // The errors shrink by k, so the gaps do too: the check is as sharp as the first run.
    let mut shrunk = model.with_tolerance_scales(1.0, k);
    shrunk.gaps.position *= k.min(1.0);
    shrunk.gaps.orientation *= k.min(1.0);
    let scaled = sweep_assembled(&shrunk, &asm, &clearances, threads, quiet)?;
    // t*(s, k) = (s/k)·t*(1, 1): with the clearances × k the geometric errors must be
    // × s·k to assemble; the run stays just inside that limit (see the module doc).
    let combined_geometric_scale = INSIDE_LIMIT * s_g * k;
    let both = model.with_tolerance_scales(combined_geometric_scale, k);
    let both_figure = geometric.figure(&both, &asm, threads)?;
    let combined_assembled = both_figure.assembled;
    let combined_max_margin = both_figure.value;
    let all = PoseSettings::new(SourceSet::All);
    // The error check is the seeded draw's whatever the mode: the worst-case errors over
    // the box cost a branch and bound per pose, and a population's are per robot.
    let mut one = both.clone();
    one.population.mode = crate::model::GeomMode::Single;
    let combined = sweep_assembled(&one, &asm, &all, threads, quiet)?;
    let reachable = combined
        .records
        .iter()
        .filter(|r| r.analysis.is_some())
        .count();
    let combined_certified = combined
        .records
        .iter()
        .filter_map(|r| r.analysis.as_ref())
        .filter(|a| a.status().is_certified())
        .count();
    Ok(StudyResult {
        geometric_errors: geometric.basis(),
        max_margin,
        margin_figure: first,
        geometric_scale,
        max_margin_at_scale,
        margin_figure_at_scale: at_scale,
        target_position_error_m: target,
        clearance_scale,
        max_position_error_at_scale: max_ub(&scaled, true).value,
        max_position_error_lb_at_scale: max_lb(&scaled),
        max_orientation_error_at_scale: max_ub(&scaled, false).value,
        max_position_error,
        max_orientation_error,
        combined_geometric_scale,
        combined_max_margin,
        combined_assembled,
        combined_of: both_figure.of,
        combined_max_position_error: max_ub(&combined, true).value,
        combined_max_orientation_error: max_ub(&combined, false).value,
        combined_certified,
        reachable,
        elapsed_s: clock.elapsed().as_secs_f64(),
    })
}
