//! `paratol analyze --draws N --shard K/N` (one slice of a population's robots into a
//! shard folder) and `paratol merge` of such folders (the population's files, as the
//! unsharded run writes them). docs/population.md, "Shards".

use std::path::{Path, PathBuf};

use paratol::analysis::{PoseSettings, Robot};
use paratol::batch::draws::{robots_of, write_shard, DrawsRun, DrawsShard, PoseRecord, FORMAT};
use paratol::batch::draws_merge::merge_draws;
use paratol::batch::Shard;
use paratol::kin::assemble_grid;
use paratol::population::exact::slice;
use paratol::population::run::Sizes;
use paratol::problem::SourceSet;
use paratol::report::study_files::{met, write_tables};

use super::analyze::Args;
use super::{Outcome, Sources};

/// The options of the run, as the shards record them.
fn run_of(robot: &Robot, args: &Args, sizes: Sizes, n: usize) -> DrawsRun {
    DrawsRun {
        sidecar: args.sidecar.display().to_string(),
        robot: args.robot.as_ref().map(|r| r.display().to_string()),
        draws: sizes.draws,
        error_draws: sizes.error_draws.min(sizes.draws),
        seed: robot.model.population.seed,
        sources: super::analyze::studies(args.sources).names(),
        plots: args.plots,
        shards: n,
    }
}

/// One shard of a population into `out`.
pub fn run(robot: &Robot, args: &Args, sizes: Sizes, shard: &str, out: &Path) -> Outcome {
    let shard: Shard = shard.parse()?;
    let run = run_of(robot, args, sizes, shard.n);
    let run_id = run.id()?;
    let model = &robot.model;
    let output = super::output::begin(out)?;
    let clock = std::time::Instant::now();
    let threads = super::worker_threads(args.threads);
    let pool = paratol::sweep::worker_pool(threads)?;
    let grid = paratol::kin::Grid::new(model)?;
    let assemblies = assemble_grid(model, &grid);
    let ks = robots_of(shard, sizes.draws);
    let settings = PoseSettings::new(SourceSet::All);
    let poses = slice(robot, &assemblies, sizes, &ks, &settings, &pool, &|| {})?;
    let elapsed_s = clock.elapsed().as_secs_f64();
    // The clearance-only study does not depend on the draw: shard 1 runs it.
    let clearances = if args.sources == Sources::Both && shard.k == 1 {
        Some(super::population::clearance_study(
            robot,
            &assemblies,
            threads,
        )?)
    } else {
        None
    };
    output.start_writing();
    let root = output.root().to_path_buf();
    let mut clearances_met = None;
    if let Some(c) = &clearances {
        let s = write_tables(model, c, SourceSet::Clearances, &root.join("clearances"))
            .map_err(|e| super::output::shown(&output, e.into()))?;
        clearances_met = Some(met(&s));
    }
    let file = DrawsShard {
        format: FORMAT.into(),
        run_id,
        run,
        k: shard.k,
        elapsed_s,
        clearances_met,
        poses: poses
            .iter()
            .map(|p| p.as_ref().map(PoseRecord::of))
            .collect(),
    };
    write_shard(&root, &file).map_err(|e| super::output::shown(&output, e.into()))?;
    super::output::commit(output, out)?;
    if !args.quiet {
        out!(
            "shard {}/{} of a population of {} robots (seed {}): robots {} computed in {:.2} s \
             → {}; join the {} shard folders with `paratol merge`",
            shard.k,
            shard.n,
            sizes.draws,
            file.run.seed,
            ks.len(),
            elapsed_s,
            out.display(),
            shard.n
        );
    }
    super::output::committed(out)?;
    Ok(true)
}

/// `paratol merge` of population shards into `out`: exit 0 when every requirement is met
/// and every robot analysed in full is certified, 1 otherwise (as `analyze`).
pub fn merge(shards: &[PathBuf], out: &Path, quiet: bool) -> Outcome {
    let target = std::fs::canonicalize(out).ok();
    if let Some(d) = shards
        .iter()
        .find(|d| target.is_some() && std::fs::canonicalize(d).ok() == target)
    {
        anyhow::bail!(
            "--out {} is one of the shard folders ({}); merge into a new folder",
            out.display(),
            d.display()
        );
    }
    let merged = merge_draws(shards)?;
    let model = &merged.robot.model;
    let output = super::output::begin(out)?;
    output.start_writing();
    let root = output.root().to_path_buf();
    let (written, files) =
        super::population::write_set(model, &merged.result, &root, merged.run.plots)
            .map_err(|e| super::output::shown(&output, e))?;
    let mut ok = written.met;
    if let Some((dir, c_met)) = &merged.clearances {
        let to = root.join("clearances");
        std::fs::create_dir(&to).map_err(|reason| paratol::Error::Write {
            path: out.join("clearances"),
            reason,
        })?;
        paratol::report::atomic::stage::link_tree(
            &dir.join("clearances"),
            &to,
            &dir.join("clearances"),
        )
        .map_err(|e| super::output::shown(&output, e.into()))?;
        ok &= c_met;
    }
    let files: Vec<PathBuf> = files.iter().map(|p| output.final_path(p)).collect();
    super::output::commit(output, out)?;
    if !quiet {
        super::population::print_summary(&written.summary, out);
        for p in files {
            out!("wrote {}", p.display());
        }
        out!("merged {} shards → {}", shards.len(), out.display());
    }
    super::output::committed(out)?;
    Ok(ok)
}
