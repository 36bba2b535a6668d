//! t*_max over the geometric-error box with certified bounds, and the robot attaining
//! the lower bound (docs/tolerance-file.md, "The worst case over the geometric-error box").

use nalgebra::DVector;

use super::faces::{branch_and_bound, Search, StopReason};
use super::gauge::evaluate;
use super::vertex::{phi, Incumbent};
use crate::problem::worst::GaugeData;
use crate::solve::SolveSettings;
use crate::Result;

/// The relative gap of t*_max: UB − LB ≤ this · LB (plus the data's rounding floor, see
/// [`worst_margin`]). Decisions compare t*_max with 1, and a designer reads two or three
/// digits of it.
pub const MARGIN_GAP: f64 = 1e-3;

/// The most faces one pose's branch and bound bounds (each one conic solve of the
/// affine rule, whose size grows with the bounded components): the IRSbot-2's 72
/// components take ~0.35 s a face on one core.
pub const WORST_MAX_FACES: usize = 200;

/// How the worst-case margin of one pose ended.
#[derive(Debug, Clone, PartialEq)]
pub enum WorstStatus {
    /// UB − LB within the gap.
    Certified,
    /// No closure row is left once the passive motions move: every robot assembles, t* = 0.
    NothingToClose,
    /// Some robot of the box has closures that no clearance scale can close (t*_max = ∞,
    /// shown by the vertex written out, as the single-robot margin shows it).
    ClosuresUnreachable,
    /// Stopped before the gap (cap, failed solve); LB and UB are still proven.
    NotCertified(StopReason),
}

impl WorstStatus {
    /// Whether [`WorstMargin::lb`] and [`WorstMargin::ub`] are within the gap.
    pub fn is_certified(&self) -> bool {
        !matches!(self, WorstStatus::NotCertified(_))
    }
}

/// The text of results.csv.
impl std::fmt::Display for WorstStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WorstStatus::Certified => f.write_str("certified"),
            WorstStatus::NothingToClose => f.write_str("nothing_to_close"),
            WorstStatus::ClosuresUnreachable => f.write_str("closures_unreachable"),
            WorstStatus::NotCertified(why) => write!(f, "not_certified: {why}"),
        }
    }
}

/// Whether every robot of the box assembles with rigid links at a pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EveryRobot {
    /// UB ≤ 1: every robot assembles.
    Yes,
    /// LB > 1: some robot (the worst one written out) must be forced.
    No,
    /// LB ≤ 1 < UB.
    Undecided,
}

impl EveryRobot {
    pub fn of(lb: f64, ub: f64) -> EveryRobot {
        let one = 1.0 + crate::pose::parts::ASSEMBLY_TOLERANCE;
        if ub <= one {
            EveryRobot::Yes
        } else if lb > one {
            EveryRobot::No
        } else {
            EveryRobot::Undecided
        }
    }

    /// `yes`, `no`, `undecided`.
    pub fn name(self) -> &'static str {
        match self {
            EveryRobot::Yes => "yes",
            EveryRobot::No => "no",
            EveryRobot::Undecided => "undecided",
        }
    }
}

/// t*_max of one pose.
#[derive(Debug, Clone)]
pub struct WorstMargin {
    /// Proven lower bound: t* of the robot at `signs` (its dual bound).
    pub lb: f64,
    /// Proven upper bound of t* over every robot of the box.
    pub ub: f64,
    pub status: WorstStatus,
    /// The worst robot found: ±1 per bounded component (upper or lower bound).
    pub signs: Vec<f64>,
    /// Conic solves, faces bounded, vertices evaluated.
    pub socps: usize,
    pub faces: usize,
    pub vertices: usize,
}

impl WorstMargin {
    pub fn every_robot(&self) -> EveryRobot {
        EveryRobot::of(self.lb, self.ub)
    }
}

/// Certified t*_max of [`GaugeData`] (see [`super::faces`] for the method): at most
/// `max_solves` gauge solves in the branch and bound. The gap is [`MARGIN_GAP`] · LB, and
/// never below 1e-9 of the data's own bound on t*_max (R·(‖centre‖ + Σᵢ‖eᵢ‖), R the polar
/// radius): the rounding level of the solves.
pub fn worst_margin(
    data: &GaugeData,
    settings: &SolveSettings,
    max_solves: usize,
) -> Result<WorstMargin> {
    let nb = data.e.ncols();
    if data.some_unreachable() {
        return Ok(unreachable(data));
    }
    if data.a.nrows() == 0 {
        return Ok(WorstMargin {
            lb: 0.0,
            ub: 0.0,
            status: WorstStatus::NothingToClose,
            signs: vec![1.0; nb],
            socps: 0,
            faces: 0,
            vertices: 0,
        });
    }
    let mut inc = Incumbent::new();
    let centre = evaluate(data, &data.centre, None, settings)?;
    inc.socps += 1;
    let start = if centre.y.is_empty() {
        vec![1.0; nb]
    } else {
        phi(data, &centre.y).1
    };
    inc.ascend(data, start, settings)?;
    let reach: f64 = data.centre.norm() + data.e.column_iter().map(|c| c.norm()).sum::<f64>();
    let floor = 1e-9 * data.polar_radius * reach;
    let gap = move |lb: f64| MARGIN_GAP * lb + floor;
    let bound = branch_and_bound(data, &mut inc, &gap, max_solves, settings)?;
    let status = match bound.search {
        Search::Converged => WorstStatus::Certified,
        Search::Stopped(why) => WorstStatus::NotCertified(why),
    };
    Ok(WorstMargin {
        lb: inc.lb,
        ub: bound.ub,
        status,
        signs: inc.signs,
        socps: inc.socps,
        faces: bound.nodes,
        vertices: inc.vertices,
    })
}

/// A robot whose closures no clearance can reach: its out-of-range part has a positive
/// product with the reference part d (the centre's when it has one, else the first
/// column's): sᵢ = sign(⟨outᵢ, d⟩) makes ⟨out(s), d⟩ ≥ ‖d‖² > 0.
fn unreachable(data: &GaugeData) -> WorstMargin {
    let out = &data.out_of_range;
    let limit = crate::problem::select::INCONSISTENT;
    let d = data
        .unreachable
        .iter()
        .position(|&u| u > limit)
        .map(|i| out[i].clone())
        .unwrap_or_else(|| DVector::zeros(0));
    let signs = out[1..]
        .iter()
        .map(|o| {
            if d.len() == o.len() && o.dot(&d) < 0.0 {
                -1.0
            } else {
                1.0
            }
        })
        .collect();
    WorstMargin {
        lb: f64::INFINITY,
        ub: f64::INFINITY,
        status: WorstStatus::ClosuresUnreachable,
        signs,
        socps: 0,
        faces: 0,
        vertices: 0,
    }
}
