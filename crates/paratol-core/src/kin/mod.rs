//! Kinematics: screws and their transport, forward kinematics, Jacobians,
//! the assembly solve (one pose, the initial pose, the workspace grid) and the mobility
//! analysis.

pub mod assemble;
pub mod coupling;
pub mod fk;
pub mod grid;
pub mod jacobian;
pub mod mobility;
pub mod numeric_zero;
pub mod poses;
pub mod screw;
pub mod sources;
pub mod start;

pub use assemble::{assemble, Assembly, AssemblyOptions, Prescribed};
pub use fk::{forward_kinematics, forward_kinematics_perturbed, Data, Perturbation};
pub use grid::{Grid, GridPose};
pub use mobility::{mobility, Mobility};
pub use poses::{assemble_at, assemble_grid, assemble_initial, initial_q};
