//! The three analyses at one assembled pose, on the model's parts (model, layout, the
//! pose's linear model): assembly margin, minimum assembly energy with the closure
//! wrenches and link stress, certified maximum pose error. `paratol_core::analysis` gives
//! the same on a `Robot`.

use std::sync::Arc;
use std::time::Instant;

use nalgebra::{DVector, Vector6};

use super::cache::{bound_key, energy_key, margin_key, memo, EnergySolution};
use super::effectors::max_over;
use super::status::{EnergyStatus, MarginStatus, PoseStatus};
use super::wrench::{beam_stress, closure_wrenches, paper_wrench, platform_wrench};
use crate::graph::Graph;
use crate::kin::Data;
use crate::linear::{linear_model, Layout, LinearModel, SourceKind};
use crate::model::Model;
use crate::problem::{self, ErrorPart, SourceSet};
use crate::solve::cache::Cache;
use crate::solve::{self, max_norm_seeded, BoundStatus, NotCertifiedReason, SolveSettings, Status};
use crate::Result;

/// What the pose analysis needs besides the model.
#[derive(Debug, Clone)]
pub struct PoseSettings {
    pub sources: SourceSet,
    pub solve: SolveSettings,
    /// Solver results shared between analyses that pose the same problems (the designs of
    /// a batch, see [`super::cache`]); None computes everything. Same results either way.
    pub cache: Option<Arc<Cache>>,
}

/// Support SOCPs one certified bound may use in a sweep before it stops with the
/// bounds reached so far (status `not_converged`): a few poses where the solver's
/// accuracy, not the gap, limits the bound must not hold up the whole map.
pub const SWEEP_MAX_SOCPS: usize = 1000;

impl PoseSettings {
    /// The settings a sweep uses: [`SolveSettings::sweep`] with [`SWEEP_MAX_SOCPS`].
    pub fn new(sources: SourceSet) -> PoseSettings {
        let solve = SolveSettings {
            max_socps: SWEEP_MAX_SOCPS,
            ..SolveSettings::sweep()
        };
        PoseSettings {
            sources,
            solve,
            cache: None,
        }
    }
}

/// t* at or below 1 + this counts as assembling (the solver's relative accuracy).
pub const ASSEMBLY_TOLERANCE: f64 = 1e-7;

/// (tolerance, max step fraction) for an assembly solve that stalls at the defaults. The
/// iterates do not depend on the tolerance until it stops them, so a stall is met again
/// at any tolerance; a shorter step takes another path (IRSbot-2 with its geometric
/// errors ÷ 100: 25 of 561 poses end InsufficientProgress at step 0.99, none at 0.9).
const ASSEMBLY_RETRIES: [(f64, f64); 4] = [(1e-10, 0.9), (1e-10, 0.8), (1e-8, 0.7), (1e-8, 0.5)];

/// Solver gap and feasibility tolerance of the energy problem.
pub const ENERGY_TOLERANCE: f64 = 1e-13;

/// (tolerance, max step fraction) for an energy solve that does not end `Solved` at
/// [`ENERGY_TOLERANCE`]: shorter steps first (the stall is met again at any tolerance),
/// then looser (a looser state is still proven, only its error bound grows). Only a
/// `Solved` state is held; `AlmostSolved` is never taken as the energy solution.
const ENERGY_RETRIES: [(f64, f64); 4] = [
    (ENERGY_TOLERANCE, 0.9),
    (ENERGY_TOLERANCE, 0.7),
    (1e-11, 0.9),
    (1e-10, 0.7),
];

/// A certified bound on a maximum platform error, with its worst case.
#[derive(Debug, Clone)]
pub struct ErrorBound {
    pub lb: f64,
    pub ub: f64,
    pub status: BoundStatus,
    pub socps: usize,
    /// Support evaluations the dedicated solver left to Clarabel, and its Newton steps.
    pub fallbacks: usize,
    pub newton_steps: usize,
    /// The worst-case configuration (SI) and its names: every variable of the pose,
    /// held elastic deformations included.
    pub worst: Vec<f64>,
    pub names: Vec<String>,
    /// The platform error vector there (base axes), rad or m.
    pub vector: [f64; 3],
}

