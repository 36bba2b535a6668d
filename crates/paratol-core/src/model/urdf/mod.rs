//! The URDF as text: what `urdf-rs` does not read or check, each with the line of the
//! element it concerns (the tree itself is built in `model::tree`).

pub(super) mod checks;
pub mod extra;
pub(super) mod lines;
pub(super) mod parse_errors;
pub mod xml;
