#![doc = include_str!("../README.md")]

pub mod analysis;
pub mod batch;
pub mod contributors;
pub mod error;
pub mod graph;
pub mod init;
pub mod kin;
pub mod linear;
pub mod model;
pub mod population;
pub mod pose;
pub mod problem;
pub mod report;
pub mod solve;
pub mod sweep;

pub use error::{Error, Result};
