//! The ranked summary printed at the end of a batch: best first — `ok` designs by their
//! margin to their requirements, then those failing a requirement (closest first), then
//! those not certified, then input errors; failing requirements marked.

use super::record::{BatchReport, DesignRow, DesignStatus, RequirementVerdict};
use crate::report::results::num;

/// One line of the ranked table.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranked {
    pub rank: usize,
    pub design: String,
    pub status: DesignStatus,
    /// The smallest relative margin over the design's requirements (negative when one
    /// fails); None without requirements.
    pub margin: Option<f64>,
    /// `name@sources` of each failing requirement.
    pub failing: Vec<String>,
    pub max_position_error_ub_m: Option<f64>,
    pub max_orientation_error_ub_rad: Option<f64>,
    pub assemble_fraction: Option<f64>,
    pub certified_fraction: Option<f64>,
    /// Which robots the figures are of ([`robots`]).
    pub robots: String,
    pub message: String,
}

/// Which robots a row's figures are of, for people: `single draw`, the worst case's
/// t*_max UB, or a population's yield with its 95 % interval.
pub fn robots(row: &DesignRow) -> String {
    use crate::model::GeomMode;
    let pct = |v: f64| format!("{:.1}", 100.0 * v);
    match (row.geometric_errors, &row.worst_case, &row.population) {
        (Some(GeomMode::Draws), _, Some(p)) => match &p.yield_ {
            Some(y) => format!(
                "{} robots: yield {}% [{}, {}]",
                p.draws,
                pct(y.value),
                pct(y.lo),
                pct(y.hi)
            ),
            None => format!("{} robots: no yield", p.draws),
        },
        (Some(GeomMode::Worst), Some(w), _) => match w.worst_assembly_margin_ub {
            Some(ub) => format!("every robot: t*max ≤ {}", num(ub)),
            None => "every robot: t*max unknown".into(),
        },
        (Some(GeomMode::Single), _, _) => "single draw".into(),
        _ => "-".into(),
    }
}

/// How far a requirement's value is inside its limit, relative: (limit − value) / limit
/// for a maximum; for "assemble everywhere" 1 − t*, t* the design's largest assembly
/// margin (met exactly, the fraction 1 says nothing of how close it came); for a
/// fraction below 1, value − limit (already relative). −∞ when no pose gives a value.
pub fn relative_margin(row: &DesignRow, r: &RequirementVerdict) -> f64 {
    let Some(v) = r.value else {
        return f64::NEG_INFINITY;
    };
    if r.name == "yield" {
        // A lower limit on the lower end of an interval: above it is inside.
        v - r.limit
    } else if r.name == "assemble" {
        match row.max_assembly_margin {
            Some(t) if r.limit >= 1.0 && r.sources == "all" => 1.0 - t,
            _ => v - r.limit,
        }
    } else if r.limit > 0.0 {
        (r.limit - v) / r.limit
    } else if v <= r.limit {
        0.0
    } else {
        f64::NEG_INFINITY
    }
}

/// `name@sources`, or `name@q99@sources` for a population's limit on a quantile.
pub fn verdict_name(r: &RequirementVerdict) -> String {
    match r.quantile {
        Some(q) => format!("{}@q{}@{}", r.name, (100.0 * q).round(), r.sources),
        None => format!("{}@{}", r.name, r.sources),
    }
}

fn margin(row: &DesignRow) -> Option<f64> {
    row.requirements
        .iter()
        .map(|r| relative_margin(row, r))
        .min_by(|a, b| a.total_cmp(b))
}

fn group(s: DesignStatus) -> u8 {
    match s {
        DesignStatus::Ok => 0,
        DesignStatus::RequirementsFailed => 1,
        DesignStatus::NotCertified => 2,
        DesignStatus::InputError => 3,
    }
}

/// The rows ranked; ties keep the batch order.
pub fn ranked(report: &BatchReport) -> Vec<Ranked> {
    let mut order: Vec<(usize, &DesignRow)> = report.rows.iter().enumerate().collect();
    let key = |r: &DesignRow| match r.status {
        DesignStatus::Ok | DesignStatus::RequirementsFailed => margin(r),
        DesignStatus::NotCertified => r.certified_fraction,
        DesignStatus::InputError => None,
    };
    order.sort_by(|(i, a), (j, b)| {
        group(a.status)
            .cmp(&group(b.status))
            // Larger first; a design without the figure after those with one.
            .then_with(|| match (key(a), key(b)) {
                (Some(x), Some(y)) => y.total_cmp(&x),
                (Some(_), None) => std::cmp::Ordering::Less,
                (None, Some(_)) => std::cmp::Ordering::Greater,
                (None, None) => std::cmp::Ordering::Equal,
            })
            .then(i.cmp(j))
    });
    order
        .into_iter()
        .enumerate()
        .map(|(k, (_, r))| Ranked {
            rank: k + 1,
            design: r.design.clone(),
            status: r.status,
            margin: margin(r),
            failing: r
                .requirements
                .iter()
                .filter(|v| !v.met)
                .map(verdict_name)
                .collect(),
            max_position_error_ub_m: r.max_position_error_ub_m,
            max_orientation_error_ub_rad: r.max_orientation_error_ub_rad,
            assemble_fraction: r.assemble_fraction,
            certified_fraction: r.certified_fraction,
            robots: robots(r),
            message: r.message.clone(),
        })
        .collect()
}

