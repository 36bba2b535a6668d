//! The tolerance file ("sidecar") as written: serde types for docs/design.md §1.1,
//! values already in SI (units are checked while parsing), names not yet
//! resolved against the robot. [`super::load`](fn@super::load) turns it into a [`super::Model`].
//!
//! Keys of the Extended-URDF sidecars are aliases: `closed_loop` + `type`
//! (`3d` = point, `6d` = weld) for `closures`, `name_mot` for `actuated`;
//! their `joint_name` + `joint_type` override URDF joint types (`ext_joints`).

use serde::Deserialize;

pub mod limits;
pub(super) mod specs;
pub mod values;

use super::units::Quantity;
use limits::LimitSpec;
use values::{self as v, Ordered};

pub use specs::{
    check_spd, AxiClearance, AxiStiffness, ClearanceSpec, GeomErrorSpec, GridSpec, StiffnessSpec,
};

/// The whole file. Every key is optional.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SidecarFile {
    /// URDF path, relative to the sidecar's folder.
    pub robot: Option<String>,
    pub base: Option<String>,
    /// One frame, a pattern, or a list of frames and patterns (several end effectors).
    pub platform: Option<v::NameList>,
    #[serde(default)]
    pub closures: Vec<ClosureSpec>,
    /// Extended-URDF form: pairs of frame names.
    #[serde(default)]
    pub closed_loop: Vec<(String, String)>,
    /// Extended-URDF form: one type per `closed_loop` pair.
    #[serde(default, rename = "type")]
    pub closed_loop_type: Vec<ClosureType>,
    /// Pair every `closing_<name>_1` frame with `closing_<name>_2` (onshape-to-robot,
    /// placo), closing them with this type.
    pub closing_frames: Option<ClosureType>,
    #[serde(default, alias = "name_mot")]
    pub actuated: Vec<String>,
    /// Extended-URDF joint overrides: URDF joint names, one `joint_type` each.
    #[serde(default)]
    pub joint_name: Vec<String>,
    /// `SPHERICAL`, `FIXED` or `UJOINT_<a><b>` (a ≠ b in X, Y, Z), one per `joint_name`.
    #[serde(default)]
    pub joint_type: Vec<String>,
    #[serde(default)]
    pub joints: Ordered<String, JointSpec>,
    #[serde(default)]
    pub links: Ordered<String, LinkSpec>,
    pub geometric_errors: Option<GeomSettings>,
    pub workspace: Option<WorkspaceSpec>,
    pub branch_and_bound: Option<GapsSpec>,
    pub requirements: Option<RequirementsSpec>,
    pub closure_tolerance: Option<ClosureToleranceSpec>,
}

/// `closure_tolerance: {length: 1 um, angle: 1 urad}`; a missing key keeps its default.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClosureToleranceSpec {
    #[serde(default, deserialize_with = "v::opt_nonneg_length")]
    pub length: Option<f64>,
    #[serde(default, deserialize_with = "v::opt_nonneg_angle")]
    pub angle: Option<f64>,
}

/// `weld` (alias `6d`), `point` (alias `3d`), `revolute` or `prismatic`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ClosureType {
    #[default]
    #[serde(alias = "6d", alias = "6D")]
    Weld,
    #[serde(alias = "3d", alias = "3D")]
    Point,
    /// Shared point and axis (a pin cut open).
    Revolute,
    /// Shared orientation and axis line (a slider cut open).
    Prismatic,
}

/// One entry of `closures`; `a` may be a pattern (see `load::patterns`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClosureSpec {
    /// Required unless `gazebo` is given.
    #[serde(default)]
    pub a: String,
    #[serde(default)]
    pub b: String,
    /// An SDF joint of the URDF's `<gazebo>` blocks (a name or a pattern) that gives `a`,
    /// `b`, `type`, the offsets, `axis` and `name` (see `model::gazebo`).
    pub gazebo: Option<String>,
    #[serde(default, rename = "type")]
    pub kind: ClosureType,
    pub offset_a: Option<OffsetSpec>,
    pub offset_b: Option<OffsetSpec>,
    pub name: Option<String>,
    /// Revolute / prismatic: the shared axis in frame `a` (a direction, any length > 0).
    pub axis: Option<[f64; 3]>,
    /// The cut joint's own play, in the cut frame (frame `a` turned so z is the axis).
    pub clearance: Option<ClearanceSpec>,
}

