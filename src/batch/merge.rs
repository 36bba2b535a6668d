//! `paratol merge SHARD_DIR… --out DIR`: the shards of one batch joined into the batch
//! the unsharded run writes — rows back in batch order, batch.csv and batch.json byte for
//! byte the same, every design folder copied (hard links where the file system allows).
//!
//! Nothing of a shard is trusted: each design name must be one `batch` accepts, each
//! design folder is copied without following a link and verified where it lands
//! ([`super::verify`]), and its row in the shard's batch.json must be the one its folder
//! holds. The merged set is built beside `DIR` and replaces it in one step, so a merge that
//! fails or is killed leaves `DIR` as it was.

use std::path::{Path, PathBuf};

use super::files::{read_report, timings_csv, timings_of, write_report};
use super::record::{BatchReport, DesignRow, ShardInfo};
use super::shard::Shard;
use super::verify::verified_row;
use crate::error::{Error, Result};
use crate::report::atomic::fs::{self, Kind};
use crate::report::atomic::set::{Layout, OutputSet, Staging};
use crate::report::atomic::stage::{link_tree, Staged};
use crate::report::study_files::Studies;

fn usage(message: String) -> Error {
    Error::Usage(message)
}

/// Each shard's report with its place; checks they are the `n` shards of one batch.
fn shards(dirs: &[PathBuf]) -> Result<Vec<(PathBuf, BatchReport, ShardInfo)>> {
    let mut out: Vec<(PathBuf, BatchReport, ShardInfo)> = Vec::new();
    for dir in dirs {
        let report = read_report(dir)?;
        let Some(info) = report.shard.clone() else {
            return Err(usage(format!(
                "{}: not a shard (its batch.json has no `shard`); merge joins the folders of \
                 `paratol batch --shard K/N` runs",
                dir.display()
            )));
        };
        if let Some((first, r, i)) = out.first() {
            let same = i.n == info.n
                && i.batch_id == info.batch_id
                && i.designs_total == info.designs_total
                && r.sources == report.sources;
            if !same {
                return Err(usage(format!(
                    "{} and {} are not shards of one batch (shard {}/{} of batch {} with \
                     sources {:?}, shard {}/{} of batch {} with sources {:?})",
                    first.display(),
                    dir.display(),
                    i.k,
                    i.n,
                    i.batch_id,
                    r.sources,
                    info.k,
                    info.n,
                    info.batch_id,
                    report.sources
                )));
            }
        }
        if let Some((other, _, _)) = out.iter().find(|(_, _, i)| i.k == info.k) {
            return Err(usage(format!(
                "{} and {} are both shard {}/{}",
                other.display(),
                dir.display(),
                info.k,
                info.n
            )));
        }
        let expected = Shard {
            k: info.k,
            n: info.n,
        }
        .size(info.designs_total);
        if report.rows.len() != expected {
            return Err(usage(format!(
                "{}: shard {}/{} of {} designs should hold {expected} rows, its batch.json has {}",
                dir.display(),
                info.k,
                info.n,
                info.designs_total,
                report.rows.len()
            )));
        }
        out.push((dir.clone(), report, info));
    }
    Ok(out)
}

/// The rows of the whole batch, in batch order, each with the folder holding it.
fn interleave(shards: &[(PathBuf, BatchReport, ShardInfo)]) -> Result<Vec<(PathBuf, DesignRow)>> {
    let Some((_, _, info)) = shards.first() else {
        return Err(usage("merge needs at least one shard folder".into()));
    };
    let (n, total) = (info.n, info.designs_total);
    // At most ten named (n is read from a file: never counted to).
    let missing: Vec<String> = (1..=n)
        .filter(|k| !shards.iter().any(|(_, _, i)| i.k == *k))
        .take(10)
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(usage(format!(
            "the batch has {n} shards; missing: {}",
            missing.join(", ")
        )));
    }
    let mut rows = Vec::with_capacity(total);
    for i in 0..total {
        let (dir, report, _) = shards
            .iter()
            .find(|(_, _, s)| s.k == i % n + 1)
            .expect("every shard is present");
        rows.push((dir.clone(), report.rows[i / n].clone()));
    }
    Ok(rows)
}