/// Seconds spent in each stage of one pose.
#[derive(Debug, Clone, Copy, Default)]
pub struct Timings {
    pub assembly_solve: f64,
    pub model: f64,
    pub assembly: f64,
    pub energy: f64,
    pub orientation: f64,
    pub position: f64,
}

/// Every figure of one pose.
#[derive(Debug, Clone)]
pub struct PoseAnalysis {
    /// t*, the clearance scale needed to assemble rigidly (∞ when none helps).
    pub assembly_margin: f64,
    pub assembles: bool,
    pub assembly_status: MarginStatus,
    /// E*, J (∞ when no deformation can close the loops).
    pub energy: f64,
    pub energy_status: EnergyStatus,
    /// Wrench [moment; force] that side a exerts on side b of each closure, base axes at
    /// the closure point (N·m, N).
    pub closure_wrenches: Vec<Vector6<f64>>,
    /// Wrench the platform-incident closures exert on the platform, base axes at its origin.
    pub platform_wrench: Vector6<f64>,
    /// The paper's Eqs. (23)–(26) figure w_p (sum over legs of the serial-chain formula).
    pub paper_wrench: Vector6<f64>,
    /// Peak von Mises stress of each beam (link index, Pa).
    pub beam_stress: Vec<(usize, f64)>,
    pub orientation: ErrorBound,
    pub position: ErrorBound,
    /// SOCPs solved for this pose (all problems).
    pub socps: usize,
    /// The elastic state the max-error bounds hold (outside the assembly zone).
    pub held: Option<problem::Held>,
    pub timings: Timings,
    /// The worst case over the geometric-error box (mode `worst`, all sources); the
    /// figures above are then those of the single draw.
    pub worst: Option<Box<super::worst::WorstPose>>,
    /// Each end effector's bounds when `platform:` names several (empty for one);
    /// `orientation` and `position` above are then their maxima over the frames.
    pub effectors: Vec<super::effectors::EffectorBounds>,
}

impl PoseAnalysis {
    /// The pose's overall outcome.
    pub fn status(&self) -> PoseStatus {
        PoseStatus::of_bounds(
            &self.orientation.status,
            &self.position.status,
            self.held.is_some(),
        )
    }
}

pub(crate) fn bound_of(b: solve::NormBound, me: &problem::MaxErrorProblem) -> ErrorBound {
    let (lb, ub) = match b.status {
        BoundStatus::Singular => (b.lb, f64::INFINITY),
        BoundStatus::Infeasible => (f64::NAN, f64::NAN),
        _ => (b.lb, b.ub),
    };
    ErrorBound {
        lb,
        ub,
        status: b.status,
        socps: b.socps,
        fallbacks: b.fallbacks,
        newton_steps: b.newton_steps,
        worst: me.complete(&b.x_at_lb),
        names: me.all.names.clone(),
        vector: b.v_at_lb,
    }
}

/// Analyse the pose whose forward kinematics `data` holds.
pub fn analyse_pose(
    model: &Model,
    graph: &Graph,
    layout: &Layout,
    data: &Data,
    settings: &PoseSettings,
) -> Result<PoseAnalysis> {
    let clock = Instant::now();
    let lin = linear_model(model, data, layout);
    let model_s = clock.elapsed().as_secs_f64();
    let mut analysis = analyse_linear(model, graph, layout, data, &lin, settings)?;
    analysis.timings.model = model_s;
    Ok(analysis)
}

