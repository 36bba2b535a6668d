//! Outputs: CSV rows, JSON summaries, pictures (the pictures with the `plots` feature).
pub mod atomic;
pub mod check;
pub mod check_assembly;
pub mod csv_cell;
pub mod error_report;
pub mod file_names;
pub mod frames;
#[cfg(feature = "plots")]
pub mod plot;
pub mod population;
#[cfg(feature = "plots")]
pub mod population_plots;
pub mod results;
pub mod results_effectors;
pub mod results_worst;
pub mod study_files;
#[cfg(feature = "plots")]
pub mod study_plots;
#[cfg(feature = "plots")]
pub mod worst_plots;
pub mod worst_robot;

pub use atomic::write_atomic;