/// The studies of a shard's `sources`.
fn studies_of(sources: &[String], dir: &Path) -> Result<Studies> {
    let names: Vec<&str> = sources.iter().map(String::as_str).collect();
    match names[..] {
        ["all"] => Ok(Studies::All),
        ["clearances"] => Ok(Studies::Clearances),
        ["all", "clearances"] => Ok(Studies::Both),
        _ => Err(usage(format!(
            "{}: its batch.json names the source sets {sources:?}; expected [\"all\"], \
             [\"clearances\"] or [\"all\", \"clearances\"]",
            dir.display()
        ))),
    }
}

/// Every design name is one `batch` accepts (a plain folder name, not one of the batch's
/// files) and no two rows share one: a shard's batch.json is read from disk.
fn check_names(rows: &[(PathBuf, DesignRow)]) -> Result<()> {
    let mut seen = std::collections::HashSet::new();
    for (dir, row) in rows {
        let shown = || format!("{}", dir.join("batch.json").display());
        super::input::check_name(&row.design).map_err(|m| usage(format!("{}: {m}", shown())))?;
        if !seen.insert(row.design.as_str()) {
            return Err(usage(format!(
                "{}: the design {} is in more than one row",
                shown(),
                crate::error::quoted(&row.design)
            )));
        }
    }
    Ok(())
}

/// One shard's design folder copied into the merged set and verified there; its row
/// must be the one of the shard's batch.json.
fn merge_design(set: &OutputSet, dir: &Path, row: &DesignRow, studies: Studies) -> Result<()> {
    let from = dir.join(&row.design);
    match fs::kind(&from) {
        Kind::Dir => {}
        Kind::Missing => {
            return Err(usage(format!(
                "{}: the folder of design `{}` is missing (its row is in batch.json)",
                dir.display(),
                row.design
            )))
        }
        k => return Err(fs::refused(&from, k)),
    }
    let staged = Staged::begin(set.root(), &row.design, set.shown().join(&row.design))?;
    link_tree(&from, staged.root(), &from)?;
    let refuse = |why: String| usage(format!("{}: {why}; the shard is not merged", dir.display()));
    let mut own = verified_row(staged.root(), None, studies)
        .map_err(|m| refuse(format!("{}/{m}", row.design)))?;
    own.design = row.design.clone();
    own.file = row.file.clone();
    own.variant_row = row.variant_row;
    if own != *row {
        return Err(refuse(format!(
            "the row of `{}` in batch.json is not the one its folder holds ({}/row.json)",
            row.design, row.design
        )));
    }
    staged.commit()
}

/// Merge the shard folders `dirs` into `out`; the merged report.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<BatchReport> {
    let shards = shards(dirs)?;
    let rows = interleave(&shards)?;
    check_names(&rows)?;
    let studies = studies_of(&shards[0].1.sources, &shards[0].0)?;
    let target = std::fs::canonicalize(out).ok();
    if let Some(d) = dirs
        .iter()
        .find(|d| target.is_some() && std::fs::canonicalize(d).ok() == target)
    {
        return Err(usage(format!(
            "--out {} is one of the shard folders ({}); merge into a new folder",
            out.display(),
            d.display()
        )));
    }
    let set = OutputSet::begin_as(out, Layout::Batch, Staging::Fresh)?;
    for (dir, row) in &rows {
        merge_design(&set, dir, row, studies).map_err(|e| set.explain(e))?;
    }
    let sources = shards[0].1.sources.clone();
    let report = BatchReport::new(sources, rows.into_iter().map(|(_, r)| r).collect(), None);
    write_report(set.root(), &report).map_err(|e| set.explain(e))?;
    let timings: Vec<_> = shards.iter().flat_map(|(d, _, _)| timings_of(d)).collect();
    let text = timings_csv(&timings)?;
    crate::report::write_atomic(&set.root().join("timings.csv"), text.as_bytes())
        .map_err(|e| set.explain(e))?;
    set.commit()?;
    Ok(report)
}