/// [`analyse_pose`] with the pose's linear model `lin` already built (a
/// an `analysis::Pose` keeps it); `timings.model` is left at zero.
pub fn analyse_linear(
    model: &Model,
    graph: &Graph,
    layout: &Layout,
    data: &Data,
    lin: &LinearModel,
    settings: &PoseSettings,
) -> Result<PoseAnalysis> {
    let mut timings = Timings::default();
    let mut socps = 0;

    // Assembly margin.
    let clock = Instant::now();
    let margin = assembly_margin(model, layout, lin, settings)?;
    socps += margin.socps;
    let assembles = margin.assembles();
    timings.assembly = clock.elapsed().as_secs_f64();

    // Minimum assembly energy and what follows from it.
    let clock = Instant::now();
    let state = min_energy(model, layout, lin, &margin, settings)?;
    socps += state.socps;
    let (assembly_margin, assembly_status) = (margin.value, margin.status);
    let (energy, energy_status) = (state.energy, state.status);
    let (closure_duals, elastic) = (&state.closure_duals, &state.elastic);
    let closure_wrenches = closure_wrenches(model, lin, closure_duals);
    let platform_wrench = platform_wrench(model, graph, lin, &closure_wrenches);
    let paper_wrench = paper_wrench(model, graph, data, layout, elastic);
    let beam_stress = beam_stress(model, layout, elastic);
    timings.energy = clock.elapsed().as_secs_f64();

    // Maximum orientation and position error of each end effector, over one feasible
    // set built once per frame; the pose's figures are the maxima over the frames.
    let (mut per_o, mut per_p) = (Vec::new(), Vec::new());
    for lk in super::effectors::effector_models(lin) {
        let clock = Instant::now();
        let parts = [ErrorPart::Orientation, ErrorPart::Position];
        let [me_o, me_p] = problem::max_errors(
            model,
            layout,
            &lk,
            settings.sources,
            parts,
            state.held.as_ref(),
        );
        per_o.push(bound_over(
            model, &me_o, parts[0], &margin, &state, settings,
        )?);
        timings.orientation += clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        per_p.push(bound_over(
            model, &me_p, parts[1], &margin, &state, settings,
        )?);
        timings.position += clock.elapsed().as_secs_f64();
    }
    let orientation = max_over(
        &per_o.iter().collect::<Vec<_>>(),
        part_gap(model, ErrorPart::Orientation),
    );
    let position = max_over(
        &per_p.iter().collect::<Vec<_>>(),
        part_gap(model, ErrorPart::Position),
    );
    socps += orientation.socps + position.socps;
    let effectors = super::effectors::named(model, per_o, per_p);
    let held = state.held.clone();
    let worst = worst_case(model, layout, lin, settings)?;
    socps += worst.as_ref().map_or(0, |w| w.socps);
    Ok(PoseAnalysis {
        assembly_margin,
        assembles,
        assembly_status,
        energy,
        energy_status,
        closure_wrenches,
        platform_wrench,
        paper_wrench,
        beam_stress,
        orientation,
        position,
        socps,
        held,
        timings,
        worst,
        effectors,
    })
}

/// The worst case over the geometric-error box when the file asks for it
/// (`geometric_errors: {mode: worst}`) and the geometric errors count.
fn worst_case(
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    settings: &PoseSettings,
) -> Result<Option<Box<super::worst::WorstPose>>> {
    if model.population.mode != crate::model::GeomMode::Worst || settings.sources != SourceSet::All
    {
        return Ok(None);
    }
    super::worst::analyse_worst(model, layout, lin, settings).map(|w| Some(Box::new(w)))
}

/// The certified bound on the maximum orientation or position error of the pose, over
/// the set the paper's Eq. (27) gives: inside the assembly zone (`margin` assembles) the
/// clearances and passive motions, outside it the same with the elastic state of
/// `state` held. The branch and bound is retried from a turned mesh and at other
/// solver tolerances when it stops short of the model's gap (three retries); the
/// assembly solution seeds the lower bound (checked before use). With several end
/// effectors, the maximum over them ([`super::effectors::max_over`]).
pub fn max_error(
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    part: ErrorPart,
    margin: &Margin,
    state: &ElasticState,
    settings: &PoseSettings,
) -> Result<ErrorBound> {
    let held = state.held.as_ref();
    let mut per = Vec::new();
    for lk in super::effectors::effector_models(lin) {
        let me = problem::max_error(model, layout, &lk, settings.sources, part, held);
        per.push(bound_over(model, &me, part, margin, state, settings)?);
    }
    Ok(max_over(
        &per.iter().collect::<Vec<_>>(),
        part_gap(model, part),
    ))
}

