//! A design folder checked before `--resume` keeps it or `merge` joins it, so no edited,
//! truncated or planted file is presented as a result (docs/batch.md, "Verified, not
//! trusted"):
//!
//! - `files.sha256` (written last when the folder is made, `sha256sum -c` format) lists
//!   every other file of the folder with its SHA-256; the folder must hold exactly those
//!   files, each with that digest, all regular files (no link, FIFO or device);
//! - `row.json` must parse and agree with `input_hash` and with the folder's tables: the
//!   status, requirement verdicts, maxima and fractions of each `summary.json`, and as
//!   many `results.csv` rows as the summary has poses; for a population design, the
//!   population figures and verdicts of its summary.json and population.csv.
//!
//! A failure is a [`Mismatch`] naming the file; `--resume` recomputes the design, `merge`
//! refuses the shard.

use std::collections::BTreeMap;
use std::path::Path;

use super::files::{DIGESTS_FILE, HASH_FILE, ROW_FILE};
use super::record::{DesignRow, DesignStatus};
use crate::model::digest::sha256_hex;
use crate::model::GeomMode;
use crate::problem::SourceSet;
use crate::report::atomic::fs::{self, read_result, Kind};
use crate::report::study_files::Studies;

/// Largest file a design folder may hold (a picture of a dense grid is a few MB).
pub const MAX_RESULT_BYTES: u64 = 1 << 30;

/// Why a folder is not a finished design: the file (relative to the folder) and what is
/// wrong with it.
#[derive(Debug, Clone, PartialEq)]
pub struct Mismatch {
    pub file: String,
    pub why: String,
}

impl std::fmt::Display for Mismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.file, self.why)
    }
}

fn bad(file: &str, why: impl Into<String>) -> Mismatch {
    Mismatch {
        file: file.to_string(),
        why: why.into(),
    }
}

/// Every regular file under `dir` (relative, `/`-separated) but the digest list, sorted.
/// A link or special file is a mismatch naming it.
fn files(dir: &Path, rel: &str, out: &mut Vec<String>) -> Result<(), Mismatch> {
    let list = std::fs::read_dir(dir).map_err(|e| bad(rel, e.to_string()))?;
    for e in list {
        let e = e.map_err(|e| bad(rel, e.to_string()))?;
        let name = e.file_name().to_string_lossy().into_owned();
        let path = if rel.is_empty() {
            name.clone()
        } else {
            format!("{rel}/{name}")
        };
        match e.file_type().map_or(Kind::Special, fs::of_type) {
            Kind::Dir => files(&e.path(), &path, out)?,
            Kind::File if path == DIGESTS_FILE => {}
            Kind::File => out.push(path),
            k => return Err(bad(&path, fs::refusal(k))),
        }
    }
    Ok(())
}

fn read(dir: &Path, rel: &str) -> Result<Vec<u8>, Mismatch> {
    read_result(&dir.join(rel), MAX_RESULT_BYTES).map_err(|e| bad(rel, e.to_string()))
}

/// The digest list of the folder `dir`, as written into `files.sha256`.
pub fn digests(dir: &Path) -> Result<String, Mismatch> {
    Ok(read_all(dir)?.0)
}

/// The bytes of a verified folder's files that are parsed after the digests (row,
/// hash, summaries, tables): each file is read once, so what is checked against the row
/// is what was hashed.
pub struct Files(BTreeMap<String, Vec<u8>>);

impl Files {
    fn get(&self, rel: &str) -> Result<&[u8], Mismatch> {
        self.0
            .get(rel)
            .map(Vec::as_slice)
            .ok_or_else(|| bad(rel, "missing from the folder"))
    }
}

/// Whether the verification parses `rel` after hashing it (the pictures are only hashed).
fn parsed(rel: &str) -> bool {
    rel == ROW_FILE
        || rel == HASH_FILE
        || rel.ends_with("summary.json")
        || rel.ends_with("results.csv")
        || rel == "population.csv"
}

/// The digest list of `dir` and the bytes of its [`parsed`] files.
fn read_all(dir: &Path) -> Result<(String, Files), Mismatch> {
    let mut list = Vec::new();
    files(dir, "", &mut list)?;
    list.sort();
    let mut text = String::new();
    let mut kept = BTreeMap::new();
    for rel in list {
        let bytes = read(dir, &rel)?;
        text.push_str(&sha256_hex(&bytes));
        text.push_str("  ");
        text.push_str(&rel);
        text.push('\n');
        if parsed(&rel) {
            kept.insert(rel, bytes);
        }
    }
    Ok((text, Files(kept)))
}

/// A digest list as a map file → digest.
fn listed(text: &str) -> BTreeMap<&str, &str> {
    text.lines()
        .filter_map(|l| l.split_once("  "))
        .map(|(d, f)| (f, d))
        .collect()
}

