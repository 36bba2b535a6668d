//! The order designs are shown in: the batch's own ranking ([`crate::batch::ranked`]),
//! so the report and the summary printed at the end of a run agree line for line.

use std::collections::HashMap;

use crate::batch::ranked::ranked as batch_ranking;
use crate::batch::BatchReport;

/// One design in rank order: its index in `report.rows` and its smallest relative margin
/// to its requirements (negative when one fails; None without requirements).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Place {
    pub row: usize,
    pub margin: Option<f64>,
}

/// The rows of `report` best first. The batch ranking names its designs; names are
/// unique in a batch (one folder each), and a repeated name would still take its rows in
/// batch order, so every row appears once.
pub fn ranked(report: &BatchReport) -> Vec<Place> {
    let mut taken = vec![false; report.rows.len()];
    let mut places = Vec::with_capacity(report.rows.len());
    // The rows of each name, in batch order, last first (taken by `pop`): a lookup per
    // ranked design, not a scan of the rows, so 10 000 designs rank in linear time.
    let mut rows_of: HashMap<&str, Vec<usize>> = HashMap::with_capacity(report.rows.len());
    for (k, r) in report.rows.iter().enumerate().rev() {
        rows_of.entry(r.design.as_str()).or_default().push(k);
    }
    for r in batch_ranking(report) {
        let found = rows_of.get_mut(r.design.as_str()).and_then(Vec::pop);
        if let Some(k) = found {
            taken[k] = true;
            places.push(Place {
                row: k,
                margin: r.margin,
            });
        }
    }
    // Defensive: a row the ranking did not name goes last, in batch order.
    places.extend(
        (0..report.rows.len())
            .filter(|&k| !taken[k])
            .map(|k| Place {
                row: k,
                margin: None,
            }),
    );
    places
}
