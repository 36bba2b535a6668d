//! The batch engine: the shard's designs, those a resume can take from their folders,
//! the others run by a few design workers on one pool of `--jobs` threads (a bounded
//! number of designs in flight, so memory stays bounded), then batch.csv, batch.json
//! and timings.csv. Nothing written depends on the order designs finish in.

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use super::design::{run_design, Context, Done};
use super::files::{complete_row, timings_csv, write_report, Timing};
use super::geometry::AssemblyCache;
use super::input::DesignInput;
use super::record::{BatchReport, DesignRow, ShardInfo};
use super::shard::{batch_id, input_hash, Shard};
use crate::error::{Error, Result};
use crate::report::study_files::Studies;

/// How a batch runs.
#[derive(Debug, Clone)]
pub struct BatchOptions {
    pub studies: Studies,
    /// Worker threads (at least one).
    pub jobs: usize,
    pub shard: Option<Shard>,
    pub resume: bool,
    pub plots: bool,
}

/// What a front end shows while a batch runs (all calls may come from several threads).
pub trait Progress: Sync {
    /// Before the work: designs to compute and poses to analyse over all of them.
    fn begin(&self, _designs: usize, _poses: u64) {}
    fn pose(&self) {}
    /// A design finished (computed, or taken from its folder by `--resume`).
    fn design(&self, _row: &DesignRow, _computed: bool) {}
    /// True once the run should stop (a signal): the poses in progress finish, the
    /// designs in flight are dropped (their temporary folders removed, their folders left
    /// as they were), the finished ones stay, nothing else is written, and
    /// [`run_batch`] returns the error [`STOPPED`].
    fn stopped(&self) -> bool {
        false
    }
}

/// The message of a run stopped by [`Progress::stopped`].
pub const STOPPED: &str =
    "stopped before the end; the finished designs are kept (--resume goes on)";

/// No progress shown.
pub struct Silent;
impl Progress for Silent {}

/// A finished batch: the report written, and what only the terminal shows.
#[derive(Debug)]
pub struct BatchOutcome {
    pub report: BatchReport,
    pub timings: Vec<Timing>,
    /// Remarks (pictures that could not be drawn), one per line.
    pub notes: Vec<String>,
    /// Grid assemblies computed and reused from another design of the same geometry.
    pub assemblies: (usize, usize),
}

/// Memory the shared grid assemblies may take (an IRSbot-2 grid of 561 poses: ~0.3 MB).
pub const ASSEMBLY_CACHE_BYTES: usize = 64 << 20;

/// Run the batch of `inputs` (all designs, in batch order) into `out`.
pub fn run_batch(
    inputs: &[DesignInput],
    options: &BatchOptions,
    out: &Path,
    progress: &dyn Progress,
) -> Result<BatchOutcome> {
    if inputs.is_empty() {
        return Err(Error::Usage("no designs to check".into()));
    }
    super::input::check_names(inputs)?;
    let hashes: Vec<String> = inputs
        .iter()
        .map(|d| input_hash(d, options.studies))
        .collect();
    let shard = options.shard.unwrap_or(Shard::WHOLE);
    std::fs::create_dir_all(out).map_err(|reason| Error::Write {
        path: out.to_path_buf(),
        reason,
    })?;
    let (_lock, _) = crate::report::atomic::set::lock_folder(out)?;
    let selected: Vec<usize> = (0..inputs.len()).filter(|&i| shard.holds(i)).collect();
    let mut rows: Vec<Option<DesignRow>> = vec![None; inputs.len()];
    let mut timings: Vec<Option<Timing>> = vec![None; inputs.len()];
    let mut todo = Vec::new();
    for &i in &selected {
        match resumed(&inputs[i], &hashes[i], options, out) {
            Some((row, timing)) => {
                progress.design(&row, false);
                rows[i] = Some(row);
                timings[i] = Some(timing);
            }
            None => todo.push(i),
        }
    }
    let poses = todo
        .iter()
        .map(|&i| poses_of(&inputs[i], options.studies))
        .sum();
    progress.begin(todo.len(), poses);
    let cache = AssemblyCache::new(ASSEMBLY_CACHE_BYTES);
    let done = compute(inputs, &hashes, &todo, options, out, &cache, progress)?;
    let mut notes = Vec::new();
    for (i, d) in done {
        notes.extend(d.notes);
        rows[i] = Some(d.row);
        timings[i] = Some(d.timing);
    }
    let shard_info = options.shard.map(|s| ShardInfo {
        k: s.k,
        n: s.n,
        designs_total: inputs.len(),
        batch_id: batch_id(inputs, &hashes, options.studies),
    });
    let rows: Vec<DesignRow> = rows.into_iter().flatten().collect();
    let timings: Vec<Timing> = timings.into_iter().flatten().collect();
    let report = BatchReport::new(options.studies.names(), rows, shard_info);
    write_report(out, &report)?;
    crate::report::write_atomic(&out.join("timings.csv"), timings_csv(&timings)?.as_bytes())?;
    Ok(BatchOutcome {
        report,
        timings,
        notes,
        assemblies: cache.counts(),
    })
}

