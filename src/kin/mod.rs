//! Kinematics: screws and their transport, forward kinematics, Jacobians,
//! the assembly solve and the mobility analysis.

pub mod assemble;
pub mod fk;
pub mod jacobian;
pub mod mobility;
pub mod numeric_zero;
pub mod screw;
pub mod start;

pub use assemble::{assemble, Assembly, AssemblyOptions, Prescribed};
pub use fk::{forward_kinematics, forward_kinematics_perturbed, Data, Perturbation};
pub use mobility::{mobility, Mobility};
