//! A population design in a batch (`geometric_errors: {mode: draws}`): the figures its
//! row carries (yield with its interval, the quantiles of each robot's worst t* and
//! errors), the population requirement verdicts, and the check of a row against the
//! folder's population summary.json and population.csv (docs/batch.md, "Populations").
//!
//! The figures are read from the population's summary.json as written (a JSON value),
//! both when the row is made and when a folder is verified, so the two agree bit for bit
//! and a row edited by hand does not.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::record::{DesignStatus, RequirementVerdict};
use crate::model::GeomMode;

/// A fraction of the robots with its 95 % Wilson interval.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RowFraction {
    pub count: usize,
    pub n: usize,
    #[serde(with = "super::number")]
    pub value: f64,
    #[serde(with = "super::number")]
    pub lo: f64,
    #[serde(with = "super::number")]
    pub hi: f64,
}

/// A quantile of the robots' worst figure over the grid with its exact 95 % interval
/// (None: unknown, or the interval's end is open with this many robots).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RowQuantile {
    #[serde(with = "super::number")]
    pub level: f64,
    #[serde(with = "super::number::option")]
    pub value: Option<f64>,
    #[serde(with = "super::number::option")]
    pub lo: Option<f64>,
    #[serde(with = "super::number::option")]
    pub hi: Option<f64>,
}

/// A population design's figures (the fields of its summary.json of the same names,
/// docs/population.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BatchPopulation {
    pub seed: u64,
    /// Robots drawn, and those of them analysed in full (error bounds, stress).
    pub draws: usize,
    pub error_draws: usize,
    /// Robots assembling at every reachable pose.
    #[serde(rename = "yield")]
    pub yield_: Option<RowFraction>,
    /// Assembling (pose, robot) pairs over the known ones.
    #[serde(with = "super::number::option")]
    pub assemble_fraction: Option<f64>,
    /// Each robot's largest t* over the grid: its 50, 90, 99 % quantiles.
    pub worst_t_star: Vec<RowQuantile>,
    /// Each fully analysed robot's largest certified error bounds over the grid (rad, m).
    pub worst_orientation_error_ub_rad: Vec<RowQuantile>,
    pub worst_position_error_ub_m: Vec<RowQuantile>,
    /// The largest scale of the geometric tolerances at which 99 % of the drawn robots
    /// assemble everywhere (None: none, or no yield curve).
    #[serde(with = "super::number::option")]
    pub scale_for_99_percent_yield: Option<f64>,
}

fn f(v: &Value, key: &str) -> Option<f64> {
    v.get(key).and_then(Value::as_f64)
}

fn count(v: &Value, key: &str) -> Result<usize, String> {
    v.get(key)
        .and_then(Value::as_u64)
        .map(|n| n as usize)
        .ok_or_else(|| format!("no `{key}`"))
}

fn fraction(v: &Value) -> Result<Option<RowFraction>, String> {
    if v.is_null() {
        return Ok(None);
    }
    let need = |k: &str| f(v, k).ok_or_else(|| format!("a fraction without `{k}`"));
    Ok(Some(RowFraction {
        count: count(v, "count")?,
        n: count(v, "n")?,
        value: need("value")?,
        lo: need("lo")?,
        hi: need("hi")?,
    }))
}

fn quantiles(v: &Value, key: &str) -> Result<Vec<RowQuantile>, String> {
    let list = v
        .get(key)
        .and_then(Value::as_array)
        .ok_or_else(|| format!("no `{key}` list"))?;
    list.iter()
        .map(|q| {
            Ok(RowQuantile {
                level: f(q, "level").ok_or_else(|| format!("`{key}`: a quantile without level"))?,
                value: f(q, "value"),
                lo: f(q, "lo"),
                hi: f(q, "hi"),
            })
        })
        .collect()
}

/// A population's summary.json, read: its figures and requirement verdicts.
#[derive(Debug, Clone, PartialEq)]
pub struct PopulationFigures {
    pub figures: BatchPopulation,
    /// Judged over the population (sources `all`).
    pub requirements: Vec<RequirementVerdict>,
    pub poses: usize,
}

