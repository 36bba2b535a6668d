//! Command-line definitions (clap) and the commands. Raw arguments are turned
//! into validated values before any work starts; the library does the work.

/// `println!` that ends the program quietly when stdout is closed (`paratol … | head`).
macro_rules! out {
    ($($t:tt)*) => {
        $crate::cli::output::print_line(format_args!($($t)*))
    };
}

pub mod analyze;
pub mod batch;
pub mod check;
pub mod coords;
pub mod draws_shard;
pub mod export;
pub mod graph;
pub mod init;
pub mod interrupt;
pub mod merge;
pub mod output;
pub mod population;
pub mod progress;
pub mod report;
pub mod study;

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

/// Tolerance analysis of parallel robots: will it assemble, how hard must it be
/// forced together, and how far can the platform end up from where it should be.
#[derive(Debug, Parser)]
#[command(name = "paratol", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Sources of error an analysis takes into account.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Sources {
    /// Geometric errors, clearances, link flexibility and joint elasticity.
    All,
    /// Clearances only (geometric errors and elastic deformations zero).
    Clearances,
    /// Both studies, the clearance-only one in the `clearances/` subfolder.
    Both,
}

/// `--geometric-errors`: how the bounded geometric errors are read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GeomModeArg {
    /// One robot drawn from the bounds with the seed (the paper's figure).
    Single,
    /// The worst case over every robot the bounds allow, certified.
    Worst,
    /// Statistics over a population of robots drawn from the bounds.
    Draws,
}

/// How the geometric-error bounds are read, over the tolerance file's `geometric_errors:`.
#[derive(Debug, Clone, Copy, Default, clap::Args)]
pub struct PopulationArgs {
    /// Override the file's `geometric_errors: {mode}`.
    #[arg(long = "geometric-errors", value_enum, value_name = "MODE")]
    pub geometric_errors: Option<GeomModeArg>,
    /// Analyse N robots drawn from the bounds (implies `--geometric-errors draws`).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=paratol::model::sidecar::values::MAX_COUNT as u64))]
    pub draws: Option<u64>,
    /// Override the file's `geometric_errors: {seed}` (the single draw's and the population's).
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
}

impl PopulationArgs {
    /// The library's form of these flags.
    pub fn overrides(&self) -> paratol::model::PopulationOverride {
        use paratol::model::GeomMode;
        paratol::model::PopulationOverride {
            mode: self.geometric_errors.map(|m| match m {
                GeomModeArg::Single => GeomMode::Single,
                GeomModeArg::Worst => GeomMode::Worst,
                GeomModeArg::Draws => GeomMode::Draws,
            }),
            draws: self.draws.map(|n| n as usize),
            seed: self.seed,
        }
    }
}

