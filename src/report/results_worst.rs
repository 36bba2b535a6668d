//! The worst-case columns of results.csv and the `worst_case` object of summary.json
//! (mode `worst`, docs/tolerance-file.md "The worst case over the geometric-error box"):
//! the contract columns stay those of the single draw.

use serde::Serialize;

use super::results::{num, Argmax};
use crate::analysis::worst::{EveryRobot, WorstPose, MARGIN_GAP};
use crate::sweep::{PoseRecord, SweepResult};

/// The worst-case columns, appended after the others.
pub const COLUMNS: [&str; 12] = [
    "worst_assembly_margin_lb",
    "worst_assembly_margin_ub",
    "assembles_every_robot",
    "worst_assembly_status",
    "worst_orientation_error_lb_rad",
    "worst_orientation_error_ub_rad",
    "worst_position_error_lb_m",
    "worst_position_error_ub_m",
    "worst_orientation_status",
    "worst_position_status",
    "worst_error_robots",
    "worst_socps",
];

/// Whether a sweep's rows carry the worst case (mode `worst`, all sources).
pub fn present(result: &SweepResult) -> bool {
    result
        .records
        .iter()
        .any(|r| r.analysis.as_ref().is_some_and(|a| a.worst.is_some()))
}

fn of(r: &PoseRecord) -> Option<&WorstPose> {
    r.analysis.as_ref().and_then(|a| a.worst.as_deref())
}

/// Which robots the worst-case errors cover: all of them where every robot assembles,
/// else those that assemble with rigid links (the others must be forced).
pub fn error_robots(w: &WorstPose) -> &'static str {
    match w.margin.every_robot() {
        EveryRobot::Yes => "every_robot",
        EveryRobot::No | EveryRobot::Undecided => "rigidly_assembling_robots",
    }
}

/// The row's worst-case cells (empty where the pose has none).
pub fn cells(r: &PoseRecord) -> Vec<String> {
    let Some(w) = of(r) else {
        return vec![String::new(); COLUMNS.len()];
    };
    let (o, p) = (&w.orientation, &w.position);
    vec![
        num(w.margin.lb),
        num(w.margin.ub),
        w.margin.every_robot().name().into(),
        w.margin.status.to_string(),
        num(o.lb),
        num(o.ub),
        num(p.lb),
        num(p.ub),
        o.status.to_string(),
        p.status.to_string(),
        error_robots(w).into(),
        w.socps.to_string(),
    ]
}

/// summary.json's `worst_case`: maxima over the reachable poses, and the counts.
#[derive(Debug, Clone, Serialize)]
pub struct WorstSummary {
    /// The contract figures of the summary and results.csv are those of one seeded draw.
    pub contract_columns: &'static str,
    /// Relative gap of t*_max (UB − LB ≤ gap · LB).
    pub margin_gap_relative: f64,
    /// Poses whose every worst-case bound is certified, and those whose are not.
    pub certified: usize,
    pub not_certified: usize,
    /// Poses where every robot assembles (UB ≤ 1), some must be forced (LB > 1),
    /// undecided.
    pub every_robot_assembles: usize,
    pub some_robot_forced: usize,
    pub undecided: usize,
    pub max_assembly_margin_lb: Option<f64>,
    pub max_assembly_margin_ub: Option<f64>,
    pub max_assembly_margin_at: Option<Argmax>,
    pub max_orientation_error_lb_rad: Option<f64>,
    pub max_orientation_error_ub_rad: Option<f64>,
    pub max_orientation_error_at: Option<Argmax>,
    pub max_position_error_lb_m: Option<f64>,
    pub max_position_error_ub_m: Option<f64>,
    pub max_position_error_at: Option<Argmax>,
    /// The largest LB and its pose: the robot `worst_robot.yaml` writes out has t* = this
    /// value there.
    pub worst_robot_at: Option<Argmax>,
}

impl WorstSummary {
    /// Every pose with a worst case is certified.
    pub fn all_certified(&self) -> bool {
        self.not_certified == 0
    }
}

