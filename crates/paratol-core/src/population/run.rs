//! The population over the grid, in four passes, each spread over poses or robots
//! with every result a function of (pose, robot) only, so the figures do not depend on
//! the thread count:
//!
//! 1. per pose: the shared parts once, then each robot's t* bounded, and solved only
//!    when the bounds do not decide whether it assembles;
//! 2. per robot: its largest t* over the grid (the yield and the yield curve), solving
//!    the poses whose bounds could exceed the largest value known;
//! 3. per pose: the quantiles of t* and E*, solving only the robots that can be the
//!    order statistics;
//! 4. per pose: the first `error_draws` robots analysed in full (the certified error
//!    bounds, link stress, E*), as `analysis::analyse_pose` would analyse that robot.

use std::time::Instant;

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use super::energy_bounds::{CHEAP_STEPS, COARSE as ENERGY_COARSE, FW_STEPS};
use super::margin_bounds::COARSE as MARGIN_COARSE;
use super::pose::{assembly_goal, decided, PoseShared};
use super::refine::{order_statistic, Bracket, Goal, SLACK};
use super::robots::Robots;
use super::stats::{order_interval, quantile_rank, Quantile, CONFIDENCE};
use crate::analysis::parts::{self, PoseSettings};
use crate::analysis::{Robot, ASSEMBLY_TOLERANCE};
use crate::kin::{forward_kinematics, Assembly, Data, Grid};
use crate::linear::linear_model;
use crate::sweep::PoseStatus;
use crate::Result;

/// The quantile levels every population reports.
pub const LEVELS: [f64; 3] = [0.5, 0.9, 0.99];

/// Robots solved at every pose before the bounds decide the others: their duals and
/// primal points adapt the bounds to the population's right-hand sides.
pub const WARM_UP: usize = 4;

/// How large a population to analyse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sizes {
    /// Robots whose assembly (t*, E*) is analysed.
    pub draws: usize,
    /// The first robots also analysed in full (errors, stress).
    pub error_draws: usize,
}

/// One robot fully analysed at one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Full {
    pub margin: f64,
    pub energy: f64,
    /// The maxima over the end effectors (rad, m).
    pub orientation_ub: f64,
    pub position_ub: f64,
    /// Largest von Mises stress over the beams, Pa (0 without beams).
    pub stress: f64,
    pub status: PoseStatus,
    /// Each end effector's bounds when `platform:` names several, in
    /// `Model::platforms` order (empty for one: its figures are the ones above).
    pub effectors: Vec<EffectorFull>,
}

/// One end effector's upper error bounds for a robot analysed in full at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EffectorFull {
    /// rad.
    pub orientation_ub: f64,
    /// m.
    pub position_ub: f64,
    /// Both of this frame's bounds are proven (as [`PoseStatus::is_certified`]).
    pub certified: bool,
}

impl Full {
    /// The figures of a robot's analysis at one pose.
    pub fn of(a: &parts::PoseAnalysis) -> Full {
        let held = a.held.is_some();
        Full {
            margin: a.assembly_margin,
            energy: a.energy,
            orientation_ub: a.orientation.ub,
            position_ub: a.position.ub,
            stress: a.beam_stress.iter().map(|s| s.1).fold(0.0, f64::max),
            status: a.status(),
            effectors: a
                .effectors
                .iter()
                .map(|e| EffectorFull {
                    orientation_ub: e.orientation.ub,
                    position_ub: e.position.ub,
                    certified: PoseStatus::of_bounds(
                        &e.orientation.status,
                        &e.position.status,
                        held,
                    )
                    .is_certified(),
                })
                .collect(),
        }
    }
}

/// The robots at one reachable pose.
#[derive(Debug, Clone)]
pub struct PoseDraws {
    /// t* of each robot: exact where solved or decided without a solve, else bounded.
    pub margin: Vec<Bracket>,
    /// Whether each robot assembles rigidly (None: its solve failed).
    pub assembles: Vec<Option<bool>>,
    /// t* and E* quantiles at [`LEVELS`].
    pub margin_quantiles: Vec<Quantile>,
    pub energy_quantiles: Vec<Quantile>,
    /// The first `error_draws` robots, analysed in full.
    pub full: Vec<Full>,
    /// Assembly solves (margin) and energy solves this pose needed.
    pub margin_solves: usize,
    pub energy_solves: usize,
}

