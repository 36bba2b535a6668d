//! `report.html`: one self-contained page (inline CSS, pictures as `data:` URIs, no
//! script, nothing fetched), readable on screen and printed (one design per page).

use std::fmt::Write;
use std::path::Path;

use super::files::{base64, design_files, DesignFiles, Picture, Table, CONTRIBUTORS_CSV};
use super::text::{anchor, html as esc, percent, pose, sig, url_path, verdict_line};
use super::{ranked, shown_rows, status_text, Place, EMBEDDED_DESIGNS};
use crate::batch::{BatchReport, DesignRow, DesignStatus};

const STYLE: &str = "\
body{font-family:system-ui,sans-serif;margin:1.5rem auto;max-width:75rem;padding:0 1rem;\
color:#111;line-height:1.4}\
table{border-collapse:collapse;margin:.5rem 0}\
th,td{border:1px solid #bbb;padding:.2rem .45rem;text-align:left;vertical-align:top}\
th{background:#eee}td.num{text-align:right;font-variant-numeric:tabular-nums}\
.ok{color:#176117}.requirements_failed,.input_error,.fail{color:#a00}\
.not_certified{color:#8a5a00}.status,.fail{font-weight:bold}.missing{color:#555}\
img{max-width:100%;height:auto}figure{margin:.5rem 0}figcaption{color:#555;font-size:.9em}\
pre{white-space:pre-wrap;background:#f4f4f4;padding:.5rem}\
section.design{border-top:2px solid #888;margin-top:2rem}\
@media print{body{max-width:none;margin:0;font-size:10pt}a{color:inherit;text-decoration:none}\
section.design{break-before:page;border:none}figure,tr{break-inside:avoid}\
thead{display:table-header-group}}";

/// The page for `report`, reading the pictures and tables under `dir`.
pub fn html(report: &BatchReport, dir: &Path) -> String {
    let order = ranked(report);
    let mut out = head(report, &order);
    for (place, p) in order.iter().enumerate() {
        let k = p.row;
        let files = design_files(dir, &report.rows[k].design, place < EMBEDDED_DESIGNS);
        design(&mut out, &report.rows[k], k, place, &files);
    }
    tail(&mut out);
    out
}

/// The page up to the designs' sections: title, counts and the ranked table.
pub(super) fn head(report: &BatchReport, order: &[Place]) -> String {
    let mut out = String::new();
    let title = format!("paratol batch: {} designs", report.designs);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
        esc(&title),
        esc(&title)
    );
    let _ = writeln!(out, "<p>{}</p>", esc(&super::counts_line(report)));
    ranking(&mut out, report, order);
    out
}

/// The end of the page, after the designs' sections.
pub(super) fn tail(out: &mut String) {
    out.push_str("</body>\n</html>\n");
}

fn cell(out: &mut String, class: &str, text: &str) {
    match class {
        "" => write!(out, "<td>{}</td>", esc(text)),
        _ => write!(out, "<td class=\"{class}\">{}</td>", esc(text)),
    }
    .unwrap_or(());
}

