//! One design's row from its studies: maxima over the source sets with where they occur,
//! the requirement verdicts of every set, and the status they give.

use super::input::DesignInput;
use super::record::{BatchWorst, DesignRow, DesignStatus, RequirementVerdict, WorstPose};
use crate::problem::SourceSet;
use crate::report::results::Summary;
use crate::sweep::{PoseAnalysis, SweepResult};

/// One source set's study of a design: its sweep and the summary written for it.
pub struct Study<'a> {
    pub set: SourceSet,
    pub result: &'a SweepResult,
    pub summary: &'a Summary,
}

/// A maximum and where, over one set.
type Max = Option<(f64, WorstPose)>;

/// The largest value of `field` (not NaN) over the analysed poses of one sweep and
/// where, the coordinates in the results.csv column order. Grid order breaks ties (the
/// first pose), as in summary.json.
fn max_of(set: SourceSet, result: &SweepResult, field: fn(&PoseAnalysis) -> f64) -> Max {
    let mut best: Option<(f64, &[f64])> = None;
    for r in &result.records {
        if let Some(a) = &r.analysis {
            let v = field(a);
            if !v.is_nan() && best.is_none_or(|(b, _)| v > b) {
                best = Some((v, &r.coords));
            }
        }
    }
    best.map(|(v, coords)| {
        let at = result.columns.iter().cloned().zip(coords.iter().copied());
        let pose = WorstPose {
            sources: set.name().to_string(),
            at: at.collect(),
        };
        (v, pose)
    })
}

/// The larger of two maxima; the earlier set on a tie.
fn larger(a: Max, b: Max) -> Max {
    match (a, b) {
        (Some(a), Some(b)) => Some(if b.0 > a.0 { b } else { a }),
        (a, b) => a.or(b),
    }
}

fn split(m: Max) -> (Option<f64>, Option<WorstPose>) {
    match m {
        Some((v, p)) => (Some(v), Some(p)),
        None => (None, None),
    }
}

/// The row of a design whose studies ran.
pub fn design_row(input: &DesignInput, studies: &[Study<'_>], input_hash: &str) -> DesignRow {
    let (mut margin, mut energy, mut orient, mut pos) = (None, None, None, None);
    let mut requirements = Vec::new();
    let (mut certified, mut reachable) = (0usize, 0usize);
    let mut assemble: Option<f64> = None;
    let mut all_certified = true;
    let mut worst_case = None;
    for s in studies {
        let sum = s.summary;
        if let Some(w) = &sum.worst_case {
            worst_case = Some(BatchWorst {
                worst_assembly_margin_ub: w.max_assembly_margin_ub,
                worst_orientation_error_ub_rad: w.max_orientation_error_ub_rad,
                worst_position_error_ub_m: w.max_position_error_ub_m,
            });
        }
        // An undecided requirement (bounds on both sides of its limit) is not certified.
        all_certified &= !sum.requirements.iter().any(|r| r.undecided);
        let (set, res) = (s.set, s.result);
        margin = larger(margin, max_of(set, res, |a| a.assembly_margin));
        energy = larger(energy, max_of(set, res, |a| a.energy));
        orient = larger(orient, max_of(set, res, |a| a.orientation.ub));
        pos = larger(pos, max_of(set, res, |a| a.position.ub));
        certified += sum.certified;
        reachable += sum.reachable;
        // The worst fraction of the sets (clearances alone always assemble).
        assemble = Some(assemble.map_or(sum.assemble_fraction, |a| a.min(sum.assemble_fraction)));
        all_certified &= sum.all_certified;
        requirements.extend(sum.requirements.iter().map(|r| RequirementVerdict {
            sources: s.set.name().to_string(),
            name: r.name.clone(),
            limit: r.limit,
            value: r.value,
            met: r.met,
            quantile: None,
        }));
    }
    let met = requirements.iter().all(|r| r.met);
    let status = DesignStatus::of_run(all_certified, met);
    let (max_assembly_margin, worst_assembly_margin_at) = split(margin);
    let (max_energy_j, worst_energy_at) = split(energy);
    let (max_orientation_error_ub_rad, worst_orientation_at) = split(orient);
    let (max_position_error_ub_m, worst_position_at) = split(pos);
    DesignRow {
        design: input.name.clone(),
        file: input.file.clone(),
        variant_row: input.variant_row,
        status,
        message: String::new(),
        requirements_met: Some(met),
        assemble_fraction: assemble,
        max_assembly_margin,
        max_energy_j,
        max_orientation_error_ub_rad,
        max_position_error_ub_m,
        certified_fraction: (reachable > 0).then(|| certified as f64 / reachable as f64),
        worst_assembly_margin_at,
        worst_energy_at,
        worst_orientation_at,
        worst_position_at,
        top_contributor: None,
        requirements,
        geometric_errors: Some(mode(input, worst_case.is_some())),
        worst_case,
        population: None,
        input_hash: input_hash.to_string(),
    }
}

/// The design's mode of geometric errors: the model's (`worst` with or without a pose
/// carrying its worst case).
fn mode(input: &DesignInput, worst: bool) -> crate::model::GeomMode {
    match input.model() {
        Ok(m) => m.population.mode,
        Err(_) if worst => crate::model::GeomMode::Worst,
        Err(_) => crate::model::GeomMode::Single,
    }
}

/// The row of a design that could not be loaded or analysed.
pub fn error_row(input: &DesignInput, message: String, input_hash: &str) -> DesignRow {
    DesignRow {
        design: input.name.clone(),
        file: input.file.clone(),
        variant_row: input.variant_row,
        status: DesignStatus::InputError,
        message,
        requirements_met: None,
        assemble_fraction: None,
        max_assembly_margin: None,
        max_energy_j: None,
        max_orientation_error_ub_rad: None,
        max_position_error_ub_m: None,
        certified_fraction: None,
        worst_assembly_margin_at: None,
        worst_energy_at: None,
        worst_orientation_at: None,
        worst_position_at: None,
        top_contributor: None,
        requirements: Vec::new(),
        worst_case: None,
        geometric_errors: None,
        population: None,
        input_hash: input_hash.to_string(),
    }
}
