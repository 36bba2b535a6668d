//! The workspace sweep: grid, warm-started assembly, the analyses at every pose.

pub mod grid;
pub mod pose;
pub mod run;
pub mod status;
pub mod study;
pub mod wrench;

pub use grid::{Grid, GridPose};
pub use pose::{
    analyse_pose, assembly_margin, elastic_state, ElasticState, ErrorBound, Margin, PoseAnalysis,
    PoseSettings, Timings,
};
pub use run::{
    assemble_at, assemble_grid, assemble_initial, initial_q, sweep, sweep_assembled, PoseRecord,
    SweepResult,
};
pub use status::{EnergyStatus, MarginStatus, PoseStatus};
