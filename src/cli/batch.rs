//! `paratol batch`: the designs checked against their requirements into one folder,
//! with a progress bar over designs and poses and the ranked summary at the end.

use std::io::IsTerminal;
use std::path::PathBuf;

use paratol::batch::{
    design_inputs_in, ranked, run_batch, BatchOptions, BatchReport, BatchVerdict, DesignRow,
    Progress, Shard,
};

use super::{Outcome, Sources};

pub struct Args {
    pub designs: Vec<PathBuf>,
    pub variants: Option<PathBuf>,
    pub out: Option<PathBuf>,
    pub sources: Sources,
    pub jobs: Option<usize>,
    pub shard: Option<String>,
    pub resume: bool,
    pub plots: bool,
    pub quiet: bool,
    pub population: paratol::model::PopulationOverride,
}

/// Designs the ranked summary lists before "… N more".
const SHOWN: usize = 20;

/// The bar over every pose of the designs to compute; `designs k/n` in its message.
struct Bar {
    bar: Option<indicatif::ProgressBar>,
    /// On a non-terminal stderr (a log, a CI job): a line every few seconds.
    lines: Option<super::progress::Lines>,
    total: std::sync::atomic::AtomicUsize,
    done: std::sync::atomic::AtomicUsize,
}

impl Bar {
    fn new(quiet: bool) -> Bar {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = indicatif::ProgressBar::new(0);
            let style = indicatif::ProgressStyle::with_template(
                "{msg} [{bar:30}] {pos}/{len} poses, {per_sec}, {eta} left",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
            bar.set_style(style.progress_chars("=> "));
            bar
        });
        let terminal = std::io::stderr().is_terminal();
        let lines = (!quiet && !terminal).then(|| super::progress::Lines::new(0, "batch".into()));
        Bar {
            bar,
            lines,
            total: 0.into(),
            done: 0.into(),
        }
    }

    fn message(&self) {
        use std::sync::atomic::Ordering::SeqCst;
        if let Some(b) = &self.bar {
            let (d, t) = (self.done.load(SeqCst), self.total.load(SeqCst));
            b.set_message(format!("designs {d}/{t}"));
        }
    }
}

impl Progress for Bar {
    fn begin(&self, designs: usize, poses: u64) {
        self.total
            .store(designs, std::sync::atomic::Ordering::SeqCst);
        if let Some(b) = &self.bar {
            b.set_length(poses);
        }
        if let Some(l) = &self.lines {
            l.set_total(poses);
        }
        self.message();
    }

    fn pose(&self) {
        if let Some(b) = &self.bar {
            b.inc(1);
        }
        if let Some(l) = &self.lines {
            l.inc();
        }
    }

    fn design(&self, _row: &DesignRow, computed: bool) {
        if computed {
            self.done.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
            self.message();
        }
    }

    fn stopped(&self) -> bool {
        super::interrupt::checkpoint("").is_err()
    }
}

pub fn run(args: Args) -> Outcome {
    // Usage errors before any work: the shard, the designs' names, the table.
    let shard = args.shard.as_deref().map(str::parse::<Shard>).transpose()?;
    let whole = shard.unwrap_or(Shard::WHOLE);
    let mut inputs = design_inputs_in(&args.designs, args.variants.as_deref(), whole)?;
    paratol::batch::apply_request(
        &mut inputs,
        &paratol::batch::input::Request {
            population: args.population,
            sets: super::analyze::studies(args.sources).sets(),
        },
    );
    if inputs.is_empty() {
        anyhow::bail!("no designs: give tolerance files, or --variants TABLE.csv");
    }
    let out = args.out.unwrap_or_else(|| PathBuf::from("out/batch"));
    let options = BatchOptions {
        studies: super::analyze::studies(args.sources),
        jobs: super::worker_threads(args.jobs),
        shard,
        resume: args.resume,
        plots: args.plots,
    };
    let bar = Bar::new(args.quiet);
    // SIGINT / SIGTERM are held for the whole run and stop it between poses: the designs
    // in flight are dropped by their own workers (never a folder removed under a commit),
    // the finished ones stay for --resume, and the binary exits 130 / 143.
    let hold = super::interrupt::guarded(|| Ok(()), |_| Vec::new())?;
    hold.start_writing();
    let outcome = run_batch(&inputs, &options, &out, &bar);
    if let Some(b) = &bar.bar {
        b.finish_and_clear();
    }
    if let Some(l) = &bar.lines {
        l.finish();
    }
    super::interrupt::checkpoint(&format!(
        "{} holds the designs finished so far; --resume goes on from there",
        out.display()
    ))?;
    drop(hold);
    let outcome = outcome?;
    for note in &outcome.notes {
        eprintln!("note: {note}");
    }
    if !args.quiet {
        out!("{}", ranked::render(&outcome.report, SHOWN).trim_end());
        let (computed, reused) = outcome.assemblies;
        let resumed = outcome.timings.iter().filter(|t| !t.computed).count();
        out!(
            "grid assemblies: {computed} computed, {reused} shared; {resumed} designs resumed \
             → {}",
            out.display()
        );
    }
    verdict(&outcome.report, &out)
}

/// Exit 0 when every design is ok, 1 when some fail or are not certified, 2 (an error)
/// when some had input errors.
pub fn verdict(report: &BatchReport, out: &std::path::Path) -> Outcome {
    match report.verdict() {
        BatchVerdict::AllOk => Ok(true),
        BatchVerdict::SomeFailed => Ok(false),
        BatchVerdict::InputErrors => anyhow::bail!(
            "{} of {} designs had input errors; their rows in {} say why",
            report.input_error,
            report.designs,
            out.join("batch.csv").display()
        ),
    }
}
