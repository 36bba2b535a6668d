//! The values `contributions` returns: per figure where it occurs and how it came out,
//! per group its contribution to each figure.

use serde::Serialize;

use crate::model::GroupKind;
use crate::problem::ErrorPart;

/// The figures a group contributes to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Figure {
    /// Max orientation error UB, rad.
    Orientation,
    /// Max position error UB, m.
    Position,
    /// Max assembly margin t* (dimensionless).
    AssemblyMargin,
}

impl Figure {
    pub const ALL: [Figure; 3] = [
        Figure::Orientation,
        Figure::Position,
        Figure::AssemblyMargin,
    ];

    /// `orientation`, `position`, `assembly_margin` (the names of `TopContributor`).
    pub fn name(self) -> &'static str {
        match self {
            Figure::Orientation => "orientation",
            Figure::Position => "position",
            Figure::AssemblyMargin => "assembly_margin",
        }
    }

    pub(super) fn part(self) -> Option<ErrorPart> {
        match self {
            Figure::Orientation => Some(ErrorPart::Orientation),
            Figure::Position => Some(ErrorPart::Position),
            Figure::AssemblyMargin => None,
        }
    }
}

/// Whether a figure's contributions were computed.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "outcome", content = "why")]
pub enum FigureOutcome {
    /// Every group's contribution computed.
    Computed,
    /// The figure is zero (t* = 0, or an error bound within its gap of 0): every
    /// contribution is 0.
    Zero,
    /// No reachable pose gives the figure.
    NoPose,
    /// The worst pose's bound is not certified: its maximiser is not known well enough.
    NotCertified(String),
    /// The figure is +∞ (t* = ∞ or a singular pose): no derivative.
    Infinite,
    /// A re-solve at a scaled tolerance failed.
    Failed(String),
}

/// One figure: its value, where it occurs, and how its contributions came out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FigureSensitivity {
    pub figure: Figure,
    /// F: the certified UB (errors) or t* at the worst pose.
    pub value: Option<f64>,
    /// Index of the worst pose in the sweep's records.
    pub pose: Option<usize>,
    /// Its grid coordinates (results.csv names, SI).
    pub at: Vec<(String, f64)>,
    /// û, the worst direction (base axes; errors only).
    pub direction: Option<[f64; 3]>,
    /// With several end effectors, the frame whose error is the figure's maximum (the
    /// one differentiated); absent for one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_effector: Option<String>,
    /// Its index in `Model::platforms` (0 for one frame).
    #[serde(skip)]
    pub effector: usize,
    /// The value differentiated at s = 1: h(û) (≈ F within the gap) or t*.
    pub support: Option<f64>,
    /// Σ of the contributions (Euler: = `support` for errors when every tolerance is in a
    /// group, 0 for t*).
    pub sum: Option<f64>,
    pub outcome: FigureOutcome,
}

/// One group's contribution to one figure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Contribution {
    /// s ∂F/∂s (central difference), in the figure's unit.
    pub value: f64,
    /// value / F (0 when F = 0).
    pub share: f64,
    /// The one-sided differences (F(1) − F(1 − ε))/ε and (F(1 + ε) − F(1))/ε: equal to
    /// `value` where F is smooth in the group, apart at a kink.
    pub backward: f64,
    pub forward: f64,
    /// The part of `value` that comes from the group's clearances (the rest, `value −
    /// from_clearances`, from its geometric errors): for a group with both, from a
    /// second central difference with its clearances only scaled (derivatives add).
    pub from_clearances: f64,
}

impl Contribution {
    /// The contribution of a group without tolerances.
    pub const ZERO: Contribution = Contribution {
        value: 0.0,
        share: 0.0,
        backward: 0.0,
        forward: 0.0,
        from_clearances: 0.0,
    };
}

/// One group's contributions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupContribution {
    pub group: String,
    pub kind: GroupKind,
    pub members: Vec<String>,
    /// False for a group without clearance or geometric error (stiffness only): its
    /// contributions are 0 by definition.
    pub has_tolerances: bool,
    /// Whether the group gives any clearance.
    pub clearances: bool,
    pub orientation: Option<Contribution>,
    pub position: Option<Contribution>,
    pub assembly_margin: Option<Contribution>,
}

impl GroupContribution {
    pub fn of(&self, f: Figure) -> Option<&Contribution> {
        match f {
            Figure::Orientation => self.orientation.as_ref(),
            Figure::Position => self.position.as_ref(),
            Figure::AssemblyMargin => self.assembly_margin.as_ref(),
        }
    }

    pub(super) fn set(&mut self, f: Figure, c: Option<Contribution>) {
        match f {
            Figure::Orientation => self.orientation = c,
            Figure::Position => self.position = c,
            Figure::AssemblyMargin => self.assembly_margin = c,
        }
    }
}

/// The contributions of one design and source set (the rows of `contributors.csv`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Contributions {
    /// `all` or `clearances`.
    pub sources: String,
    /// ε of the central differences.
    pub step: f64,
    /// In [`Figure::ALL`] order.
    pub figures: Vec<FigureSensitivity>,
    /// In the model's group order.
    pub groups: Vec<GroupContribution>,
    /// SOCPs solved for the contributions.
    pub socps: usize,
}

impl Contributions {
    pub fn figure(&self, f: Figure) -> &FigureSensitivity {
        &self.figures[Figure::ALL.iter().position(|&x| x == f).unwrap_or(0)]
    }
}