/// The absolute gap UB − LB ≤ gap the file asks of a bound on `part` (rad or m).
pub(crate) fn part_gap(model: &Model, part: ErrorPart) -> f64 {
    match part {
        ErrorPart::Orientation => model.gaps.orientation,
        ErrorPart::Position => model.gaps.position,
    }
}

/// [`max_error`] over its problem `me`, built from the same pose, margin and state.
fn bound_over(
    model: &Model,
    me: &problem::MaxErrorProblem,
    part: ErrorPart,
    margin: &Margin,
    state: &ElasticState,
    settings: &PoseSettings,
) -> Result<ErrorBound> {
    let gap = part_gap(model, part);
    let assembles = margin.assembles();
    // A problem without variables (everything held, or fixed by the closures) is the
    // one-point case of `max_norm`.
    Ok(
        if let Some(status) = without_state(assembles, settings.sources, state) {
            no_bound(status, me)
        } else if !me.consistent {
            no_bound(BoundStatus::Infeasible, me)
        } else {
            let seeds: Vec<Vec<f64>> = assembly_seed(margin, me).into_iter().collect();
            let bound = memo(
                settings,
                || bound_key(me, gap, &seeds, settings),
                || certified_bound(me, gap, &settings.solve, &seeds),
            )?;
            bound_of(bound, me)
        },
    )
}

/// Outside the assembly zone, the bound's status when there is no elastic state to hold:
/// infeasible when no deformation closes the loops, not converged when the energy solve
/// did not end `Solved` (its state is never used as exact). None when the bounds can be
/// computed.
fn without_state(assembles: bool, sources: SourceSet, state: &ElasticState) -> Option<BoundStatus> {
    if assembles || sources != SourceSet::All || state.held.is_some() {
        return None;
    }
    Some(match state.status {
        EnergyStatus::ClosuresUnreachable => BoundStatus::Infeasible,
        EnergyStatus::Solver(s) if s.is_primal_infeasible() => BoundStatus::Infeasible,
        EnergyStatus::Solver(s) => {
            BoundStatus::NotConverged(NotCertifiedReason::NoEnergyState { solver: Some(s) })
        }
        EnergyStatus::AssemblesRigidly => {
            BoundStatus::NotConverged(NotCertifiedReason::NoEnergyState { solver: None })
        }
    })
}

/// A bound that was not computed: LB = UB = NaN.
pub(crate) fn no_bound(status: BoundStatus, me: &problem::MaxErrorProblem) -> ErrorBound {
    ErrorBound {
        lb: f64::NAN,
        ub: f64::NAN,
        status,
        socps: 0,
        fallbacks: 0,
        newton_steps: 0,
        worst: Vec::new(),
        names: me.all.names.clone(),
        vector: [f64::NAN; 3],
    }
}

/// The assembly margin t* of one pose.
#[derive(Debug, Clone)]
pub struct Margin {
    /// t* (∞ when no clearance scale closes the loops; NaN when the solver failed).
    pub value: f64,
    pub status: MarginStatus,
    pub socps: usize,
    /// The verified solution at t* (the assembly problem's columns, clearance scale
    /// last; empty when none): with t* ≤ 1 a feasible point of the max-error set.
    pub point: Vec<f64>,
    /// The layout column of each entry of `point` but the last.
    pub layout_col: Vec<usize>,
}

impl Margin {
    pub fn assembles(&self) -> bool {
        self.value <= 1.0 + ASSEMBLY_TOLERANCE
    }
}

/// Solve the assembly problem.
pub fn assembly_margin(
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    settings: &PoseSettings,
) -> Result<Margin> {
    let asm = problem::assembly(model, layout, lin, settings.sources);
    if !asm.consistent {
        return Ok(Margin {
            value: f64::INFINITY,
            status: MarginStatus::ClosuresUnreachable,
            socps: 0,
            point: Vec::new(),
            layout_col: Vec::new(),
        });
    }
    if asm.problem.b.iter().all(|&v| v == 0.0) {
        // Nothing to close (no geometric error reaches the loops, e.g. clearances only):
        // x = 0, t = 0 is feasible, so t* = 0 without a solve.
        return Ok(Margin {
            value: 0.0,
            status: MarginStatus::NothingToClose,
            socps: 0,
            point: Vec::new(),
            layout_col: Vec::new(),
        });
    }
    let mut margin = memo(
        settings,
        || margin_key(&asm.problem, settings),
        || solve_margin(&asm, settings),
    )?;
    margin.layout_col = asm.columns.layout_col;
    Ok(margin)
}

