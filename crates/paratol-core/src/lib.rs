//! The core of paratol: the URDF + tolerance-file model, the kinematics, the linear error
//! model, the conic problems and their solvers, the three analyses at a pose, the sweep
//! over the workspace, the population statistics and the inference of a starter tolerance
//! file. No command-line, terminal or plotting crate: the `paratol` crate (reports,
//! batches, the binary) and the Python module are front ends over it, and `paratol`
//! re-exports every module here under the same path. The layers and their order are in
//! docs/design.md §8 (checked by .ci/layers).

pub mod analysis;
pub mod error;
pub mod graph;
pub mod init;
pub mod kin;
pub mod linear;
pub mod model;
pub mod population;
pub mod pose;
pub mod problem;
pub mod solve;
pub mod sweep;

pub use error::{Error, Result};
