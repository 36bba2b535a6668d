//! `paratol merge SHARD_DIR… --out DIR`: the shards of one batch joined into the batch
//! the unsharded run writes — rows back in batch order, batch.csv and batch.json byte for
//! byte the same, every design folder copied (hard links where the file system allows).

use std::path::{Path, PathBuf};

use super::files::{read_report, timings_lines, write_report};
use super::record::{BatchReport, DesignRow, ShardInfo};
use super::shard::Shard;
use crate::error::{Error, Result};
use crate::report::atomic::OutputSet;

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
    let missing: Vec<String> = (1..=n)
        .filter(|k| !shards.iter().any(|(_, _, i)| i.k == *k))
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

/// Hard-link (or copy) every file of `from` into `to`, keeping the folder structure.
fn link_tree(from: &Path, to: &Path) -> Result<()> {
    let read = |p: &Path| {
        std::fs::read_dir(p).map_err(|source| Error::Io {
            path: p.to_path_buf(),
            source,
        })
    };
    let write = |p: &Path, reason| Error::Write {
        path: p.to_path_buf(),
        reason,
    };
    std::fs::create_dir_all(to).map_err(|e| write(to, e))?;
    for entry in read(from)? {
        let entry = entry.map_err(|source| Error::Io {
            path: from.to_path_buf(),
            source,
        })?;
        let (src, dst) = (entry.path(), to.join(entry.file_name()));
        if src.is_dir() {
            link_tree(&src, &dst)?;
        } else if std::fs::hard_link(&src, &dst).is_err() {
            std::fs::copy(&src, &dst).map_err(|e| write(&dst, e))?;
        }
    }
    Ok(())
}

/// Merge the shard folders `dirs` into `out`; the merged report.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<BatchReport> {
    let shards = shards(dirs)?;
    let rows = interleave(&shards)?;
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
    std::fs::create_dir_all(out).map_err(|reason| Error::Write {
        path: out.to_path_buf(),
        reason,
    })?;
    let (_lock, _) = crate::report::atomic::set::lock_folder(out)?;
    for (dir, row) in &rows {
        let from = dir.join(&row.design);
        if !from.is_dir() {
            return Err(usage(format!(
                "{}: the folder of design `{}` is missing (its row is in batch.json)",
                dir.display(),
                row.design
            )));
        }
        let set = OutputSet::begin(&out.join(&row.design))?;
        link_tree(&from, set.root()).map_err(|e| set.explain(e))?;
        set.commit()?;
    }
    let sources = shards[0].1.sources.clone();
    let report = BatchReport::new(sources, rows.into_iter().map(|(_, r)| r).collect(), None);
    write_report(out, &report)?;
    let mut timings = String::from("design,elapsed_s,socps,computed\n");
    for (dir, _, _) in &shards {
        for line in timings_lines(dir) {
            timings.push_str(&line);
            timings.push('\n');
        }
    }
    crate::report::write_atomic(&out.join("timings.csv"), timings.as_bytes())?;
    Ok(report)
}