/// The assembly problem solved, with its retries (`layout_col` left empty).
fn solve_margin(asm: &problem::AssemblyProblem, settings: &PoseSettings) -> Result<Margin> {
    Ok(solve_margin_with_duals(asm, settings)?.0)
}

/// The assembly problem solved with its retries (as [`assembly_margin`] does), with the duals of the reduced closure rows (`asm.equalities`, in
/// Clarabel's sign: t* = −bᵀz) when the margin is verified: a population of robots at
/// one pose keeps them to bound the t* of the others (`crate::population`).
pub fn solve_margin_with_duals(
    asm: &problem::AssemblyProblem,
    settings: &PoseSettings,
) -> Result<(Margin, Option<Vec<f64>>)> {
    let verified = |sol: &solve::Solution| {
        sol.status.is_solved()
            && solve::check::violation_at_scale(&asm.problem, &sol.x) <= ASSEMBLY_TOLERANCE
    };
    let mut sol = solve::solve(&asm.problem, &settings.solve)?;
    let mut socps = 1;
    if !settings.solve.refinement && !verified(&sol) && !sol.status.is_primal_infeasible() {
        // Unrefined KKT solves can stall where the refined ones converge.
        sol = solve::solve(&asm.problem, &settings.solve.refined())?;
        socps += 1;
    }
    // A stall (insufficient progress) is retried with shorter interior-point steps, then
    // also looser: t* is a margin, not a certificate, and 1e-8 of it decides `assembles`.
    // A "solved" point is taken only if it meets the constraints (relative to the rows'
    // magnitudes at the variables' scale) to the accuracy that decides `assembles`: on
    // badly scaled data
    // (a clearance of 6283 rad beside one of 20 µm) Clarabel ends `AlmostSolved` at
    // t* = 3.8e-7 with closures violated by 100 %, which would call a pose that needs
    // t* = 1.3 assembled.
    for (tol, step) in ASSEMBLY_RETRIES {
        if verified(&sol) || sol.status.is_primal_infeasible() {
            break;
        }
        let looser = SolveSettings {
            tol_gap_abs: tol,
            tol_gap_rel: tol,
            tol_feas: tol,
            max_step_fraction: step,
            refinement: true,
            ..settings.solve.clone()
        };
        sol = solve::solve(&asm.problem, &looser)?;
        socps += 1;
    }
    let rows = asm.equalities.a.nrows();
    let duals = verified(&sol).then(|| sol.z[..rows].to_vec());
    let (value, status, point) = if verified(&sol) {
        let t = sol.x[sol.x.len() - 1].max(0.0);
        (t, MarginStatus::Solver(sol.status), sol.x)
    } else if sol.status.is_solved() {
        (f64::NAN, MarginStatus::Unverified(sol.status), Vec::new())
    } else if sol.status.is_primal_infeasible() {
        (f64::INFINITY, MarginStatus::Solver(sol.status), Vec::new())
    } else {
        (f64::NAN, MarginStatus::Solver(sol.status), Vec::new())
    };
    let margin = Margin {
        value,
        status,
        socps,
        point,
        layout_col: Vec::new(),
    };
    Ok((margin, duals))
}

/// The assembly solution as a point of the max-error problem `me` (inside the assembly
/// zone, t* ≤ 1: the clearances at t* lie in their full sets), matched by layout column;
/// None when there is none or a column of `me` is missing from it.
fn assembly_seed(margin: &Margin, me: &problem::MaxErrorProblem) -> Option<Vec<f64>> {
    if margin.point.is_empty() || !margin.assembles() {
        return None;
    }
    let full: Option<Vec<f64>> = me
        .all
        .layout_col
        .iter()
        .map(|c| {
            let k = margin.layout_col.iter().position(|l| l == c)?;
            Some(margin.point[k])
        })
        .collect();
    Some(me.restrict(&full?))
}

