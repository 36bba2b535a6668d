#![doc = include_str!("../README.md")]

pub mod error;
pub mod model;
pub mod problem;

pub use error::{Error, Result};