/// A population analysed over the grid.
#[derive(Debug, Clone)]
pub struct PopulationResult {
    pub robots: Robots,
    pub sizes: Sizes,
    pub columns: Vec<String>,
    pub coords: Vec<Vec<f64>>,
    /// Per grid pose (None: not reachable).
    pub poses: Vec<Option<PoseDraws>>,
    /// Per robot: its largest t* over the reachable poses (NaN when a solve it needs
    /// failed).
    pub worst: Vec<f64>,
    /// No closure mismatch at any reachable pose: t* scales with the geometric errors
    /// and the yield curve holds.
    pub homogeneous: bool,
    pub elapsed_s: f64,
}

/// Pass 1's result at one pose: the shared parts, each robot's t*, the solves.
type FirstPass = (PoseShared, Vec<Bracket>, usize);

/// Pass 2's result for one robot: its worst t*, and the (pose, bracket) it narrowed.
type WorstPass = (f64, Vec<(usize, Bracket)>);

/// Analyse the population of `robot` (its `geometric_errors:` seed and laws) over the
/// grid's nominal `assemblies`; `progress` is called once per pose of each pass.
pub fn population(
    robot: &Robot,
    assemblies: &[Option<Assembly>],
    sizes: Sizes,
    settings: &PoseSettings,
    pool: &rayon::ThreadPool,
    progress: &(dyn Fn() + Sync),
) -> Result<PopulationResult> {
    let clock = Instant::now();
    let (model, layout) = (&robot.model, &robot.layout);
    let grid = Grid::new(model)?;
    let robots = Robots::of(model, layout, sizes.draws);
    let all: Vec<usize> = (0..sizes.draws).collect();
    let g = robots.matrix(&all);
    // Pass 1.
    let first: Vec<Result<Option<FirstPass>>> = pool.install(|| {
        assemblies
            .par_iter()
            .map(|a| {
                let out = match a {
                    Some(a) if a.converged => first_pass(robot, a, &g, settings).map(Some),
                    _ => Ok(None),
                };
                progress();
                out
            })
            .collect()
    });
    let mut shared = Vec::with_capacity(first.len());
    let mut margins = Vec::with_capacity(first.len());
    let mut solves = Vec::with_capacity(first.len());
    for r in first {
        match r? {
            Some((s, m, n)) => {
                shared.push(Some(s));
                margins.push(Some(m));
                solves.push(n);
            }
            None => {
                shared.push(None);
                margins.push(None);
                solves.push(0);
            }
        }
    }
    // Pass 2.
    let worst_pass: Vec<Result<WorstPass>> = pool.install(|| {
        (0..sizes.draws)
            .into_par_iter()
            .map(|k| worst_of(&shared, &margins, &g, k, settings))
            .collect()
    });
    let mut worst = Vec::with_capacity(sizes.draws);
    for (k, r) in worst_pass.into_iter().enumerate() {
        let (w, solved) = r?;
        worst.push(w);
        for (p, t) in solved {
            if let Some(m) = margins[p].as_mut() {
                m[k] = t;
                solves[p] += usize::from(t.done);
            }
        }
    }
    // Passes 3 and 4.
    let third: Vec<Result<Option<PoseDraws>>> = pool.install(|| {
        (0..assemblies.len())
            .into_par_iter()
            .map(|p| {
                let out = match (&shared[p], &margins[p], &assemblies[p]) {
                    (Some(s), Some(m), Some(a)) => {
                        let d = PoseWork {
                            robot,
                            shared: s,
                            assembly: a,
                            g: &g,
                            settings,
                        };
                        d.finish(m.clone(), solves[p], sizes).map(Some)
                    }
                    _ => Ok(None),
                };
                progress();
                out
            })
            .collect()
    });
    let poses = third.into_iter().collect::<Result<Vec<_>>>()?;
    let homogeneous = shared.iter().flatten().all(PoseShared::mismatch_free);
    Ok(PopulationResult {
        robots,
        sizes,
        columns: grid.column_names(model),
        coords: grid.poses.iter().map(|p| p.coords.clone()).collect(),
        poses,
        worst,
        homogeneous,
        elapsed_s: clock.elapsed().as_secs_f64(),
    })
}

