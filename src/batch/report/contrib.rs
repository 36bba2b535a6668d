//! `contributors.csv` as the reports show it: the groups with the largest share of the
//! figure the design's top contributor was chosen on (batch.csv's `top_contributor`, the
//! figure whose requirement is most violated) first, at most [`CONTRIBUTOR_ROWS`] of them, SI columns in the units
//! a designer reads (`_m` in µm, `_rad` in µrad, `_share` in %). Columns are recognised
//! by these suffixes, so a column added to the file later is shown as written.

use super::text::{percent, sig};

/// Rows of a `contributors.csv` shown per design.
pub const CONTRIBUTOR_ROWS: usize = 12;

/// The table to draw: headers, cells (class, text) and how many rows were left out.
#[derive(Debug, Clone, PartialEq)]
pub struct Shown {
    pub header: Vec<String>,
    pub rows: Vec<Vec<(&'static str, String)>>,
    pub more: usize,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Unit {
    Micro,
    Share,
    AsWritten,
}

fn column(h: &str) -> (String, Unit) {
    if let Some(base) = h.strip_suffix("_share") {
        (format!("{base} share"), Unit::Share)
    } else if let Some(base) = h.strip_suffix("_m") {
        (format!("{base} [µm]"), Unit::Micro)
    } else if let Some(base) = h.strip_suffix("_rad") {
        (format!("{base} [µrad]"), Unit::Micro)
    } else {
        (h.to_string(), Unit::AsWritten)
    }
}

fn number(c: &str) -> Option<f64> {
    c.trim().parse::<f64>().ok()
}

fn cell(c: &str, unit: Unit) -> (&'static str, String) {
    match (unit, number(c)) {
        (Unit::Share, Some(v)) => ("num", percent(Some(v))),
        (Unit::Micro, Some(v)) => ("num", sig(Some(v * 1e6))),
        (Unit::AsWritten, Some(v)) if c.contains(['.', 'e', 'E']) || v.is_infinite() => {
            ("num", sig(Some(v)))
        }
        (_, Some(_)) => ("num", c.to_string()),
        (_, None) => ("", c.to_string()),
    }
}

/// How a row ranks: its share of `figure` when the table has that share column, else
/// the largest share it has (−∞ when none).
fn rank_key(row: &[String], header: &[String], units: &[Unit], figure: Option<&str>) -> f64 {
    let column = figure.and_then(|f| header.iter().position(|h| *h == format!("{f}_share")));
    row.iter()
        .enumerate()
        .filter(|(i, _)| match column {
            Some(c) => *i == c,
            None => units.get(*i) == Some(&Unit::Share),
        })
        .filter_map(|(_, c)| number(c).filter(|v| !v.is_nan()))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The shown part of a table read from `contributors.csv`, ranked on `figure`
/// (`orientation`, `position`, `assembly_margin`) when given.
pub fn shown(header: &[String], rows: &[Vec<String>], figure: Option<&str>) -> Shown {
    let (names, units): (Vec<String>, Vec<Unit>) = header.iter().map(|h| column(h)).unzip();
    let key: Vec<f64> = rows
        .iter()
        .map(|r| rank_key(r, header, &units, figure))
        .collect();
    let mut order: Vec<usize> = (0..rows.len()).collect();
    // Largest share first; the sort is stable, so ties keep the file's order.
    order.sort_by(|&a, &b| key[b].total_cmp(&key[a]));
    let rows_shown = order
        .iter()
        .take(CONTRIBUTOR_ROWS)
        .map(|&k| {
            let unit = |i: usize| units.get(i).copied().unwrap_or(Unit::AsWritten);
            rows[k]
                .iter()
                .enumerate()
                .map(|(i, c)| cell(c, unit(i)))
                .collect()
        })
        .collect();
    Shown {
        header: names,
        rows: rows_shown,
        more: rows.len().saturating_sub(CONTRIBUTOR_ROWS),
    }
}

/// `… 4 more rows` past the shown rows.
pub fn more_rows(more: usize) -> Option<String> {
    (more > 0).then(|| format!("… {more} more row{}", if more == 1 { "" } else { "s" }))
}
