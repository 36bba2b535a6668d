//! The tolerance file's requirements read over a population (docs/population.md):
//!
//! - a plain limit (`assemble: everywhere`, `max_position_error: 20 um`) holds for the
//!   population when every drawn robot meets it;
//! - a limit with a quantile (`{limit: 20 um, quantile: 99 %}`) holds when the upper
//!   end of the 95 % interval of that quantile of the robots' worst figure is within it;
//! - `yield: 99 %` holds when the lower end of the 95 % Wilson interval of the fraction
//!   of robots meeting every plain requirement (assembling everywhere when the file
//!   names no `assemble:`) reaches it.
//!
//! The error bounds of a robot count only where they are certified (a proof for that
//! robot); they and the energy are read on the robots analysed in full.

use super::curve;
use super::run::PopulationResult;
use super::stats::{quantile, Fraction};
use super::summary::RequirementYield;
use crate::analysis::ASSEMBLY_TOLERANCE;
use crate::model::Requirements;

/// Per robot: the fraction of the reachable poses where it assembles (unknown poses
/// count as not assembling).
fn grid_fractions(result: &PopulationResult) -> Vec<f64> {
    let n = result.sizes.draws;
    let mut count = vec![0usize; n];
    let mut reachable = 0usize;
    for p in result.poses.iter().flatten() {
        reachable += 1;
        for (k, a) in p.assembles.iter().enumerate() {
            count[k] += usize::from(*a == Some(true));
        }
    }
    count
        .iter()
        .map(|&c| {
            if reachable == 0 {
                0.0
            } else {
                c as f64 / reachable as f64
            }
        })
        .collect()
}

/// Robot meets `limit` with worst figure `w` (an unknown figure does not).
fn within(w: f64, limit: f64) -> bool {
    !w.is_nan() && w <= limit
}

/// The requirement verdicts; `figures` are the worst (energy, orientation UB, position
/// UB, stress) of each robot analysed in full.
pub fn verdicts(
    result: &PopulationResult,
    req: &Requirements,
    figures: &[[f64; 4]],
) -> Vec<RequirementYield> {
    let fractions = grid_fractions(result);
    let mut out = Vec::new();
    let assemble = req.assemble_fraction;
    let meets_assembly = |k: usize| match assemble {
        Some(f) if f < 1.0 => fractions[k] >= f - ASSEMBLY_TOLERANCE,
        _ => curve::assembles_at(result.worst[k], 1.0),
    };
    if let Some(f) = assemble {
        let count = (0..result.sizes.draws)
            .filter(|&k| meets_assembly(k))
            .count();
        let meeting = Fraction::of(count, result.sizes.draws);
        out.push(RequirementYield {
            name: "assemble".into(),
            limit: f,
            quantile: None,
            meeting,
            value: meeting.map(|m| m.value),
            met: meeting.is_some_and(|m| m.count == m.n),
        });
    }
    let limits = [
        ("max_energy", req.max_energy, req.quantiles.energy, 0),
        (
            "max_orientation_error",
            req.max_orientation_error,
            req.quantiles.orientation,
            1,
        ),
        (
            "max_position_error",
            req.max_position_error,
            req.quantiles.position,
            2,
        ),
    ];
    for (name, limit, level, i) in limits {
        let Some(limit) = limit else { continue };
        let worst: Vec<f64> = figures.iter().map(|f| f[i]).collect();
        let count = worst.iter().filter(|&&w| within(w, limit)).count();
        let meeting = Fraction::of(count, worst.len());
        let (value, met) = match level {
            Some(q) => {
                let hi = quantile(&worst, q).map(|q| q.hi);
                (hi, hi.is_some_and(|h| within(h, limit)))
            }
            None => {
                let all = meeting.is_some_and(|m| m.count == m.n);
                let max = worst.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let unknown = worst.iter().any(|w| w.is_nan());
                let value = (!worst.is_empty() && !unknown).then_some(max);
                (value, all)
            }
        };
        out.push(RequirementYield {
            name: name.into(),
            limit,
            quantile: level,
            meeting,
            value,
            met,
        });
    }
    if let Some(target) = req.yield_fraction {
        out.push(yield_verdict(result, req, figures, target, &meets_assembly));
    }
    out
}

/// `yield:` over the robots on which every plain requirement can be read.
fn yield_verdict(
    result: &PopulationResult,
    req: &Requirements,
    figures: &[[f64; 4]],
    target: f64,
    meets_assembly: &dyn Fn(usize) -> bool,
) -> RequirementYield {
    let plain = [
        (req.max_energy, req.quantiles.energy, 0),
        (req.max_orientation_error, req.quantiles.orientation, 1),
        (req.max_position_error, req.quantiles.position, 2),
    ];
    let limits: Vec<(f64, usize)> = plain
        .iter()
        .filter(|(_, q, _)| q.is_none())
        .filter_map(|&(l, _, i)| l.map(|l| (l, i)))
        .collect();
    let n = if limits.is_empty() {
        result.sizes.draws
    } else {
        figures.len()
    };
    let count = (0..n)
        .filter(|&k| meets_assembly(k) && limits.iter().all(|&(l, i)| within(figures[k][i], l)))
        .count();
    let meeting = Fraction::of(count, n);
    RequirementYield {
        name: "yield".into(),
        limit: target,
        quantile: None,
        meeting,
        value: meeting.map(|m| m.lo),
        met: meeting.is_some_and(|m| m.lo >= target),
    }
}