/// The folder's files are exactly those of its digest list, with those digests; the
/// bytes of those read back then.
pub fn check_digests(dir: &Path) -> Result<Files, Mismatch> {
    let recorded = read(dir, DIGESTS_FILE)?;
    let recorded = String::from_utf8_lossy(&recorded).into_owned();
    let (now, bytes) = read_all(dir)?;
    if recorded == now {
        return Ok(bytes);
    }
    let (was, is) = (listed(&recorded), listed(&now));
    let changed = was
        .iter()
        .find(|(f, d)| is.get(*f) != Some(*d))
        .map(|(f, _)| *f)
        .or_else(|| is.keys().find(|f| !was.contains_key(*f)).copied())
        .unwrap_or(DIGESTS_FILE);
    Err(bad(
        changed,
        format!("added, removed or changed since the folder was written (see {DIGESTS_FILE})"),
    ))
}

/// The row of a verified folder: digests, then the row against the hash and the tables.
/// `hash` is the input hash the row must have (None: the row's own, for `merge`).
pub fn verified_row(
    dir: &Path,
    hash: Option<&str>,
    studies: Studies,
) -> Result<DesignRow, Mismatch> {
    let files = check_digests(dir)?;
    let row: DesignRow = serde_json::from_slice(files.get(ROW_FILE)?)
        .map_err(|e| bad(ROW_FILE, format!("not a paratol row: {e}")))?;
    let recorded = String::from_utf8_lossy(files.get(HASH_FILE)?)
        .trim()
        .to_string();
    if recorded != row.input_hash || hash.is_some_and(|h| h != recorded) {
        return Err(bad(
            HASH_FILE,
            "does not match the design's inputs or its row.json",
        ));
    }
    if row.status != DesignStatus::InputError {
        check_tables(&files, &row, studies)?;
    }
    Ok(row)
}

/// A number of summary.json (None for `null`).
fn number(v: &serde_json::Value, key: &str) -> Option<f64> {
    v.get(key).and_then(serde_json::Value::as_f64)
}

/// `a` and `b` agree: equal, or `b` null where `a` is not finite (JSON has no infinity).
fn same(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (Some(x), Some(y)) => x == y,
        (Some(x), None) => !x.is_finite(),
        (None, None) => true,
        (None, Some(_)) => false,
    }
}

/// The larger of two optional maxima.
fn max(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.max(y)),
        (a, b) => a.or(b),
    }
}

/// One source set's summary.json, checked to hold its pose counts, with as many
/// results.csv rows as it has poses.
fn summary_of(
    files: &Files,
    studies: Studies,
    set: crate::problem::SourceSet,
) -> Result<serde_json::Value, Mismatch> {
    let folder = studies.folder(Path::new(""), set);
    let rel = |f: &str| folder.join(f).to_string_lossy().replace('\\', "/");
    let (sum_rel, csv_rel) = (rel("summary.json"), rel("results.csv"));
    let s: serde_json::Value = serde_json::from_slice(files.get(&sum_rel)?)
        .map_err(|e| bad(&sum_rel, format!("not a summary: {e}")))?;
    let count = |k: &str| s.get(k).and_then(serde_json::Value::as_u64);
    let (Some(poses), Some(_), Some(_)) = (count("poses"), count("reachable"), count("certified"))
    else {
        return Err(bad(&sum_rel, "no pose counts"));
    };
    let rows = csv::Reader::from_reader(files.get(&csv_rel)?)
        .records()
        .try_fold(0u64, |n, r| r.map(|_| n + 1))
        .map_err(|e| bad(&csv_rel, e.to_string()))?;
    if rows != poses {
        let why = format!("{rows} rows, but {sum_rel} has {poses} poses");
        return Err(bad(&csv_rel, why));
    }
    Ok(s)
}

