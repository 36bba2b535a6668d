//! The robot as the analyses see it: the URDF tree plus everything the
//! tolerance file says about it, resolved to indices and SI values.
//! Built once by [`load`](fn@load) and never changed; configuration-dependent
//! quantities live in `kin::Data`.

pub mod beam;
pub mod couplings;
pub mod design;
pub mod digest;
mod duplicate_closure;
pub mod ext_joints;
mod extends;
pub mod gazebo;
pub mod grid_size;
pub mod groups;
pub mod load;
mod merged;
pub mod placements;
pub mod population;
pub mod rng;
mod scale;
pub mod sidecar;
pub mod text_input;
pub mod tree;
pub mod units;
pub mod urdf;
mod var_path;
mod variants;
mod yaml;

use std::path::PathBuf;

use nalgebra::{Isometry3, Matrix6, Rotation3, Vector6};

pub use groups::{scaled, scaled_tolerances, GroupKind, ToleranceGroup};
pub use load::limits::{extent, EXTENTS};
pub use load::{load, load_from_str};
pub use population::{Distribution, GeomBounds, GeomMode, PopulationOverride, PopulationSpec};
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
    /// The origins coincide and the frames share an axis (a pin cut open): 5 rows.
    Revolute,
    /// The frames keep their orientation and share an axis line (a slider cut open): 5 rows.
    Prismatic,
    /// A URDF `<mimic>`: q_follower = multiplier · q_leader + offset, 1 row (see
    /// [`Coupling`]); frame `a` is the follower's child at its origin, `b` the leader's.
    Coupling,
}

impl ClosureKind {
    /// The name the tolerance file uses for the kind (`type:`).
    pub fn name(self) -> &'static str {
        match self {
            ClosureKind::Weld => "weld",
            ClosureKind::Point => "point",
            ClosureKind::Revolute => "revolute",
            ClosureKind::Prismatic => "prismatic",
            ClosureKind::Coupling => "mimic",
        }
    }

    /// Rows of the closure equation: 6, 3, 5 or 5 — the angular rows, then the linear ones.
    pub fn rows(self) -> usize {
        self.angular_rows() + self.linear_rows()
    }

    /// Rotation rows: all 3 (weld, prismatic), the 2 across the axis (revolute), none
    /// (point); a coupling's one row counts as an angle (a slide's is divided by L).
    pub fn angular_rows(self) -> usize {
        match self {
            ClosureKind::Weld | ClosureKind::Prismatic => 3,
            ClosureKind::Revolute => 2,
            ClosureKind::Point => 0,
            ClosureKind::Coupling => 1,
        }
    }

    /// Translation rows: all 3, or the 2 across the axis (prismatic), none (coupling).
    pub fn linear_rows(self) -> usize {
        match self {
            ClosureKind::Prismatic => 2,
            ClosureKind::Coupling => 0,
            _ => 3,
        }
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
    /// The shared axis of a revolute or prismatic cut, a unit vector in frame `a`
    /// (and, once assembled, the same in frame `b`); +z unless the file says.
    pub axis: nalgebra::Unit<nalgebra::Vector3<f64>>,
    /// The joints a `Coupling` ties (None for the other kinds).
    pub coupling: Option<Coupling>,
}

/// A `<mimic>` coupling as a constraint of the model: q_f − multiplier · q_l − offset = 0,
/// its one row divided by `scale` (1 for a rotation, the characteristic length L for a
/// slide, so the row is an angle). To first order it is δq_f − multiplier · δq_l = 0, where
/// δq of a joint is the rotation (or slide) of its child about (along) its axis against
/// its parent: the passive motion, plus the axial play and elasticity of the joint, so a
/// leader's actuator play drives the follower too (docs/tolerance-file.md, `<mimic>`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupling {
    /// Joint indices.
    pub follower: usize,
    pub leader: usize,
    pub multiplier: f64,
    /// rad or m.
    pub offset: f64,
    /// The joints slide (prismatic) rather than turn.
    pub slide: bool,
    /// 1 for turning joints, L for slides.
    pub scale: f64,
}

impl Closure {
    /// Two unit vectors across the axis, base axes, for frame `a` at `t_0_a`.
    pub fn across(&self, t_0_a: &Isometry3<f64>) -> [nalgebra::Vector3<f64>; 2] {
        let r = t_0_a.rotation * align_z(&self.axis);
        [r * nalgebra::Vector3::x(), r * nalgebra::Vector3::y()]
    }

