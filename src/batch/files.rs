//! The files of a batch: `batch.csv` (the rows flattened, numbers as in results.csv),
//! `batch.json` (the [`BatchReport`]), `timings.csv` (wall time, not deterministic), and
//! in each design folder `row.json` and `input_hash`, from which `--resume` and `merge`
//! read a finished design back.

use std::path::Path;

use super::record::{BatchReport, DesignRow, TopContributor, WorstPose};
use crate::error::{Error, Result};
use crate::report::atomic::fs::read_result;
use crate::report::csv_cell::text_cell;
use crate::report::results::num;
use crate::report::study_files::pretty;

/// The columns of batch.csv, in order.
pub const COLUMNS: [&str; 19] = [
    "design",
    "file",
    "variant_row",
    "status",
    "message",
    "requirements_met",
    "assemble_fraction",
    "max_assembly_margin",
    "max_energy_J",
    "max_orientation_error_ub_rad",
    "max_position_error_ub_m",
    "certified_fraction",
    "worst_assembly_margin_at",
    "worst_energy_at",
    "worst_orientation_at",
    "worst_position_at",
    "top_contributor",
    "failed_requirements",
    "input_hash",
];

// The names are the output layer's, which must know them to replace a design folder whole.
pub use crate::report::file_names::{DESIGN_FILES, DIGESTS_FILE, HASH_FILE, ROW_FILE};

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), num)
}

/// `x_m=-0.1;z_m=-0.5`: the grid coordinates of a worst pose (SI, column names).
pub fn pose_text(p: &Option<WorstPose>) -> String {
    p.as_ref().map_or(String::new(), |p| {
        let parts: Vec<String> =
            p.at.iter()
                .map(|(k, v)| format!("{k}={}", num(*v)))
                .collect();
        parts.join(";")
    })
}

/// `group=…;figure=…;share=…`.
pub fn contributor_text(t: &Option<TopContributor>) -> String {
    t.as_ref().map_or(String::new(), |t| {
        format!(
            "group={};figure={};share={}",
            t.group,
            t.figure,
            num(t.share)
        )
    })
}

/// `name@sources` of each requirement not met, `;`-separated (`name@q99@sources` for a
/// population's quantile limit).
fn failed(row: &DesignRow) -> String {
    let names: Vec<String> = row
        .requirements
        .iter()
        .filter(|r| !r.met)
        .map(super::ranked::verdict_name)
        .collect();
    names.join(";")
}

/// One batch.csv row (same length as [`COLUMNS`]); text cells escaped against formula
/// injection ([`text_cell`]), numbers written as numbers.
pub fn csv_row(r: &DesignRow) -> Vec<String> {
    vec![
        text_cell(&r.design),
        text_cell(&r.file),
        r.variant_row.map_or(String::new(), |v| v.to_string()),
        r.status.name().to_string(),
        text_cell(&r.message),
        r.requirements_met.map_or(String::new(), |m| m.to_string()),
        opt(r.assemble_fraction),
        opt(r.max_assembly_margin),
        opt(r.max_energy_j),
        opt(r.max_orientation_error_ub_rad),
        opt(r.max_position_error_ub_m),
        opt(r.certified_fraction),
        text_cell(&pose_text(&r.worst_assembly_margin_at)),
        text_cell(&pose_text(&r.worst_energy_at)),
        text_cell(&pose_text(&r.worst_orientation_at)),
        text_cell(&pose_text(&r.worst_position_at)),
        text_cell(&contributor_text(&r.top_contributor)),
        text_cell(&failed(r)),
        r.input_hash.clone(),
    ]
}

fn csv_error(e: impl std::fmt::Display) -> Error {
    Error::Usage(format!("cannot format batch.csv: {e}"))
}

/// The column after [`COLUMNS`]: how the design's geometric errors were taken, `single`
/// (one seeded draw: every figure is one robot's), `worst` or `draws`.
pub const MODE_COLUMN: &str = "geometric_errors";

/// The columns batch.csv adds after [`MODE_COLUMN`] when some design ran the worst case over
/// the geometric-error box.
pub const WORST_COLUMNS: [&str; 3] = [
    "worst_assembly_margin_ub",
    "worst_orientation_error_ub_rad",
    "worst_position_error_ub_m",
];

fn worst_cells(r: &DesignRow) -> [String; 3] {
    match &r.worst_case {
        Some(w) => [
            opt(w.worst_assembly_margin_ub),
            opt(w.worst_orientation_error_ub_rad),
            opt(w.worst_position_error_ub_m),
        ],
        None => Default::default(),
    }
}