/// Whether every worst-case bound of a pose is certified.
pub fn certified(w: &WorstPose) -> bool {
    w.margin.status.is_certified()
        && [&w.orientation.status, &w.position.status]
            .iter()
            .all(|s| s.is_certified() || **s == crate::solve::BoundStatus::Infeasible)
}

/// The largest non-NaN `field` over the poses with a worst case, and where.
fn max_of(
    result: &SweepResult,
    field: impl Fn(&WorstPose) -> f64,
) -> (Option<f64>, Option<Argmax>) {
    let mut best: Option<(f64, &PoseRecord)> = None;
    for r in &result.records {
        if let Some(w) = of(r) {
            let v = field(w);
            if !v.is_nan() && best.is_none_or(|(b, _)| v > b) {
                best = Some((v, r));
            }
        }
    }
    super::results::located(result, best)
}

/// The `worst_case` summary, None when the rows carry no worst case.
pub fn summary(result: &SweepResult) -> Option<WorstSummary> {
    if !present(result) {
        return None;
    }
    let poses: Vec<&WorstPose> = result.records.iter().filter_map(of).collect();
    let count = |e: EveryRobot| poses.iter().filter(|w| w.margin.every_robot() == e).count();
    let certified_poses = poses.iter().filter(|w| certified(w)).count();
    let (lb, lb_at) = max_of(result, |w| w.margin.lb);
    let (ub, ub_at) = max_of(result, |w| w.margin.ub);
    let (o_lb, _) = max_of(result, |w| w.orientation.lb);
    let (o_ub, o_at) = max_of(result, |w| w.orientation.ub);
    let (p_lb, _) = max_of(result, |w| w.position.lb);
    let (p_ub, p_at) = max_of(result, |w| w.position.ub);
    Some(WorstSummary {
        contract_columns: "single_draw",
        margin_gap_relative: MARGIN_GAP,
        certified: certified_poses,
        not_certified: poses.len() - certified_poses,
        every_robot_assembles: count(EveryRobot::Yes),
        some_robot_forced: count(EveryRobot::No),
        undecided: count(EveryRobot::Undecided),
        max_assembly_margin_lb: lb,
        max_assembly_margin_ub: ub,
        max_assembly_margin_at: ub_at,
        max_orientation_error_lb_rad: o_lb,
        max_orientation_error_ub_rad: o_ub,
        max_orientation_error_at: o_at,
        max_position_error_lb_m: p_lb,
        max_position_error_ub_m: p_ub,
        max_position_error_at: p_at,
        worst_robot_at: lb_at,
    })
}

/// The pose whose worst robot has the largest proven t* (the robot worst_robot.yaml
/// writes out), if any.
pub fn worst_record(result: &SweepResult) -> Option<&PoseRecord> {
    let mut best: Option<(f64, &PoseRecord)> = None;
    for r in &result.records {
        if let Some(w) = of(r) {
            let v = w.margin.lb;
            if !v.is_nan() && best.is_none_or(|(b, _)| v > b) {
                best = Some((v, r));
            }
        }
    }
    best.map(|(_, r)| r)
}

/// `assemble: every_robot`: met when every reachable pose has UB ≤ 1, failed when some
/// pose has LB > 1, undecided (not met, not certified) otherwise; the value is the
/// largest UB. None when the file does not ask for it.
pub fn every_robot_check(
    model: &crate::model::Model,
    result: &SweepResult,
) -> Option<super::results::RequirementCheck> {
    if !model.requirements.every_robot {
        return None;
    }
    let reachable: Vec<&PoseRecord> = result
        .records
        .iter()
        .filter(|r| r.analysis.is_some())
        .collect();
    let outcomes: Vec<Option<EveryRobot>> = reachable
        .iter()
        .map(|r| of(r).map(|w| w.margin.every_robot()))
        .collect();
    let failed = outcomes.contains(&Some(EveryRobot::No));
    let met = !reachable.is_empty() && outcomes.iter().all(|o| *o == Some(EveryRobot::Yes));
    Some(super::results::RequirementCheck {
        name: "assemble_every_robot".into(),
        limit: 1.0,
        value: max_of(result, |w| w.margin.ub).0,
        met,
        undecided: !met && !failed,
    })
}
