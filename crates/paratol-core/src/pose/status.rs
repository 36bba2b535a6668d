//! How each analysis of a pose ended, as enums; their text (the strings of results.csv
//! and the terminal) is given only by `Display` and `Serialize`, at the edge.

use serde::{Serialize, Serializer};

use crate::solve::{BoundStatus, Status};

/// How the assembly-margin solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarginStatus {
    /// No clearance scale and no passive motion can close the loops (t* = ∞, no solve).
    ClosuresUnreachable,
    /// No geometric error reaches the loops: t* = 0 without a solve.
    NothingToClose,
    /// The solver's final status.
    Solver(Status),
    /// The solver reported an optimum whose point violates the constraints (t* = NaN,
    /// the pose is not taken as assembling).
    Unverified(Status),
}

/// How the minimum-energy solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EnergyStatus {
    /// The pose assembles with rigid links: E* = 0, no solve.
    AssemblesRigidly,
    /// No deformation can close the loops (E* = ∞, no solve).
    ClosuresUnreachable,
    /// The solver's final status (only `Solved` gives an elastic state to hold).
    Solver(Status),
}

/// The overall outcome of one pose (results.csv `status`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseStatus {
    /// The nominal assembly did not converge.
    Unreachable,
    /// Both bounds are proven for the paper's set (inside the assembly zone, or
    /// clearances only: no elastic state is involved).
    Certified,
    /// Both bounds are proven for the set at the computed energy state; how far that
    /// state may be from the exact minimiser is proven separately and written beside it
    /// (`energy_state_error_J`).
    CertifiedForEnergyState,
    /// The support function is unbounded (a singular pose for the passive joints).
    Singular,
    /// The max-error set is empty.
    Infeasible,
    /// A bound stopped short of its gap, or its problem could not be set up (an energy
    /// solve that did not end `Solved`): its figures are not a certificate.
    NotConverged,
}

impl PoseStatus {
    /// The bounds are proven (for the paper's set or for the computed energy state).
    pub fn is_certified(self) -> bool {
        matches!(
            self,
            PoseStatus::Certified | PoseStatus::CertifiedForEnergyState
        )
    }

    /// The text of results.csv.
    pub fn as_str(self) -> &'static str {
        match self {
            PoseStatus::Unreachable => "unreachable",
            PoseStatus::Certified => "certified",
            PoseStatus::CertifiedForEnergyState => "certified_for_energy_state",
            PoseStatus::Singular => "singular",
            PoseStatus::Infeasible => "infeasible",
            PoseStatus::NotConverged => "not_converged",
        }
    }

    /// The pose's outcome from its two bounds: singular first, then the first that did
    /// not certify; certified for the energy state when an elastic state is held.
    pub fn of_bounds(orientation: &BoundStatus, position: &BoundStatus, held: bool) -> PoseStatus {
        let both = [orientation, position];
        if both.iter().any(|s| **s == BoundStatus::Singular) {
            return PoseStatus::Singular;
        }
        for s in both {
            match s {
                BoundStatus::Certified | BoundStatus::Singular => {}
                BoundStatus::Infeasible => return PoseStatus::Infeasible,
                BoundStatus::NotConverged(_) => return PoseStatus::NotConverged,
            }
        }
        if held {
            PoseStatus::CertifiedForEnergyState
        } else {
            PoseStatus::Certified
        }
    }
}

impl std::fmt::Display for MarginStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MarginStatus::ClosuresUnreachable => f.write_str("closures_unreachable"),
            MarginStatus::NothingToClose => f.write_str("nothing_to_close"),
            MarginStatus::Solver(s) => s.fmt(f),
            MarginStatus::Unverified(s) => write!(f, "unverified_{s}"),
        }
    }
}

impl std::fmt::Display for EnergyStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EnergyStatus::AssemblesRigidly => f.write_str("assembles_rigidly"),
            EnergyStatus::ClosuresUnreachable => f.write_str("closures_unreachable"),
            EnergyStatus::Solver(s) => s.fmt(f),
        }
    }
}

impl std::fmt::Display for PoseStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

macro_rules! serialize_as_text {
    ($($t:ty),*) => {$(
        impl Serialize for $t {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.collect_str(self)
            }
        }
    )*};
}
serialize_as_text!(MarginStatus, EnergyStatus, PoseStatus);
