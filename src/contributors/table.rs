//! `contributors.csv` and the top contributor of a design.

use std::path::Path;

use super::{Contributions, Figure, FigureOutcome};
use crate::batch::TopContributor;
use crate::model::Requirements;
use crate::report::results::num;
use crate::Result;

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

/// The text of `contributors.csv`: one row per source set and group (groups in the
/// file's order), members separated by spaces; a contribution that could not be computed
/// (see each figure's [`FigureOutcome`]) is empty. The last three columns are the part of
/// each contribution that comes from the group's clearances (the rest is from its
/// geometric errors).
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
            for f in Figure::ALL {
                row.push(g.of(f).map_or(String::new(), |c| num(c.from_clearances)));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contributors::{Contribution, FigureSensitivity, GroupContribution};
    use crate::model::GroupKind;

    /// A set whose figures have `values` and whose groups `a`, `b` have `shares`.
    fn set(values: [f64; 3], shares: [[f64; 3]; 2]) -> Contributions {
        let figures = Figure::ALL
            .iter()
            .zip(values)
            .map(|(&figure, v)| FigureSensitivity {
                figure,
                value: Some(v),
                pose: Some(0),
                at: Vec::new(),
                direction: None,
                support: None,
                sum: None,
                outcome: FigureOutcome::Computed,
            })
            .collect();
        let c = |s: f64| {
            Some(Contribution {
                share: s,
                ..Contribution::ZERO
            })
        };
        let groups = ["a", "b"]
            .iter()
            .zip(shares)
            .map(|(name, s)| GroupContribution {
                group: name.to_string(),
                kind: GroupKind::Joint,
                members: vec![name.to_string()],
                has_tolerances: true,
                clearances: true,
                orientation: c(s[0]),
                position: c(s[1]),
                assembly_margin: c(s[2]),
            })
            .collect();
        Contributions {
            sources: "all".into(),
            step: 1e-3,
            figures,
            groups,
            socps: 0,
        }
    }

    #[test]
    fn the_most_violated_requirement_picks_the_figure() {
        // Orientation 2 mrad against 1 mrad (×2), position 30 µm against 20 µm (×1.5).
        let sets = [set([2e-3, 30e-6, 0.5], [[0.3, 0.9, 1.0], [0.7, 0.1, -1.0]])];
        let mut r = Requirements {
            max_orientation_error: Some(1e-3),
            max_position_error: Some(20e-6),
            ..Requirements::default()
        };
        let top = top_contributor(&sets, &r).expect("top");
        assert_eq!(
            (top.group.as_str(), top.figure.as_str()),
            ("b", "orientation")
        );
        // Must assemble everywhere and t* = 3: the margin is the most violated.
        let sets = [set([2e-3, 30e-6, 3.0], [[0.3, 0.9, 1.0], [0.7, 0.1, -1.0]])];
        r.assemble_fraction = Some(1.0);
        let top = top_contributor(&sets, &r).expect("top");
        assert_eq!(
            (top.group.as_str(), top.figure.as_str()),
            ("a", "assembly_margin")
        );
        // No requirement: the position error of the set where it is largest.
        let sets = [
            set([2e-3, 30e-6, 0.5], [[0.3, 0.9, 1.0], [0.7, 0.1, -1.0]]),
            set([2e-3, 40e-6, 0.5], [[0.3, 0.2, 1.0], [0.7, 0.8, -1.0]]),
        ];
        let top = top_contributor(&sets, &Requirements::default()).expect("top");
        assert_eq!((top.group.as_str(), top.figure.as_str()), ("b", "position"));
        // No positive share: none.
        let sets = [set([2e-3, 30e-6, 0.5], [[0.0; 3], [-0.1; 3]])];
        assert_eq!(top_contributor(&sets, &Requirements::default()), None);
    }
}