fn fixed(v: Option<f64>, scale: f64, digits: usize) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{:.*}", digits, v * scale),
        Some(v) => num(v),
        None => "-".into(),
    }
}

/// The table as text, at most `lines` designs (the rest counted), then the totals.
pub fn render(report: &BatchReport, lines: usize) -> String {
    let rows = ranked(report);
    let width = rows
        .iter()
        .map(|r| r.design.chars().count())
        .max()
        .unwrap_or(6)
        .max(6);
    let mut out = format!(
        "{:>4}  {:<width$}  {:<19}  {:>8}  {:>10}  {:>11}  {:>8}  {:<32}  failing / message\n",
        "rank", "design", "status", "margin%", "pos_ub_um", "orient_urad", "assem%", "robots"
    );
    for r in rows.iter().take(lines) {
        let note = if r.status == DesignStatus::InputError {
            first_line(&r.message)
        } else {
            r.failing
                .iter()
                .map(|f| format!("✗ {f}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        out.push_str(&format!(
            "{:>4}  {:<width$}  {:<19}  {:>8}  {:>10}  {:>11}  {:>8}  {:<32}  {note}\n",
            r.rank,
            r.design,
            r.status.name(),
            fixed(r.margin, 100.0, 1),
            fixed(r.max_position_error_ub_m, 1e6, 3),
            fixed(r.max_orientation_error_ub_rad, 1e6, 2),
            fixed(r.assemble_fraction, 100.0, 1),
            r.robots,
        ));
    }
    if rows.len() > lines {
        out.push_str(&format!("   … {} more in batch.csv\n", rows.len() - lines));
    }
    out.push_str(&format!(
        "{} designs: {} ok, {} failing requirements, {} not certified, {} input errors\n",
        report.designs,
        report.ok,
        report.requirements_failed,
        report.not_certified,
        report.input_error
    ));
    out
}

/// The first line of a message, at most 100 characters.
fn first_line(m: &str) -> String {
    let line = m.lines().next().unwrap_or("");
    match line.char_indices().nth(100) {
        Some((cut, _)) => format!("{}…", &line[..cut]),
        None => line.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::row::error_row;

    fn row(name: &str, status: DesignStatus, reqs: &[(&str, f64, f64)]) -> DesignRow {
        let input = crate::batch::DesignInput::loaded(
            name.into(),
            format!("{name}.yaml"),
            None,
            Err(crate::Error::Usage("unused".into())),
            Vec::new(),
        );
        let mut r = error_row(&input, String::new(), "h");
        r.status = status;
        r.requirements = reqs
            .iter()
            .map(|&(n, limit, v)| RequirementVerdict {
                sources: "all".into(),
                name: n.into(),
                limit,
                value: Some(v),
                met: if n == "assemble" {
                    v >= limit
                } else {
                    v <= limit
                },
                quantile: None,
            })
            .collect();
        r
    }

    #[test]
    fn best_margin_first_then_failing_then_uncertified_then_errors() {
        use DesignStatus::*;
        let rows = vec![
            row("err", InputError, &[]),
            row("tight", Ok, &[("max_position_error", 20e-6, 19e-6)]),
            row("uncertified", NotCertified, &[]),
            row(
                "far_off",
                RequirementsFailed,
                &[("max_position_error", 20e-6, 40e-6)],
            ),
            row(
                "roomy",
                Ok,
                &[("max_position_error", 20e-6, 5e-6), ("assemble", 1.0, 1.0)],
            ),
            row(
                "close",
                RequirementsFailed,
                &[("max_position_error", 20e-6, 21e-6)],
            ),
        ];
        let mut rows = rows;
        rows[4].max_assembly_margin = Some(0.5);
        let report = BatchReport::new(vec!["all".into()], rows, None);
        let order: Vec<String> = ranked(&report).into_iter().map(|r| r.design).collect();
        assert_eq!(
            order,
            ["roomy", "tight", "close", "far_off", "uncertified", "err"]
        );
        let r = ranked(&report);
        // roomy: assembles everywhere with t* ≤ 0.5 (margin 0.5), the tighter of its two.
        assert_eq!(r[0].margin, Some(0.5));
        assert!((r[1].margin.unwrap() - 0.05).abs() < 1e-12);
        assert!((r[2].margin.unwrap() + 0.05).abs() < 1e-12);
        assert_eq!(r[2].failing, ["max_position_error@all"]);
        let text = render(&report, 3);
        assert!(text.contains("✗ max_position_error@all"), "{text}");
        assert!(text.contains("… 3 more in batch.csv"), "{text}");
    }
}