    /// The rows × 6 selection S of the closure: its rows are S · [δθ; δp] of the
    /// relative displacement of `a` against `b` (base axes at o_a). Identity for a
    /// weld, [0 I] for a point; a revolute keeps the rotation across the axis and
    /// the translation, a prismatic the rotation and the translation across it,
    /// row i = [(u_i × d)ᵀ, u_iᵀ] with d = o_a − o_b the slide along the axis
    /// (u_i turns with frame a).
    pub fn selection(
        &self,
        t_0_a: &Isometry3<f64>,
        o_b: &nalgebra::Vector3<f64>,
    ) -> nalgebra::DMatrix<f64> {
        let mut s = nalgebra::DMatrix::zeros(self.kind.rows(), 6);
        if let Some(c) = &self.coupling {
            // The follower's axis (frame `a` is its child at its origin): rotation or slide.
            let z = t_0_a.rotation * self.axis.into_inner() / c.scale;
            let at = if c.slide { 3 } else { 0 };
            s.view_mut((0, at), (1, 3)).copy_from(&z.transpose());
            return s;
        }
        let [u1, u2] = self.across(t_0_a);
        let ang = self.kind.angular_rows();
        match ang {
            3 => s.view_mut((0, 0), (3, 3)).fill_with_identity(),
            2 => {
                s.view_mut((0, 0), (1, 3)).copy_from(&u1.transpose());
                s.view_mut((1, 0), (1, 3)).copy_from(&u2.transpose());
            }
            _ => {}
        }
        if self.kind.linear_rows() == 3 {
            s.view_mut((ang, 3), (3, 3)).fill_with_identity();
        } else {
            let d = t_0_a.translation.vector - o_b;
            for (i, u) in [u1, u2].iter().enumerate() {
                s.view_mut((ang + i, 0), (1, 3))
                    .copy_from(&u.cross(&d).transpose());
                s.view_mut((ang + i, 3), (1, 3)).copy_from(&u.transpose());
            }
        }
        s
    }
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
    /// ‖(RX,RY)‖ ≤ radial_rotation, |RZ| ≤ axial_rotation, and a ball of translations
    /// ‖(TX,TY,TZ)‖ ≤ radius (m): a ball-in-socket clearance, the same in any frame.
    Ball {
        radial_rotation: f64,
        axial_rotation: f64,
        radius: f64,
    },
}

impl Clearance {
    /// The set scaled by `s` about its centre (every bound times `s`).
    pub fn scaled(self, s: f64) -> Clearance {
        match self {
            Clearance::Axisymmetric {
                radial_rotation,
                axial_rotation,
                radial_translation,
                axial_translation,
            } => Clearance::Axisymmetric {
                radial_rotation: s * radial_rotation,
                axial_rotation: s * axial_rotation,
                radial_translation: s * radial_translation,
                axial_translation: s * axial_translation,
            },
            Clearance::Box(b) => Clearance::Box(b.map(|v| s * v)),
            Clearance::Ball {
                radial_rotation,
                axial_rotation,
                radius,
            } => Clearance::Ball {
                radial_rotation: s * radial_rotation,
                axial_rotation: s * axial_rotation,
                radius: s * radius,
            },
        }
    }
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
    /// `assemble: every_robot`: every robot of the geometric-error box assembles at every
    /// reachable pose (mode `worst`; docs/tolerance-file.md).
    pub every_robot: bool,
    pub max_position_error: Option<f64>,
    pub max_orientation_error: Option<f64>,
    pub max_energy: Option<f64>,
    /// The quantile each of the three limits above applies to over a population (None:
    /// every robot), see docs/population.md.
    pub quantiles: LimitQuantiles,
    /// `yield:` — the fraction of a population's robots that must meet the other
    /// requirements (met when the lower end of its 95 % interval reaches it).
    pub yield_fraction: Option<f64>,
}

/// The quantile levels of the error and energy limits of [`Requirements`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LimitQuantiles {
    pub position: Option<f64>,
    pub orientation: Option<f64>,
    pub energy: Option<f64>,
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
    /// The frame whose pose error is reported (required by analyze/export): the first
    /// end effector of `platform:` (docs/tolerance-file.md, "Several end effectors").
    pub platform: Option<Frame>,
    /// The end effectors after the first, in file order (a list or pattern in
    /// `platform:`); empty for a robot with one platform frame.
    pub extra_platforms: Vec<Frame>,
    pub closures: Vec<Closure>,
    pub roles: Vec<JointRole>,
    /// Clearance sets in the aligned joint frame.
    pub clearance: Vec<Option<Clearance>>,
    /// Joint elasticity, 6 × 6 in the aligned joint frame (z on the axis).
    pub joint_stiffness: Vec<Option<Matrix6<f64>>>,
    /// Geometric error screw in the URDF joint frame, before the joint's motion: the
    /// fixed `value:`, or the single seeded draw of the bounds.
    pub geometric_error: Vec<Option<Vector6<f64>>>,
    /// The bounds a file gave (`min`, `max`), where it gave them; `geometric_error` holds
    /// the single draw there. Same frame and indexing as `geometric_error`.
    pub geometric_bounds: Vec<Option<GeomBounds>>,
    /// How the bounds are read: one draw, the whole box, or a population.
    pub population: PopulationSpec,
    pub beams: Vec<Option<Beam>>,
    /// The tolerance groups of the file: `joints:` entries, `links:` entries, then
    /// closure clearances, each in file order (see [`groups`]).
    pub groups: Vec<ToleranceGroup>,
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
            extra_platforms: Vec::new(),
            closures: Vec::new(),
            roles,
            clearance: vec![None; nj],
            joint_stiffness: vec![None; nj],
            geometric_error: vec![None; nj],
            geometric_bounds: vec![None; nj],
            population: PopulationSpec::default(),
            beams: vec![None; nl],
            groups: Vec::new(),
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
    /// Every end effector: `platform` then `extra_platforms` (empty without a platform).
    pub fn platforms(&self) -> Vec<&Frame> {
        self.platform.iter().chain(&self.extra_platforms).collect()
    }

    /// The same model with end effector `k` (an index of [`Model::platforms`]) as its only
    /// platform: what a single-frame file naming that frame loads to.
    pub fn with_platform(&self, k: usize) -> Model {
        let mut m = self.clone();
        let frame = self.platforms()[k].clone();
        m.platform = Some(frame);
        m.extra_platforms.clear();
        m
    }

    pub fn link_frame(&self, link: usize) -> Frame {
        Frame {
            name: self.tree.links[link].name.clone(),
            link,
            offset: Isometry3::identity(),
        }
    }
}