/// batch.csv as text.
pub fn batch_csv(report: &BatchReport) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let worst = report.rows.iter().any(|r| r.worst_case.is_some());
    let population = report.rows.iter().any(|r| r.population.is_some());
    let mut head: Vec<&str> = COLUMNS.to_vec();
    head.push(MODE_COLUMN);
    if worst {
        head.extend(WORST_COLUMNS);
    }
    if population {
        head.extend(super::population::COLUMNS);
    }
    w.write_record(head).map_err(csv_error)?;
    for r in &report.rows {
        let mut cells = csv_row(r);
        cells.push(r.geometric_errors.map_or("", |m| m.name()).to_string());
        if worst {
            cells.extend(worst_cells(r));
        }
        if population {
            cells.extend(super::population::cells(r.population.as_ref()));
        }
        w.write_record(cells).map_err(csv_error)?;
    }
    let bytes = w.into_inner().map_err(csv_error)?;
    String::from_utf8(bytes).map_err(csv_error)
}

/// Write batch.csv and batch.json into `dir` (each atomically).
pub fn write_report(dir: &Path, report: &BatchReport) -> Result<()> {
    crate::report::write_atomic(&dir.join("batch.csv"), batch_csv(report)?.as_bytes())?;
    crate::report::write_atomic(&dir.join("batch.json"), &pretty(report)?)?;
    // The reports for people (report.html, report.md) read the design folders, so they
    // are written last, by the batch and by a merge alike.
    super::report::write(report, dir).map(|_| ())
}

/// Largest batch.json `merge` reads (a 100 000-design batch is a few hundred MB).
pub const MAX_REPORT_BYTES: u64 = 4 << 30;

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let bytes = read_result(path, MAX_REPORT_BYTES)?;
    serde_json::from_slice(&bytes).map_err(|e| Error::Sidecar {
        path: path.to_path_buf(),
        at: Some(crate::error::Location {
            line: e.line(),
            column: e.column(),
        }),
        message: format!("not a paratol batch file: {e}"),
    })
}

/// batch.json of a batch or shard folder.
pub fn read_report(dir: &Path) -> Result<BatchReport> {
    read_json(&dir.join("batch.json"))
}

/// One line of timings.csv.
#[derive(Debug, Clone, PartialEq)]
pub struct Timing {
    pub design: String,
    /// Wall time of the design in this run (0 when resumed).
    pub elapsed_s: f64,
    pub socps: usize,
    /// False when `--resume` took the design from its folder.
    pub computed: bool,
}

/// timings.csv as text.
pub fn timings_csv(timings: &[Timing]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["design", "elapsed_s", "socps", "computed"])
        .map_err(csv_error)?;
    for t in timings {
        let rec = [
            text_cell(&t.design),
            format!("{:.3}", t.elapsed_s),
            t.socps.to_string(),
            t.computed.to_string(),
        ];
        w.write_record(rec).map_err(csv_error)?;
    }
    let bytes = w.into_inner().map_err(csv_error)?;
    String::from_utf8(bytes).map_err(csv_error)
}

/// The timings of a shard's timings.csv (for `merge`); none when it is absent or not a
/// paratol timings file (it is not part of the verified results).
pub fn timings_of(dir: &Path) -> Vec<Timing> {
    let Ok(bytes) = read_result(&dir.join("timings.csv"), MAX_REPORT_BYTES) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for r in csv::Reader::from_reader(&bytes[..]).records() {
        let Ok(r) = r else { return out };
        let (Some(d), Some(e), Some(s), Some(c)) = (r.get(0), r.get(1), r.get(2), r.get(3)) else {
            continue;
        };
        if let (Ok(elapsed_s), Ok(socps), Ok(computed)) = (e.parse(), s.parse(), c.parse()) {
            out.push(Timing {
                design: d.to_string(),
                elapsed_s,
                socps,
                computed,
            });
        }
    }
    out
}

/// Write `row.json`, `input_hash` and, last, the digests of every file of the design
/// folder being written (`dir`).
pub fn write_design_files(dir: &Path, row: &DesignRow) -> Result<()> {
    crate::report::write_atomic(&dir.join(ROW_FILE), &pretty(row)?)?;
    crate::report::write_atomic(
        &dir.join(HASH_FILE),
        format!("{}\n", row.input_hash).as_bytes(),
    )?;
    let digests = super::verify::digests(dir).map_err(|m| Error::Write {
        path: dir.join(&m.file),
        reason: std::io::Error::other(m.why),
    })?;
    crate::report::write_atomic(&dir.join(DIGESTS_FILE), digests.as_bytes())
}
