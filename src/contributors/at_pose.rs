//! The figures of one pose re-solved with one tolerance group scaled: the assembly
//! margin t*(s), and the support value h(û; s) = max_{x ∈ S(s)} û·v(x) along a fixed
//! direction û of the max-error problem, with the elastic state δe*(s) the bound holds
//! at that scale (outside the assembly zone, sources `all`) re-solved, not frozen.
//!
//! Every solve goes through the same builders as the sweep (`problem::assembly`,
//! `sweep::elastic_state`, `problem::max_error`), so the value differentiated is the one
//! the certified bound is made of, row reduction, passive elimination and solver scaling
//! included.

use crate::analysis::parts::{assembly_margin, elastic_state};
use crate::analysis::PoseSettings;
use crate::kin::Data;
use crate::linear::{linear_model, Layout};
use crate::model::Model;
use crate::problem::{self, ErrorPart, Held, SourceSet};
use crate::solve::{SolveSettings, SupportOracle};
use crate::Result;

/// Gap and feasibility tolerance of the solves differentiated (scaled units): the
/// central difference divides their error by 2ε (see [`super::STEP`]).
pub const TIGHT: f64 = 1e-12;

/// (tolerance, step fraction) of the retries of a support solve that does not end
/// `Solved` at [`TIGHT`]; the last is the sweep's default accuracy.
const SUPPORT_RETRIES: [(f64, f64); 3] = [(TIGHT, 0.9), (1e-11, 0.7), (1e-10, 0.9)];

/// Relative error up to which an `AlmostSolved` support value is used (its own upper
/// bound confirms it): 1e-8 of h, 1e-5 of F once divided by 2ε.
const ALMOST: f64 = 1e-8;

/// One pose with one tolerance scaling: the pieces every figure of the pose reads.
pub struct Scaled {
    pub model: Model,
    pub lin: crate::linear::LinearModel,
    /// t* at this scaling (∞ / NaN as the sweep reports them).
    pub margin: f64,
    /// The elastic state the max-error problems hold (None inside the assembly zone or
    /// with sources `clearances`).
    pub held: Option<Held>,
    /// The end effector (index of `Model::platforms`) whose error the support solves
    /// range over: the frame of the figure's maximum (docs/tolerance-file.md).
    pub effector: usize,
}

/// Why a scaled pose gave no value.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// The energy solve at this scaling gave no state to hold.
    NoElasticState(String),
    /// The closures cannot hold at this scaling.
    Inconsistent,
    /// The support SOCP did not end `Solved`.
    Support(String),
    /// The assembly solve did not give t*.
    Margin(String),
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::NoElasticState(s) => write!(f, "no elastic state to hold ({s})"),
            Failure::Inconsistent => f.write_str("the closures cannot hold"),
            Failure::Support(s) => write!(f, "the support SOCP ended {s}"),
            Failure::Margin(s) => write!(f, "the assembly solve ended {s}"),
        }
    }
}

/// The settings of the solves differentiated: the caller's, at [`TIGHT`].
pub fn tight(settings: &PoseSettings) -> PoseSettings {
    PoseSettings {
        sources: settings.sources,
        solve: SolveSettings {
            tol_gap_abs: TIGHT,
            tol_gap_rel: TIGHT,
            tol_feas: TIGHT,
            support_tol: TIGHT,
            // Differentiated solves need every digit (no unrefined KKT steps).
            refinement: true,
            ..settings.solve.clone()
        },
        cache: settings.cache.clone(),
    }
}

/// Assembly margin and held state of `model` (already scaled) at the pose in `data`.
/// `socps` counts the solves.
pub fn scaled_pose(
    model: Model,
    layout: &Layout,
    data: &Data,
    settings: &PoseSettings,
    socps: &mut usize,
) -> Result<std::result::Result<Scaled, Failure>> {
    let lin = linear_model(&model, data, layout);
    let margin = assembly_margin(&model, layout, &lin, settings)?;
    *socps += margin.socps;
    let mut held = None;
    if settings.sources == SourceSet::All && !margin.assembles() {
        let state = elastic_state(&model, layout, &lin, settings)?;
        *socps += state.socps;
        match state.held {
            Some(h) => held = Some(h),
            None => return Ok(Err(Failure::NoElasticState(state.status.to_string()))),
        }
    }
    Ok(Ok(Scaled {
        margin: margin.value,
        model,
        lin,
        held,
        effector: 0,
    }))
}

/// The max-error problem of `part` at this scaling (its feasible set is what the
/// support solves range over), or why there is none.
fn max_error_set(
    s: &Scaled,
    layout: &Layout,
    settings: &PoseSettings,
    part: ErrorPart,
) -> std::result::Result<problem::MaxErrorProblem, Failure> {
    let lin = match s.lin.effectors() {
        1 => std::borrow::Cow::Borrowed(&s.lin),
        _ => std::borrow::Cow::Owned(s.lin.at_effector(s.effector)),
    };
    let me = problem::max_error(
        &s.model,
        layout,
        &lin,
        settings.sources,
        part,
        s.held.as_ref(),
    );
    if me.consistent {
        Ok(me)
    } else {
        Err(Failure::Inconsistent)
    }
}