/// With `--resume`, the row of a design whose folder is complete for its hash (and its
/// timing line); None when it must be computed.
fn resumed(
    input: &DesignInput,
    hash: &str,
    options: &BatchOptions,
    out: &Path,
) -> Option<(DesignRow, Timing)> {
    if !options.resume {
        return None;
    }
    let row = complete_row(&out.join(&input.name), hash, options.studies, options.plots)?;
    let timing = Timing {
        design: input.name.clone(),
        elapsed_s: 0.0,
        socps: 0,
        computed: false,
    };
    Some((refreshed(row, input), timing))
}

/// A row read back from its folder, named as the batch names the design now (the hash
/// covers the results, not the spelling of the file on the command line).
fn refreshed(mut row: DesignRow, input: &DesignInput) -> DesignRow {
    row.design = input.name.clone();
    row.file = input.file.clone();
    row.variant_row = input.variant_row;
    row
}

/// Poses a design's studies analyse (0 when it did not load).
fn poses_of(input: &DesignInput, studies: Studies) -> u64 {
    let n = input.model.as_ref().map_or(0, |m| {
        crate::sweep::grid::pose_count(&m.workspace.axes).unwrap_or(0)
    });
    (n * studies.sets().len()) as u64
}

/// Run the designs `todo` on min(jobs, designs) workers sharing one pool. The first
/// output error stops the workers after their current design and is returned.
fn compute(
    inputs: &[DesignInput],
    hashes: &[String],
    todo: &[usize],
    options: &BatchOptions,
    out: &Path,
    cache: &AssemblyCache,
    progress: &dyn Progress,
) -> Result<Vec<(usize, Done)>> {
    let pool = crate::sweep::run::worker_pool(options.jobs)?;
    let tick = || progress.pose();
    let stop = || progress.stopped();
    let solved = crate::analysis::cache::new_cache();
    let cx = Context {
        out,
        studies: options.studies,
        plots: options.plots,
        pool: &pool,
        cache,
        solved: &solved,
        tick: &tick,
        stop: &stop,
    };
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let results: Mutex<Vec<(usize, Result<Done>)>> = Mutex::new(Vec::new());
    let workers = options.jobs.max(1).min(todo.len());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                if k >= todo.len() || failed.load(Ordering::SeqCst) || stop() {
                    break;
                }
                let i = todo[k];
                let done = run_design(&cx, &inputs[i], &hashes[i]);
                match &done {
                    Ok(d) => progress.design(&d.row, true),
                    Err(_) => failed.store(true, Ordering::SeqCst),
                }
                results
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .push((i, done));
            });
        }
    });
    if stop() {
        return Err(Error::Usage(STOPPED.into()));
    }
    let mut results = results.into_inner().unwrap_or_else(|p| p.into_inner());
    results.sort_by_key(|(i, _)| *i);
    results
        .into_iter()
        .map(|(i, d)| d.map(|d| (i, d)))
        .collect()
}
