//! `batch`: many designs checked against their requirements into one output folder
//! (replaced whole, as `paratol batch` does), the GIL released while it runs.

use std::path::PathBuf;

use pyo3::prelude::*;

use paratol::batch::{design_inputs_in, run_batch, BatchOptions, Shard, Silent};
use paratol::report::study_files::Studies;

use crate::errors::{to_py, usage};

/// `--sources` of a batch: `all`, `clearances` or `both`.
fn studies(py: Python<'_>, name: &str) -> PyResult<Studies> {
    match name {
        "all" => Ok(Studies::All),
        "clearances" => Ok(Studies::Clearances),
        "both" => Ok(Studies::Both),
        _ => Err(usage(
            py,
            format!("sources `{name}`: expected `all`, `clearances` or `both`"),
        )),
    }
}

/// How a batch runs (a dict with every key; python/paratol/__init__.py fills it).
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct BatchArgs {
    variants: Option<PathBuf>,
    sources: String,
    threads: Option<usize>,
    shard: Option<String>,
    resume: bool,
}

/// Run the batch of `designs` (tolerance files; with `variants`, the base of a variant
/// table) into `out`: batch.csv and batch.json as written there (text). A design with bad
/// input is a row with status `input_error`, not an exception.
#[pyfunction]
pub fn batch_csv(
    py: Python<'_>,
    designs: Vec<PathBuf>,
    out: PathBuf,
    args: BatchArgs,
) -> PyResult<(String, String)> {
    let studies = studies(py, &args.sources)?;
    let jobs = crate::robot::threads(py, args.threads)?;
    let shard = args
        .shard
        .as_deref()
        .map(str::parse::<Shard>)
        .transpose()
        .map_err(|e| to_py(py, e))?;
    let (variants, resume) = (args.variants, args.resume);
    py.allow_threads(|| {
        let whole = shard.unwrap_or(Shard::WHOLE);
        let mut inputs = design_inputs_in(&designs, variants.as_deref(), whole)?;
        let request = paratol::batch::input::Request {
            population: Default::default(),
            sets: studies.sets(),
        };
        paratol::batch::apply_request(&mut inputs, &request);
        let options = BatchOptions {
            studies,
            jobs,
            shard,
            resume,
            plots: false,
        };
        let outcome = run_batch(&inputs, &options, &out, &Silent)?;
        let csv = paratol::batch::files::batch_csv(&outcome.report)?;
        let json = serde_json::to_string(&outcome.report)
            .map_err(|e| paratol::Error::Usage(format!("batch.json: {e}")))?;
        Ok((csv, json))
    })
    .map_err(|e| to_py(py, e))
}
