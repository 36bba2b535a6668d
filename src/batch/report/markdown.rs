//! `report.md`: the same tables as `report.html` in GitHub-flavoured Markdown, for a
//! hardware repository that commits its batch folder; pictures are linked relative to
//! the folder (a Markdown viewer shows them beside the file, none is fetched).

use std::fmt::Write;
use std::path::Path;

use super::files::{design_files, DesignFiles, Picture, Table, CONTRIBUTORS_CSV};
use super::text::{md, md_code_block, percent, pose, sig, url_path, verdict_line};
use super::{ranked, shown_rows, status_text, Place};
use crate::batch::{BatchReport, DesignRow, DesignStatus};

/// The Markdown report of `report`, reading the tables under `dir`.
pub fn markdown(report: &BatchReport, dir: &Path) -> String {
    let order = ranked(report);
    let mut out = head(report, &order);
    for (place, p) in order.iter().enumerate() {
        let k = p.row;
        let files = design_files(dir, &report.rows[k].design, false);
        design(&mut out, &report.rows[k], place, &files);
    }
    out
}

/// The report up to the designs' sections: title, counts and the ranked table.
pub(super) fn head(report: &BatchReport, order: &[Place]) -> String {
    let mut out = format!(
        "# paratol batch: {} designs\n\n{}\n\n",
        report.designs,
        md(&super::counts_line(report))
    );
    ranking(&mut out, report, order);
    out
}

/// A status, bold when it is not `ok`.
fn status(r: &DesignRow) -> String {
    match r.status {
        DesignStatus::Ok => status_text(r.status).into(),
        s => format!("**{}**", status_text(s)),
    }
}

/// The verdicts of a row in one table cell, failing ones bold and marked ✗.
fn verdicts(r: &DesignRow) -> String {
    if r.requirements.is_empty() {
        return "none".into();
    }
    let each = r.requirements.iter().map(|v| {
        let text = format!(
            "{} ({}): {}",
            md(&super::text::requirement_name(v)),
            md(&v.sources),
            md(&verdict_line(v))
        );
        if v.met {
            format!("✓ {text}")
        } else {
            format!("**✗ {text}**")
        }
    });
    each.collect::<Vec<_>>().join("<br>")
}

fn ranking(out: &mut String, report: &BatchReport, order: &[Place]) {
    out.push_str(
        "## Designs, best first\n\n\
         | # | design | status | requirements | margin | assembles | max t* | max E* [J] | \
         max orientation UB [µrad] | max position UB [µm] | certified | top contributor | \
         robots |\n\
         |---:|---|---|---|---:|---:|---:|---:|---:|---:|---:|---|---|\n",
    );
    for (place, p) in order.iter().enumerate() {
        let r = &report.rows[p.row];
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            place + 1,
            md(&r.design),
            status(r),
            verdicts(r),
            percent(p.margin),
            percent(r.assemble_fraction),
            sig(r.max_assembly_margin),
            sig(r.max_energy_j),
            sig(r.max_orientation_error_ub_rad.map(|v| v * 1e6)),
            sig(r.max_position_error_ub_m.map(|v| v * 1e6)),
            percent(r.certified_fraction),
            md(&super::contributor_text(r)),
            md(&crate::batch::ranked::robots(r))
        );
    }
    out.push('\n');
}

