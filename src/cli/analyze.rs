//! `paratol analyze`: the sweep (or one pose with --at), results.csv,
//! summary.json and the pictures.

use std::path::{Path, PathBuf};

use paratol::analysis::{sweep_assembled, PoseSettings, Robot};
use paratol::kin::assemble_grid;
use paratol::model::Model;
use paratol::problem::SourceSet;
use paratol::report::results;
use paratol::report::study_files::{met, write_tables, Studies};
use paratol::sweep::SweepResult;

use super::{coords::parse_at, Outcome, Sources};

pub struct Args {
    pub sidecar: PathBuf,
    pub robot: Option<PathBuf>,
    pub out: Option<PathBuf>,
    pub sources: Sources,
    pub at: Option<String>,
    pub threads: Option<usize>,
    pub plots: bool,
    pub quiet: bool,
    pub population: paratol::model::PopulationOverride,
    /// With `mode: draws`: the first N robots are also analysed in full (error bounds,
    /// stress).
    pub error_draws: Option<usize>,
    /// With `mode: draws`: `K/N`, one shard of the robots.
    pub shard: Option<String>,
}

/// The library's name for the `--sources` choice.
pub fn studies(s: Sources) -> Studies {
    match s {
        Sources::All => Studies::All,
        Sources::Clearances => Studies::Clearances,
        Sources::Both => Studies::Both,
    }
}

fn source_sets(s: Sources) -> Vec<SourceSet> {
    studies(s).sets()
}

/// Where one source set's files go: DIR, or DIR/clearances for the second study of `both`.
fn folder(out: &Path, sources: Sources, set: SourceSet) -> PathBuf {
    studies(sources).folder(out, set)
}

fn write_outputs(
    model: &Model,
    result: &SweepResult,
    set: SourceSet,
    dir: &Path,
) -> anyhow::Result<results::Summary> {
    Ok(write_tables(model, result, set, dir)?)
}

pub fn run(args: Args) -> Outcome {
    let mut model = super::load_with_platform(&args.sidecar, args.robot.as_deref())?;
    model.apply_population(&args.population);
    // Every mode runs here: `single` and `worst` through the sweep below, `draws` as a
    // population.
    let draws = model.population.mode == paratol::model::GeomMode::Draws;
    let robot = Robot::new(model);
    let model = &robot.model;
    paratol::analysis::worst::check_request(model, &source_sets(args.sources))?;
    let (stem, out) = super::output_folder(&args.sidecar, args.out.as_deref());
    if draws {
        return super::population::run(&robot, &args, &out);
    }
    if let Some(shard) = &args.shard {
        anyhow::bail!(
            "{}: --shard {shard} splits the robots of a population (geometric_errors mode \
             `draws`, or --draws N); to split designs, use `paratol batch --shard K/N`",
            args.sidecar.display()
        );
    }
    if let Some(at) = &args.at {
        return run_at(&robot, &args, at, &out);
    }
    // The whole set (tables, summaries, pictures) is written into a temporary folder
    // that replaces `out` at the end: a run stopped anywhere leaves the old set.
    let output = super::output::begin(&out)?;
    let threads = super::worker_threads(args.threads);
    let mut studies = Vec::new();
    // One warm-started assembly of the grid serves both source sets.
    let grid = paratol::kin::Grid::new(model)?;
    let assemblies = assemble_grid(model, &grid);
    for set in source_sets(args.sources) {
        let settings = PoseSettings::new(set);
        let bar = super::progress::Progress::new(
            grid.poses.len() as u64,
            args.quiet,
            format!("sources: {}", set.name()),
        );
        let tick = || bar.as_ref().map_or((), |b| b.inc());
        let result = sweep_assembled(&robot, &assemblies, &settings, threads, &tick)?;
        if let Some(b) = bar {
            b.finish();
        }
        studies.push((set, result));
    }
    output.start_writing();
    let mut summaries = Vec::new();
    for (set, result) in &studies {
        let dir = folder(output.root(), args.sources, *set);
        let written = write_outputs(model, result, *set, &dir);
        summaries.push((*set, written.map_err(|e| super::output::shown(&output, e))?));
        super::interrupt::checkpoint(&format!(
            "while writing; {} is left as it was",
            out.display()
        ))?;
    }
    let written = if args.plots {
        // A signal while drawing stops after the panel; the set's temporary folder is removed.
        let mut between = || {
            super::interrupt::checkpoint(
                "while drawing the pictures; the output folder is left as it was",
            )
            .map_err(anyhow::Error::from)
        };
        let pictures = paratol::report::study_plots::write_study(
            model,
            &studies,
            output.root(),
            &stem,
            &mut between,
        )
        .map_err(|e| super::output::shown(&output, e))?;
        if let Some(note) = pictures.note {
            eprintln!("note: {note}");
        }
        pictures.written
    } else {
        Vec::new()
    };
    let written: Vec<PathBuf> = written.iter().map(|p| output.final_path(p)).collect();
    super::output::commit(output, &out)?;
    if !args.quiet {
        for (set, s) in &summaries {
            print_summary(s, &folder(&out, args.sources, *set));
        }
        for p in written {
            out!("wrote {}", p.display());
        }
    }
    super::output::committed(&out)?;
    Ok(summaries.iter().all(|(_, s)| met(s)))
}

