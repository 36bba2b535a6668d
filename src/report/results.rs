//! `results.csv` (docs/design.md §7: contract columns first, extras after) and
//! `summary.json`, from a sweep's records.

use serde::Serialize;

use crate::model::Model;
use crate::sweep::{PoseRecord, PoseStatus, SweepResult};

/// The contract columns after the coordinates, in order (docs/design.md §7).
pub const CONTRACT: [&str; 15] = [
    "reachable",
    "assembly_margin",
    "assembles",
    "energy_J",
    "wrench_mx_Nm",
    "wrench_my_Nm",
    "wrench_mz_Nm",
    "wrench_fx_N",
    "wrench_fy_N",
    "wrench_fz_N",
    "orientation_error_lb_rad",
    "orientation_error_ub_rad",
    "position_error_lb_m",
    "position_error_ub_m",
    "status",
];

const WRENCH: [&str; 6] = ["mx_Nm", "my_Nm", "mz_Nm", "fx_N", "fy_N", "fz_N"];

/// Shortest round-trip text of a number; `inf`, `-inf`, `nan` spelled out.
pub fn num(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else {
        format!("{v}")
    }
}

pub(crate) fn safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The header: coordinates, contract columns, then the extras.
pub fn header(model: &Model, result: &SweepResult) -> Vec<String> {
    let mut h: Vec<String> = result.columns.clone();
    h.extend(CONTRACT.iter().map(|s| s.to_string()));
    h.extend(WRENCH.iter().map(|w| format!("paper_wp_{w}")));
    h.push("max_von_mises_Pa".into());
    // Outside the assembly zone: the proven bound on ½(δe* − δe_exact)ᵀK(δe* − δe_exact),
    // how far the held elastic state may be from the exact minimiser.
    h.push("energy_state_error_J".into());
    h.extend(
        [
            "assembly_status",
            "energy_status",
            "orientation_status",
            "position_status",
        ]
        .map(String::from),
    );
    h.extend(["orientation_socps", "position_socps", "socps"].map(String::from));
    h.extend(["closure_residual_m", "closure_residual_rad"].map(String::from));
    for c in &model.closures {
        h.extend(
            WRENCH
                .iter()
                .map(|w| format!("closure_{}_{w}", safe(&c.name))),
        );
    }
    h
}

/// Overall status of a row (see [`PoseStatus::of_bounds`]).
pub fn row_status(r: &PoseRecord) -> PoseStatus {
    r.analysis
        .as_ref()
        .map_or(PoseStatus::Unreachable, |a| a.status())
}

/// One CSV row (same length as [`header`]).
pub fn row(model: &Model, r: &PoseRecord) -> Vec<String> {
    let mut out: Vec<String> = r.coords.iter().map(|&v| num(v)).collect();
    let n_extra = header_extras(model);
    let Some(a) = &r.analysis else {
        out.push("false".into());
        out.extend(std::iter::repeat_n(String::new(), CONTRACT.len() - 2));
        out.push("unreachable".into());
        out.extend(std::iter::repeat_n(String::new(), n_extra));
        return out;
    };
    out.push("true".into());
    out.push(num(a.assembly_margin));
    out.push(a.assembles.to_string());
    out.push(num(a.energy));
    out.extend(a.platform_wrench.iter().map(|&v| num(v)));
    out.extend(
        [
            a.orientation.lb,
            a.orientation.ub,
            a.position.lb,
            a.position.ub,
        ]
        .map(num),
    );
    out.push(row_status(r).to_string());
    out.extend(a.paper_wrench.iter().map(|&v| num(v)));
    out.push(num(a.beam_stress.iter().map(|s| s.1).fold(0.0, f64::max)));
    out.push(
        a.held
            .as_ref()
            .map_or(String::new(), |h| num(h.state_error)),
    );
    out.extend([
        a.assembly_status.to_string(),
        a.energy_status.to_string(),
        a.orientation.status.to_string(),
        a.position.status.to_string(),
    ]);
    out.extend([a.orientation.socps, a.position.socps, a.socps].map(|n| n.to_string()));
    let asm = r.assembly.as_ref();
    out.push(asm.map_or(String::new(), |a| num(a.residual_m)));
    out.push(asm.map_or(String::new(), |a| num(a.residual_rad)));
    for w in &a.closure_wrenches {
        out.extend(w.iter().map(|&v| num(v)));
    }
    out
}

