//! Batch checking of robot designs: many tolerance files or variant-table rows, one
//! verdict row each, shards for a cluster, resumable.

pub mod record;

pub use record::{
    BatchReport, DesignRow, DesignStatus, RequirementVerdict, TopContributor, WorstPose,
};
