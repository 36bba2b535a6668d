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
use crate::error::Result;
use crate::kin::Grid;
use crate::model::Model;
use crate::problem::SourceSet;
use crate::report::atomic::OutputSet;
use crate::report::study_files::{write_tables, Studies};
use crate::sweep::SweepResult;

/// What every design of a run shares.
pub struct Context<'a> {
    pub out: &'a Path,
    pub studies: Studies,
    pub plots: bool,
    pub pool: &'a rayon::ThreadPool,
    pub cache: &'a AssemblyCache,
    /// Called once per analysed pose.
    pub tick: &'a (dyn Fn() + Sync),
}

/// A design done: its row, its timing, and remarks for the terminal (pictures that
/// could not be drawn).
pub struct Done {
    pub row: DesignRow,
    pub timing: Timing,
    pub notes: Vec<String>,
}

/// The model and studies of one design, or the message of its input error.
type Analysed<'i> = std::result::Result<(&'i Model, Vec<(SourceSet, SweepResult)>), String>;

/// The studies of one design, or the message of its input error.
fn analyse<'i>(cx: &Context<'_>, input: &'i DesignInput) -> Analysed<'i> {
    let model = input.model.as_ref().map_err(|e| e.to_string())?;
    if model.platform.is_none() {
        return Err(format!(
            "{}: no `platform:` in the tolerance file; add the frame whose pose error is reported",
            model.sources.sidecar.display()
        ));
    }
    let grid = Grid::new(model).map_err(|e| e.to_string())?;
    let assemblies = cx.cache.assemblies(model, &grid);
    let prepared = Prepared {
        model,
        graph: crate::graph::build(model),
        layout: crate::linear::Layout::new(model),
        grid,
        assemblies: &assemblies,
    };
    let mut studies = Vec::new();
    for set in cx.studies.sets() {
        let result = sweep_in(cx.pool, &prepared, &PoseSettings::new(set), cx.tick)
            .map_err(|e| format!("{}: {e}", input.file))?;
        studies.push((set, result));
    }
    Ok((model, studies))
}

/// The contributions of each tolerance group to each study's figures, written to
/// `contributors.csv` in `root` (on the batch's pool: they re-solve the worst poses).
fn contributors(
    cx: &Context<'_>,
    model: &Model,
    studies: &[(SourceSet, SweepResult)],
    root: &Path,
) -> Result<Vec<crate::contributors::Contributions>> {
    let sets = cx.pool.install(|| {
        studies
            .iter()
            .map(|(set, result)| {
                crate::contributors::contributions(model, result, &PoseSettings::new(*set))
            })
            .collect::<Result<Vec<_>>>()
    })?;
    crate::contributors::write_csv(&root.join("contributors.csv"), &sets)?;
    Ok(sets)
}

/// Run one design and commit its folder. An error here is the output's (a folder that
/// cannot be written), never the design's: those become its `input_error` row.
pub fn run_design(cx: &Context<'_>, input: &DesignInput, hash: &str) -> Result<Done> {
    let clock = Instant::now();
    // Begun first: a folder that cannot be written fails before the computation.
    let set = OutputSet::begin(&cx.out.join(&input.name))?;
    let studies = analyse(cx, input);
    let root = set.root();
    let mut notes = Vec::new();
    let (row, socps) = match &studies {
        Err(message) => (error_row(input, message.clone(), hash), 0),
        Ok((model, done)) => {
            let mut summaries = Vec::new();
            for (s, result) in done {
                let dir = cx.studies.folder(root, *s);
                summaries.push(write_tables(model, result, *s, &dir).map_err(|e| set.explain(e))?);
            }
            if cx.plots {
                let mut between = || Ok::<(), crate::Error>(());
                let drawn = crate::report::study_plots::write_study(
                    model,
                    done,
                    root,
                    &input.name,
                    &mut between,
                );
                match drawn {
                    Ok(p) => notes.extend(p.note.map(|n| format!("{}: {n}", input.name))),
                    Err(e) => notes.push(format!("{}: {}", input.name, set.explain(e))),
                }
            }
            let contributors = contributors(cx, model, done, root);
            let top = match contributors {
                Ok(sets) => crate::contributors::top_contributor(&sets, &model.requirements),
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
            let socps = done.iter().map(|(_, r)| r.socps).sum();
            let mut row = design_row(input, &parts, hash);
            row.top_contributor = top;
            (row, socps)
        }
    };
    write_design_files(root, &row).map_err(|e| set.explain(e))?;
    set.commit()?;
    let timing = Timing {
        design: input.name.clone(),
        elapsed_s: clock.elapsed().as_secs_f64(),
        socps,
        computed: true,
    };
    Ok(Done { row, timing, notes })
}
