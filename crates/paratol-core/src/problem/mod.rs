//! The analyses as plain conic-problem values (Clarabel's convention), built
//! from the linear model and never solved here.

pub mod assembly;
mod build;
pub mod conic;
pub mod eliminate;
pub mod energy;
pub mod held;
pub mod max_error;
pub mod select;
pub mod worst;

pub use assembly::{assembly, AssemblyProblem};
pub use conic::{Cone, ConicProblem, Csc, NormProblem};
pub use energy::{energy, EnergyProblem};
pub use held::Held;
pub use max_error::{max_error, max_errors, ErrorPart, MaxErrorProblem};
pub use select::SourceSet;
