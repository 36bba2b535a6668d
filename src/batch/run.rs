//! The batch engine: the shard's designs, those a resume can take from their (verified)
//! folders, the others run by a few design workers on one pool of `--jobs` threads (a
//! bounded number of designs in flight, so memory stays bounded), then batch.csv,
//! batch.json and timings.csv, all into the staged set that then replaces the output
//! folder whole. Nothing written depends on the order designs finish in.

use std::collections::HashSet;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use super::design::{run_design, Context, Done};
use super::files::{timings_csv, write_report, Timing};
use super::geometry::AssemblyCache;
use super::input::DesignInput;
use super::record::{BatchReport, DesignRow, ShardInfo};
use super::shard::{batch_id, input_hash, Shard};
use super::verify::verified_row;
use crate::error::{Error, Result};
use crate::report::atomic::fs::{self, Kind};
use crate::report::atomic::set::{Layout, OutputSet, Staging};
use crate::report::atomic::stage::{link_tree, Staged};
use crate::report::study_files::Studies;

/// How a batch runs.
#[derive(Debug, Clone)]
pub struct BatchOptions {
    pub studies: Studies,
    /// Worker threads (at least one).
    pub jobs: usize,
    pub shard: Option<Shard>,
    pub resume: bool,
    /// Draw each design's pictures (needs the `plots` feature: an error without it).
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
///
/// The new set is built in `.DIR.next` beside `out` and replaces `out` in one step at the
/// end ([`OutputSet`], [`Layout::Batch`]): at every instant `out` holds one complete set,
/// the old or the new. A run that stops leaves `out` as it was and its finished designs
/// in `.DIR.next`, where `--resume` finds them.
pub fn run_batch(
    inputs: &[DesignInput],
    options: &BatchOptions,
    out: &Path,
    progress: &dyn Progress,
) -> Result<BatchOutcome> {
    if inputs.is_empty() {
        return Err(Error::Usage("no designs to check".into()));
    }
    if options.plots && !cfg!(feature = "plots") {
        return Err(Error::Usage(
            "pictures asked for, but paratol was built without its `plots` feature".into(),
        ));
    }
    super::input::check_names(inputs)?;
    let shard = options.shard.unwrap_or(Shard::WHOLE);
    // Only the shard's designs are hashed: the others are never looked at here.
    let hashes: Vec<String> = inputs
        .iter()
        .enumerate()
        .map(|(i, d)| {
            if shard.holds(i) {
                input_hash(d, options.studies, options.plots)
            } else {
                String::new()
            }
        })
        .collect();
    let staging = Staging::Kept {
        resume: options.resume,
    };
    let set = OutputSet::begin_as(out, Layout::Batch, staging)?;
    let selected: Vec<usize> = (0..inputs.len()).filter(|&i| shard.holds(i)).collect();
    let mut rows: Vec<Option<DesignRow>> = vec![None; inputs.len()];
    let mut timings: Vec<Option<Timing>> = vec![None; inputs.len()];
    let mut todo = Vec::new();
    let found = on_workers(&selected, options.jobs, |i| {
        resumed(&inputs[i], &hashes[i], options, &set)
    });
    for (i, found) in selected.iter().copied().zip(found) {
        match found {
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
    let done = compute(inputs, &hashes, &todo, options, &set, &cache, progress)?;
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
        batch_id: batch_id(inputs, options.studies, options.plots),
    });
    let rows: Vec<DesignRow> = rows.into_iter().flatten().collect();
    let timings: Vec<Timing> = timings.into_iter().flatten().collect();
    let report = BatchReport::new(options.studies.names(), rows, shard_info);
    let names: HashSet<&str> = report.rows.iter().map(|r| r.design.as_str()).collect();
    prune(set.root(), &names);
    let root = set.root();
    write_report(root, &report).map_err(|e| set.explain(e))?;
    let timings_text = timings_csv(&timings)?;
    crate::report::write_atomic(&root.join("timings.csv"), timings_text.as_bytes())
        .map_err(|e| set.explain(e))?;
    set.commit()?;
    Ok(BatchOutcome {
        report,
        timings,
        notes,
        assemblies: cache.counts(),
    })
}

/// `f` of every item, on `jobs` threads (each design's verification reads and hashes
/// its own folder only), in the items' order.
fn on_workers<T: Send>(
    items: &[usize],
    jobs: usize,
    f: impl Fn(usize) -> Option<T> + Sync,
) -> Vec<Option<T>> {
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<(usize, Option<T>)>> = Mutex::new(Vec::with_capacity(items.len()));
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1).min(items.len()) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                let Some(&i) = items.get(k) else { break };
                let r = f(i);
                out.lock().unwrap_or_else(|p| p.into_inner()).push((k, r));
            });
        }
    });
    let mut out = out.into_inner().unwrap_or_else(|p| p.into_inner());
    out.sort_by_key(|(k, _)| *k);
    out.into_iter().map(|(_, r)| r).collect()
}

/// Remove from the staged set every design folder not of this batch (left by an
/// interrupted run of another batch) and every stray temporary entry: one pass.
fn prune(root: &Path, names: &HashSet<&str>) {
    let Ok(list) = std::fs::read_dir(root) else {
        return;
    };
    for e in list.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let batch_file = crate::report::atomic::set::BATCH_FILES.contains(&name.as_str());
        let design = names.contains(name.as_str()) && fs::kind(&e.path()) == Kind::Dir;
        if !batch_file && !design {
            crate::report::atomic::set::remove_stale(&e.path());
        }
    }
}

/// With `--resume`, the row of a design whose folder (staged by an interrupted run, or in
/// the old set) is verified complete for its hash ([`super::verify`]), now in the staged
/// set; None when it must be computed.
fn resumed(
    input: &DesignInput,
    hash: &str,
    options: &BatchOptions,
    set: &OutputSet,
) -> Option<(DesignRow, Timing)> {
    if !options.resume {
        return None;
    }
    let staged = set.root().join(&input.name);
    let row = match fs::kind(&staged) {
        Kind::Dir => verified_row(&staged, Some(hash), options.studies).ok(),
        _ => None,
    };
    let row = row.or_else(|| from_old_set(input, hash, options, set))?;
    let timing = Timing {
        design: input.name.clone(),
        elapsed_s: 0.0,
        socps: 0,
        computed: false,
    };
    Some((refreshed(row, input), timing))
}

/// The design's folder of the old set linked into the staged set, if it verifies there
/// (checked after linking, so a file changed meanwhile is not taken).
fn from_old_set(
    input: &DesignInput,
    hash: &str,
    options: &BatchOptions,
    set: &OutputSet,
) -> Option<DesignRow> {
    let old = set.target().join(&input.name);
    if fs::kind(&old) != Kind::Dir {
        return None;
    }
    let shown = set.shown().join(&input.name);
    let staged = Staged::begin(set.root(), &input.name, shown.clone()).ok()?;
    link_tree(&old, staged.root(), &shown).ok()?;
    let row = verified_row(staged.root(), Some(hash), options.studies).ok()?;
    staged.commit().ok()?;
    Some(row)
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
    let n = input.model().as_ref().map_or(0, |m| {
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
    set: &OutputSet,
    cache: &AssemblyCache,
    progress: &dyn Progress,
) -> Result<Vec<(usize, Done)>> {
    let pool = crate::sweep::run::worker_pool(options.jobs)?;
    let tick = || progress.pose();
    let stop = || progress.stopped();
    let solved = crate::analysis::cache::new_cache();
    let cx = Context {
        out: set.root(),
        shown: set.shown(),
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
