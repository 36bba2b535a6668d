//! A population design of a batch (`geometric_errors: {mode: draws}`): the population
//! run on the batch's pool, its folder written as `analyze --draws` writes it
//! (population.csv, summary.json, yield_curve.csv, the maps with `--plots`; with
//! `--sources both` the clearance-only study, which does not depend on the draw, once in
//! `clearances/`), and its row ([`super::population`]).

use super::design::{settings, Context};
use super::input::DesignInput;
use super::population::{error_counts, figures_of, merge_into};
use super::record::DesignRow;
use super::row::{design_row, Study};
use super::sweep::{sweep_in, Prepared};
use crate::analysis::Robot;
use crate::error::{Error, Result};
use crate::kin::Grid;
use crate::model::{GeomMode, Model};
use crate::population::run::{population, Sizes};
use crate::problem::SourceSet;
use crate::report::atomic::stage::Staged;
use crate::report::study_files::write_tables_timed;

/// The usage error of a population the source sets or the file cannot run: clearances
/// only (the robots differ only in their geometric errors), or no number of robots.
pub fn check_request(model: &Model, sets: &[SourceSet]) -> Result<()> {
    if model.population.mode != GeomMode::Draws {
        return Ok(());
    }
    let file = model.sources.sidecar.display();
    if !sets.contains(&SourceSet::All) {
        return Err(Error::Usage(format!(
            "{file}: geometric errors in mode `draws` with `--sources clearances`: the robots \
             of a population differ only in their geometric errors, which the clearance-only \
             study leaves out; use `--sources all`, or `both` (the clearance-only study is \
             then run once)"
        )));
    }
    sizes(model).map(|_| ())
}

/// The population's sizes from the file and the command line (`--draws N`).
fn sizes(model: &Model) -> Result<Sizes> {
    let spec = &model.population;
    let draws = spec.draws.ok_or_else(|| {
        Error::Usage(format!(
            "{}: geometric_errors mode `draws` needs a number of robots: \
             `geometric_errors: {{mode: draws, draws: N}}` or `batch --draws N`",
            model.sources.sidecar.display()
        ))
    })?;
    Ok(Sizes {
        draws,
        error_draws: spec.error_draws.unwrap_or(0).min(draws),
    })
}

/// What a population design computed.
pub struct Computed {
    robot: Robot,
    result: crate::population::run::PopulationResult,
    clearances: Option<crate::sweep::SweepResult>,
}

/// The population of `model` (and its clearance-only study with `--sources both`), or
/// the message of the design's input error.
pub fn compute(cx: &Context<'_>, model: &Model) -> std::result::Result<Computed, String> {
    let sets = cx.studies.sets();
    check_request(model, &sets).map_err(|e| e.to_string())?;
    let sizes = sizes(model).map_err(|e| e.to_string())?;
    let file = model.sources.sidecar.display();
    let grid = Grid::new(model).map_err(|e| e.to_string())?;
    let assemblies = cx.cache.assemblies(model, &grid);
    let robot = Robot::new(model.clone());
    let result = population(
        &robot,
        &assemblies,
        sizes,
        &settings(cx, SourceSet::All),
        cx.pool,
        cx.tick,
    )
    .map_err(|e| format!("{file}: {e}"))?;
    let clearances = if sets.contains(&SourceSet::Clearances) {
        let prepared = Prepared {
            robot: &robot,
            grid,
            assemblies: &assemblies,
        };
        let s = settings(cx, SourceSet::Clearances);
        Some(
            sweep_in(cx.pool, &prepared, &s, cx.tick, cx.stop)
                .map_err(|e| format!("{file}: {e}"))?,
        )
    } else {
        None
    };
    Ok(Computed {
        robot,
        result,
        clearances,
    })
}

/// The population's files into the set being written, and the design's row; its solve
/// count (margin, energy and SOCP solves).
pub fn write(
    cx: &Context<'_>,
    set: &Staged,
    input: &DesignInput,
    done: &Computed,
    hash: &str,
) -> Result<(DesignRow, usize)> {
    let (model, root) = (&done.robot.model, set.root());
    // Untimed: the folder is the same bytes however the batch was run.
    let (written, _) =
        crate::report::population::write_set(model, &done.result, root, cx.plots, false)
            .map_err(|e| set.explain(e))?;
    let mut studies = Vec::new();
    let mut summaries = Vec::new();
    if let Some(c) = &done.clearances {
        let dir = cx.studies.folder(root, SourceSet::Clearances);
        let s = write_tables_timed(model, c, SourceSet::Clearances, &dir, false)
            .map_err(|e| set.explain(e))?;
        summaries.push(s);
    }
    if let (Some(c), Some(s)) = (&done.clearances, summaries.first()) {
        studies.push(Study {
            set: SourceSet::Clearances,
            result: c,
            summary: s,
        });
    }
    let mut row = design_row(input, &studies, hash);
    let other = summaries.first().map_or((0, 0, true), |s| {
        let decided = !s.requirements.iter().any(|r| r.undecided);
        (s.certified, s.reachable, s.all_certified && decided)
    });
    let json = serde_json::to_value(&written.summary)
        .map_err(|e| Error::Usage(format!("cannot format summary.json: {e}")))?;
    let figures = figures_of(&json).map_err(Error::Usage)?;
    let text = std::fs::read(root.join("population.csv")).map_err(|e| Error::Write {
        path: root.join("population.csv"),
        reason: e,
    })?;
    let errors = error_counts(&text).map_err(Error::Usage)?;
    merge_into(&mut row, &figures, errors, other);
    let solves = written.summary.margin_solves
        + written.summary.energy_solves
        + done.clearances.as_ref().map_or(0, |c| c.socps);
    Ok((row, solves))
}