/// The minimum-energy elastic state of one pose.
#[derive(Debug, Clone)]
pub struct ElasticState {
    /// E*, J.
    pub energy: f64,
    pub status: EnergyStatus,
    /// Duals of the closure rows (m_c), the closure wrenches stacked.
    pub closure_duals: DVector<f64>,
    /// Every linear-model column: δe and δb of the solution, zero elsewhere.
    pub elastic: DVector<f64>,
    /// What the max-error problems hold (None when the pose assembles rigidly or the
    /// energy solve did not end `Solved`).
    pub held: Option<problem::Held>,
    pub socps: usize,
}

impl ElasticState {
    /// The state of a pose that assembles with rigid links: E* = 0 exactly.
    pub fn rigid(layout: &Layout, closure_rows: usize) -> ElasticState {
        ElasticState {
            energy: 0.0,
            status: EnergyStatus::AssemblesRigidly,
            closure_duals: DVector::zeros(closure_rows),
            elastic: DVector::zeros(layout.n),
            held: None,
            socps: 0,
        }
    }
}

/// The minimum-energy elastic state of the pose: E* = 0 with no deformation when
/// `margin` says it assembles with rigid links, else the energy problem's solution
/// ([`elastic_state`], retried until it ends `Solved`).
pub fn min_energy(
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    margin: &Margin,
    settings: &PoseSettings,
) -> Result<ElasticState> {
    if margin.assembles() {
        Ok(ElasticState::rigid(layout, lin.closure.nrows()))
    } else {
        elastic_state(model, layout, lin, settings)
    }
}

/// Solve the energy problem (for a pose that does not assemble rigidly).
pub fn elastic_state(
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    settings: &PoseSettings,
) -> Result<ElasticState> {
    let mut state = ElasticState::rigid(layout, lin.closure.nrows());
    let en = problem::energy(model, layout, lin, settings.sources);
    if !en.consistent {
        state.energy = f64::INFINITY;
        state.status = EnergyStatus::ClosuresUnreachable;
        return Ok(state);
    }
    let blocks = problem::energy::elastic_blocks(model, layout, &en.columns);
    let sol = memo(
        settings,
        || energy_key(&en, &blocks, settings),
        || solve_energy(&en, &blocks, settings),
    )?;
    state.socps = sol.socps;
    state.status = EnergyStatus::Solver(sol.status);
    if sol.status == Status::Solved {
        state.energy = sol.primal_objective.max(0.0);
        let r = en.equalities.a.nrows();
        state.closure_duals = &en.equalities.map * DVector::from_column_slice(&sol.z[..r]);
        for (k, &col) in en.columns.layout_col.iter().enumerate() {
            if matches!(
                layout_source_kind(layout, col),
                SourceKind::Flexibility | SourceKind::Elasticity
            ) {
                state.elastic[col] = sol.x[k];
            }
        }
        if state.energy.is_finite() {
            // The state held is the solution made feasible (contacts on their boundaries,
            // closures to rounding), with its proven error; the raw solution when none
            // could be built (its error then unknown).
            let (x, state_error) = sol.proven.unwrap_or_else(|| (sol.x.clone(), f64::INFINITY));
            state.held = Some(problem::Held {
                energy: state.energy,
                x,
                state_error,
            });
        }
    } else if sol.status.is_primal_infeasible() {
        state.energy = f64::INFINITY;
    } else {
        state.energy = f64::NAN;
    }
    Ok(state)
}