fn header_extras(model: &Model) -> usize {
    6 + 1 + 1 + 4 + 3 + 2 + 6 * model.closures.len()
}

/// results.csv as text.
pub fn results_csv(model: &Model, result: &SweepResult) -> crate::Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let to_err = |e: csv::Error| crate::Error::Usage(format!("cannot format results.csv: {e}"));
    let worst = super::results_worst::present(result);
    let mut h = header(model, result);
    if worst {
        h.extend(super::results_worst::COLUMNS.iter().map(|s| s.to_string()));
    }
    h.extend(super::results_effectors::header(model));
    w.write_record(h).map_err(to_err)?;
    for r in &result.records {
        let mut cells = row(model, r);
        if worst {
            cells.extend(super::results_worst::cells(r));
        }
        cells.extend(super::results_effectors::cells(model, r));
        w.write_record(cells).map_err(to_err)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| crate::Error::Usage(format!("cannot format results.csv: {e}")))?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// Where a maximum occurs.
#[derive(Debug, Clone, Serialize)]
pub struct Argmax {
    pub value: f64,
    /// Grid coordinates (SI), named like the CSV columns.
    pub at: serde_json::Map<String, serde_json::Value>,
}

/// summary.json (docs/design.md §7 keys first). A maximum over no pose is `null`, never NaN.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub poses: usize,
    pub reachable: usize,
    pub assemble_fraction: f64,
    #[serde(rename = "max_energy_J")]
    pub max_energy_j: Option<f64>,
    pub max_orientation_error_ub_rad: Option<f64>,
    pub max_position_error_ub_m: Option<f64>,
    /// Seconds of the run; absent in a batch design's folder, whose bytes must not depend
    /// on the machine's speed (docs/batch.md: the time is in `timings.csv`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elapsed_s: Option<f64>,
    pub socp_solves: usize,
    pub sources: String,
    /// Reachable poses whose bounds are proven (`certified` or
    /// `certified_for_energy_state`).
    pub certified: usize,
    /// Of those, the poses proven for the computed energy state (outside the assembly
    /// zone), whose state error is bounded by `max_energy_state_error_J`.
    pub certified_for_energy_state: usize,
    /// The largest proven energy-state error of those poses, J.
    #[serde(rename = "max_energy_state_error_J")]
    pub max_energy_state_error_j: Option<f64>,
    /// Reachable poses whose bounds are not proven (singular, infeasible, not converged).
    pub not_certified: usize,
    pub singular: usize,
    /// At least one pose is reachable and every reachable pose is certified: the run's
    /// bounds are a proof. False makes `analyze` exit 1.
    pub all_certified: bool,
    pub max_energy_at: Option<Argmax>,
    pub max_orientation_error_at: Option<Argmax>,
    pub max_position_error_at: Option<Argmax>,
    pub orientation_gap_rad: f64,
    pub position_gap_m: f64,
    pub geometric_error_seed: Option<u64>,
    /// `single_draw`: these figures describe one robot (the seeded draw of the bounds,
    /// or the fixed `value:` errors), not the population the tolerances allow.
    pub geometric_errors: &'static str,
    pub requirements: Vec<RequirementCheck>,
    /// The worst case over the geometric-error box (mode `worst`, all sources).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub worst_case: Option<super::results_worst::WorstSummary>,
    /// Each end effector's figures when `platform:` names several (absent for one);
    /// the maxima and requirements above are then over every frame.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub end_effectors: Vec<super::results_effectors::EffectorSummary>,
}

/// One requirement of the sidecar and whether the sweep meets it (`value` null when no
/// pose gives one: not met).
#[derive(Debug, Clone, Serialize)]
pub struct RequirementCheck {
    pub name: String,
    pub limit: f64,
    pub value: Option<f64>,
    pub met: bool,
    /// Not met because the bounds do not decide it (`assemble: every_robot` with some
    /// pose LB ≤ 1 < UB and none LB > 1): not certified, not failed.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub undecided: bool,
}

