//! One design of a batch: its studies on the shared pool, its folder `DIR/<design>/`
//! written as one atomic set (the tables as `analyze` writes them, the pictures with
//! `--plots`, `row.json` and `input_hash`), and its row.

use std::path::Path;
use std::time::Instant;

use super::files::{write_design_files, Timing};
use super::geometry::AssemblyCache;
use super::input::DesignInput;
use super::record::DesignRow;
use super::row::{design_row, error_row, Study};
use super::sweep::{sweep_in, Prepared};
use crate::analysis::PoseSettings;
use crate::analysis::Robot;
use crate::error::Result;
use crate::kin::Grid;
use crate::problem::SourceSet;
use crate::report::atomic::stage::Staged;
use crate::report::study_files::{write_tables_timed, Studies};
use crate::sweep::SweepResult;

/// What every design of a run shares.
pub struct Context<'a> {
    /// The staged set the design folders are written into.
    pub out: &'a Path,
    /// The output folder as the user named it (for messages).
    pub shown: &'a Path,
    pub studies: Studies,
    pub plots: bool,
    pub pool: &'a rayon::ThreadPool,
    pub cache: &'a AssemblyCache,
    /// The solver results every design and source set share ([`crate::analysis::cache`]):
    /// a problem two designs pose alike is solved once.
    pub solved: &'a std::sync::Arc<crate::solve::cache::Cache>,
    /// Called once per analysed pose.
    pub tick: &'a (dyn Fn() + Sync),
    /// True once the run should stop ([`super::Progress::stopped`]).
    pub stop: &'a (dyn Fn() -> bool + Sync),
}

/// A design done: its row, its timing, and remarks for the terminal (pictures that
/// could not be drawn).
pub struct Done {
    pub row: DesignRow,
    pub timing: Timing,
    pub notes: Vec<String>,
}

/// The analysis settings of every design and source set of a batch (one place, so what
/// the designs share — the solver cache — is given to all alike).
pub fn settings(cx: &Context<'_>, set: SourceSet) -> PoseSettings {
    PoseSettings {
        cache: Some(cx.solved.clone()),
        ..PoseSettings::new(set)
    }
}

/// The robot and studies of one design, or the message of its input error.
type Analysed = std::result::Result<(Robot, Vec<(SourceSet, SweepResult)>), String>;

/// The design's model, or the message of its input error (it did not load, or it has
/// no platform frame to report).
fn checked(input: &DesignInput) -> std::result::Result<&crate::model::Model, String> {
    let model = input.model().as_ref().map_err(|e| e.to_string())?;
    if model.platform.is_none() {
        return Err(format!(
            "{}: no `platform:` in the tolerance file; add the frame whose pose error is reported",
            model.sources.sidecar.display()
        ));
    }
    Ok(model)
}

/// The studies of one design, or the message of its input error.
fn analyse(cx: &Context<'_>, input: &DesignInput) -> Analysed {
    let model = checked(input)?;
    let grid = Grid::new(model).map_err(|e| e.to_string())?;
    let assemblies = cx.cache.assemblies(model, &grid);
    let robot = Robot::new(model.clone());
    let prepared = Prepared {
        robot: &robot,
        grid,
        assemblies: &assemblies,
    };
    let mut studies = Vec::new();
    for set in cx.studies.sets() {
        let result = sweep_in(cx.pool, &prepared, &settings(cx, set), cx.tick, cx.stop)
            .map_err(|e| format!("{}: {e}", input.file))?;
        studies.push((set, result));
    }
    Ok((robot, studies))
}

/// The contributions of each tolerance group to each study's figures, written to
/// `contributors.csv` in `root` with their bar chart (`contributors.svg`, `.png`: the
/// report shows it with or without `--plots`; drawn with the `plots` feature), on the batch's pool (they re-solve the
/// worst poses).
fn contributors(
    cx: &Context<'_>,
    robot: &Robot,
    studies: &[(SourceSet, SweepResult)],
    root: &Path,
) -> Result<Vec<crate::contributors::Contributions>> {
    let sets = cx.pool.install(|| {
        studies
            .iter()
            .map(|(set, result)| {
                crate::contributors::contributions(robot, result, &settings(cx, *set))
            })
            .collect::<Result<Vec<_>>>()
    })?;
    crate::contributors::write_csv(&root.join("contributors.csv"), &sets)?;
    // Without the `plots` feature the report shows the table alone.
    #[cfg(feature = "plots")]
    crate::contributors::chart::write_chart(&root.join("contributors"), &sets)?;
    Ok(sets)
}

