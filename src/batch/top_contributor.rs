//! The top contributor of a design: the tolerance group to tighten first, from the
//! contributions of `contributors.csv` and the design's requirements.

use super::record::TopContributor;
use crate::contributors::{Contributions, Figure, FigureOutcome};
use crate::model::Requirements;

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
                end_effector: None,
                effector: 0,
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
