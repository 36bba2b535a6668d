//! Several end effectors (docs/tolerance-file.md, "Several end effectors"): the
//! max-error branch and bound of each frame on its own platform rows, over the same
//! feasible set, and the maximum over the frames.
//!
//! The maximum over the frames of each frame's maximum error lies in
//! [max_k LB_k, max_k UB_k], and when every frame is certified to the gap the pair is
//! too: with k* the frame of the largest UB, max UB − max LB ≤ UB_k* − LB_k* ≤ gap.

use std::borrow::Cow;

use super::parts::ErrorBound;
use crate::linear::LinearModel;
use crate::model::Model;
use crate::solve::BoundStatus;

/// One end effector's certified bounds.
#[derive(Debug, Clone)]
pub struct EffectorBounds {
    /// The frame's name as the tolerance file wrote it.
    pub name: String,
    pub orientation: ErrorBound,
    pub position: ErrorBound,
}

/// The linear model of each end effector (the first borrowed when it is the only one).
pub(crate) fn effector_models(lin: &LinearModel) -> Vec<Cow<'_, LinearModel>> {
    if lin.effectors() == 1 {
        return vec![Cow::Borrowed(lin)];
    }
    (0..lin.effectors())
        .map(|k| Cow::Owned(lin.at_effector(k)))
        .collect()
}

/// The names of the model's end effectors, in [`Model::platforms`] order.
pub fn effector_names(model: &Model) -> Vec<String> {
    model.platforms().iter().map(|p| p.name.clone()).collect()
}

/// The maximum over frames of the frames' maximum errors: LB and UB the largest of
/// theirs (NaN when any is NaN), certified when every frame is, else the status of the
/// first frame that is not; the worst case is that of the frame with the largest LB.
pub fn max_over(bounds: &[&ErrorBound]) -> ErrorBound {
    let first = bounds.first().expect("at least one end effector");
    let fold = |f: fn(&ErrorBound) -> f64| {
        bounds.iter().map(|b| f(b)).fold(f64::NEG_INFINITY, |m, v| {
            if m.is_nan() || v.is_nan() {
                f64::NAN
            } else {
                m.max(v)
            }
        })
    };
    let (lb, ub) = (fold(|b| b.lb), fold(|b| b.ub));
    let at = bounds
        .iter()
        .filter(|b| !b.lb.is_nan())
        .max_by(|a, b| a.lb.total_cmp(&b.lb))
        .unwrap_or(first);
    let status = bounds
        .iter()
        .map(|b| &b.status)
        .find(|s| !matches!(s, BoundStatus::Certified))
        .cloned()
        .unwrap_or(BoundStatus::Certified);
    ErrorBound {
        lb,
        ub,
        status,
        socps: bounds.iter().map(|b| b.socps).sum(),
        fallbacks: bounds.iter().map(|b| b.fallbacks).sum(),
        newton_steps: bounds.iter().map(|b| b.newton_steps).sum(),
        worst: at.worst.clone(),
        names: at.names.clone(),
        vector: at.vector,
    }
}

/// The per-frame bounds of a robot with several end effectors, with their names; empty
/// for one frame (its figures are the pose's own).
pub(crate) fn named(
    model: &Model,
    orientation: Vec<ErrorBound>,
    position: Vec<ErrorBound>,
) -> Vec<EffectorBounds> {
    if orientation.len() < 2 {
        return Vec::new();
    }
    effector_names(model)
        .into_iter()
        .zip(orientation.into_iter().zip(position))
        .map(|(name, (orientation, position))| EffectorBounds {
            name,
            orientation,
            position,
        })
        .collect()
}
