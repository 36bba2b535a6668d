//! `contributors.csv` and the top contributor of a design.

use std::path::Path;

use super::{Contributions, Figure, FigureOutcome};
use crate::batch::TopContributor;
use crate::model::Requirements;
use crate::report::results::num;
use crate::Result;

/// The columns of `contributors.csv`, in order.
pub const CSV_HEADER: [&str; 10] = [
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
];

/// The text of `contributors.csv`: one row per source set and group (groups in the
/// file's order), members separated by spaces; a contribution that could not be computed
/// (see each figure's [`FigureOutcome`]) is empty.
pub fn csv_text(sets: &[Contributions]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut rows: Vec<Vec<String>> = vec![CSV_HEADER.iter().map(|s| s.to_string()).collect()];
    for set in sets {
        for g in &set.groups {
            let mut row = vec![
                set.sources.clone(),
                g.group.clone(),
                g.kind.name().to_string(),
                g.members.join(" "),
            ];
            for f in Figure::ALL {
                match g.of(f) {
                    Some(c) => row.extend([num(c.value), num(c.share)]),
                    None => row.extend([String::new(), String::new()]),
                }
            }
            rows.push(row);
        }
    }
    for row in rows {
        // Writing into memory cannot fail.
        let _ = w.write_record(&row);
    }
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Writes [`csv_text`] to `path` atomically.
pub fn write_csv(path: &Path, sets: &[Contributions]) -> Result<()> {
    crate::report::write_atomic(path, csv_text(sets).as_bytes())
}

/// The limit the design's requirements put on a figure: `max_orientation_error`,
/// `max_position_error`, and t* ≤ 1 when it must assemble everywhere.
fn limit(f: Figure, r: &Requirements) -> Option<f64> {
    match f {
        Figure::Orientation => r.max_orientation_error,
        Figure::Position => r.max_position_error,
        Figure::AssemblyMargin => r.assemble_fraction.filter(|&a| a >= 1.0).map(|_| 1.0),
    }
    .filter(|l| *l > 0.0)
}

/// The group to tighten first: the one with the largest (positive) share of the figure
/// whose requirement is most violated (largest value / limit over the figures that have a
/// requirement and the source sets run), else of the largest position error. Figures
/// whose contributions could not be computed are passed over; None when none is left or
/// no group has a positive share.
pub fn top_contributor(
    sets: &[Contributions],
    requirements: &Requirements,
) -> Option<TopContributor> {
    let mut ranked: Vec<(f64, &Contributions, Figure)> = Vec::new();
    for set in sets {
        for f in Figure::ALL {
            let fig = set.figure(f);
            let (Some(v), FigureOutcome::Computed) = (fig.value, &fig.outcome) else {
                continue;
            };
            match limit(f, requirements) {
                Some(l) => ranked.push((v / l, set, f)),
                // Without a requirement only the position error is a candidate, ranked
                // after every figure that has one.
                None if f == Figure::Position => ranked.push((f64::NEG_INFINITY, set, f)),
                None => {}
            }
        }
    }
    let position = |set: &Contributions| set.figure(Figure::Position).value.unwrap_or(0.0);
    ranked.sort_by(|a, b| {
        b.0.total_cmp(&a.0)
            .then_with(|| position(b.1).total_cmp(&position(a.1)))
    });
    ranked.into_iter().find_map(|(_, set, f)| {
        set.groups
            .iter()
            .filter_map(|g| g.of(f).map(|c| (g, c.share)))
            .filter(|(_, s)| *s > 0.0)
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(g, share)| TopContributor {
                group: g.group.clone(),
                figure: f.name().to_string(),
                share,
            })
    })
}
