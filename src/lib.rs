#![doc = include_str!("../README.md")]

pub mod error;
pub mod kin;
pub mod linear;
pub mod model;
pub mod problem;
pub mod report;
pub mod solve;

pub use error::{Error, Result};