/// Pass 1 at one pose: the shared parts, every robot's t* bracket (exact where solved),
/// and the number of solves.
fn first_pass(
    robot: &Robot,
    assembly: &Assembly,
    g: &DMatrix<f64>,
    settings: &PoseSettings,
) -> Result<FirstPass> {
    let (model, layout) = (&robot.model, &robot.layout);
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &assembly.q);
    let lin = linear_model(model, &data, layout);
    let mut shared = PoseShared::new(model, layout, lin);
    let rhs = shared.right_hand_sides(g);
    let mut out = Vec::with_capacity(g.ncols());
    let mut solves = 0;
    for k in 0..g.ncols() {
        let b = shared.reduced(&rhs.column(k).into_owned());
        let b = match structural(b) {
            Ok(t) => {
                out.push(Bracket::exact(t));
                continue;
            }
            Err(b) => b,
        };
        let mut m = shared.bounds_of(Some(&b));
        let mut tight = false;
        if k >= WARM_UP && decided(m.lo, m.hi).is_none() {
            m = shared.tightened_of(Some(&b), assembly_goal());
            tight = true;
        }
        let bracket = if k < WARM_UP || decided(m.lo, m.hi).is_none() {
            solves += 1;
            Bracket::exact(shared.solve_and_learn(&b, settings)?)
        } else if tight {
            Bracket::tightened_towards(m.lo, m.hi, assembly_goal(), MARGIN_COARSE)
        } else {
            Bracket::between(m.lo, m.hi)
        };
        out.push(bracket);
    }
    Ok((shared, out, solves))
}

/// t* where it needs no solve: ∞ when the closures cannot hold (`b` None), 0 for a zero
/// right-hand side; else the reduced right-hand side back (a solve decides t*).
pub fn structural(b: Option<DVector<f64>>) -> std::result::Result<f64, DVector<f64>> {
    match b {
        None => Ok(f64::INFINITY),
        Some(b) if b.iter().all(|&v| v == 0.0) => Ok(0.0),
        Some(b) => Err(b),
    }
}

/// The reduced right-hand side of robot k at a pose (None: the closures cannot hold).
fn reduced_of(shared: &PoseShared, g: &DMatrix<f64>, k: usize) -> Option<DVector<f64>> {
    let rhs = shared.right_hand_sides(&g.columns(k, 1).into_owned());
    shared.reduced(&rhs.column(0).into_owned())
}

/// Robot k's t* bracket at a pose one step narrower: the dense solver's (towards `goal`)
/// when `b` is the cheap one, else the solver's value (see [`solve_at`]).
fn refine_at(
    shared: &PoseShared,
    g: &DMatrix<f64>,
    k: usize,
    b: Bracket,
    goal: Goal,
    settings: &PoseSettings,
) -> Result<Bracket> {
    if b.tight {
        return Ok(Bracket::exact(solve_at(shared, g, k, settings)?));
    }
    let m = shared.tightened_of(reduced_of(shared, g, k).as_ref(), goal);
    let (lo, hi) = (m.lo.max(b.lo), m.hi.min(b.hi));
    Ok(Bracket::tightened_towards(lo, hi, goal, MARGIN_COARSE))
}

/// Robot k's t* at a pose, solved (NaN when the solve failed or the closures cannot
/// hold — the latter is ∞ and never reaches here: its bracket is exact).
fn solve_at(
    shared: &PoseShared,
    g: &DMatrix<f64>,
    k: usize,
    settings: &PoseSettings,
) -> Result<f64> {
    match reduced_of(shared, g, k) {
        None => Ok(f64::INFINITY),
        Some(b) => Ok(shared.solve(&b, settings)?.0.value),
    }
}