pub(super) fn design(out: &mut String, r: &DesignRow, place: usize, files: &DesignFiles) {
    let _ = writeln!(
        out,
        "## {}. {} — {}\n\nfile {}{}\n",
        place + 1,
        md(&r.design),
        status(r),
        md(&r.file),
        r.variant_row
            .map_or(String::new(), |n| format!(", variant table row {n}"))
    );
    if !r.message.is_empty() {
        out.push_str(&md_code_block(&r.message));
        out.push('\n');
    }
    if r.status == DesignStatus::InputError {
        return;
    }
    let links: Vec<String> = files
        .tables
        .iter()
        .map(|t| format!("[{}]({})", md(t), url_path(t)))
        .collect();
    if !links.is_empty() {
        let _ = writeln!(out, "tables: {}\n", links.join(" · "));
    }
    if !r.requirements.is_empty() {
        out.push_str(
            "| requirement | sources | value | | limit | verdict |\n|---|---|---:|---|---:|---|\n",
        );
        for v in &r.requirements {
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} | {} |",
                md(&super::text::requirement_name(v)),
                md(&v.sources),
                super::text::requirement_value(&v.name, v.value),
                super::text::requirement_relation(&v.name),
                super::text::requirement_value(&v.name, Some(v.limit)),
                if v.met { "✓ met" } else { "**✗ not met**" }
            );
        }
        out.push('\n');
    }
    if r.assemble_fraction.is_some() || r.certified_fraction.is_some() {
        out.push_str("| figure | maximum | at |\n|---|---:|---|\n");
        for (name, value, at) in shown_rows(r) {
            let _ = writeln!(out, "| {name} | {value} | {} |", md(&pose(at)));
        }
        out.push('\n');
    }
    let robots = super::population::robot_rows(r);
    if !robots.is_empty() {
        out.push_str("| robots | |\n|---|---|\n");
        for (name, value) in robots {
            let _ = writeln!(out, "| {} | {} |", md(&name), md(&value));
        }
        out.push('\n');
    }
    contributors(out, r, files);
    maps(out, files);
}

fn image(out: &mut String, p: &Picture, alt: &str) {
    match &p.bytes {
        Ok(_) => {
            let _ = writeln!(out, "![{}]({})\n", md(alt), url_path(&p.rel));
        }
        Err(e) => {
            let _ = writeln!(out, "{} could not be read: {}\n", md(&p.rel), md(e));
        }
    }
}

fn contributors(out: &mut String, r: &DesignRow, files: &DesignFiles) {
    out.push_str("### Which tolerance to change\n\n");
    let Some(folder) = &files.folder else {
        let _ = writeln!(out, "No folder {}/ in the batch folder.\n", md(&r.design));
        return;
    };
    if let Some(line) = super::change_first(r) {
        let _ = writeln!(out, "**{}**\n", md(&line));
    }
    match &files.chart {
        Some(p) => image(out, p, &format!("contributor chart of {}", r.design)),
        None => {
            let _ = writeln!(out, "No contributor chart in {}/.\n", md(folder));
        }
    }
    let _ = match &files.contributors {
        Table::Absent => writeln!(out, "No {CONTRIBUTORS_CSV} in {}/.\n", md(folder)),
        Table::Unreadable(e) => writeln!(
            out,
            "{}/{CONTRIBUTORS_CSV} could not be read: {}\n",
            md(folder),
            md(e)
        ),
        Table::Read { header, rows } => {
            let figure = r.top_contributor.as_ref().map(|c| c.figure.as_str());
            let shown = super::contrib::shown(header, rows, figure);
            table(out, &shown);
            match super::contrib::more_rows(shown.more) {
                Some(more) => writeln!(out, "{more} in {}/{CONTRIBUTORS_CSV}.\n", md(folder)),
                None => Ok(()),
            }
        }
    };
}

fn table(out: &mut String, shown: &super::contrib::Shown) {
    let line = |cells: Vec<String>| format!("| {} |\n", cells.join(" | "));
    out.push_str(&line(shown.header.iter().map(|h| md(h)).collect()));
    let rule = shown
        .header
        .iter()
        .enumerate()
        .map(|(i, _)| {
            let numeric = shown
                .rows
                .first()
                .is_some_and(|r| r.get(i).is_some_and(|c| c.0 == "num"));
            if numeric { "---:" } else { "---" }.to_string()
        })
        .collect();
    out.push_str(&line(rule));
    for row in &shown.rows {
        out.push_str(&line(row.iter().map(|(_, c)| md(c)).collect()));
    }
    out.push('\n');
}

fn maps(out: &mut String, files: &DesignFiles) {
    let Some(folder) = &files.folder else {
        return;
    };
    out.push_str("### Maps over the workspace\n\n");
    if files.maps.is_empty() {
        let _ = writeln!(out, "{}\n", md(&super::no_maps(folder)));
    }
    for p in &files.maps {
        image(out, p, &format!("maps {}", p.rel));
    }
}
