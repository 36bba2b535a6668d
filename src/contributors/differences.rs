//! The central differences: every asked figure of one pose re-solved at s = 1 and with
//! each group scaled by 1 ± ε (in parallel), then turned into contributions.

use rayon::prelude::*;

use super::at_pose::{scaled_pose, support_value, Failure};
use super::{Contribution, Figure, FigureOutcome, FigureSensitivity, GroupContribution, STEP};
use crate::analysis::PoseSettings;
use crate::kin::Data;
use crate::linear::Layout;
use crate::model::{scaled, Model};
use crate::Result;

/// The value of each asked figure at one scaling, or why there is none.
type Figures = Vec<std::result::Result<f64, Failure>>;

/// Per job (base, then group × (1 − ε, 1 + ε)), the value of each asked figure.
pub(super) struct Values {
    base: Figures,
    /// Per model group: None without tolerances, else (at 1 − ε, at 1 + ε).
    scaled: Vec<Option<[Figures; 2]>>,
}

/// Re-solves the asked figures at s = 1 and with each group scaled by 1 ± [`STEP`].
pub(super) fn scaled_values(
    model: &Model,
    layout: &Layout,
    data: &Data,
    settings: &PoseSettings,
    asked: &[(Figure, Option<[f64; 3]>)],
    socps: &mut usize,
) -> Result<Values> {
    let mut jobs: Vec<(usize, f64)> = vec![(usize::MAX, 1.0)];
    for (g, group) in model.groups.iter().enumerate() {
        if group.has_tolerances() {
            jobs.push((g, 1.0 - STEP));
            jobs.push((g, 1.0 + STEP));
        }
    }
    let out: Vec<Result<(Figures, usize)>> = jobs
        .par_iter()
        .map(|&(g, factor)| {
            let m = scaled(model, g, factor);
            let mut n = 0;
            let values = match scaled_pose(m, layout, data, settings, &mut n)? {
                Err(f) => vec![Err(f); asked.len()],
                Ok(s) => {
                    let mut v = Vec::with_capacity(asked.len());
                    for &(figure, dir) in asked {
                        v.push(match (figure.part(), dir) {
                            (Some(part), Some(u)) => {
                                support_value(&s, layout, settings, part, u, &mut n)?
                            }
                            _ if s.margin.is_finite() => Ok(s.margin),
                            _ => Err(Failure::Margin(format!("t* = {}", s.margin))),
                        });
                    }
                    v
                }
            };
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
    let scaled = model
        .groups
        .iter()
        .map(|group| {
            group.has_tolerances().then(|| {
                let lo = it.next().unwrap_or_default();
                let hi = it.next().unwrap_or_default();
                [lo, hi]
            })
        })
        .collect();
    Ok(Values { base, scaled })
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
    for s in &values.scaled {
        let Some([lo, hi]) = s else {
            made.push(Contribution {
                value: 0.0,
                share: 0.0,
                backward: 0.0,
                forward: 0.0,
            });
            continue;
        };
        let (lo, hi) = match (&lo[i], &hi[i]) {
            (Ok(a), Ok(b)) => (*a, *b),
            (Err(e), _) | (_, Err(e)) => {
                f.outcome = FigureOutcome::Failed(format!("with a group scaled: {e}"));
                return;
            }
        };
        let c = (hi - lo) / (2.0 * STEP);
        made.push(Contribution {
            value: c,
            share: if value != 0.0 { c / value } else { 0.0 },
            backward: (h0 - lo) / STEP,
            forward: (hi - h0) / STEP,
        });
    }
    f.support = Some(h0);
    f.sum = Some(made.iter().map(|c| c.value).sum());
    for (g, c) in groups.iter_mut().zip(made) {
        g.set(f.figure, Some(c));
    }
}
