//! How a certified bound ended ([`BoundStatus`]), and, when it is not certified, why
//! ([`NotCertifiedReason`]): a typed reason a caller can act on (retry with a wider gap,
//! give up on a pose), whose `Display` is the message results.csv shows, with the setting
//! to change.
//!
//! # An empty set
//!
//! The maximum over an empty feasible set has no value: an `Infeasible` bound has
//! LB = UB = NaN, in [`NormBound`](super::NormBound) as in the analyses' error bounds, so
//! results.csv leaves both cells empty. An LB of −∞ is something else: a bound that
//! stopped before any feasible point was known (status `NotConverged`), still valid.

use super::sphere::RADIUS_RESOLUTION;
use super::Status;
use serde::{Serialize, Serializer};

/// How a [`max_norm`](super::max_norm) call ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundStatus {
    /// LB ≤ V* ≤ UB with UB − LB ≤ gap.
    Certified,
    /// The support function is unbounded along some direction (the pose is singular for
    /// the passive joints): UB = +∞.
    Singular,
    /// The feasible set is empty, proven: LB = UB = NaN (see the module doc).
    Infeasible,
    /// Stopped before UB − LB ≤ gap; LB and UB are still valid bounds.
    NotConverged(NotCertifiedReason),
}

impl BoundStatus {
    pub fn is_certified(&self) -> bool {
        *self == BoundStatus::Certified
    }

    /// The reason a bound is not certified (None unless `NotConverged`).
    pub fn reason(&self) -> Option<&NotCertifiedReason> {
        match self {
            BoundStatus::NotConverged(why) => Some(why),
            _ => None,
        }
    }
}

/// The text of results.csv: `certified`, `singular`, `infeasible`, `not_converged: why`.
impl std::fmt::Display for BoundStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BoundStatus::Certified => f.write_str("certified"),
            BoundStatus::Singular => f.write_str("singular"),
            BoundStatus::Infeasible => f.write_str("infeasible"),
            BoundStatus::NotConverged(why) => write!(f, "not_converged: {why}"),
        }
    }
}

/// Why a bound stopped short of its gap. The bounds reached so far stay valid in every
/// case; the variants differ in what would help.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum NotCertifiedReason {
    /// The branch and bound solved as many support SOCPs as one bound may.
    SocpCap {
        /// [`SolveSettings::max_socps`](super::SolveSettings::max_socps).
        cap: usize,
    },
    /// A support SOCP ended infeasible without a certificate of emptiness, or while a
    /// feasible point was known: a solver failure, not a proof.
    SocpInfeasibleUnproven {
        /// The direction u of the support problem (unit, base axes).
        direction: [f64; 3],
        status: Status,
        /// A feasible point was known (so the set is certainly not empty).
        feasible_known: bool,
    },
    /// A support SOCP gave no finite upper bound (its dual was unusable).
    SocpNoBound { direction: [f64; 3], status: Status },
    /// The support solver could not be set up or run (its message).
    SolverError(String),
    /// The cell to split next is below the angular size at which a support value's
    /// accuracy can still separate its vertices, and its bound stays above LB + gap.
    AccuracyLimit {
        /// The cell's angular radius as computed, rad: below
        /// [`RADIUS_RESOLUTION`], so 0 (the cell's
        /// size reads as 0).
        radius: f64,
        /// The cell's upper bound, in the problem's unit (rad or m).
        cell_bound: f64,
        /// The lower bound then, same unit.
        lb: f64,
        /// The gap asked for, same unit.
        gap: f64,
    },
    /// Outside the assembly zone, the minimum-energy solve gave no elastic state to hold:
    /// it ended with this solver status (None: no solve gave a state).
    NoEnergyState { solver: Option<Status> },
}

impl std::fmt::Display for NotCertifiedReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use NotCertifiedReason::*;
        const GAPS: &str = "branch_and_bound: orientation_gap / position_gap";
        match self {
            SocpCap { cap } => write!(
                f,
                "reached the cap of {cap} support SOCPs; a wider gap ({GAPS}) needs fewer"
            ),
            SocpInfeasibleUnproven {
                direction,
                status,
                feasible_known,
            } => write!(
                f,
                "the support SOCP along {direction:?} ended {status} {}; the bounds so far \
                 are valid, the pose's set is badly scaled for the solver",
                if *feasible_known {
                    "although a feasible point is known"
                } else {
                    "without a certificate of emptiness"
                }
            ),
            SocpNoBound { direction, status } => write!(
                f,
                "the support SOCP along {direction:?} gave no bound ({status}); the bounds \
                 so far are valid, the pose's set is badly scaled for the solver"
            ),
            SolverError(message) => write!(f, "the support solver failed: {message}"),
            AccuracyLimit {
                radius,
                cell_bound,
                lb,
                gap,
            } => {
                write!(
                f,
                "a cell of angular radius {} rad still bounds {cell_bound:e} against {lb:e}: the \
                 SOCP accuracy limits the bound to a gap of {:.1e} (asked {gap:.1e}); widen \
                 {GAPS} to at least that",
                if *radius > 0.0 {
                    format!("{radius:.1e}")
                } else {
                    format!("< {RADIUS_RESOLUTION:.1e}")
                },
                cell_bound - lb
            )
            }
            NoEnergyState { solver: Some(s) } => write!(
                f,
                "the energy solve ended {s}: no elastic state to hold; the bound needs one \
                 outside the assembly zone (analyse with `--sources clearances`, or check the \
                 stiffnesses)"
            ),
            NoEnergyState { solver: None } => f.write_str(
                "no elastic state to hold; the bound needs one outside the assembly zone \
                 (analyse with `--sources clearances`, or check the stiffnesses)",
            ),
        }
    }
}

/// As its message: JSON outputs keep the text results.csv shows.
impl Serialize for NotCertifiedReason {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}
