//! What a design's figures are of, for both reports: one seeded draw, the worst case
//! over the geometric-error box (its certified maxima), or a population (its yield with
//! the 95 % interval and the quantiles of each robot's worst figures).

use super::text::{percent, sig};
use crate::batch::population::{BatchPopulation, RowQuantile};
use crate::batch::DesignRow;
use crate::model::GeomMode;

/// `q50 / q90 / q99` of a list, each scaled (`—` where unknown), with the upper end of
/// the 99 % quantile's interval (`open` where this many robots cannot bound it).
fn levels(q: &[RowQuantile], scale: f64) -> String {
    let v = |x: Option<f64>| sig(x.map(|x| x * scale));
    let at = |l: f64| crate::batch::population::at_level(q, l);
    let hi = at(0.99).map_or("—".into(), |q| q.hi.map_or("open".into(), |h| v(Some(h))));
    format!(
        "{} / {} / {} (99 %: 95 % upper end {hi})",
        v(at(0.5).and_then(|q| q.value)),
        v(at(0.9).and_then(|q| q.value)),
        v(at(0.99).and_then(|q| q.value)),
    )
}

fn population_rows(p: &BatchPopulation) -> Vec<(String, String)> {
    let mut rows = vec![(
        "robots".to_string(),
        format!(
            "{} drawn (seed {}), {} of them analysed in full",
            p.draws, p.seed, p.error_draws
        ),
    )];
    let y = p.yield_.as_ref().map_or("—".into(), |y| {
        format!(
            "{} ({} of {}; 95 % interval {} to {})",
            percent(Some(y.value)),
            y.count,
            y.n,
            percent(Some(y.lo)),
            percent(Some(y.hi))
        )
    });
    rows.push(("yield (robots assembling everywhere)".into(), y));
    rows.push((
        "assembling pairs of pose and robot".into(),
        percent(p.assemble_fraction),
    ));
    rows.push((
        "each robot's max t*: 50 / 90 / 99 % of the robots".into(),
        levels(&p.worst_t_star, 1.0),
    ));
    rows.push((
        "each robot's max position error UB [µm]: 50 / 90 / 99 %".into(),
        levels(&p.worst_position_error_ub_m, 1e6),
    ));
    rows.push((
        "each robot's max orientation error UB [µrad]: 50 / 90 / 99 %".into(),
        levels(&p.worst_orientation_error_ub_rad, 1e6),
    ));
    rows.push((
        "scale of the geometric tolerances for a 99 % yield".into(),
        sig(p.scale_for_99_percent_yield),
    ));
    rows
}

/// (figure, value) lines saying which robots the design's figures are of.
pub fn robot_rows(r: &DesignRow) -> Vec<(String, String)> {
    match (r.geometric_errors, &r.worst_case, &r.population) {
        (Some(GeomMode::Draws), _, Some(p)) => population_rows(p),
        (Some(GeomMode::Worst), w, _) => {
            let w = w.as_ref();
            let ub = |f: fn(&crate::batch::record::BatchWorst) -> Option<f64>, s: f64| {
                sig(w.and_then(f).map(|v| v * s))
            };
            vec![
                (
                    "geometric errors".into(),
                    "every robot of the geometric-error box (certified upper bounds); the \
                     figures above are of one seeded draw"
                        .into(),
                ),
                (
                    "max t*_max UB (≤ 1: every robot assembles everywhere)".into(),
                    ub(|w| w.worst_assembly_margin_ub, 1.0),
                ),
                (
                    "worst-case orientation error UB [µrad]".into(),
                    ub(|w| w.worst_orientation_error_ub_rad, 1e6),
                ),
                (
                    "worst-case position error UB [µm]".into(),
                    ub(|w| w.worst_position_error_ub_m, 1e6),
                ),
            ]
        }
        (Some(GeomMode::Single), _, _) => vec![(
            "geometric errors".into(),
            "a single draw: every figure is one robot's (the seeded draw of the bounds, or \
             the file's `value:` errors)"
                .into(),
        )],
        _ => Vec::new(),
    }
}
