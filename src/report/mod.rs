//! Outputs: CSV rows, JSON summaries, pictures.
pub mod atomic;
pub mod batch_report;
pub mod check;
pub mod contributors_chart;
pub mod csv_cell;
pub mod error_report;
pub mod frames;
pub mod init;
pub mod plot;
pub mod population;
pub mod population_plots;
pub mod results;
pub mod results_effectors;
pub mod results_worst;
pub mod study_files;
pub mod study_plots;
pub mod worst_plots;
pub mod worst_robot;

pub use atomic::write_atomic;
