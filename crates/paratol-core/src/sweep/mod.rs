//! The workspace sweep: the analyses at every assembled pose of the grid, spread over
//! threads, and the tolerance-scale study. The analyses themselves are in
//! [`crate::pose`] (and `paratol_core::analysis` on a `Robot`), the nominal assembly in
//! [`crate::kin`]; their old paths here are re-exported.

pub mod at;
pub mod run;
pub mod study;
pub mod study_modes;

pub use crate::kin::grid;
pub use crate::kin::grid::{Grid, GridPose};
pub use crate::kin::poses::{assemble_at, assemble_grid, assemble_initial, initial_q};
pub use crate::pose::parts as pose;
pub use crate::pose::parts::{
    analyse_pose, assembly_margin, elastic_state, ElasticState, ErrorBound, Margin, PoseAnalysis,
    PoseSettings, Timings,
};
pub use crate::pose::{status, wrench};
pub use run::{
    sweep, sweep_assembled, sweep_on, sweep_with, worker_pool, Parts, PoseRecord, SweepResult,
};
pub use status::{EnergyStatus, MarginStatus, PoseStatus};
