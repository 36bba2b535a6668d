//! The worst case over the geometric-error box (docs/tolerance-file.md, "The worst case
//! over the geometric-error box"): every bounded geometric-error component is a bounded
//! variable instead of a draw.
//!
//! - [`margin`]: t*_max, certified [LB, UB], and the worst robot (a vertex of the box);
//!   method in [`cones`], lower bounds in [`vertex`], one certified solve in [`gauge`].

pub mod cones;
pub mod gauge;
pub mod margin;
pub mod vertex;

pub use margin::{worst_margin, EveryRobot, WorstMargin, WorstStatus, MARGIN_GAP};

#[cfg(test)]
mod tests;