/// The energy problem solved, with its retries, and the proven state when the solve
/// ended `Solved` with a finite energy.
fn solve_energy(
    en: &problem::EnergyProblem,
    blocks: &[(usize, nalgebra::Matrix6<f64>)],
    settings: &PoseSettings,
) -> Result<EnergySolution> {
    // The multipliers (the wrenches) and the deformations converge more slowly than the
    // objective when stiffnesses span many decades (IRSbot-2: 1 to 1e8 N·m/rad), so this
    // solve runs to tighter gaps than the others.
    // Always refined: unrefined, the energies agree to 1e-10 but the held state and the
    // wrenches move by 5e-6 relative (IRSbot-2), which the contributions' finite
    // differences and the bounds certified for that state would inherit.
    let refined = settings.solve.refined();
    let mut sol = solve::solve(&en.problem, &at_tolerance(&refined, ENERGY_TOLERANCE, None))?;
    let mut socps = 1;
    for (tol, step) in ENERGY_RETRIES {
        if sol.status == Status::Solved || sol.status.is_primal_infeasible() {
            break;
        }
        sol = solve::solve(&en.problem, &at_tolerance(&refined, tol, Some(step)))?;
        socps += 1;
    }
    let proven = (sol.status == Status::Solved && sol.primal_objective.max(0.0).is_finite())
        .then(|| {
            solve::energy_state::state_error(
                en,
                blocks,
                &sol.x,
                &sol.z,
                settings.solve.variable_bound,
            )
        })
        .flatten();
    Ok(EnergySolution {
        status: sol.status,
        x: sol.x,
        z: sol.z,
        primal_objective: sol.primal_objective,
        socps,
        proven,
    })
}

/// `base` with gap and feasibility tolerances at most `tol` (and the given step).
fn at_tolerance(base: &SolveSettings, tol: f64, step: Option<f64>) -> SolveSettings {
    SolveSettings {
        tol_gap_abs: base.tol_gap_abs.min(tol),
        tol_gap_rel: base.tol_gap_rel.min(tol),
        tol_feas: base.tol_feas.min(tol),
        max_step_fraction: step.unwrap_or(base.max_step_fraction),
        refinement: base.refinement || step.is_some(),
        ..base.clone()
    }
}

/// Retries of a bound that stopped short of its gap: (support tolerance, mesh turn in
/// rad). `None`: a hundred times away from the first run's tolerance (looser from 1e-10,
/// tighter from the sweep's 1e-8), so no retry repeats the first run.
const RETRIES: [(Option<f64>, f64); 3] = [(Some(1e-10), 0.3), (None, 0.0), (Some(1e-10), 0.7)];

/// The branch and bound, retried from a turned mesh and at another solver tolerance when
/// it stops short of the gap: the support SOCPs of thin feasible sets sometimes stall at
/// one direction or tolerance and not at another. Every run's LB is attained and every
/// UB is valid, so the best of each is kept and the pair is certified once UB − LB ≤ gap.
/// `seeds`: further points believed feasible (the assembly solution), checked before use.
pub(crate) fn certified_bound(
    me: &problem::MaxErrorProblem,
    gap: f64,
    settings: &SolveSettings,
    seeds: &[Vec<f64>],
) -> Result<solve::NormBound> {
    let known = me.known_feasible.as_deref();
    let mut best = max_norm_seeded(&me.problem, gap, me.symmetric, settings, known, seeds)?;
    for (tol, turn) in RETRIES {
        if !matches!(best.status, BoundStatus::NotConverged(_)) {
            break;
        }
        let first = settings.support_tol;
        let tol = tol.unwrap_or(if first <= 1e-9 {
            first * 100.0
        } else {
            first / 100.0
        });
        let retry_settings = SolveSettings {
            support_tol: tol,
            mesh_turn: turn,
            ..settings.clone()
        };
        let retry = max_norm_seeded(
            &me.problem,
            gap,
            me.symmetric,
            &retry_settings,
            known,
            seeds,
        )?;
        best.socps += retry.socps;
        best.cells += retry.cells;
        best.fallbacks += retry.fallbacks;
        best.newton_steps += retry.newton_steps;
        if !matches!(
            retry.status,
            BoundStatus::Certified | BoundStatus::NotConverged(_)
        ) {
            continue;
        }
        if retry.lb > best.lb {
            best.lb = retry.lb;
            best.x_at_lb = retry.x_at_lb;
            best.v_at_lb = retry.v_at_lb;
        }
        best.ub = best.ub.min(retry.ub);
        if best.ub - best.lb <= gap {
            best.status = BoundStatus::Certified;
        }
    }
    Ok(best)
}

fn layout_source_kind(layout: &Layout, col: usize) -> SourceKind {
    let k = layout.offsets.partition_point(|&o| o <= col) - 1;
    layout.vars[k].kind
}