/// The row's figures and verdicts are those of the folder's summaries and tables (for a
/// population design, its summary.json and population.csv: [`super::population`]).
fn check_tables(files: &Files, row: &DesignRow, studies: Studies) -> Result<(), Mismatch> {
    let draws = row.geometric_errors == Some(GeomMode::Draws);
    let (mut certified, mut reachable, mut all_certified) = (0u64, 0u64, true);
    let (mut energy, mut orient, mut pos) = (None, None, None);
    let mut assemble: Option<f64> = None;
    let mut verdicts = BTreeMap::new();
    for set in studies.sets() {
        if draws && set == SourceSet::All {
            continue;
        }
        let s = summary_of(files, studies, set)?;
        if set == SourceSet::All {
            check_worst(&s, row)?;
        }
        let count = |k: &str| s.get(k).and_then(serde_json::Value::as_u64).unwrap_or(0);
        let (r, c) = (count("reachable"), count("certified"));
        reachable += r;
        certified += c;
        all_certified &= s.get("all_certified").and_then(serde_json::Value::as_bool) == Some(true);
        let fraction = number(&s, "assemble_fraction").unwrap_or(f64::NAN);
        assemble = Some(assemble.map_or(fraction, |a| a.min(fraction)));
        energy = max(energy, number(&s, "max_energy_J"));
        orient = max(orient, number(&s, "max_orientation_error_ub_rad"));
        pos = max(pos, number(&s, "max_position_error_ub_m"));
        for r in s
            .get("requirements")
            .and_then(|r| r.as_array())
            .into_iter()
            .flatten()
        {
            let name = r
                .get("name")
                .and_then(|n| n.as_str())
                .unwrap_or("")
                .to_string();
            // An undecided verdict (bounds on both sides of its limit) is not certified.
            all_certified &= r.get("undecided").and_then(|u| u.as_bool()) != Some(true);
            let v = (
                number(r, "limit"),
                number(r, "value"),
                r.get("met").and_then(|m| m.as_bool()),
                number(r, "quantile"),
            );
            verdicts.insert((set.name().to_string(), name), v);
        }
    }
    if draws {
        let (p, errors) = population_part(files, row)?;
        certified += (errors.analysed - errors.not_certified) as u64;
        reachable += errors.analysed as u64;
        all_certified &= errors.not_certified == 0;
        if let Some(a) = p.figures.assemble_fraction {
            assemble = Some(assemble.map_or(a, |b| b.min(a)));
        }
        for r in p.requirements {
            let v = (Some(r.limit), r.value, Some(r.met), r.quantile);
            verdicts.insert((r.sources, r.name), v);
        }
    }
    let theirs: BTreeMap<_, _> = row
        .requirements
        .iter()
        .map(|r| {
            (
                (r.sources.clone(), r.name.clone()),
                (Some(r.limit), r.value, Some(r.met), r.quantile),
            )
        })
        .collect();
    let agree = theirs.len() == verdicts.len()
        && theirs.iter().all(|(k, (l, v, m, q))| {
            verdicts.get(k).is_some_and(|(l2, v2, m2, q2)| {
                same(*l, *l2) && same(*v, *v2) && m == m2 && same(*q, *q2)
            })
        });
    let met = verdicts.values().all(|(_, _, m, _)| *m == Some(true));
    let status = DesignStatus::of_run(all_certified, met);
    let fraction = (reachable > 0).then(|| certified as f64 / reachable as f64);
    let figures = same(row.max_energy_j, energy)
        && same(row.max_orientation_error_ub_rad, orient)
        && same(row.max_position_error_ub_m, pos)
        && row.certified_fraction == fraction
        && same(row.assemble_fraction, assemble)
        && row.requirements_met == Some(met);
    if !agree || !figures || status != row.status {
        return Err(bad(
            ROW_FILE,
            "its status, figures or requirement verdicts differ from the design's summary.json",
        ));
    }
    Ok(())
}

/// A population design's summary.json and population.csv, read and checked against the
/// row's population figures.
fn population_part(
    files: &Files,
    row: &DesignRow,
) -> Result<
    (
        super::population::PopulationFigures,
        super::population::ErrorCounts,
    ),
    Mismatch,
> {
    let (sum_rel, csv_rel) = ("summary.json", "population.csv");
    let s: serde_json::Value = serde_json::from_slice(files.get(sum_rel)?)
        .map_err(|e| bad(sum_rel, format!("not a summary: {e}")))?;
    let p = super::population::figures_of(&s).map_err(|why| bad(sum_rel, why))?;
    let errors =
        super::population::error_counts(files.get(csv_rel)?).map_err(|why| bad(csv_rel, why))?;
    if errors.rows != p.poses {
        let why = format!("{} rows, but {sum_rel} has {} poses", errors.rows, p.poses);
        return Err(bad(csv_rel, why));
    }
    if row.population.as_ref() != Some(&p.figures) {
        return Err(bad(
            ROW_FILE,
            "its population figures differ from the design's summary.json",
        ));
    }
    Ok((p, errors))
}

/// The row's mode and worst case agree with the summary of the `all` study: a worst
/// case there exactly for a `worst` row, with the row's maxima.
fn check_worst(s: &serde_json::Value, row: &DesignRow) -> Result<(), Mismatch> {
    let w = s.get("worst_case").filter(|w| !w.is_null());
    let ok = match (row.geometric_errors, w, &row.worst_case) {
        (Some(GeomMode::Single), None, None) => true,
        (Some(GeomMode::Worst), None, None) => true,
        (Some(GeomMode::Worst), Some(w), Some(r)) => {
            same(
                r.worst_assembly_margin_ub,
                number(w, "max_assembly_margin_ub"),
            ) && same(
                r.worst_orientation_error_ub_rad,
                number(w, "max_orientation_error_ub_rad"),
            ) && same(
                r.worst_position_error_ub_m,
                number(w, "max_position_error_ub_m"),
            )
        }
        _ => false,
    };
    if ok {
        Ok(())
    } else {
        Err(bad(
            ROW_FILE,
            "its geometric-error mode or worst case differs from the design's summary.json",
        ))
    }
}