/// The ranked table: one line per design, failing requirements marked.
fn ranking(out: &mut String, report: &BatchReport, order: &[Place]) {
    out.push_str(
        "<h2>Designs, best first</h2>\n<table class=\"rank\">\n<thead><tr><th>#</th>\
         <th>design</th><th>status</th><th>requirements</th><th>margin</th><th>assembles</th>\
         <th>max t*</th><th>max E* [J]</th><th>max orientation UB [µrad]</th>\
         <th>max position UB [µm]</th><th>certified</th><th>top contributor</th>\
         <th>robots</th></tr></thead>\n<tbody>\n",
    );
    for (place, p) in order.iter().enumerate() {
        let (k, r) = (p.row, &report.rows[p.row]);
        let _ = write!(
            out,
            "<tr><td class=\"num\">{}</td><td><a href=\"#{}\">{}</a></td>\
             <td class=\"status {}\">{}</td><td>",
            place + 1,
            anchor(k, &r.design),
            esc(&r.design),
            r.status.name(),
            esc(status_text(r.status))
        );
        verdict_list(out, r);
        out.push_str("</td>");
        cell(out, "num", &percent(p.margin));
        cell(out, "num", &percent(r.assemble_fraction));
        cell(out, "num", &sig(r.max_assembly_margin));
        cell(out, "num", &sig(r.max_energy_j));
        cell(
            out,
            "num",
            &sig(r.max_orientation_error_ub_rad.map(|v| v * 1e6)),
        );
        cell(out, "num", &sig(r.max_position_error_ub_m.map(|v| v * 1e6)));
        cell(out, "num", &percent(r.certified_fraction));
        cell(out, "", &super::contributor_text(r));
        cell(out, "", &crate::batch::ranked::robots(r));
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
}

/// The requirement verdicts of a row, one per line, failing ones marked ✗.
fn verdict_list(out: &mut String, r: &DesignRow) {
    if r.requirements.is_empty() {
        out.push_str("<span class=\"missing\">none</span>");
    }
    for (i, v) in r.requirements.iter().enumerate() {
        let (open, mark) = if v.met {
            ("<span>", "✓")
        } else {
            ("<span class=\"fail\">", "✗")
        };
        let _ = write!(
            out,
            "{}{open}{mark} {} ({}): {}</span>",
            if i > 0 { "<br>" } else { "" },
            esc(&super::text::requirement_name(v)),
            esc(&v.sources),
            esc(&verdict_line(v))
        );
    }
}

/// One design's section: verdicts, figures, contributors, maps.
pub(super) fn design(out: &mut String, r: &DesignRow, k: usize, place: usize, files: &DesignFiles) {
    let _ = write!(
        out,
        "<section class=\"design\" id=\"{}\">\n<h2>{}. {} — <span class=\"status {}\">{}</span>\
         </h2>\n<p>file <code>{}</code>{}</p>\n",
        anchor(k, &r.design),
        place + 1,
        esc(&r.design),
        r.status.name(),
        esc(status_text(r.status)),
        esc(&r.file),
        r.variant_row
            .map_or(String::new(), |n| format!(", variant table row {n}"))
    );
    if !r.message.is_empty() {
        let _ = writeln!(out, "<pre class=\"fail\">{}</pre>", esc(&r.message));
    }
    if r.status == DesignStatus::InputError {
        // Nothing was analysed: the message is the whole story.
        out.push_str("</section>\n");
        return;
    }
    let links: Vec<String> = files
        .tables
        .iter()
        .map(|t| format!("<a href=\"{}\">{}</a>", esc(&url_path(t)), esc(t)))
        .collect();
    if !links.is_empty() {
        let _ = writeln!(out, "<p>tables: {}</p>", links.join(" · "));
    }
    let embed = place < EMBEDDED_DESIGNS;
    requirements(out, r);
    figures(out, r);
    robots(out, r);
    contributors(out, r, files, embed);
    maps(out, files, embed);
    out.push_str("</section>\n");
}

fn requirements(out: &mut String, r: &DesignRow) {
    if r.requirements.is_empty() {
        out.push_str("<p class=\"missing\">The design's file states no requirements.</p>\n");
        return;
    }
    out.push_str(
        "<h3>Requirements</h3>\n<table>\n<thead><tr><th>requirement</th><th>sources</th>\
         <th>value</th><th></th><th>limit</th><th>verdict</th></tr></thead>\n<tbody>\n",
    );
    for v in &r.requirements {
        let (class, verdict) = if v.met {
            ("", "✓ met")
        } else {
            ("fail", "✗ not met")
        };
        out.push_str(if v.met { "<tr>" } else { "<tr class=\"fail\">" });
        cell(out, "", &super::text::requirement_name(v));
        cell(out, "", &v.sources);
        cell(
            out,
            "num",
            &super::text::requirement_value(&v.name, v.value),
        );
        cell(out, "", super::text::requirement_relation(&v.name));
        cell(
            out,
            "num",
            &super::text::requirement_value(&v.name, Some(v.limit)),
        );
        cell(out, class, verdict);
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
}

/// The maxima of the design and where they occur.
fn figures(out: &mut String, r: &DesignRow) {
    if r.assemble_fraction.is_none() && r.certified_fraction.is_none() {
        return;
    }
    out.push_str(
        "<h3>Worst cases</h3>\n<table>\n<thead><tr><th>figure</th><th>maximum</th>\
         <th>at</th></tr></thead>\n<tbody>\n",
    );
    for (name, value, at) in shown_rows(r) {
        out.push_str("<tr>");
        cell(out, "", name);
        cell(out, "num", &value);
        cell(out, "", &pose(at));
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
}

/// Which robots the figures are of: a single draw, the worst case, a population.
fn robots(out: &mut String, r: &DesignRow) {
    let rows = super::population::robot_rows(r);
    if rows.is_empty() {
        return;
    }
    out.push_str(
        "<h3>Robots</h3>\n<table>\n<thead><tr><th>figure</th><th>value</th></tr></thead>\n\
         <tbody>\n",
    );
    for (name, value) in rows {
        out.push_str("<tr>");
        cell(out, "", &name);
        cell(out, "", &value);
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
}

/// A picture as an `<img>` with a `data:` URI (or a link to the file when not embedded).
fn picture(out: &mut String, p: &Picture, alt: &str, embed: bool) {
    match &p.bytes {
        Err(reason) => {
            let _ = writeln!(
                out,
                "<p class=\"missing\">{} could not be read: {}</p>",
                esc(&p.rel),
                esc(reason)
            );
        }
        Ok(bytes) if embed => {
            let _ = writeln!(
                out,
                "<figure><img src=\"data:{};base64,{}\" alt=\"{}\">\
                 <figcaption>{}</figcaption></figure>",
                p.mime,
                base64(bytes),
                esc(alt),
                esc(&p.rel)
            );
        }
        Ok(_) => {
            let _ = writeln!(
                out,
                "<p><a href=\"{}\">{}</a> (not embedded: the report embeds the pictures \
                 of the {EMBEDDED_DESIGNS} best-ranked designs)</p>",
                esc(&url_path(&p.rel)),
                esc(&p.rel)
            );
        }
    }
}

fn missing(out: &mut String, text: &str) {
    let _ = writeln!(out, "<p class=\"missing\">{}</p>", esc(text));
}

fn contributors(out: &mut String, r: &DesignRow, files: &DesignFiles, embed: bool) {
    out.push_str("<h3>Which tolerance to change</h3>\n");
    let Some(folder) = &files.folder else {
        missing(
            out,
            &format!("No folder {}/ in the batch folder.", r.design),
        );
        return;
    };
    if let Some(line) = super::change_first(r) {
        let _ = writeln!(out, "<p><strong>{}</strong></p>", esc(&line));
    }
    match &files.chart {
        Some(p) => picture(out, p, &format!("contributor chart of {}", r.design), embed),
        None => missing(out, &format!("No contributor chart in {folder}/.")),
    }
    match &files.contributors {
        Table::Absent => missing(out, &format!("No {CONTRIBUTORS_CSV} in {folder}/.")),
        Table::Unreadable(e) => missing(
            out,
            &format!("{folder}/{CONTRIBUTORS_CSV} could not be read: {e}"),
        ),
        Table::Read { header, rows } => contributor_table(out, r, folder, header, rows),
    }
}

fn contributor_table(
    out: &mut String,
    r: &DesignRow,
    folder: &str,
    header: &[String],
    rows: &[Vec<String>],
) {
    let figure = r.top_contributor.as_ref().map(|c| c.figure.as_str());
    let table = super::contrib::shown(header, rows, figure);
    out.push_str("<table>\n<thead><tr>");
    for h in &table.header {
        let _ = write!(out, "<th>{}</th>", esc(h));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for row in &table.rows {
        out.push_str("<tr>");
        for (class, text) in row {
            cell(out, class, text);
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
    if let Some(more) = super::contrib::more_rows(table.more) {
        missing(out, &format!("{more} in {folder}/{CONTRIBUTORS_CSV}."));
    }
}

fn maps(out: &mut String, files: &DesignFiles, embed: bool) {
    let Some(folder) = &files.folder else {
        return;
    };
    out.push_str("<h3>Maps over the workspace</h3>\n");
    if files.maps.is_empty() {
        missing(out, &super::no_maps(folder));
    }
    for p in &files.maps {
        picture(out, p, &format!("maps {}", p.rel), embed);
    }
}
