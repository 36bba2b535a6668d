//! Solver settings: one struct with defaults, deserialisable from YAML/JSON, checked by
//! [`SolveSettings::validate`] before any solve.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Tolerances and limits for Clarabel and for the branch and bound of
/// [`max_norm`](super::max_norm).
///
/// The tolerances apply to the *scaled* problem (variables divided by
/// `ConicProblem::scale`, objective and constraints of unit magnitude, see
/// [`scaling`](super::scaling)), so they are relative to the problem's own magnitudes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolveSettings {
    /// Absolute duality gap tolerance (Clarabel `tol_gap_abs`), scaled units.
    pub tol_gap_abs: f64,
    /// Relative duality gap tolerance (Clarabel `tol_gap_rel`).
    pub tol_gap_rel: f64,
    /// Primal and dual feasibility tolerance (Clarabel `tol_feas`), scaled units.
    pub tol_feas: f64,
    /// Interior-point iteration limit per solve.
    pub max_iter: u32,
    /// Wall-time limit per solve in seconds; `None` for no limit.
    pub time_limit_s: Option<f64>,
    /// Print Clarabel's iteration log.
    pub verbose: bool,
    /// Branch and bound: the most support SOCPs one `max_norm` call may solve.
    pub max_socps: usize,
    /// Branch and bound: the assumed bound R on every feasible point, |xⱼ| ≤ R·scaleⱼ
    /// (or R·|x*ⱼ| where the solution x* is larger). It converts the dual residual of
    /// each support SOCP into a rigorous slack on its upper bound (see
    /// [`support`](mod@super::support)).
    pub variable_bound: f64,
    /// Branch and bound: turn the starting icosahedron by this angle (rad) away from its
    /// default first direction. A retry with another turn meets other support directions
    /// (a direction whose SOCP stalls can otherwise hold a bound far above the maximum).
    pub mesh_turn: f64,
    /// Clarabel's `max_step_fraction` (how close to the cone boundary a step may go).
    /// A solve that stalls on a badly conditioned problem often passes with a shorter
    /// step; the retries use that.
    pub max_step_fraction: f64,
    /// Gap and feasibility tolerance of the support SOCPs of the branch and bound (scaled
    /// units, in place of the three tolerances above). Their upper bound is weak duality
    /// at whatever dual the solver stops at and their points count only once checked, so
    /// this trades SOCP iterations against cell splits, never a certificate.
    pub support_tol: f64,
    /// Iterative refinement of the KKT solves in [`solve`](super::solve). Off (the sweep's
    /// assembly-margin solves), a solve that does not end `Solved` is retried by the
    /// caller with it on; the energy solve always refines (its multipliers are the
    /// closure wrenches).
    pub refinement: bool,
    /// Branch and bound: solve the support problems with the dedicated dual solver
    /// (src/solve/dual.rs) where the set is a product of simple sets with an interior
    /// point, Clarabel only as its counted fallback. On by default: the IRSbot-2
    /// clearance-only sweep takes 0.70–0.79× the CPU it takes with Clarabel's support
    /// solves (about 13 Newton steps per support value, benches/study_timing.rs), every
    /// bound within its gap of Clarabel's; the bounds seeded by the energy state (every
    /// all-sources bound there) stay Clarabel's.
    pub dedicated_support: bool,
}

impl Default for SolveSettings {
    fn default() -> Self {
        SolveSettings {
            tol_gap_abs: 1e-10,
            tol_gap_rel: 1e-10,
            tol_feas: 1e-10,
            max_iter: 200,
            time_limit_s: None,
            verbose: false,
            max_socps: 20_000,
            variable_bound: 1e3,
            mesh_turn: 0.0,
            max_step_fraction: 0.99,
            support_tol: 1e-10,
            refinement: true,
            dedicated_support: true,
        }
    }
}

/// [`SolveSettings::support_tol`] of [`SolveSettings::sweep`]. Measured on the IRSbot-2
/// study (both source sets, 1122 poses): 1e-8 in place of 1e-10 saves a sixth of the
/// CPU with every bound still certified and within its gap of the 1e-10 one; 1e-7 loses
/// certificates (the duals become too loose for the small cells) and triples the SOCPs.
pub const SWEEP_SUPPORT_TOL: f64 = 1e-8;

impl SolveSettings {
    /// The defaults with the given gap and feasibility tolerances, checked.
    pub fn with_tolerances(tol_gap: f64, tol_feas: f64) -> Result<SolveSettings> {
        let s = SolveSettings {
            tol_gap_abs: tol_gap,
            tol_gap_rel: tol_gap,
            tol_feas,
            support_tol: tol_gap,
            ..SolveSettings::default()
        };
        s.validate()?;
        Ok(s)
    }

