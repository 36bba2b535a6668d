//! The per-end-effector columns of results.csv and the `end_effectors` objects of
//! summary.json, for a `platform:` naming several frames (docs/tolerance-file.md,
//! "Several end effectors"). The contract columns hold the maxima over the frames; a
//! single-frame file writes neither these columns nor the objects.

use serde::Serialize;

use super::results::{located, num, Argmax, RequirementCheck};
use crate::analysis::effectors::{effector_names, EffectorBounds};
use crate::analysis::ErrorBound;
use crate::model::Model;
use crate::sweep::{PoseRecord, PoseStatus, SweepResult};

/// The columns of one frame, each prefixed `ee_<frame>_`.
const COLUMNS: [&str; 6] = [
    "orientation_error_lb_rad",
    "orientation_error_ub_rad",
    "position_error_lb_m",
    "position_error_ub_m",
    "orientation_status",
    "position_status",
];

/// The end effectors of a model with several (empty for one).
pub fn frames(model: &Model) -> Vec<String> {
    match model.extra_platforms.is_empty() {
        true => Vec::new(),
        false => effector_names(model),
    }
}

/// The per-frame column names, appended after the others (none for one frame).
pub fn header(model: &Model) -> Vec<String> {
    let safe = super::results::safe;
    frames(model)
        .iter()
        .flat_map(|f| COLUMNS.iter().map(move |c| format!("ee_{}_{c}", safe(f))))
        .collect()
}

/// The row's per-frame cells (empty strings where the pose was not analysed).
pub fn cells(model: &Model, r: &PoseRecord) -> Vec<String> {
    let n = frames(model).len();
    let per = r.analysis.as_ref().map(|a| &a.effectors);
    match per.filter(|e| e.len() == n) {
        Some(per) => per.iter().flat_map(frame_cells).collect(),
        None => vec![String::new(); n * COLUMNS.len()],
    }
}

fn frame_cells(e: &EffectorBounds) -> Vec<String> {
    let (o, p) = (&e.orientation, &e.position);
    vec![
        num(o.lb),
        num(o.ub),
        num(p.lb),
        num(p.ub),
        o.status.to_string(),
        p.status.to_string(),
    ]
}

/// One end effector in summary.json: its maxima over the reachable poses, where they
/// occur, how many poses certify both its bounds, and its requirement checks.
#[derive(Debug, Clone, Serialize)]
pub struct EffectorSummary {
    pub name: String,
    pub max_orientation_error_ub_rad: Option<f64>,
    pub max_orientation_error_at: Option<Argmax>,
    pub max_position_error_ub_m: Option<f64>,
    pub max_position_error_at: Option<Argmax>,
    /// Reachable poses where both of this frame's bounds are proven.
    pub certified: usize,
    /// The file's error requirements judged on this frame alone.
    pub requirements: Vec<RequirementCheck>,
}

/// The largest non-NaN `field` of frame `k` over the analysed poses, and where.
fn max_of(
    result: &SweepResult,
    k: usize,
    field: impl Fn(&EffectorBounds) -> f64,
) -> (Option<f64>, Option<Argmax>) {
    let mut best: Option<(f64, &PoseRecord)> = None;
    for r in &result.records {
        let Some(e) = r.analysis.as_ref().and_then(|a| a.effectors.get(k)) else {
            continue;
        };
        let v = field(e);
        if !v.is_nan() && best.is_none_or(|(b, _)| v > b) {
            best = Some((v, r));
        }
    }
    located(result, best)
}

/// Proven as the pose's own bounds are ([`PoseStatus::of_bounds`]).
fn certified(e: &EffectorBounds, held: bool) -> bool {
    PoseStatus::of_bounds(&e.orientation.status, &e.position.status, held).is_certified()
}

/// summary.json's `end_effectors` (empty for one frame).
pub fn summary(model: &Model, result: &SweepResult) -> Vec<EffectorSummary> {
    frames(model)
        .into_iter()
        .enumerate()
        .map(|(k, name)| {
            let ub = |f: fn(&EffectorBounds) -> &ErrorBound| move |e: &EffectorBounds| f(e).ub;
            let (max_o, o_at) = max_of(result, k, ub(|e| &e.orientation));
            let (max_p, p_at) = max_of(result, k, ub(|e| &e.position));
            let certified = (result.records.iter())
                .filter_map(|r| r.analysis.as_ref())
                .filter(|a| {
                    a.effectors
                        .get(k)
                        .is_some_and(|e| certified(e, a.held.is_some()))
                })
                .count();
            let req = &model.requirements;
            let mut requirements = Vec::new();
            for (req, limit, value) in [
                ("max_position_error", req.max_position_error, max_p),
                ("max_orientation_error", req.max_orientation_error, max_o),
            ] {
                if let Some(limit) = limit {
                    requirements.push(RequirementCheck {
                        name: req.into(),
                        limit,
                        value,
                        met: value.is_some_and(|v| v <= limit),
                        undecided: false,
                    });
                }
            }
            EffectorSummary {
                name,
                max_orientation_error_ub_rad: max_o,
                max_orientation_error_at: o_at,
                max_position_error_ub_m: max_p,
                max_position_error_at: p_at,
                certified,
                requirements,
            }
        })
        .collect()
}
