//! The report of a batch folder for people: `report.html` (one self-contained page: inline
//! CSS, pictures as base64 `data:` URIs, no network, no script) and `report.md` (the same
//! tables, pictures linked relative to the folder). Both show the designs ranked best
//! first with their status and requirement verdicts (value against limit, failing ones
//! marked), each design's contributor chart and table (`<design>/contributors.*`) and its
//! Fig. 5-style maps (`<design>/*_fig5.*`, written with `--plots`), saying so where a file
//! is absent.
//!
//! Everything shown is read from `batch.json` ([`BatchReport`]) and the files of the
//! folder, nothing from the clock or the folder's own path: the report of a merged
//! sharded run is the same text as the unsharded run's.

mod contrib;
mod files;
mod html;
mod markdown;
mod population;
mod rank;
#[cfg(test)]
mod tests;
mod text;

use std::path::{Path, PathBuf};

pub use contrib::CONTRIBUTOR_ROWS;
pub use files::base64;
pub use html::html;
pub use markdown::markdown;
pub use rank::{ranked, Place};

use crate::batch::{BatchReport, DesignRow, DesignStatus, WorstPose};

/// The designs (best-ranked first) whose pictures `report.html` embeds; the pictures of
/// the others are linked, so a batch of thousands of variants stays a page a browser
/// opens.
pub const EMBEDDED_DESIGNS: usize = 25;

/// Write `dir/report.html` and `dir/report.md` (each whole or not at all); returns their
/// paths.
pub fn write(report: &BatchReport, dir: &Path) -> crate::Result<[PathBuf; 2]> {
    let paths = [dir.join("report.html"), dir.join("report.md")];
    let order = ranked(report);
    // Both reports built in one pass over the designs: each folder listed and its
    // contributors table read once, a picture's bytes only where report.html embeds it
    // (the EMBEDDED_DESIGNS best-ranked), and nothing of a design kept past its sections.
    let mut page = html::head(report, &order);
    let mut text = markdown::head(report, &order);
    for (place, p) in order.iter().enumerate() {
        let (k, row) = (p.row, &report.rows[p.row]);
        let files = files::design_files(dir, &row.design, place < EMBEDDED_DESIGNS);
        html::design(&mut page, row, k, place, &files);
        markdown::design(&mut text, row, place, &files);
    }
    html::tail(&mut page);
    crate::report::write_atomic(&paths[0], page.as_bytes())?;
    crate::report::write_atomic(&paths[1], text.as_bytes())?;
    Ok(paths)
}

/// The status as a reader says it.
fn status_text(s: DesignStatus) -> &'static str {
    match s {
        DesignStatus::Ok => "ok",
        DesignStatus::RequirementsFailed => "requirements failed",
        DesignStatus::NotCertified => "not certified",
        DesignStatus::InputError => "input error",
    }
}

/// `12 designs (sources: all, clearances): 3 ok, 7 requirements failed, …`.
fn counts_line(r: &BatchReport) -> String {
    let plural = |n: usize, one: &str| format!("{n} {one}{}", if n == 1 { "" } else { "s" });
    format!(
        "{} (sources: {}): {} ok, {} failed requirements, {} not certified, {}.",
        plural(r.designs, "design"),
        r.sources.join(", "),
        r.ok,
        r.requirements_failed,
        r.not_certified,
        plural(r.input_error, "input error")
    )
}

/// The sentence saying which tolerance to change first, from the row's top contributor.
fn change_first(r: &DesignRow) -> Option<String> {
    r.top_contributor.as_ref().map(|c| {
        let figure = match c.figure.as_str() {
            "orientation" => "the worst-case orientation error",
            "position" => "the worst-case position error",
            "assembly_margin" => "the assembly margin t*",
            other => other,
        };
        format!(
            "Change first: {} ({} of {figure}).",
            c.group,
            text::percent(Some(c.share))
        )
    })
}

/// `pass1 (position, 62.5 %)`, or `—`.
fn contributor_text(r: &DesignRow) -> String {
    r.top_contributor.as_ref().map_or("—".into(), |c| {
        format!(
            "{} ({}, {})",
            c.group,
            c.figure,
            text::percent(Some(c.share))
        )
    })
}

/// The worst-case figures of a row: name with unit, value, where.
fn shown_rows(r: &DesignRow) -> [(&'static str, String, Option<&WorstPose>); 6] {
    let scaled = |v: Option<f64>| text::sig(v.map(|v| v * 1e6));
    [
        (
            "assembles (fraction of reachable poses)",
            text::percent(r.assemble_fraction),
            None,
        ),
        (
            "assembly margin t*",
            text::sig(r.max_assembly_margin),
            r.worst_assembly_margin_at.as_ref(),
        ),
        (
            "assembly energy E* [J]",
            text::sig(r.max_energy_j),
            r.worst_energy_at.as_ref(),
        ),
        (
            "orientation error UB [µrad]",
            scaled(r.max_orientation_error_ub_rad),
            r.worst_orientation_at.as_ref(),
        ),
        (
            "position error UB [µm]",
            scaled(r.max_position_error_ub_m),
            r.worst_position_at.as_ref(),
        ),
        (
            "certified (of reachable poses)",
            text::percent(r.certified_fraction),
            None,
        ),
    ]
}

fn no_maps(folder: &str) -> String {
    format!(
        "No maps in {folder}/: they are drawn when the batch runs with --plots, for a \
         workspace grid over exactly two coordinates."
    )
}
