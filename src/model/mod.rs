//! The robot as the analyses see it: the URDF tree plus everything the
//! tolerance file says about it, resolved to indices and SI values.
//! Built once by [`load`] and never changed; configuration-dependent
//! quantities live in [`crate::kin::Data`].

pub mod beam;
pub mod load;
mod load_closures;
mod load_joints;
mod load_links;
mod load_match;
mod load_workspace;
pub mod rng;
mod scale;
pub mod sidecar;
mod sidecar_specs;
pub mod sidecar_values;
pub mod tree;
pub mod units;

use std::path::PathBuf;

use nalgebra::{Isometry3, Matrix6, Rotation3, Vector6};

pub use load::{load, load_from_str};
pub use tree::{Joint, JointKind, Link, Tree};

/// A frame rigidly attached to a link: `T_0_frame = T_0_link · offset`.
#[derive(Debug, Clone)]
pub struct Frame {
    /// The name the tolerance file used (a link or a joint name).
    pub name: String,
    pub link: usize,
    pub offset: Isometry3<f64>,
}

/// How a closure constrains its two frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClosureKind {
    /// All six components coincide (alias `6d`).
    Weld,
    /// Only the origins coincide (alias `3d`): a spherical joint.
    Point,
}

impl ClosureKind {
    /// Rows of the closure equation: 6 or 3.
    pub fn rows(self) -> usize {
        match self {
            ClosureKind::Weld => 6,
            ClosureKind::Point => 3,
        }
    }

    /// First component of a [rotation; translation] screw that the closure keeps:
    /// 0 for a weld, 3 (the translation) for a point closure.
    pub fn first_row(self) -> usize {
        6 - self.rows()
    }
}

/// Two frames that coincide once the robot is assembled.
#[derive(Debug, Clone)]
pub struct Closure {
    /// `a~b`, or the name given in the tolerance file.
    pub name: String,
    pub a: Frame,
    pub b: Frame,
    pub kind: ClosureKind,
}

/// What a moving joint does in the error model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointRole {
    /// Held by its actuator: first-order motion zero.
    Actuated,
    /// Free first-order motion δq along its axis.
    Passive,
    /// A flexure: no free motion, only elasticity.
    Compliant,
    /// A URDF fixed joint.
    Fixed,
}

/// A clearance set in the joint's aligned frame (origin at the joint origin,
/// z along the joint axis; for a fixed joint, the URDF joint frame).
/// Screw order rotation first: [RX RY RZ TX TY TZ].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Clearance {
    /// ‖(RX,RY)‖ ≤ radial_rotation, |RZ| ≤ axial_rotation,
    /// ‖(TX,TY)‖ ≤ radial_translation, |TZ| ≤ axial_translation (rad, m).
    Axisymmetric {
        radial_rotation: f64,
        axial_rotation: f64,
        radial_translation: f64,
        axial_translation: f64,
    },
    /// |component i| ≤ bound i.
    Box([f64; 6]),
}

/// A flexible link segment modelled as a circular Euler–Bernoulli cantilever
/// (VJM): clamped at the link frame origin, its tip at the origin of joint `to`.
#[derive(Debug, Clone)]
pub struct Beam {
    /// Child joint whose origin is the beam tip.
    pub to: usize,
    pub length: f64,
    /// Tip frame in the link frame: origin at the tip, x along the beam.
    pub tip: Isometry3<f64>,
    /// 6 × 6 stiffness in the tip frame, rotation first (N·m/rad, N/m, N).
    pub stiffness: Matrix6<f64>,
    /// Section data for the stress estimate, when given as a beam (m, Pa, –).
    pub section: Option<Section>,
}

/// Circular section and material of a beam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    pub radius: f64,
    pub young: f64,
    pub poisson: f64,
}

/// A platform coordinate in the base frame that a workspace may prescribe.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlatformCoord {
    X,
    Y,
    Z,
    Roll,
    Pitch,
    Yaw,
}

impl PlatformCoord {
    pub const ALL: [PlatformCoord; 6] = [
        PlatformCoord::X,
        PlatformCoord::Y,
        PlatformCoord::Z,
        PlatformCoord::Roll,
        PlatformCoord::Pitch,
        PlatformCoord::Yaw,
    ];
    pub fn name(self) -> &'static str {
        match self {
            PlatformCoord::X => "x",
            PlatformCoord::Y => "y",
            PlatformCoord::Z => "z",
            PlatformCoord::Roll => "roll",
            PlatformCoord::Pitch => "pitch",
            PlatformCoord::Yaw => "yaw",
        }
    }
    pub fn is_angle(self) -> bool {
        matches!(
            self,
            PlatformCoord::Roll | PlatformCoord::Pitch | PlatformCoord::Yaw
        )
    }
}

/// One grid axis: what is prescribed and its values (SI), in grid order.
#[derive(Debug, Clone, PartialEq)]
pub enum GridAxis {
    Platform(PlatformCoord, Vec<f64>),
    /// An actuated joint (index into `tree.joints`).
    Actuator(usize, Vec<f64>),
}

/// The workspace to sweep. The grid is the Cartesian product of the axes,
/// the first axis outermost.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    pub axes: Vec<GridAxis>,
    /// Initial joint values (joint index, value) selecting the assembly mode.
    pub initial: Vec<(usize, f64)>,
}