/// The problem `export` prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ProblemKind {
    Assembly,
    Energy,
    Orientation,
    Position,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Structure, assembled initial pose and mobility of a robot.
    Check {
        sidecar: PathBuf,
        /// URDF to use instead of the tolerance file's `robot:`.
        #[arg(long)]
        robot: Option<PathBuf>,
        /// Print the JSON object of docs/design.md §7 instead of the summary.
        #[arg(long)]
        json: bool,
        /// Print the poses of the platform and of the closure frames at the initial
        /// pose; with names (links, joints or closures, separated by commas or spaces),
        /// only those.
        #[arg(long, num_args = 0.., value_delimiter = ',', value_name = "NAMES")]
        frames: Option<Vec<String>>,
    },
    /// A starter tolerance file for a URDF: closures, platform, actuators, templates.
    Init {
        urdf: PathBuf,
        /// Where to write it (default: the URDF's path with `.yaml`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace an existing file.
        #[arg(long)]
        force: bool,
        /// Close frames A and B (link or joint names) that do not meet at q = 0, e.g.
        /// `--close rod_tip~platform_ball`; repeat for several (the file lists near misses).
        #[arg(long, value_name = "A~B")]
        close: Vec<String>,
    },
    /// The kinematic tree, its legs and closures.
    Graph {
        sidecar: PathBuf,
        #[arg(long)]
        robot: Option<PathBuf>,
        /// Graphviz text, closures as dashed edges.
        #[arg(long)]
        dot: bool,
    },
    /// The three analyses over the workspace grid (or at one pose with --at).
    Analyze {
        sidecar: PathBuf,
        #[arg(long)]
        robot: Option<PathBuf>,
        /// Output folder (default out/<sidecar stem>).
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long, value_enum, default_value = "all")]
        sources: Sources,
        /// One pose, e.g. `x=-100mm,z=-500mm`: print a full report.
        #[arg(long)]
        at: Option<String>,
        /// Worker threads (default: all cores).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Draw the pictures (the default).
        #[arg(long, overrides_with = "no_plots")]
        plots: bool,
        /// Do not draw the pictures.
        #[arg(long, overrides_with = "plots")]
        no_plots: bool,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        #[command(flatten)]
        population: PopulationArgs,
        /// With `--draws` (mode draws): also analyse the first N robots in full — the
        /// certified error bounds and the link stress (default 0: assembly and energy only).
        #[arg(long, value_name = "N")]
        error_draws: Option<usize>,
        /// With `--draws` (mode draws): only the robots i (0-based) with i mod N = K − 1,
        /// into a shard folder; join the N folders with `paratol merge`.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
    },
    /// The tolerance study: the largest uniform scale of the geometric errors at which
    /// the robot assembles everywhere, and the clearance scale that meets an accuracy
    /// target (exact by homogeneity of the linear model, then checked by re-running).
    Study {
        sidecar: PathBuf,
        #[arg(long)]
        robot: Option<PathBuf>,
        /// Output folder for study.json (default out/<sidecar stem>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Position accuracy target, e.g. `20um` (default: the tolerance file's
        /// `requirements: max_position_error`).
        #[arg(long)]
        accuracy: Option<String>,
        /// Worker threads (default: all cores).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        #[command(flatten)]
        population: PopulationArgs,
    },
    /// Check many designs against their requirements: one row each in DIR/batch.csv and
    /// batch.json, one folder each as `analyze` writes it. Exit 0 when every design is ok,
    /// 1 when some fail a requirement or are not certified, 2 when some had input errors.
    Batch {
        /// Tolerance files, one design each (the folder of each is named by its stem); the
        /// base file of a variant table without a `base` column.
        designs: Vec<PathBuf>,
        /// A variant table: one design per row.
        #[arg(long, value_name = "TABLE.csv")]
        variants: Option<PathBuf>,
        /// Output folder (default out/batch).
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long, value_enum, default_value = "all")]
        sources: Sources,
        // `--jobs`, the old spelling, is a hidden alias: one spelling shown across commands.
        /// Worker threads (default: all cores).
        #[arg(long, value_name = "N", alias = "jobs")]
        threads: Option<usize>,
        /// Only the designs i (0-based, batch order) with i mod N = K − 1, e.g. `2/8`.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Skip designs whose folder holds a complete set with the same input hash.
        #[arg(long)]
        resume: bool,
        /// Draw each design's pictures (default: the tables and the contributor chart only).
        #[arg(long, overrides_with = "no_plots")]
        plots: bool,
        /// Do not draw the pictures (the default).
        #[arg(long, overrides_with = "plots")]
        no_plots: bool,
        /// No progress bar, no summary.
        #[arg(long)]
        quiet: bool,
        #[command(flatten)]
        population: PopulationArgs,
    },
    /// Join the folders of `batch --shard K/N` runs into one batch.csv / batch.json, or
    /// those of `analyze --draws N --shard K/N` into the population's files.
    Merge {
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
        /// No summary.
        #[arg(long)]
        quiet: bool,
    },
    /// One pose's conic problem as JSON (Clarabel's convention) on stdout.
    Export {
        sidecar: PathBuf,
        #[arg(long)]
        robot: Option<PathBuf>,
        /// The pose (workspace coordinates); without it, the initial pose.
        #[arg(long)]
        at: Option<String>,
        #[arg(long, value_enum)]
        problem: ProblemKind,
        /// With several end effectors, the frame whose orientation / position problem is
        /// printed.
        #[arg(long)]
        effector: Option<String>,
        #[arg(long, value_enum, default_value = "all")]
        sources: Sources,
    },
}

