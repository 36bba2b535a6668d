#![doc = include_str!("../README.md")]

pub use paratol_core::analysis;
pub mod batch;
pub mod contributors;
pub use paratol_core::error;
pub use paratol_core::graph;
pub use paratol_core::init;
pub use paratol_core::kin;
pub use paratol_core::linear;
pub use paratol_core::model;
pub use paratol_core::population;
pub use paratol_core::pose;
pub use paratol_core::problem;
pub mod report;
pub use paratol_core::solve;
pub use paratol_core::sweep;

pub use error::{Error, Result};
