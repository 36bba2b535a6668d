//! The worst pose of each figure in a sweep, and its worst direction sharpened.

use super::at_pose::{self, scaled_pose};
use super::{Figure, FigureOutcome, FigureSensitivity};
use crate::analysis::{PoseAnalysis, PoseSettings};
use crate::kin::Data;
use crate::linear::Layout;
use crate::model::Model;
use crate::solve::BoundStatus;
use crate::sweep::SweepResult;
use crate::Result;

/// The figure's worst pose in the sweep and whether its contributions can be computed.
pub(super) fn worst(figure: Figure, sweep: &SweepResult, model: &Model) -> FigureSensitivity {
    let value_of = |a: &PoseAnalysis| match figure {
        Figure::Orientation => a.orientation.ub,
        Figure::Position => a.position.ub,
        Figure::AssemblyMargin => a.assembly_margin,
    };
    let mut best: Option<(usize, f64)> = None;
    for (i, r) in sweep.records.iter().enumerate() {
        let Some(a) = r.analysis.as_ref() else {
            continue;
        };
        let v = value_of(a);
        if !v.is_nan() && best.is_none_or(|(_, b)| v > b) {
            best = Some((i, v));
        }
    }
    let mut out = FigureSensitivity {
        figure,
        value: None,
        pose: None,
        at: Vec::new(),
        direction: None,
        end_effector: None,
        effector: 0,
        support: None,
        sum: None,
        outcome: FigureOutcome::NoPose,
    };
    let Some((i, v)) = best else {
        return out;
    };
    let a = sweep.records[i].analysis.as_ref().expect("analysed pose");
    out.value = Some(v);
    out.pose = Some(i);
    out.at = sweep
        .columns
        .iter()
        .cloned()
        .zip(sweep.records[i].coords.iter().copied())
        .collect();
    out.outcome = if v.is_infinite() {
        FigureOutcome::Infinite
    } else {
        FigureOutcome::Computed
    };
    let bound = match figure {
        Figure::Orientation => &a.orientation,
        Figure::Position => &a.position,
        Figure::AssemblyMargin => {
            if v == 0.0 {
                out.outcome = FigureOutcome::Zero;
            }
            return out;
        }
    };
    if out.outcome != FigureOutcome::Computed {
        return out;
    }
    if bound.status != BoundStatus::Certified {
        out.outcome = FigureOutcome::NotCertified(bound.status.to_string());
        return out;
    }
    let gap = match figure {
        Figure::Orientation => model.gaps.orientation,
        _ => model.gaps.position,
    };
    // Several end effectors: the frame whose bound is the maximum (its LB is the pose's).
    let per = a.effectors.iter().map(|e| match figure {
        Figure::Orientation => &e.orientation,
        _ => &e.position,
    });
    if let Some(k) = per.clone().position(|b| b.lb == bound.lb) {
        out.effector = k;
        out.end_effector = Some(a.effectors[k].name.clone());
    }
    let w = bound.vector;
    let norm = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    let positive = norm > 0.0;
    if v <= gap || !positive {
        out.outcome = FigureOutcome::Zero;
    } else {
        out.direction = Some(w.map(|c| c / norm));
    }
    out
}

/// Replaces the error figures' directions (among `at`) by [`at_pose::refine_direction`]'s.
pub(super) fn sharpen(
    model: &Model,
    layout: &Layout,
    data: &Data,
    settings: &PoseSettings,
    figures: &mut [FigureSensitivity],
    at: &[usize],
    socps: &mut usize,
) -> Result<()> {
    let needs = |f: &FigureSensitivity| f.figure.part().is_some() && f.direction.is_some();
    if !at.iter().any(|&k| needs(&figures[k])) {
        return Ok(());
    }
    let mut base = match scaled_pose(model.clone(), layout, data, settings, socps)? {
        Ok(b) => b,
        Err(e) => {
            for &k in at {
                figures[k].outcome =
                    FigureOutcome::Failed(format!("at the unscaled tolerances: {e}"));
            }
            return Ok(());
        }
    };
    for &k in at {
        let (Some(part), Some(u)) = (figures[k].figure.part(), figures[k].direction) else {
            continue;
        };
        base.effector = figures[k].effector;
        match at_pose::refine_direction(&base, layout, settings, part, u, socps)? {
            Ok((u, _)) => figures[k].direction = Some(u),
            Err(e) => figures[k].outcome = FigureOutcome::Failed(e.to_string()),
        }
    }
    Ok(())
}
