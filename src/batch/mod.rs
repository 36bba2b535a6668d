//! Batch checking of robot designs: many tolerance files or variant-table rows, one
//! verdict row each, shards for a cluster, resumable.
//!
//! [`run_batch`] takes the designs ([`design_inputs`]) and writes `DIR/batch.csv`,
//! `DIR/batch.json` ([`BatchReport`]), `DIR/timings.csv` and one folder per design;
//! [`merge()`] joins shard folders; [`ranked::render`] is the summary the CLI prints.

pub mod design;
pub mod files;
pub mod geometry;
pub mod hash;
pub mod input;
pub mod merge;
pub mod number;
pub mod ranked;
pub mod record;
pub mod row;
pub mod run;
pub mod shard;
pub mod sweep;

pub use input::{design_inputs, DesignInput};
pub use merge::merge;
pub use record::{
    BatchReport, BatchVerdict, DesignRow, DesignStatus, RequirementVerdict, ShardInfo,
    TopContributor, WorstPose,
};
pub use run::{run_batch, BatchOptions, BatchOutcome, Progress, Silent};
pub use shard::Shard;
