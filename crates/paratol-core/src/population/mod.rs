//! Populations of robots built to a tolerance file: N robots drawn from the geometric
//! error bounds, each analysed as a single robot, and the statistics over them — the
//! fraction that assembles per pose and everywhere (the yield), quantiles of the
//! figures, and the yield against a uniform scale of the geometric tolerances
//! (docs/population.md). Which figures are proofs and which are statistics: each
//! draw's certified bounds are proofs about that robot; fractions and quantiles are
//! estimates with their 95 % intervals.

pub mod curve;
pub mod draw;
pub mod energy_bounds;
pub mod exact;
pub mod gauge;
pub mod margin_bounds;
pub mod pose;
pub mod refine;
pub mod robots;
pub mod run;
pub mod stats;
pub mod study;
pub mod summary;
pub mod verdicts;
