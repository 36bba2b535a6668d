//! Batch checking of robot designs: many tolerance files or variant-table rows, one
//! verdict row each, shards for a cluster, resumable.
//!
//! [`run_batch`] takes the designs ([`design_inputs`]: design files, `extends:` merged,
//! then the variant table's rows) and writes into `DIR`:
//!
//! - `batch.csv` and `batch.json` ([`BatchReport`]): one [`DesignRow`] per design, in
//!   batch order. Deterministic: the same designs give the same bytes whether run at once,
//!   as shards joined by [`merge()`], or resumed; no wall-clock figure is in them.
//! - `timings.csv`: wall time and SOCPs per design (not deterministic; not compared).
//! - `DIR/<design>/`, written as one atomic set ([`crate::report::atomic::OutputSet`]):
//!   `results.csv` and `summary.json` as `analyze` writes them (`clearances/` for
//!   `--sources both`), the pictures with `--plots`, `contributors.csv`, `row.json` (the
//!   row, read back by `--resume` and `merge`) and `input_hash`. A design with an input
//!   error gets a folder holding only its row and hash, so no earlier results survive
//!   beside its error.
//!
//! Designs with the same geometry (see [`geometry`]) share the nominal grid assembly;
//! each design's poses run on one pool of `--jobs` threads shared by a few designs in
//! flight. Nothing written depends on the order designs finish in, on `--jobs`, or on
//! the shard. A run stopped anywhere (a signal, a kill) leaves every design folder either
//! as it was or complete, and no batch.csv half written; hidden temporary folders it
//! leaves are removed when the next run writes that design.

pub mod design;
pub mod draws;
pub mod draws_merge;
pub mod files;
pub mod geometry;
pub mod input;
pub mod merge;
pub mod number;
pub mod population;
pub mod population_run;
pub mod ranked;
pub mod record;
pub mod report;
pub mod row;
pub mod run;
pub mod shard;
pub mod sweep;
pub mod top_contributor;
pub mod verify;

pub use input::{apply_request, design_inputs, design_inputs_in, DesignInput};
pub use merge::merge;
pub use record::{
    BatchReport, BatchVerdict, DesignRow, DesignStatus, RequirementVerdict, ShardInfo,
    TopContributor, WorstPose,
};
pub use run::{run_batch, BatchOptions, BatchOutcome, Progress, Silent};
pub use shard::Shard;