/// The figures of a population summary.json (as a JSON value), or what is missing.
pub fn figures_of(s: &Value) -> Result<PopulationFigures, String> {
    if s.get("geometric_errors").and_then(Value::as_str) != Some(GeomMode::Draws.name()) {
        return Err("not the summary of a population (`geometric_errors` is not `draws`)".into());
    }
    let figures = BatchPopulation {
        seed: s.get("seed").and_then(Value::as_u64).ok_or("no `seed`")?,
        draws: count(s, "draws")?,
        error_draws: count(s, "error_draws")?,
        yield_: fraction(s.get("yield").unwrap_or(&Value::Null))?,
        assemble_fraction: f(s, "assemble_fraction"),
        worst_t_star: quantiles(s, "worst_t_star")?,
        worst_orientation_error_ub_rad: quantiles(s, "worst_orientation_error_ub_rad")?,
        worst_position_error_ub_m: quantiles(s, "worst_position_error_ub_m")?,
        scale_for_99_percent_yield: f(s, "scale_for_99_percent_yield"),
    };
    let list = s
        .get("requirements")
        .and_then(Value::as_array)
        .ok_or("no `requirements` list")?;
    let requirements = list
        .iter()
        .map(|r| {
            Ok(RequirementVerdict {
                sources: crate::problem::SourceSet::All.name().to_string(),
                name: r
                    .get("name")
                    .and_then(Value::as_str)
                    .ok_or("a requirement without name")?
                    .to_string(),
                limit: f(r, "limit").ok_or("a requirement without limit")?,
                value: f(r, "value"),
                met: r
                    .get("met")
                    .and_then(Value::as_bool)
                    .ok_or("a requirement without verdict")?,
                quantile: f(r, "quantile"),
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok(PopulationFigures {
        figures,
        requirements,
        poses: count(s, "poses")?,
    })
}

/// What population.csv says of the robots analysed in full: (pairs of pose and robot
/// analysed, of which not certified), and its number of rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ErrorCounts {
    pub analysed: usize,
    pub not_certified: usize,
    pub rows: usize,
}

/// The [`ErrorCounts`] of population.csv's text.
pub fn error_counts(csv_text: &[u8]) -> Result<ErrorCounts, String> {
    let mut r = csv::Reader::from_reader(csv_text);
    let head = r.headers().map_err(|e| e.to_string())?.clone();
    let col = |name: &str| {
        head.iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("no `{name}` column"))
    };
    let (a, n) = (col("error_robots")?, col("error_not_certified")?);
    let mut out = ErrorCounts::default();
    for rec in r.records() {
        let rec = rec.map_err(|e| e.to_string())?;
        out.rows += 1;
        let cell = |i: usize| -> Result<usize, String> {
            match rec.get(i).unwrap_or("") {
                "" => Ok(0),
                t => t.parse().map_err(|_| format!("`{t}` is not a count")),
            }
        };
        out.analysed += cell(a)?;
        out.not_certified += cell(n)?;
    }
    Ok(out)
}

/// The part of a design row a population gives, merged into the row of its other
/// studies (the clearance-only study with `--sources both`, or none): the figures, the
/// verdicts first (sources `all`), the worst of the assembly fractions, the certified
/// fraction over the pairs of pose and robot analysed in full and the poses of the
/// other studies, and the status they give. `other` is (certified, reachable,
/// all certified) of the other studies.
pub fn merge_into(
    row: &mut super::record::DesignRow,
    pop: &PopulationFigures,
    errors: ErrorCounts,
    other: (usize, usize, bool),
) {
    row.geometric_errors = Some(GeomMode::Draws);
    let mut requirements = pop.requirements.clone();
    requirements.append(&mut row.requirements);
    row.requirements = requirements;
    if let Some(a) = pop.figures.assemble_fraction {
        row.assemble_fraction = Some(row.assemble_fraction.map_or(a, |b| b.min(a)));
    }
    let certified = other.0 + errors.analysed - errors.not_certified;
    let total = other.1 + errors.analysed;
    row.certified_fraction = (total > 0).then(|| certified as f64 / total as f64);
    let met = row.requirements.iter().all(|r| r.met);
    row.requirements_met = Some(met);
    let all_certified = other.2 && errors.not_certified == 0;
    row.status = DesignStatus::of_run(all_certified, met);
    row.population = Some(pop.figures.clone());
}

/// The quantile at `level` of a list (None when absent).
pub fn at_level(q: &[RowQuantile], level: f64) -> Option<&RowQuantile> {
    q.iter().find(|q| (q.level - level).abs() < 1e-9)
}

/// The columns batch.csv adds when some design is a population.
pub const COLUMNS: [&str; 12] = [
    "population_draws",
    "population_error_draws",
    "yield",
    "yield_lo",
    "yield_hi",
    "worst_t_star_q50",
    "worst_t_star_q90",
    "worst_t_star_q99",
    "worst_t_star_q99_hi",
    "worst_position_error_ub_q99_m",
    "worst_position_error_ub_q99_hi_m",
    "worst_orientation_error_ub_q99_rad",
];

/// A population row's cells of [`COLUMNS`] (empty for other rows).
pub fn cells(p: Option<&BatchPopulation>) -> Vec<String> {
    let Some(p) = p else {
        return vec![String::new(); COLUMNS.len()];
    };
    let num = |v: Option<f64>| v.map_or(String::new(), crate::report::results::num);
    let q = |list: &[RowQuantile], level: f64, hi: bool| {
        num(at_level(list, level).and_then(|q| if hi { q.hi } else { q.value }))
    };
    let y = p.yield_.as_ref();
    vec![
        p.draws.to_string(),
        p.error_draws.to_string(),
        num(y.map(|y| y.value)),
        num(y.map(|y| y.lo)),
        num(y.map(|y| y.hi)),
        q(&p.worst_t_star, 0.5, false),
        q(&p.worst_t_star, 0.9, false),
        q(&p.worst_t_star, 0.99, false),
        q(&p.worst_t_star, 0.99, true),
        q(&p.worst_position_error_ub_m, 0.99, false),
        q(&p.worst_position_error_ub_m, 0.99, true),
        q(&p.worst_orientation_error_ub_rad, 0.99, false),
    ]
}
