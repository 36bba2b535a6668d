//! The central differences: every asked figure of one pose re-solved at s = 1 and with
//! each group scaled by 1 ± ε (in parallel), then turned into contributions.

use rayon::prelude::*;

use super::at_pose::{scaled_pose, support_value, Failure};
use super::{Contribution, Figure, FigureOutcome, FigureSensitivity, GroupContribution, STEP};
use crate::analysis::PoseSettings;
use crate::kin::Data;
use crate::linear::Layout;
use crate::model::{scaled, scaled_tolerances, Model};
use crate::Result;

/// The value of each asked figure at one scaling, or why there is none.
type Figures = Vec<std::result::Result<f64, Failure>>;

/// The figures at 1 − ε and at 1 + ε.
type Ends = [Figures; 2];

/// Which tolerances of a group a job scales.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Scope {
    /// Clearances and geometric errors.
    Whole,
    /// The clearances only (for a group that has both kinds).
    Clearances,
}

/// Per job (base, then group × (1 − ε, 1 + ε)), the value of each asked figure.
pub(super) struct Values {
    base: Figures,
    /// Per model group: None without tolerances, else (at 1 − ε, at 1 + ε) with the
    /// whole group scaled, and with its clearances only when it also has geometric errors.
    scaled: Vec<Option<(Ends, Option<Ends>)>>,
}

/// Re-solves the asked figures at s = 1 and with each group scaled by 1 ± [`STEP`].
pub(super) fn scaled_values(
    model: &Model,
    layout: &Layout,
    data: &Data,
    settings: &PoseSettings,
    asked: &[(Figure, Option<[f64; 3]>, usize)],
    socps: &mut usize,
) -> Result<Values> {
    let mut jobs: Vec<(usize, f64, Scope)> = vec![(usize::MAX, 1.0, Scope::Whole)];
    for (g, group) in model.groups.iter().enumerate() {
        if group.has_tolerances() {
            jobs.push((g, 1.0 - STEP, Scope::Whole));
            jobs.push((g, 1.0 + STEP, Scope::Whole));
        }
        if mixed(group) {
            jobs.push((g, 1.0 - STEP, Scope::Clearances));
            jobs.push((g, 1.0 + STEP, Scope::Clearances));
        }
    }
    let out: Vec<Result<(Figures, usize)>> = jobs
        .par_iter()
        .map(|&(g, factor, scope)| {
            let m = match scope {
                Scope::Whole => scaled(model, g, factor),
                Scope::Clearances => scaled_tolerances(model, g, factor, 1.0),
            };
            let mut n = 0;
            let values = figures(m, layout, data, settings, asked, &mut n)?;
            Ok((values, n))
        })
        .collect();
    let mut results = Vec::with_capacity(out.len());
    for r in out {
        let (v, n) = r?;
        *socps += n;
        results.push(v);
    }
    let mut it = results.into_iter();
    let base = it.next().unwrap_or_default();
    let mut pair = || [it.next().unwrap_or_default(), it.next().unwrap_or_default()];
    let scaled = model
        .groups
        .iter()
        .map(|group| {
            group
                .has_tolerances()
                .then(|| (pair(), mixed(group).then(&mut pair)))
        })
        .collect();
    Ok(Values { base, scaled })
}

/// A group with both clearances and geometric errors: its contribution is split.
fn mixed(g: &crate::model::ToleranceGroup) -> bool {
    !g.clearance.is_empty() && !g.geometric_error.is_empty()
}

/// The asked figures of the scaled model `m`.
fn figures(
    m: Model,
    layout: &Layout,
    data: &Data,
    settings: &PoseSettings,
    asked: &[(Figure, Option<[f64; 3]>, usize)],
    n: &mut usize,
) -> Result<Figures> {
    let mut s = match scaled_pose(m, layout, data, settings, n)? {
        Err(f) => return Ok(vec![Err(f); asked.len()]),
        Ok(s) => s,
    };
    let mut v = Vec::with_capacity(asked.len());
    for &(figure, dir, effector) in asked {
        s.effector = effector;
        v.push(match (figure.part(), dir) {
            (Some(part), Some(u)) => support_value(&s, layout, settings, part, u, n)?,
            _ if s.margin.is_finite() => Ok(s.margin),
            _ => Err(Failure::Margin(format!("t* = {}", s.margin))),
        });
    }
    Ok(v)
}

/// (F(1 − ε), F(1 + ε)) of figure `i`, or the failure.
fn ends(pair: &Ends, i: usize) -> std::result::Result<(f64, f64), String> {
    match (&pair[0][i], &pair[1][i]) {
        (Ok(a), Ok(b)) => Ok((*a, *b)),
        (Err(e), _) | (_, Err(e)) => Err(e.to_string()),
    }
}

/// Fills the contributions of figure `f` (the `i`-th asked at its pose).
pub(super) fn finish(
    f: &mut FigureSensitivity,
    groups: &mut [GroupContribution],
    values: &Values,
    i: usize,
) {
    let value = f.value.unwrap_or(f64::NAN);
    let h0 = match &values.base[i] {
        Ok(h) => *h,
        Err(e) => {
            f.outcome = FigureOutcome::Failed(format!("at the unscaled tolerances: {e}"));
            return;
        }
    };
    let mut made = Vec::with_capacity(groups.len());
    for (s, group) in values.scaled.iter().zip(groups.iter()) {
        let Some((whole, clearances)) = s else {
            made.push(Contribution::ZERO);
            continue;
        };
        let ((lo, hi), part) = match (ends(whole, i), clearances.as_ref().map(|c| ends(c, i))) {
            (Ok(w), None) => (w, None),
            (Ok(w), Some(Ok((a, b)))) => (w, Some((b - a) / (2.0 * STEP))),
            (Err(e), _) | (_, Some(Err(e))) => {
                f.outcome = FigureOutcome::Failed(format!("with a group scaled: {e}"));
                return;
            }
        };
        let c = (hi - lo) / (2.0 * STEP);
        // A group of one kind: all of it, or none of it, is clearance.
        let from_clearances = part.unwrap_or(if group.clearances { c } else { 0.0 });
        made.push(Contribution {
            value: c,
            share: if value != 0.0 { c / value } else { 0.0 },
            backward: (h0 - lo) / STEP,
            forward: (hi - h0) / STEP,
            from_clearances,
        });
    }
    f.support = Some(h0);
    f.sum = Some(made.iter().map(|c| c.value).sum());
    for (g, c) in groups.iter_mut().zip(made) {
        g.set(f.figure, Some(c));
    }
}