    /// The settings of the workspace analyses: the defaults with the support tolerance
    /// [`SWEEP_SUPPORT_TOL`] and no iterative refinement in the assembly-margin solves
    /// (retried with it when they do not end `Solved`; t* moves by 1e-8 relative at most,
    /// against the 1e-7 that decides `assembles`).
    pub fn sweep() -> SolveSettings {
        SolveSettings {
            support_tol: SWEEP_SUPPORT_TOL,
            refinement: false,
            ..SolveSettings::default()
        }
    }

    /// This with iterative refinement on (a retry of a solve that stalled without it).
    pub fn refined(&self) -> SolveSettings {
        SolveSettings {
            refinement: true,
            ..self.clone()
        }
    }

    /// Every tolerance finite and > 0, limits ≥ 1, `variable_bound` ≥ 1.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("tol_gap_abs", self.tol_gap_abs),
            ("tol_gap_rel", self.tol_gap_rel),
            ("tol_feas", self.tol_feas),
            ("support_tol", self.support_tol),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(key, "a finite number > 0", v));
            }
        }
        if self.max_iter == 0 {
            return Err(bad("max_iter", "an integer ≥ 1", 0.0));
        }
        if let Some(t) = self.time_limit_s {
            if !(t.is_finite() && t > 0.0) {
                return Err(bad("time_limit_s", "a finite number of seconds > 0", t));
            }
        }
        if self.max_socps == 0 {
            return Err(bad("max_socps", "an integer ≥ 1", 0.0));
        }
        if !(self.max_step_fraction > 0.0 && self.max_step_fraction < 1.0) {
            return Err(bad(
                "max_step_fraction",
                "a number in (0, 1)",
                self.max_step_fraction,
            ));
        }
        if !(self.variable_bound.is_finite() && self.variable_bound >= 1.0) {
            return Err(bad(
                "variable_bound",
                "a finite number ≥ 1",
                self.variable_bound,
            ));
        }
        Ok(())
    }

    /// Clarabel's settings: ours, presolve and zero dropping off (so that `update_q`
    /// is always allowed), everything else Clarabel's default.
    pub(crate) fn to_clarabel(&self) -> clarabel::solver::DefaultSettings<f64> {
        clarabel::solver::DefaultSettings {
            tol_gap_abs: self.tol_gap_abs,
            tol_gap_rel: self.tol_gap_rel,
            tol_feas: self.tol_feas,
            max_iter: self.max_iter,
            time_limit: self.time_limit_s.unwrap_or(f64::INFINITY),
            verbose: self.verbose,
            presolve_enable: false,
            input_sparse_dropzeros: false,
            max_step_fraction: self.max_step_fraction,
            iterative_refinement_enable: self.refinement,
            ..clarabel::solver::DefaultSettings::default()
        }
    }

    /// [`Self::to_clarabel`] for the support SOCPs of the branch and bound, without
    /// iterative refinement of the KKT solves. Their upper bound is weak duality evaluated
    /// at the projected dual, valid however accurate the iterate, and their points count
    /// for the lower bound only once checked against every constraint, so the refinement
    /// buys no certificate; it costs a third of the solver's time on these small problems
    /// (the IRSbot-2 sweep: the same 337 k interior-point iterations, a fifth less CPU).
    /// A solve that does not end `Solved` without it is repeated with it
    /// ([`SupportOracle`](super::SupportOracle)): on ill-conditioned sets the unrefined
    /// steps can stall where the refined ones converge.
    /// Their tolerances are [`Self::support_tol`].
    pub(crate) fn to_clarabel_support(&self) -> clarabel::solver::DefaultSettings<f64> {
        clarabel::solver::DefaultSettings {
            iterative_refinement_enable: false,
            ..self.to_clarabel_support_refined()
        }
    }

    /// [`Self::to_clarabel_support`] with iterative refinement (the repeat of a solve
    /// that did not end `Solved` without it).
    pub(crate) fn to_clarabel_support_refined(&self) -> clarabel::solver::DefaultSettings<f64> {
        clarabel::solver::DefaultSettings {
            tol_gap_abs: self.support_tol,
            tol_gap_rel: self.support_tol,
            tol_feas: self.support_tol,
            iterative_refinement_enable: true,
            ..self.to_clarabel()
        }
    }
}

fn bad(key: &str, expected: &str, found: f64) -> Error {
    Error::Usage(format!(
        "solve settings: `{key}` must be {expected}, found {found}"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_values_name_the_key() {
        SolveSettings::default().validate().unwrap();
        let s = SolveSettings {
            tol_feas: -1.0,
            ..SolveSettings::default()
        };
        let msg = s.validate().unwrap_err().to_string();
        assert!(msg.contains("tol_feas"), "{msg}");
        let s: SolveSettings = serde_json::from_str(r#"{"max_socps": 7}"#).unwrap();
        assert_eq!(s.max_socps, 7);
        assert_eq!(s.tol_feas, SolveSettings::default().tol_feas);
        assert!(serde_json::from_str::<SolveSettings>(r#"{"max_sopcs": 7}"#).is_err());
    }
}
