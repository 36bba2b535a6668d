//! The tables of one study as `analyze` writes them (and each design folder of `batch`):
//! `results.csv` and `summary.json` per source set, the clearance-only study of `both` in
//! the `clearances/` subfolder.

use std::path::{Path, PathBuf};

use super::results::{self, Summary};
use super::write_atomic;
use crate::model::Model;
use crate::problem::SourceSet;
use crate::sweep::SweepResult;

/// The studies a run makes: one source set, or both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Studies {
    /// Every error source.
    #[default]
    All,
    /// Clearances only (geometric errors and elastic deformations zero).
    Clearances,
    /// Both, the clearance-only one in `clearances/`.
    Both,
}

impl Studies {
    /// The source sets, in the order they are run and reported.
    pub fn sets(self) -> Vec<SourceSet> {
        match self {
            Studies::All => vec![SourceSet::All],
            Studies::Clearances => vec![SourceSet::Clearances],
            Studies::Both => vec![SourceSet::All, SourceSet::Clearances],
        }
    }

    /// The source sets' names (`all`, `clearances`).
    pub fn names(self) -> Vec<String> {
        self.sets().iter().map(|s| s.name().to_string()).collect()
    }

    /// Where one source set's files go: `out`, or `out/clearances` for the second study
    /// of `both`.
    pub fn folder(self, out: &Path, set: SourceSet) -> PathBuf {
        if self == Studies::Both && set == SourceSet::Clearances {
            out.join("clearances")
        } else {
            out.to_path_buf()
        }
    }

    /// The files a complete set of tables holds, relative to its folder.
    pub fn table_files(self) -> Vec<PathBuf> {
        let mut files = Vec::new();
        for set in self.sets() {
            let dir = self.folder(Path::new(""), set);
            files.push(dir.join("results.csv"));
            files.push(dir.join("summary.json"));
        }
        files
    }
}

/// Write `results.csv` and `summary.json` of one source set into `dir` (each atomically)
/// and return the summary.
pub fn write_tables(
    model: &Model,
    result: &SweepResult,
    set: SourceSet,
    dir: &Path,
) -> crate::Result<Summary> {
    write_tables_timed(model, result, set, dir, true)
}

/// [`write_tables`]; with `timed` false the written `summary.json` has no `elapsed_s`
/// (a batch design's folder: the same bytes on any machine, sharded or not).
pub fn write_tables_timed(
    model: &Model,
    result: &SweepResult,
    set: SourceSet,
    dir: &Path,
    timed: bool,
) -> crate::Result<Summary> {
    write_atomic(
        &dir.join("results.csv"),
        results::results_csv(model, result)?.as_bytes(),
    )?;
    let summary = results::summary(model, result, set.name());
    let written = Summary {
        elapsed_s: summary.elapsed_s.filter(|_| timed),
        ..summary.clone()
    };
    write_atomic(&dir.join("summary.json"), &pretty(&written)?)?;
    if let Some(text) = worst_robot(model, result) {
        write_atomic(&dir.join("worst_robot.yaml"), text.as_bytes())?;
    }
    Ok(summary)
}

/// `worst_robot.yaml` of a sweep with a worst case: the robot of the largest proven t*,
/// extending the design by its absolute path (the file is read from the output folder).
fn worst_robot(model: &Model, result: &SweepResult) -> Option<String> {
    let record = super::results_worst::worst_record(result)?;
    let design = &model.sources.sidecar;
    let design = std::fs::canonicalize(design).unwrap_or_else(|_| design.clone());
    let layout = crate::linear::Layout::new(model);
    super::worst_robot::worst_robot_yaml(model, &layout, &result.columns, record, &design)
}

/// Pretty JSON with a final newline.
pub fn pretty<T: serde::Serialize>(value: &T) -> crate::Result<Vec<u8>> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| crate::Error::Usage(format!("cannot format JSON: {e}")))?;
    Ok((text + "\n").into_bytes())
}

/// Every requirement of the tolerance file is met and every reachable pose (at least
/// one) is certified: otherwise `analyze` exits 1.
pub fn met(summary: &Summary) -> bool {
    summary.all_certified && summary.requirements.iter().all(|r| r.met)
}
