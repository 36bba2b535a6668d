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
use crate::linear::{linear_model, Layout};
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

/// What the study found; lengths in m, angles in rad.
#[derive(Debug, Clone, Serialize)]
pub struct StudyResult {
    /// max t* with the tolerance file's geometric errors.
    pub max_margin: Worst,
    /// 1 / max t*: the largest uniform scale of the geometric errors at which every
    /// reachable pose assembles with rigid links (∞ when there are none, 0 when no
    /// clearance scale can close the loops).
    pub geometric_scale: f64,
    /// max t* re-computed with the geometric errors × `geometric_scale` (≤ 1).
    pub max_margin_at_scale: f64,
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
    pub combined_assembled: usize,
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
    let grid = Grid::new(model)?;
    let layout = Layout::new(model);
    let settings = PoseSettings::new(SourceSet::All);
    let pool = super::run::worker_pool(threads)?;
    let values: Vec<Result<Option<f64>>> = pool.install(|| {
        assemblies
            .par_iter()
            .map_init(
                || Data::new(model),
                |data, a| match a {
                    Some(a) if a.converged => {
                        forward_kinematics(model, data, &a.q);
                        let lin = linear_model(model, data, &layout);
                        assembly_margin(model, &layout, &lin, &settings).map(|m| Some(m.value))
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

/// Runs the study (see the module doc) for an accuracy target on the position error.
pub fn study(model: &Model, target: f64, threads: usize) -> Result<StudyResult> {
    let clock = std::time::Instant::now();
    let quiet = &|| {};
    // The nominal assemblies depend on the geometry only: one for every run below.
    let asm = assemble_grid(model, &Grid::new(model)?);
    let t = margins(model, &asm, threads)?;
    let max_margin = worst(t.iter().filter_map(|(c, v)| Some((c.as_slice(), (*v)?))));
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
    let at_scale = margins(&model.with_tolerance_scales(s_g, 1.0), &asm, threads)?;
    let max_margin_at_scale = worst(
        at_scale
            .iter()
            .filter_map(|(c, v)| Some((c.as_slice(), (*v)?))),
    )
    .value;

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
    let both_margins = margins(&both, &asm, threads)?;
    let combined_assembled = both_margins
        .iter()
        .filter(|(_, t)| t.is_some_and(|t| t <= 1.0 + crate::pose::parts::ASSEMBLY_TOLERANCE))
        .count();
    let combined_max_margin = worst(
        both_margins
            .iter()
            .filter_map(|(c, v)| Some((c.as_slice(), (*v)?))),
    )
    .value;
    let all = PoseSettings::new(SourceSet::All);
    let combined = sweep_assembled(&both, &asm, &all, threads, quiet)?;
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
        max_margin,
        geometric_scale,
        max_margin_at_scale,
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
        combined_max_position_error: max_ub(&combined, true).value,
        combined_max_orientation_error: max_ub(&combined, false).value,
        combined_certified,
        reachable,
        elapsed_s: clock.elapsed().as_secs_f64(),
    })
}