/// A maximum for the summary line: `none` when no pose gives one.
fn value(v: Option<f64>, unit: &str) -> String {
    match v {
        None => "none".into(),
        Some(v) if unit.is_empty() => format!("{v:.4e}"),
        Some(v) => format!("{v:.4e} {unit}"),
    }
}

/// What the summary line says about the certificates.
fn certificates(s: &results::Summary) -> String {
    if s.reachable == 0 {
        return "NOT CERTIFIED: no pose is reachable".into();
    }
    let state = if s.certified_for_energy_state > 0 {
        format!(
            " ({} for the computed energy state, its error ≤ {})",
            s.certified_for_energy_state,
            value(s.max_energy_state_error_j, "J")
        )
    } else {
        String::new()
    };
    let head = if s.all_certified {
        String::new()
    } else {
        format!(
            "NOT CERTIFIED: {} of {} reachable poses have no proven bound; ",
            s.not_certified, s.reachable
        )
    };
    format!("{head}{} of {} certified{state}", s.certified, s.reachable)
}

fn print_summary(s: &results::Summary, dir: &Path) {
    out!(
        "sources {}: {} poses, {} reachable, {:.1}% assemble; max energy {}; max orientation error ≤ {}; \
         max position error ≤ {}; {}; {} SOCPs in {:.2} s → {}",
        s.sources,
        s.poses,
        s.reachable,
        100.0 * s.assemble_fraction,
        value(s.max_energy_j, "J"),
        value(s.max_orientation_error_ub_rad, "rad"),
        value(s.max_position_error_ub_m, "m"),
        certificates(s),
        s.socp_solves,
        s.elapsed_s.unwrap_or_default(),
        dir.display()
    );
    if let Some(w) = &s.worst_case {
        print_worst(w);
    }
    for e in &s.end_effectors {
        out!(
            "  end effector `{}`: max orientation error ≤ {}; max position error ≤ {}; {} of {} certified",
            e.name,
            value(e.max_orientation_error_ub_rad, "rad"),
            value(e.max_position_error_ub_m, "m"),
            e.certified,
            s.reachable
        );
    }
    for r in &s.requirements {
        out!(
            "  requirement {}: {} (limit {:.4e}, value {})",
            r.name,
            if r.met {
                "met"
            } else if r.undecided {
                "NOT CERTIFIED (undecided)"
            } else {
                "NOT met"
            },
            r.limit,
            r.value.map_or("none".into(), |v| format!("{v:.4e}"))
        );
    }
}

/// The worst case's summary line (the line above is the single draw's).
fn print_worst(w: &paratol::report::results_worst::WorstSummary) {
    let poses = w.certified + w.not_certified;
    let head = if w.all_certified() {
        String::new()
    } else {
        format!("NOT CERTIFIED: {} of {poses} poses; ", w.not_certified)
    };
    out!(
        "  worst case over the geometric-error box (the line above is the single draw): \
         max t*_max in [{}, {}]; every robot assembles at {} of {poses} poses, some must be \
         forced at {}, undecided at {}; over the robots that assemble rigidly, max \
         orientation error ≤ {}, max position error ≤ {}; {head}{} of {poses} certified",
        value(w.max_assembly_margin_lb, ""),
        value(w.max_assembly_margin_ub, ""),
        w.every_robot_assembles,
        w.some_robot_forced,
        w.undecided,
        value(w.max_orientation_error_ub_rad, "rad"),
        value(w.max_position_error_ub_m, "m"),
        w.certified,
    );
}

/// Why `analyze --at` exits 1: each requirement the pose misses, or its bounds not proven.
fn say_unmet(s: &results::Summary, set: SourceSet) {
    for r in s.requirements.iter().filter(|r| !r.met) {
        out!(
            "requirement {} NOT met at this pose (sources {}): value {}, limit {:.4e} (exit code 1)",
            r.name,
            set.name(),
            r.value.map_or("none".into(), |v| format!("{v:.4e}")),
            r.limit
        );
    }
    if !s.all_certified {
        out!(
            "the bounds at this pose are NOT certified (sources {}; exit code 1)",
            set.name()
        );
    }
}

/// One pose: a readable report of every figure; the one-row files with --out.
fn run_at(robot: &Robot, args: &Args, at: &str, out: &Path) -> Outcome {
    let model = &robot.model;
    let (coords, prescribed) = parse_at(model, at)?;
    let pose = robot.pose_at(&prescribed);
    let output = match args.out {
        Some(_) => Some(super::output::begin(out)?),
        None => None,
    };
    let mut ok = true;
    for set in source_sets(args.sources) {
        let settings = PoseSettings::new(set);
        let result = paratol::analysis::pose_result(robot, &pose, &coords, &settings)?;
        super::report::print_pose(model, &result.records[0], set, at);
        // Exit 1 when the pose is not certified, with or without --out.
        if let Some(output) = &output {
            output.start_writing();
            let dir = folder(output.root(), args.sources, set);
            let written = write_outputs(model, &result, set, &dir);
            let s = written.map_err(|e| super::output::shown(output, e))?;
            say_unmet(&s, set);
            ok &= met(&s);
            super::interrupt::checkpoint(&format!(
                "while writing; {} is left as it was",
                out.display()
            ))?;
            output.start_computing();
        } else {
            let s = results::summary(model, &result, set.name());
            say_unmet(&s, set);
            ok &= met(&s);
        }
    }
    if let Some(output) = output {
        super::output::commit(output, out)?;
        super::output::committed(out)?;
    }
    Ok(ok)
}
