//! Several end effectors (docs/tolerance-file.md, "Several end effectors"): the
//! max-error branch and bound of each frame on its own platform rows, over the same
//! feasible set, and the maximum over the frames.
//!
//! The maximum over the frames of each frame's maximum error lies in
//! [max_k LB_k, max_k UB_k] whatever each frame's own status, so that pair is certified
//! when its width is within the gap, by the single-frame rule UB − LB ≤ gap: a frame
//! stopped short of its gap does not matter once its UB is below another's LB. When every
//! frame is certified the pair is too: with k* the frame of the largest UB,
//! max UB − max LB ≤ UB_k* − LB_k* ≤ gap.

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

/// The maximum over frames of the frames' maximum errors, all bounds of one part
/// (orientation, rad, or position, m) to the absolute `gap` each frame's bound used: LB
/// and UB the largest of theirs (NaN when any is NaN), the status that of the pair (see
/// `max_status`); the worst case is that of the frame with the largest LB.
pub fn max_over(bounds: &[&ErrorBound], gap: f64) -> ErrorBound {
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
    let status = max_status(bounds, lb, ub, gap);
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

/// The status of the maximum [lb, ub] over the frames `bounds`: certified when
/// ub − lb ≤ gap (NaN, an infinite UB or a −∞ LB never are). Otherwise the status of the
/// frame of the largest UB, which is then not certified itself (its own interval is at
/// least as wide, UB_k* − LB_k* ≥ ub − lb > gap), or where that frame is not defined (NaN
/// bounds) the status of the first frame that is not certified.
fn max_status(bounds: &[&ErrorBound], lb: f64, ub: f64, gap: f64) -> BoundStatus {
    if ub - lb <= gap {
        return BoundStatus::Certified;
    }
    let uncertified = |b: &&&ErrorBound| !b.status.is_certified();
    bounds
        .iter()
        .filter(|b| !b.ub.is_nan())
        .max_by(|a, b| a.ub.total_cmp(&b.ub))
        .filter(uncertified)
        .or_else(|| bounds.iter().find(uncertified))
        .map_or(BoundStatus::Certified, |b| b.status.clone())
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::NotCertifiedReason;

    const GAP: f64 = 1e-6;

    fn bound(lb: f64, ub: f64, status: BoundStatus) -> ErrorBound {
        ErrorBound {
            lb,
            ub,
            status,
            socps: 3,
            fallbacks: 0,
            newton_steps: 0,
            worst: vec![lb],
            names: vec!["q".into()],
            vector: [lb, 0.0, 0.0],
        }
    }

    fn capped() -> BoundStatus {
        BoundStatus::NotConverged(NotCertifiedReason::SocpCap { cap: 7 })
    }

    #[test]
    fn an_uncertified_frame_below_the_others_lb_leaves_the_max_certified() {
        let a = bound(1e-3, 1e-3 + 0.5 * GAP, BoundStatus::Certified);
        // Frame B stopped far from its gap, but its UB is below A's LB.
        let b = bound(1e-4, 9e-4, capped());
        for order in [[&a, &b], [&b, &a]] {
            let m = max_over(&order, GAP);
            assert_eq!((m.lb, m.ub), (a.lb, a.ub));
            assert_eq!(m.status, BoundStatus::Certified);
            assert_eq!(m.worst, a.worst, "the worst case is A's (largest LB)");
            assert_eq!(m.socps, 6);
        }
    }

    #[test]
    fn the_max_is_certified_exactly_when_its_width_is_within_the_gap() {
        let a = bound(1e-3, 1e-3 + 0.5 * GAP, BoundStatus::Certified);
        // B's UB above A's LB by less than the gap: the max is [LB_A, UB_B], decided.
        let b = bound(2e-4, 1e-3 + 0.9 * GAP, capped());
        let m = max_over(&[&a, &b], GAP);
        assert_eq!((m.lb, m.ub), (a.lb, b.ub));
        assert_eq!(m.status, BoundStatus::Certified);
        // By more than the gap: undecided, and the status is B's (the largest UB).
        let b = bound(2e-4, 1e-3 + 1.5 * GAP, capped());
        let m = max_over(&[&a, &b], GAP);
        assert!(m.ub - m.lb > GAP);
        assert_eq!(m.status, capped());
        // The same pair is decided at a gap twice as wide.
        assert_eq!(
            max_over(&[&a, &b], 2.0 * GAP).status,
            BoundStatus::Certified
        );
    }

    #[test]
    fn a_singular_or_infeasible_frame_is_never_certified_away() {
        let a = bound(1e-3, 1e-3, BoundStatus::Certified);
        let s = bound(0.0, f64::INFINITY, BoundStatus::Singular);
        assert_eq!(max_over(&[&a, &s], GAP).status, BoundStatus::Singular);
        let e = bound(f64::NAN, f64::NAN, BoundStatus::Infeasible);
        let m = max_over(&[&a, &e], GAP);
        assert!(m.lb.is_nan() && m.ub.is_nan());
        assert_eq!(m.status, BoundStatus::Infeasible);
        // No feasible point known (LB = −∞): never certified.
        let open = bound(f64::NEG_INFINITY, 1e-4, capped());
        assert_eq!(max_over(&[&open], GAP).status, capped());
    }

    #[test]
    fn every_frame_certified_gives_a_certified_max() {
        let a = bound(1e-3, 1e-3 + GAP, BoundStatus::Certified);
        let b = bound(1e-3 + 0.5 * GAP, 1e-3 + 1.5 * GAP, BoundStatus::Certified);
        let m = max_over(&[&a, &b], GAP);
        assert_eq!((m.lb, m.ub), (b.lb, b.ub));
        assert_eq!(m.status, BoundStatus::Certified);
    }
}