/// Pass 2 for robot k: its largest t* over the poses, and the (pose, t*) it narrowed.
/// Exact to the solver's accuracy: every pose whose upper bound, widened by [`SLACK`],
/// reaches the largest solved value is narrowed until it is left out or solved. The
/// largest lower bound is solved first; the open poses are then tightened from the
/// highest upper bound down, each only until it is left out or rises above the
/// largest value known (it is then solved next, which may leave more out).
fn worst_of(
    shared: &[Option<PoseShared>],
    margins: &[Option<Vec<Bracket>>],
    g: &DMatrix<f64>,
    k: usize,
    settings: &PoseSettings,
) -> Result<WorstPass> {
    let mut at: Vec<(usize, Bracket)> = margins
        .iter()
        .enumerate()
        .filter_map(|(p, m)| m.as_ref().map(|m| (p, m[k])))
        .collect();
    let mut solved = Vec::new();
    let mut refine = |at: &mut Vec<(usize, Bracket)>, i: usize, goal: Goal| -> Result<Bracket> {
        let (p, b) = at[i];
        let t = refine_at(
            shared[p].as_ref().expect("reachable"),
            g,
            k,
            b,
            goal,
            settings,
        )?;
        solved.push((p, t));
        at[i].1 = t;
        Ok(t)
    };
    'outer: loop {
        let Some(i) = (0..at.len())
            .filter(|&i| !at[i].1.lo.is_nan())
            .max_by(|&x, &y| at[x].1.lo.total_cmp(&at[y].1.lo).then(y.cmp(&x)))
        else {
            return Ok((f64::NAN, solved));
        };
        let top = at[i].1;
        if !top.done {
            refine(&mut at, i, Goal::NONE)?;
            continue;
        }
        let best = top.lo;
        let left_out = |b: &Bracket| b.done || b.hi + SLACK * b.hi.abs() < best;
        let mut open: Vec<usize> = (0..at.len()).filter(|&i| !left_out(&at[i].1)).collect();
        if open.is_empty() {
            let unknown = at.iter().any(|(_, b)| b.value().is_nan() && b.done);
            return Ok((if unknown { f64::NAN } else { best }, solved));
        }
        open.sort_by(|&x, &y| at[y].1.hi.total_cmp(&at[x].1.hi).then(x.cmp(&y)));
        let goal = Goal {
            below: best,
            above: best,
            slack: SLACK,
        };
        for i in open {
            let t = refine(&mut at, i, goal)?;
            if t.lo > best {
                continue 'outer;
            }
        }
    }
}

/// What passes 3 and 4 read at one pose.
struct PoseWork<'a> {
    robot: &'a Robot,
    shared: &'a PoseShared,
    assembly: &'a Assembly,
    g: &'a DMatrix<f64>,
    settings: &'a PoseSettings,
}