/// Run one design and commit its folder. An error here is the output's (a folder that
/// cannot be written) or a stop, never the design's: those become its `input_error` row.
pub fn run_design(cx: &Context<'_>, input: &DesignInput, hash: &str) -> Result<Done> {
    let clock = Instant::now();
    // Begun first: a folder that cannot be written fails before the computation.
    let set = Staged::begin(cx.out, &input.name, cx.shown.join(&input.name))?;
    if let Ok(model) = input.model() {
        if model.population.mode == crate::model::GeomMode::Draws {
            return run_population(cx, set, input, hash, clock);
        }
    }
    let studies = analyse(cx, input);
    if (cx.stop)() {
        // Dropped unwritten: the temporary folder goes, the design's folder stays as it was.
        return Err(crate::Error::Usage(super::run::STOPPED.into()));
    }
    let mut notes = Vec::new();
    let (row, socps) = match &studies {
        Err(message) => (error_row(input, message.clone(), hash), 0),
        Ok((robot, done)) => write_studies(cx, &set, input, robot, done, hash, &mut notes)?,
    };
    finish(set, input, row, socps, clock, notes)
}

/// The design's row files written into its staged folder, the folder committed, and the
/// design's timing.
fn finish(
    set: Staged,
    input: &DesignInput,
    row: DesignRow,
    socps: usize,
    clock: Instant,
    notes: Vec<String>,
) -> Result<Done> {
    write_design_files(set.root(), &row).map_err(|e| set.explain(e))?;
    set.commit()?;
    let timing = Timing {
        design: input.name.clone(),
        elapsed_s: clock.elapsed().as_secs_f64(),
        socps,
        computed: true,
    };
    Ok(Done { row, timing, notes })
}

/// [`run_design`] for a population design ([`super::population_run`]): no
/// contributors (they are figures of one robot).
fn run_population(
    cx: &Context<'_>,
    set: Staged,
    input: &DesignInput,
    hash: &str,
    clock: Instant,
) -> Result<Done> {
    let computed = checked(input).and_then(|m| super::population_run::compute(cx, m));
    if (cx.stop)() {
        return Err(crate::Error::Usage(super::run::STOPPED.into()));
    }
    let (row, socps) = match &computed {
        Err(message) => (error_row(input, message.clone(), hash), 0),
        Ok(done) => super::population_run::write(cx, &set, input, done, hash)?,
    };
    finish(set, input, row, socps, clock, Vec::new())
}

/// The tables, pictures and contributors of a design's studies into the set being
/// written; its row and SOCP count. Pictures or contributors that fail are a note.
fn write_studies(
    cx: &Context<'_>,
    set: &Staged,
    input: &DesignInput,
    robot: &Robot,
    done: &[(SourceSet, SweepResult)],
    hash: &str,
    notes: &mut Vec<String>,
) -> Result<(DesignRow, usize)> {
    let (model, root) = (&robot.model, set.root());
    let mut summaries = Vec::new();
    for (s, result) in done {
        let dir = cx.studies.folder(root, *s);
        // Untimed: a design's folder is the same bytes whether run at once, in shards or
        // resumed (its time is in timings.csv).
        let written = write_tables_timed(model, result, *s, &dir, false);
        summaries.push(written.map_err(|e| set.explain(e))?);
    }
    #[cfg(feature = "plots")]
    if cx.plots {
        let mut between = || Ok::<(), crate::Error>(());
        let drawn =
            crate::report::study_plots::write_study(model, done, root, &input.name, &mut between);
        match drawn {
            Ok(p) => notes.extend(p.note.map(|n| format!("{}: {n}", input.name))),
            Err(e) => notes.push(format!("{}: {}", input.name, set.explain(e))),
        }
    }
    let top = match contributors(cx, robot, done, root) {
        Ok(sets) => super::top_contributor::top_contributor(&sets, &model.requirements),
        Err(e) => {
            notes.push(format!("{}: contributors: {}", input.name, set.explain(e)));
            None
        }
    };
    let parts: Vec<Study<'_>> = done
        .iter()
        .zip(&summaries)
        .map(|((s, result), summary)| Study {
            set: *s,
            result,
            summary,
        })
        .collect();
    let mut row = design_row(input, &parts, hash);
    row.top_contributor = top;
    Ok((row, done.iter().map(|(_, r)| r.socps).sum()))
}
