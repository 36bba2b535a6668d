//! `contributors.csv` and the top contributor of a design.

use std::path::Path;

use super::{Contributions, Figure};
use crate::report::results::num;
use crate::Result;
use serde::{Deserialize, Serialize};

/// The columns of `contributors.csv`, in order.
pub const CSV_HEADER: [&str; 13] = [
    "sources",
    "group",
    "kind",
    "members",
    "orientation_rad",
    "orientation_share",
    "position_m",
    "position_share",
    "assembly_margin",
    "assembly_margin_share",
    "orientation_from_clearances_rad",
    "position_from_clearances_m",
    "assembly_margin_from_clearances",
];

/// One row of `contributors.csv` (the columns of [`CSV_HEADER`]): a group's contributions
/// to the three figures of one source set, in the figures' units; `None` (an empty cell)
/// where the figure could not be differentiated (see its [`FigureOutcome`](super::FigureOutcome)). The last
/// three are the part of each contribution that comes from the group's clearances (the
/// rest is from its geometric errors).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContributorRow {
    /// `all` or `clearances`.
    pub sources: String,
    pub group: String,
    /// `joint`, `link` or `closure`.
    pub kind: String,
    /// Member names, space separated.
    pub members: String,
    pub orientation_rad: Option<f64>,
    pub orientation_share: Option<f64>,
    pub position_m: Option<f64>,
    pub position_share: Option<f64>,
    pub assembly_margin: Option<f64>,
    pub assembly_margin_share: Option<f64>,
    pub orientation_from_clearances_rad: Option<f64>,
    pub position_from_clearances_m: Option<f64>,
    pub assembly_margin_from_clearances: Option<f64>,
}

/// The rows of `contributors.csv`: per source set, one per group in the file's order.
pub fn rows(sets: &[Contributions]) -> Vec<ContributorRow> {
    let mut out = Vec::new();
    for set in sets {
        for g in &set.groups {
            let [o, p, t] = Figure::ALL.map(|f| g.of(f).copied());
            out.push(ContributorRow {
                sources: set.sources.clone(),
                group: g.group.clone(),
                kind: g.kind.name().to_string(),
                members: g.members.join(" "),
                orientation_rad: o.map(|c| c.value),
                orientation_share: o.map(|c| c.share),
                position_m: p.map(|c| c.value),
                position_share: p.map(|c| c.share),
                assembly_margin: t.map(|c| c.value),
                assembly_margin_share: t.map(|c| c.share),
                orientation_from_clearances_rad: o.map(|c| c.from_clearances),
                position_from_clearances_m: p.map(|c| c.from_clearances),
                assembly_margin_from_clearances: t.map(|c| c.from_clearances),
            });
        }
    }
    out
}

/// The text of `contributors.csv`: [`CSV_HEADER`], then [`rows`], numbers written as in
/// results.csv (shortest round-trip text).
pub fn csv_text(sets: &[Contributions]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let cell = |v: Option<f64>| v.map_or(String::new(), num);
    // Writing into memory cannot fail.
    let _ = w.write_record(CSV_HEADER);
    for r in rows(sets) {
        let text = crate::report::csv_cell::text_cell;
        let mut record = vec![text(&r.sources), text(&r.group), r.kind, text(&r.members)];
        record.extend(
            [
                r.orientation_rad,
                r.orientation_share,
                r.position_m,
                r.position_share,
                r.assembly_margin,
                r.assembly_margin_share,
                r.orientation_from_clearances_rad,
                r.position_from_clearances_m,
                r.assembly_margin_from_clearances,
            ]
            .map(cell),
        );
        let _ = w.write_record(&record);
    }
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Reads a `contributors.csv` back (e.g. for a report over a batch folder).
pub fn read_csv(path: &Path) -> Result<Vec<ContributorRow>> {
    let bad = |message: String| crate::Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, message),
    };
    let mut r = csv::Reader::from_path(path).map_err(|e| bad(e.to_string()))?;
    let header: Vec<String> = r
        .headers()
        .map_err(|e| bad(e.to_string()))?
        .iter()
        .map(String::from)
        .collect();
    if header != CSV_HEADER {
        return Err(bad(format!(
            "not a contributors.csv: expected the columns {}",
            CSV_HEADER.join(",")
        )));
    }
    r.deserialize()
        .collect::<std::result::Result<Vec<ContributorRow>, _>>()
        .map_err(|e| bad(e.to_string()))
}

/// Writes [`csv_text`] to `path` atomically.
pub fn write_csv(path: &Path, sets: &[Contributions]) -> Result<()> {
    crate::report::write_atomic(path, csv_text(sets).as_bytes())
}