impl PoseWork<'_> {
    fn finish(&self, mut margin: Vec<Bracket>, solves: usize, sizes: Sizes) -> Result<PoseDraws> {
        let mut margin_solves = solves;
        let mut err = None;
        let mut eval_margin = |k: usize, b: Bracket, goal: Goal| {
            margin_solves += usize::from(b.tight);
            refine_at(self.shared, self.g, k, b, goal, self.settings).unwrap_or_else(|e| {
                err.get_or_insert(e);
                Bracket::exact(f64::NAN)
            })
        };
        let margin_quantiles = quantiles(&mut margin, &mut eval_margin);
        if let Some(e) = err.take() {
            return Err(e);
        }
        let assembles: Vec<Option<bool>> = margin.iter().map(|b| assembles(*b)).collect();
        let rhs = self.shared.right_hand_sides(self.g);
        let mut energy: Vec<Bracket> = assembles
            .iter()
            .enumerate()
            .map(|(k, a)| match (a, &self.shared.energy) {
                (Some(true), _) => Bracket::exact(0.0),
                (Some(false), Some(e)) => {
                    let (lo, hi) = e.bounds(&rhs.column(k).into_owned(), CHEAP_STEPS, Goal::NONE);
                    Bracket::between(lo, hi)
                }
                _ => Bracket::between(0.0, f64::INFINITY),
            })
            .collect();
        let mut energy_solves = 0;
        let mut eval_energy =
            |k: usize, b: Bracket, goal: Goal| match (&self.shared.energy, b.tight) {
                (Some(e), false) => {
                    let (lo, hi) = e.bounds(&rhs.column(k).into_owned(), FW_STEPS, goal);
                    Bracket::tightened_towards(lo.max(b.lo), hi.min(b.hi), goal, ENERGY_COARSE)
                }
                _ => {
                    energy_solves += 1;
                    Bracket::exact(self.energy_of(k).unwrap_or_else(|e| {
                        err.get_or_insert(e);
                        f64::NAN
                    }))
                }
            };
        let energy_quantiles = quantiles(&mut energy, &mut eval_energy);
        if let Some(e) = err {
            return Err(e);
        }
        let full = (0..sizes.error_draws.min(sizes.draws))
            .map(|k| self.full(k))
            .collect::<Result<Vec<_>>>()?;
        Ok(PoseDraws {
            margin,
            assembles,
            margin_quantiles,
            energy_quantiles,
            full,
            margin_solves,
            energy_solves,
        })
    }

    /// Robot k's E* at this pose (it does not assemble rigidly).
    fn energy_of(&self, k: usize) -> Result<f64> {
        let (model, layout) = (&self.robot.model, &self.robot.layout);
        let lin = self
            .shared
            .lin
            .with_geometric(&self.g.column(k).into_owned());
        Ok(parts::elastic_state(model, layout, &lin, self.settings)?.energy)
    }

    /// Robot k analysed in full at this pose.
    fn full(&self, k: usize) -> Result<Full> {
        let (model, layout) = (&self.robot.model, &self.robot.layout);
        let mut data = Data::new(model);
        forward_kinematics(model, &mut data, &self.assembly.q);
        let lin = self
            .shared
            .lin
            .with_geometric(&self.g.column(k).into_owned());
        let a =
            parts::analyse_linear(model, &self.robot.graph, layout, &data, &lin, self.settings)?;
        Ok(Full::of(&a))
    }
}

/// Whether a robot of t* bracket `b` assembles (None: unknown).
pub fn assembles(b: Bracket) -> Option<bool> {
    if b.lo == b.hi {
        return (!b.lo.is_nan()).then_some(b.lo <= 1.0 + ASSEMBLY_TOLERANCE);
    }
    decided(b.lo, b.hi)
}

/// The quantiles at [`LEVELS`] of bracketed values, each with its order-statistic
/// interval, evaluating what they need. The interval's ends take the unknown values at
/// their extremes (see `stats::quantile`).
pub fn quantiles(
    items: &mut [Bracket],
    eval: &mut dyn FnMut(usize, Bracket, Goal) -> Bracket,
) -> Vec<Quantile> {
    let n = items.len();
    if n == 0 {
        return Vec::new();
    }
    let rth = |items: &[Bracket], f: fn(&Bracket) -> f64, r: usize| {
        let mut v: Vec<f64> = items.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v[r - 1]
    };
    LEVELS
        .iter()
        .map(|&level| {
            let value = order_statistic(items, quantile_rank(level, n), eval);
            let (l, u) = order_interval(level, n, CONFIDENCE);
            let lo = if l == 0 {
                f64::NEG_INFINITY
            } else {
                order_statistic(items, l, eval);
                rth(items, |b| b.lo, l)
            };
            let hi = if u > n {
                f64::INFINITY
            } else {
                order_statistic(items, u, eval);
                rth(items, |b| b.hi, u)
            };
            Quantile {
                level,
                value,
                lo,
                hi,
            }
        })
        .collect()
}