/// A placement offset: translation then roll-pitch-yaw (URDF convention).
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OffsetSpec {
    #[serde(default, deserialize_with = "v::lengths3")]
    pub xyz: [f64; 3],
    #[serde(default, deserialize_with = "v::angles3")]
    pub rpy: [f64; 3],
}

/// What `joints:` says about one joint or pattern.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    pub clearance: Option<ClearanceSpec>,
    pub compliant: Option<bool>,
    pub stiffness: Option<StiffnessSpec>,
    pub geometric_error: Option<GeomErrorSpec>,
}

/// What `links:` says about one link or pattern: a beam or an explicit stiffness.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    pub beam: Option<BeamSpec>,
    /// 6 × 6 in the tip frame, rotation first.
    pub stiffness: Option<StiffnessSpec>,
    /// The child joint whose origin is the segment's tip.
    pub to: Option<String>,
}

/// A circular Euler–Bernoulli beam (SI after parsing).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamSpec {
    #[serde(deserialize_with = "v::pos_length")]
    pub radius: f64,
    #[serde(deserialize_with = "v::pos_pressure")]
    pub young: f64,
    #[serde(deserialize_with = "v::nonneg_number")]
    pub poisson: f64,
    #[serde(default, deserialize_with = "v::opt_pos_length")]
    pub length: Option<f64>,
    /// Also accepted here; same meaning as the link-level `to`.
    pub to: Option<String>,
}

/// `geometric_errors: {seed: N, mode: single|worst|draws, draws: N, distribution: uniform|normal}`.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeomSettings {
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub mode: super::GeomMode,
    /// How many robots `mode: draws` analyses (at least 1).
    #[serde(default, deserialize_with = "v::opt_positive_count")]
    pub draws: Option<usize>,
    #[serde(default)]
    pub distribution: super::Distribution,
    /// How many of the drawn robots are also analysed in full (error bounds, stress).
    #[serde(default, deserialize_with = "v::opt_positive_count")]
    pub error_draws: Option<usize>,
}

/// A platform coordinate key of `workspace.prescribe`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CoordKey {
    X,
    Y,
    Z,
    Roll,
    Pitch,
    Yaw,
}

/// `workspace:`; values keep their units until the kind is known.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorkspaceSpec {
    pub prescribe: Option<Ordered<CoordKey, GridSpec>>,
    pub actuators: Option<Ordered<String, GridSpec>>,
    #[serde(default)]
    pub initial: Ordered<String, Quantity>,
}

/// `branch_and_bound:`.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GapsSpec {
    #[serde(default, deserialize_with = "v::opt_pos_angle")]
    pub orientation_gap: Option<f64>,
    #[serde(default, deserialize_with = "v::opt_pos_length")]
    pub position_gap: Option<f64>,
}

/// `requirements:`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RequirementsSpec {
    /// `everywhere` (= 1), `every_robot` or a fraction in (0, 1].
    #[serde(default, deserialize_with = "super::sidecar::specs::assemble")]
    pub assemble: Option<super::sidecar::specs::AssembleSpec>,
    /// A limit, or `{limit, quantile}` for a population (docs/population.md).
    #[serde(default, deserialize_with = "super::sidecar::limits::length_limit")]
    pub max_position_error: Option<LimitSpec>,
    #[serde(default, deserialize_with = "super::sidecar::limits::angle_limit")]
    pub max_orientation_error: Option<LimitSpec>,
    #[serde(default, deserialize_with = "super::sidecar::limits::energy_limit")]
    pub max_energy: Option<LimitSpec>,
    /// The fraction of a population's robots that must meet the other requirements.
    #[serde(
        default,
        rename = "yield",
        deserialize_with = "super::sidecar::limits::yield_fraction"
    )]
    pub yield_fraction: Option<f64>,
}