/// Branch-and-bound gaps: certified UB − LB (rad, m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gaps {
    pub orientation: f64,
    pub position: f64,
}

impl Default for Gaps {
    /// The paper's 1e-6 rad and 1e-3 mm.
    fn default() -> Self {
        Gaps {
            orientation: 1e-6,
            position: 1e-6,
        }
    }
}

/// Optional batch-check requirements.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Requirements {
    /// Fraction of the reachable grid that must assemble (1.0 = everywhere).
    pub assemble_fraction: Option<f64>,
    pub max_position_error: Option<f64>,
    pub max_orientation_error: Option<f64>,
    pub max_energy: Option<f64>,
}

/// Where the model's inputs came from.
#[derive(Debug, Clone, Default)]
pub struct Sources {
    pub sidecar: PathBuf,
    pub urdf: PathBuf,
}

/// The whole model. Per-joint vectors are indexed like `tree.joints`,
/// per-link vectors like `tree.links`.
#[derive(Debug, Clone)]
pub struct Model {
    pub tree: Tree,
    /// The base link (the URDF root unless the file says otherwise).
    pub base: usize,
    /// The frame whose pose error is reported (required by analyze/export).
    pub platform: Option<Frame>,
    pub closures: Vec<Closure>,
    pub roles: Vec<JointRole>,
    /// Clearance sets in the aligned joint frame.
    pub clearance: Vec<Option<Clearance>>,
    /// Joint elasticity, 6 × 6 in the aligned joint frame (z on the axis).
    pub joint_stiffness: Vec<Option<Matrix6<f64>>>,
    /// Geometric error screw in the URDF joint frame, before the joint's motion.
    pub geometric_error: Vec<Option<Vector6<f64>>>,
    pub beams: Vec<Option<Beam>>,
    pub workspace: Workspace,
    pub gaps: Gaps,
    pub requirements: Requirements,
    /// Seed used to sample geometric errors given as bounds (recorded for reports).
    pub seed: Option<u64>,
    pub sources: Sources,
    /// Non-fatal remarks found while loading (printed by `check`).
    pub warnings: Vec<String>,
    /// Characteristic length L of the robot (m), see `kin::numeric_zero`.
    pub length: f64,
    /// How far apart closure frames may stay once assembled (CAD exports).
    pub closure_tolerance: ClosureTolerance,
}

/// `closure_tolerance:` — closures that meet to within it assemble; the mismatch left is
/// reported and enters the analyses as a measured geometric error at the cut.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosureTolerance {
    /// m.
    pub length: f64,
    /// rad.
    pub angle: f64,
}

impl ClosureTolerance {
    /// The default for a robot of characteristic length `l`: what CAD exports leave
    /// (mates solved to ~0.1 µm, six to nine printed digits): max(1 µm, 1e-6 L) for lengths
    /// and the angle that length makes over L, at least 1 µrad.
    pub fn default_for(l: f64) -> ClosureTolerance {
        let length = (1e-6 * l).max(1e-6);
        ClosureTolerance {
            length,
            angle: (length / l).max(1e-6),
        }
    }
}

impl Model {
    /// Rotation from the aligned joint frame (z on the axis) to the URDF joint frame.
    pub fn joint_alignment(&self, j: usize) -> Rotation3<f64> {
        align_z(&self.tree.joints[j].axis)
    }

    /// Actuated joint indices, in tree order.
    pub fn actuated(&self) -> Vec<usize> {
        self.joints_with(JointRole::Actuated)
    }

    pub fn joints_with(&self, role: JointRole) -> Vec<usize> {
        (0..self.tree.joints.len())
            .filter(|&j| self.roles[j] == role)
            .collect()
    }
}

/// A rotation taking +z to `axis` (the smallest one; identity for +z).
pub fn align_z(axis: &nalgebra::Unit<nalgebra::Vector3<f64>>) -> Rotation3<f64> {
    Rotation3::rotation_between(&nalgebra::Vector3::z(), axis).unwrap_or_else(|| {
        // axis = −z: turn half a revolution about x.
        Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), std::f64::consts::PI)
    })
}

impl Model {
    /// A model of `tree` with no closures, no platform and no tolerances:
    /// every moving joint passive. The loader starts from this.
    pub fn from_tree(tree: Tree) -> Model {
        let nj = tree.joints.len();
        let nl = tree.links.len();
        let roles = tree
            .joints
            .iter()
            .map(|j| {
                if j.kind.is_moving() {
                    JointRole::Passive
                } else {
                    JointRole::Fixed
                }
            })
            .collect();
        Model {
            tree,
            base: 0,
            platform: None,
            closures: Vec::new(),
            roles,
            clearance: vec![None; nj],
            joint_stiffness: vec![None; nj],
            geometric_error: vec![None; nj],
            beams: vec![None; nl],
            workspace: Workspace::default(),
            gaps: Gaps::default(),
            requirements: Requirements::default(),
            seed: None,
            sources: Sources::default(),
            warnings: Vec::new(),
            length: 1.0,
            closure_tolerance: ClosureTolerance::default_for(1.0),
        }
    }

    /// The frame of a link, identity offset.
    pub fn link_frame(&self, link: usize) -> Frame {
        Frame {
            name: self.tree.links[link].name.clone(),
            link,
            offset: Isometry3::identity(),
        }
    }
}