/// Exit status of a command that ran: 0 success, 1 a check or requirement failed.
pub type Outcome = anyhow::Result<bool>;

pub fn run(cli: Cli) -> Outcome {
    // SIGINT / SIGTERM end every command with 130 / 143, never halfway through a write.
    interrupt::install();
    match cli.command {
        Command::Check {
            sidecar,
            robot,
            json,
            frames,
        } => check::run(&sidecar, robot.as_deref(), json, frames.as_deref()),
        Command::Init {
            urdf,
            out,
            force,
            close,
        } => init::run(&urdf, out.as_deref(), force, &close),
        Command::Graph {
            sidecar,
            robot,
            dot,
        } => graph::run(&sidecar, robot.as_deref(), dot),
        Command::Analyze {
            sidecar,
            robot,
            out,
            sources,
            at,
            threads,
            plots: _,
            no_plots,
            quiet,
            population,
            error_draws,
            shard,
        } => analyze::run(analyze::Args {
            sidecar,
            robot,
            out,
            sources,
            at,
            threads,
            plots: !no_plots,
            quiet,
            population: population.overrides(),
            error_draws,
            shard,
        }),
        Command::Study {
            sidecar,
            robot,
            out,
            accuracy,
            threads,
            population,
        } => study::run(study::Args {
            sidecar,
            robot,
            out,
            accuracy,
            threads,
            population: population.overrides(),
        }),
        Command::Batch {
            designs,
            variants,
            out,
            sources,
            threads,
            shard,
            resume,
            plots,
            no_plots: _,
            quiet,
            population,
        } => batch::run(batch::Args {
            designs,
            variants,
            out,
            sources,
            jobs: threads,
            shard,
            resume,
            plots,
            quiet,
            population: population.overrides(),
        }),
        Command::Merge { shards, out, quiet } => merge::run(&shards, &out, quiet),
        Command::Export {
            sidecar,
            robot,
            at,
            problem,
            effector,
            sources,
        } => {
            let pose = export::Request {
                at: at.as_deref(),
                effector: effector.as_deref(),
            };
            export::run(&sidecar, robot.as_deref(), pose, problem, sources)
        }
    }
}

/// Load the model, with the path in the error chain.
pub fn load(
    sidecar: &std::path::Path,
    robot: Option<&std::path::Path>,
) -> anyhow::Result<paratol::model::Model> {
    Ok(paratol::model::load(sidecar, robot)?)
}

/// The model of a command that reports the platform's error: `load` plus the check that
/// the tolerance file names a platform.
pub fn load_with_platform(
    sidecar: &std::path::Path,
    robot: Option<&std::path::Path>,
) -> anyhow::Result<paratol::model::Model> {
    let model = load(sidecar, robot)?;
    if model.platform.is_none() {
        anyhow::bail!(
            "{}: no `platform:` in the tolerance file; add the frame whose pose error is reported",
            sidecar.display()
        );
    }
    Ok(model)
}

/// The sidecar's file stem (`robot` when it has none) and the output folder: `out`, or
/// out/<stem> by default.
pub fn output_folder(
    sidecar: &std::path::Path,
    out: Option<&std::path::Path>,
) -> (String, std::path::PathBuf) {
    let stem = sidecar
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "robot".into());
    let folder = out.map_or_else(
        || std::path::Path::new("out").join(&stem),
        |o| o.to_path_buf(),
    );
    (stem, folder)
}

/// `--threads`, or every core.
pub fn worker_threads(threads: Option<usize>) -> usize {
    threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}