/// The largest non-NaN value of `field` over the analysed poses, and where.
fn argmax(
    result: &SweepResult,
    field: impl Fn(&crate::sweep::PoseAnalysis) -> f64,
) -> (Option<f64>, Option<Argmax>) {
    let mut best: Option<(f64, &PoseRecord)> = None;
    for r in &result.records {
        if let Some(a) = &r.analysis {
            let v = field(a);
            if !v.is_nan() && best.is_none_or(|(b, _)| v > b) {
                best = Some((v, r));
            }
        }
    }
    located(result, best)
}

/// A maximum and the grid coordinates of its pose (`None` over no pose).
pub(crate) fn located(
    result: &SweepResult,
    best: Option<(f64, &PoseRecord)>,
) -> (Option<f64>, Option<Argmax>) {
    best.map_or((None, None), |(v, r)| {
        let at = result
            .columns
            .iter()
            .zip(&r.coords)
            .map(|(c, &x)| (c.clone(), serde_json::json!(x)))
            .collect();
        (Some(v), Some(Argmax { value: v, at }))
    })
}

/// The requirement checks of the tolerance file against the sweep's figures.
fn requirement_checks(
    model: &Model,
    fraction: f64,
    maxima: [Option<f64>; 3],
) -> Vec<RequirementCheck> {
    let req = &model.requirements;
    let [max_e, max_o, max_p] = maxima;
    let mut checks = Vec::new();
    let mut check = |name: &str, limit: Option<f64>, value: Option<f64>, at_least: bool| {
        if let Some(limit) = limit {
            let met = value.is_some_and(|v| if at_least { v >= limit } else { v <= limit });
            checks.push(RequirementCheck {
                name: name.into(),
                limit,
                value,
                met,
                undecided: false,
            });
        }
    };
    check("assemble", req.assemble_fraction, Some(fraction), true);
    check("max_position_error", req.max_position_error, max_p, false);
    check(
        "max_orientation_error",
        req.max_orientation_error,
        max_o,
        false,
    );
    check("max_energy", req.max_energy, max_e, false);
    checks
}

pub fn summary(model: &Model, result: &SweepResult, sources: &str) -> Summary {
    let statuses: Vec<PoseStatus> = result.records.iter().map(row_status).collect();
    let count = |f: &dyn Fn(PoseStatus) -> bool| statuses.iter().filter(|&&s| f(s)).count();
    let reachable = count(&|s| s != PoseStatus::Unreachable);
    let certified = count(&|s| s.is_certified());
    let assembling = result
        .records
        .iter()
        .filter(|r| r.analysis.as_ref().is_some_and(|a| a.assembles))
        .count();
    let (max_e, e_at) = argmax(result, |a| a.energy);
    let (max_o, o_at) = argmax(result, |a| a.orientation.ub);
    let (max_p, p_at) = argmax(result, |a| a.position.ub);
    let (max_state_error, _) = argmax(result, |a| {
        a.held.as_ref().map_or(f64::NAN, |h| h.state_error)
    });
    let fraction = if reachable > 0 {
        assembling as f64 / reachable as f64
    } else {
        0.0
    };
    let worst_case = super::results_worst::summary(result);
    let worst_certified = worst_case.as_ref().is_none_or(|w| w.all_certified());
    let mut requirements = requirement_checks(model, fraction, [max_e, max_o, max_p]);
    requirements.extend(super::results_worst::every_robot_check(model, result));
    Summary {
        poses: result.records.len(),
        reachable,
        assemble_fraction: fraction,
        max_energy_j: max_e,
        max_orientation_error_ub_rad: max_o,
        max_position_error_ub_m: max_p,
        elapsed_s: Some(result.elapsed_s),
        socp_solves: result.socps,
        sources: sources.into(),
        certified,
        certified_for_energy_state: count(&|s| s == PoseStatus::CertifiedForEnergyState),
        max_energy_state_error_j: max_state_error,
        not_certified: reachable - certified,
        singular: count(&|s| s == PoseStatus::Singular),
        all_certified: reachable > 0 && certified == reachable && worst_certified,
        max_energy_at: e_at,
        max_orientation_error_at: o_at,
        max_position_error_at: p_at,
        orientation_gap_rad: model.gaps.orientation,
        position_gap_m: model.gaps.position,
        geometric_error_seed: model.seed,
        geometric_errors: "single_draw",
        requirements,
        worst_case,
        end_effectors: super::results_effectors::summary(model, result),
    }
}
