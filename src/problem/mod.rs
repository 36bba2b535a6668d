//! The analyses as plain conic-problem values (Clarabel's convention), built
//! from the linear model and never solved here.

pub mod conic;

pub use conic::{Cone, ConicProblem, Csc, NormProblem};
