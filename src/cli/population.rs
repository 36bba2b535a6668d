//! `paratol analyze` with `geometric_errors: {mode: draws}`: the population's files
//! (population.csv, summary.json, yield_curve.csv, the maps and the curve), and with
//! `--sources both` the clearance-only study once in `clearances/` (it does not depend
//! on the draw).

use std::path::Path;

use paratol::analysis::{sweep_assembled, PoseSettings, Robot};
use paratol::kin::assemble_grid;
use paratol::population::run::{population, Sizes};
use paratol::problem::SourceSet;
use paratol::report::population::{PopulationSummary, Written};
use paratol::report::study_files::{met, write_tables};

use super::analyze::Args;
use super::{Outcome, Sources};

/// The population's sizes from the model and the command line, or a clear error.
pub fn sizes(robot: &Robot, error_draws: Option<usize>) -> anyhow::Result<Sizes> {
    let spec = &robot.model.population;
    let draws = spec.draws.ok_or_else(|| {
        anyhow::anyhow!(
            "{}: geometric_errors mode `draws` needs a number of robots: \
             `geometric_errors: {{mode: draws, draws: N}}` or --draws N",
            robot.model.sources.sidecar.display()
        )
    })?;
    Ok(Sizes {
        draws,
        error_draws: error_draws.or(spec.error_draws).unwrap_or(0).min(draws),
    })
}

/// The checks of a population run that do not need a solve.
fn check_request(robot: &Robot, args: &Args) -> anyhow::Result<()> {
    let file = robot.model.sources.sidecar.display();
    if args.sources == Sources::Clearances {
        anyhow::bail!(
            "{file}: --sources clearances with geometric_errors mode `draws`: the robots of a \
             population differ only in their geometric errors, which the clearance-only study \
             leaves out; use --sources all, or both (the clearance-only study is then run once)"
        );
    }
    if args.at.is_some() {
        anyhow::bail!(
            "{file}: --at with geometric_errors mode `draws`: a population is analysed over the \
             grid; analyse one pose with --geometric-errors single"
        );
    }
    Ok(())
}

/// The draws-mode `analyze` (one shard of it with `--shard K/N`).
pub fn run(robot: &Robot, args: &Args, out: &Path) -> Outcome {
    check_request(robot, args)?;
    let sizes = sizes(robot, args.error_draws)?;
    if let Some(shard) = &args.shard {
        return super::draws_shard::run(robot, args, sizes, shard, out);
    }
    let model = &robot.model;
    let output = super::output::begin(out)?;
    let threads = super::worker_threads(args.threads);
    let pool = paratol::sweep::worker_pool(threads)?;
    let grid = paratol::kin::Grid::new(model)?;
    let assemblies = assemble_grid(model, &grid);
    let settings = PoseSettings::new(SourceSet::All);
    let result = population(robot, &assemblies, sizes, &settings, &pool, &|| {})?;
    let clearances = if args.sources == Sources::Both {
        Some(clearance_study(robot, &assemblies, threads)?)
    } else {
        None
    };
    output.start_writing();
    let root = output.root().to_path_buf();
    let (written, mut files) = write_set(model, &result, &root, args.plots)
        .map_err(|e| super::output::shown(&output, e))?;
    let mut ok = written.met;
    if let Some(c) = &clearances {
        let dir = root.join("clearances");
        let s = write_tables(model, c, SourceSet::Clearances, &dir)
            .map_err(|e| super::output::shown(&output, e.into()))?;
        ok &= met(&s);
    }
    files = files.iter().map(|p| output.final_path(p)).collect();
    super::output::commit(output, out)?;
    if !args.quiet {
        print_summary(&written.summary, out);
        for p in files {
            out!("wrote {}", p.display());
        }
    }
    super::output::committed(out)?;
    Ok(ok)
}

/// The clearance-only study over the grid (it does not depend on the draw).
pub fn clearance_study(
    robot: &Robot,
    assemblies: &[Option<paratol::kin::Assembly>],
    threads: usize,
) -> anyhow::Result<paratol::sweep::SweepResult> {
    let settings = PoseSettings::new(SourceSet::Clearances);
    Ok(sweep_assembled(
        robot,
        assemblies,
        &settings,
        threads,
        &|| {},
    )?)
}

/// The population's files in `root` ([`paratol::report::population::write_set`], timed).
pub fn write_set(
    model: &paratol::model::Model,
    result: &paratol::population::run::PopulationResult,
    root: &Path,
    plots: bool,
) -> anyhow::Result<(Written, Vec<std::path::PathBuf>)> {
    Ok(paratol::report::population::write_set(
        model, result, root, plots, true,
    )?)
}

fn fraction(f: &Option<paratol::report::population::FractionJson>) -> String {
    f.as_ref().map_or("none".into(), |f| {
        format!(
            "{:.1}% ({} of {}; 95% interval {:.1}% to {:.1}%)",
            100.0 * f.value,
            f.count,
            f.n,
            100.0 * f.lo,
            100.0 * f.hi
        )
    })
}

pub fn print_summary(s: &PopulationSummary, dir: &Path) {
    out!(
        "population of {} robots (seed {}, {} drawn components; {} analysed in full): \
         {} reachable poses; yield (assemble everywhere) {}; {} margin and {} energy solves in {:.2} s → {}",
        s.draws,
        s.seed,
        s.drawn_components,
        s.error_draws,
        s.reachable,
        fraction(&s.yield_),
        s.margin_solves,
        s.energy_solves,
        s.elapsed_s.unwrap_or_default(),
        dir.display()
    );
    for q in &s.worst_t_star {
        let v = |x: Option<f64>| x.map_or("unbounded".into(), |x| format!("{x:.4}"));
        out!(
            "  worst t* over the grid, {:.0}% of the robots: ≤ {} (95% interval {} to {})",
            100.0 * q.level,
            v(q.value),
            v(q.lo),
            v(q.hi)
        );
    }
    for r in &s.requirements {
        out!(
            "  requirement {}{}: {} (limit {:.4e}, value {}, robots meeting it {})",
            r.name,
            r.quantile
                .map_or(String::new(), |q| format!(" at {:.0}%", 100.0 * q)),
            if r.met { "met" } else { "NOT met" },
            r.limit,
            r.value.map_or("none".into(), |v| format!("{v:.4e}")),
            r.meeting
                .as_ref()
                .map_or("none".into(), |m| format!("{} of {}", m.count, m.n))
        );
    }
}