/// h(û) = max û·(Gx + g) over the max-error set of `part` at this scaling: the primal
/// value of the support SOCP solved to [`TIGHT`] (retried shorter and looser).
pub fn support_value(
    s: &Scaled,
    layout: &Layout,
    settings: &PoseSettings,
    part: ErrorPart,
    u: [f64; 3],
    socps: &mut usize,
) -> Result<std::result::Result<f64, Failure>> {
    let me = match max_error_set(s, layout, settings, part) {
        Ok(me) => me,
        Err(why) => return Ok(Err(why)),
    };
    let p = &me.problem;
    if p.feasible.n() == 0 {
        // Nothing ranges: the set is the single point g.
        return Ok(Ok(dot(&u, &p.norm_offset)));
    }
    let mut solver = Retrying::new(p, &settings.solve);
    Ok(match solver.eval(u, socps)? {
        Ok(v) => Ok(dot(&u, &v)),
        Err(why) => Err(Failure::Support(why)),
    })
}

/// Support SOCPs along changing directions, each tried at [`SUPPORT_RETRIES`] in turn
/// until one ends `Solved` (one solver per setting, built on first use).
struct Retrying<'a> {
    problem: &'a problem::NormProblem,
    base: SolveSettings,
    oracles: Vec<Option<SupportOracle>>,
}

impl<'a> Retrying<'a> {
    fn new(problem: &'a problem::NormProblem, base: &SolveSettings) -> Retrying<'a> {
        Retrying {
            problem,
            base: base.clone(),
            oracles: SUPPORT_RETRIES.iter().map(|_| None).collect(),
        }
    }

    /// v = G x* + g at the support maximiser along u, or the last status.
    fn eval(
        &mut self,
        u: [f64; 3],
        socps: &mut usize,
    ) -> Result<std::result::Result<[f64; 3], String>> {
        let mut last = String::new();
        let mut almost: Option<(f64, [f64; 3])> = None;
        for (k, &(tol, step)) in SUPPORT_RETRIES.iter().enumerate() {
            if self.oracles[k].is_none() {
                let solve = SolveSettings {
                    tol_gap_abs: tol,
                    tol_gap_rel: tol,
                    tol_feas: tol,
                    support_tol: tol,
                    max_step_fraction: step,
                    ..self.base.clone()
                };
                self.oracles[k] = Some(SupportOracle::new(self.problem, &solve)?);
            }
            let Some(oracle) = self.oracles[k].as_mut() else {
                continue;
            };
            let value = oracle.eval(u)?;
            *socps += 1;
            if value.status == crate::solve::Status::Solved {
                return Ok(Ok(value.v));
            }
            if value.status.is_solved() {
                // An `AlmostSolved` value is taken when its own proven bound confirms it:
                // u·v ≤ h ≤ ub up to the point's rounding, so |ub − u·v| bounds its error.
                let h = dot(&u, &value.v);
                let error = (value.ub - h).abs();
                if error <= ALMOST * h.abs() && almost.is_none_or(|(e, _)| error < e) {
                    almost = Some((error, value.v));
                }
            }
            last = value.status.to_string();
        }
        Ok(almost.map(|(_, v)| v).ok_or(last))
    }
}

/// Most support solves [`refine_direction`] spends.
const REFINE_ITERATIONS: usize = 40;

/// The worst direction sharpened from `u0` (the certified bound's maximiser, whose
/// direction is only known to within its gap: with a gap δ, up to ~√(2δ/F) rad off): the
/// ascent u ← v(x*(u))/‖v‖, x*(u) the support maximiser along u. Each step raises ‖v‖
/// (‖v_{k+1}‖ ≥ u_{k+1}·v_{k+1} ≥ u_{k+1}·v_k = ‖v_k‖) and a fixed point is a stationary
/// direction, where the envelope argument holds. Needed because ∂h/∂s at a direction
/// off by θ is off by O(θ), not O(θ²). Stops when the direction moves less than 1e-10
/// rad; returns (û, h(û)), or the failure of the first solve.
pub fn refine_direction(
    s: &Scaled,
    layout: &Layout,
    settings: &PoseSettings,
    part: ErrorPart,
    u0: [f64; 3],
    socps: &mut usize,
) -> Result<std::result::Result<([f64; 3], f64), Failure>> {
    let me = match max_error_set(s, layout, settings, part) {
        Ok(me) => me,
        Err(why) => return Ok(Err(why)),
    };
    let p = &me.problem;
    if p.feasible.n() == 0 {
        return Ok(Ok((u0, dot(&u0, &p.norm_offset))));
    }
    let mut solver = Retrying::new(p, &settings.solve);
    let mut u = u0;
    let mut best: Option<([f64; 3], f64)> = None;
    let mut why = String::new();
    for _ in 0..REFINE_ITERATIONS {
        let v = match solver.eval(u, socps)? {
            Ok(v) => v,
            Err(status) => {
                why = status;
                break;
            }
        };
        best = Some((u, dot(&u, &v)));
        let norm = dot(&v, &v).sqrt();
        let positive = norm > 0.0;
        if !positive {
            break;
        }
        let next = v.map(|c| c / norm);
        let moved = (0..3).map(|i| (next[i] - u[i]).powi(2)).sum::<f64>().sqrt();
        u = next;
        if moved < 1e-10 {
            break;
        }
    }
    match best {
        Some(b) => Ok(Ok(b)),
        None => Ok(Err(Failure::Support(why))),
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
