//! A certified branch and bound for V* = max ‖G x + g‖ over x ∈ F (docs/design.md §4).
//!
//! V* = max over unit u of h(u), h the support function of the set {Gx + g : x ∈ F}.
//! The sphere of directions is covered by spherical triangles (an icosahedron's faces,
//! only one of each antipodal pair when the set is symmetric). A triangle's bound is
//! [`cell_bound`]: the largest ‖v‖ with v in the triangle's cone and aₖ·v ≤ h(aₖ) at
//! its three vertices aₖ — every point of the set whose direction is in the triangle
//! obeys both, so the bound is valid given valid upper bounds of h (see
//! [`support`](mod@super::support)). It is at most min over vertices of h(aₖ)/cos dₖ,
//! dₖ the largest angle from aₖ to the other two vertices (every direction of the
//! triangle is within dₖ of aₖ), so it tends to h(u) as a triangle shrinks to u. It can
//! be looser than h(u₀)/cos θ at its centre u₀ (θ its angular radius): the support at
//! the vertices may exceed the one at the centre by more than that factor
//! (`tests/certificate_bounds.rs` has such a set).
//! Vertices are shared between neighbouring triangles, so a split costs at most three
//! SOCPs. LB is the largest ‖Gx* + g‖ at the SOCP solutions x*, each first moved into
//! the set ([`repair`](mod@super::repair)): a solver's point is feasible only to its
//! tolerance, which on a thin set reaches above the maximum. The triangle with the largest bound is split into four until
//! UB − LB ≤ gap, UB = the largest bound of any live or discarded triangle.
//!
//! A search seeded by a known feasible point (outside the assembly zone: the energy
//! state, in a set whose loaded contacts only touch their cones) starts from the
//! octahedron instead (8 octants, 6 SOCPs; an octant's bound is a box corner): on the
//! IRSbot-2 grid that halves the support SOCPs of those bounds (14 590 → 7 858), every
//! bound still certified.
//!
//! `Infeasible` is a proof, never a solver status: it needs a support SOCP whose dual
//! passes the Farkas check of [`SupportOracle::proves_empty`] (weak duality evaluated
//! directly) while no feasible point is known. Before any SOCP the search offers the
//! known point, the origin and the least-norm closing state ([`seed`](mod@super::seed)),
//! so a clearance-only set (which holds the origin) has a finite LB from the start. Any
//! other infeasibility claim leaves the search `NotConverged` with the bounds proven so
//! far (the cell stays open).

use super::repair::Repairer;
use super::sphere::{cell_bound, Mesh, RADIUS_RESOLUTION};
pub use super::status::{BoundStatus, NotCertifiedReason};
use super::{SolveSettings, SupportOracle};
use crate::error::{Error, Result};
use crate::problem::{ConicProblem, NormProblem};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use serde::Serialize;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Certified bounds on max ‖G x + g‖ over the feasible set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NormBound {
    pub status: BoundStatus,
    /// ‖G x_at_lb + g‖, the best norm at a feasible point found.
    pub lb: f64,
    /// An upper bound of the maximum.
    pub ub: f64,
    /// The maximiser found (SI, length n; empty when none).
    pub x_at_lb: Vec<f64>,
    /// G x_at_lb + g.
    pub v_at_lb: [f64; 3],
    /// Support SOCPs solved.
    pub socps: usize,
    /// Spherical triangles bounded.
    pub cells: usize,
    /// Support evaluations the dedicated solver could not prove, solved by Clarabel.
    pub fallbacks: usize,
    /// Newton steps of the dedicated solver (0 without it).
    pub newton_steps: usize,
}

/// Relative constraint violation up to which a support SOCP's solution counts as a
/// feasible point for the lower bound.
pub const FEASIBLE_TOL: f64 = 1e-9;

/// A triangle on the heap, ordered by its bound.
struct Cell {
    bound: f64,
    tri: [usize; 3],
}

impl PartialEq for Cell {
    fn eq(&self, o: &Self) -> bool {
        self.bound.total_cmp(&o.bound) == Ordering::Equal
    }
}
impl Eq for Cell {}
impl PartialOrd for Cell {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Cell {
    fn cmp(&self, o: &Self) -> Ordering {
        self.bound.total_cmp(&o.bound)
    }
}

/// Why the search stopped before certifying.
enum Stop {
    Singular,
    Infeasible,
    NotConverged(NotCertifiedReason),
}

/// The search state: mesh, support bounds per vertex, incumbent.
struct Search {
    oracle: SupportOracle,
    /// The feasible set, to check the points that set the lower bound.
    feasible: ConicProblem,
    /// Moves the lower bound's points into a product-of-simple-sets feasible set.
    repairer: Option<Repairer>,
    /// The last resort at the accuracy limit ([`polish`](mod@super::polish)).
    polisher: super::polish::Polisher,
    /// Solver points above LB not yet repaired: (‖Gx + g‖, x, Gx + g).
    pending: Vec<(f64, Vec<f64>, [f64; 3])>,
    mesh: Mesh,
    h: Vec<Option<f64>>,
    max_socps: usize,
    lb: f64,
    x_at_lb: Vec<f64>,
    v_at_lb: [f64; 3],
    cells: usize,
    /// F = −F and g = 0: h(−u) = h(u), so a vertex whose antipode is bounded is free.
    symmetric: bool,
    /// The gap UB − LB the search certifies.
    gap: f64,
}

impl Search {
    /// The upper bound of h at vertex i, solving its SOCP on first use.
    fn vertex(&mut self, i: usize) -> std::result::Result<f64, Stop> {
        if let Some(Some(h)) = self.h.get(i) {
            return Ok(*h);
        }
        if let Some(h) = self.antipode_bound(i) {
            self.set_h(i, h);
            return Ok(h);
        }
        if self.oracle.socps >= self.max_socps {
            return Err(Stop::NotConverged(NotCertifiedReason::SocpCap {
                cap: self.max_socps,
            }));
        }
        let u = self.mesh.dirs[i];
        // A vertex whose h is proven below the incumbent plus half the gap never holds a
        // cell open (every cell's bound tends to its vertices' as it shrinks), so its
        // support needs no more accuracy than that proof. The incumbent counts the points
        // not yet repaired at their own norm (the repair moves them by the solver's
        // residual only); the half gap keeps the level below the repaired LB plus gap.
        let incumbent = self.lb.max(self.pending_raw());
        self.oracle
            .set_level(incumbent.is_finite().then_some(incumbent + 0.5 * self.gap));
        let s = self
            .oracle
            .eval(u)
            .map_err(|e| Stop::NotConverged(NotCertifiedReason::SolverError(e.to_string())))?;
        if s.status.is_primal_infeasible() {
            // A status is not a proof: on badly scaled data Clarabel ends
            // `PrimalInfeasible` on sets that hold the origin. Only a dual that passes the
            // Farkas check of `proves_empty` on a set where no point was accepted makes
            // the set empty; anything else leaves the cell open, not certified.
            let proven = self.oracle.proves_empty();
            if proven && self.lb == f64::NEG_INFINITY {
                return Err(Stop::Infeasible);
            }
            return Err(Stop::NotConverged(
                NotCertifiedReason::SocpInfeasibleUnproven {
                    direction: u,
                    status: s.status,
                    feasible_known: self.lb > f64::NEG_INFINITY,
                },
            ));
        }
        if s.status.is_dual_infeasible() {
            return Err(Stop::Singular);
        }
        if !s.ub.is_finite() {
            return Err(Stop::NotConverged(NotCertifiedReason::SocpNoBound {
                direction: u,
                status: s.status,
            }));
        }
        let raw = (s.v[0].powi(2) + s.v[1].powi(2) + s.v[2].powi(2)).sqrt();
        let mut norm = raw;
        if self.oracle.last_was_dual() && self.repairer.is_some() {
            // The dedicated solver's point is off the equalities by its Newton residual
            // and its free variables lag the touched sets (src/solve/dual.rs): its
            // repaired value may exceed its raw norm by up to the support's own gap,
            // so it is ranked by h(u) ≥ u·v, the most the repair can make of it.
            norm = norm.max(s.ub);
        }
        if norm > self.lb {
            let x = self.oracle.last_x().to_vec();
            if self.repairer.is_some() {
                // Repaired only when LB is needed (`settle`): a few per bound, not one
                // per point that raises it.
                self.pending.push((norm, x, s.v));
            } else {
                self.accept(&x, s.v, raw);
            }
        }
        self.set_h(i, s.ub);
        Ok(s.ub)
    }

    fn set_h(&mut self, i: usize, h: f64) {
        if self.h.len() <= i {
            self.h.resize(self.mesh.dirs.len(), None);
        }
        self.h[i] = Some(h);
    }

    /// The bound already known at −u for a symmetric set (the icosahedron's vertices
    /// come in antipodal pairs, so the starting hemisphere needs 6 SOCPs, not 12). The
    /// antipode's maximiser, negated, is already counted in LB: same norm.
    fn antipode_bound(&self, i: usize) -> Option<f64> {
        if !self.symmetric {
            return None;
        }
        let u = self.mesh.dirs[i];
        self.h.iter().enumerate().find_map(|(j, h)| {
            let v = self.mesh.dirs[j];
            let antipodal = (u[0] + v[0]).abs() + (u[1] + v[1]).abs() + (u[2] + v[2]).abs() < 1e-12;
            h.filter(|_| antipodal)
        })
    }

    /// Takes `x` as the incumbent if it is feasible and better.
    fn offer(&mut self, x: &[f64], p: &NormProblem) {
        let (v, norm) = image(p, x);
        if norm > self.lb {
            self.accept(x, v, norm);
        }
    }

    /// The lower bound must be attained. On a product of simple sets a point counts once
    /// [`Repairer`] has moved it into the set, at the value it proves (a solver's point
    /// meets the constraints only to its tolerance, and on a thin set that tolerance
    /// reaches far above the maximum). Otherwise only points that meet every constraint
    /// to [`FEASIBLE_TOL`] count (an AlmostSolved SOCP may stop well outside the set).
    fn accept(&mut self, x: &[f64], v: [f64; 3], norm: f64) {
        let (x, v, value) = match &self.repairer {
            Some(r) => match r.repair(x) {
                Some(p) => (p.x, p.v, p.value),
                None => return,
            },
            None if super::check::violation(&self.feasible, x) <= FEASIBLE_TOL => {
                (x.to_vec(), v, norm)
            }
            None => return,
        };
        if value > self.lb {
            self.lb = value;
            self.v_at_lb = v;
            self.x_at_lb = x;
        }
    }

    /// The largest norm among the points not yet repaired (−∞ when none).
    fn pending_norm(&self) -> f64 {
        self.pending
            .iter()
            .map(|p| p.0)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The largest norm ‖Gx + g‖ at the points not yet repaired (−∞ when none).
    fn pending_raw(&self) -> f64 {
        self.pending
            .iter()
            .map(|p| (p.2[0].powi(2) + p.2[1].powi(2) + p.2[2].powi(2)).sqrt())
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Repairs the pending points from the largest norm down, until none left could
    /// raise LB (a repair only lowers a point's value below its norm).
    fn settle(&mut self) {
        let mut pending = std::mem::take(&mut self.pending);
        pending.sort_by(|a, b| b.0.total_cmp(&a.0));
        for (norm, x, v) in pending {
            if norm <= self.lb {
                break;
            }
            self.accept(&x, v, norm);
        }
    }

    /// At a cell the accuracy limit stops ([`polish`](mod@super::polish)): the support
    /// points of its vertices solved again and moved into the set by every route; true
    /// when LB rose.
    fn polish(&mut self, tri: [usize; 3], gap: f64) -> std::result::Result<bool, Stop> {
        self.settle();
        let Some(r) = self.repairer.clone() else {
            return Ok(false);
        };
        let before = self.lb;
        for i in tri {
            if self.oracle.socps >= self.max_socps {
                break;
            }
            let s = self
                .oracle
                .eval(self.mesh.dirs[i])
                .map_err(|e| Stop::NotConverged(NotCertifiedReason::SolverError(e.to_string())))?;
            let mut points = Vec::with_capacity(2);
            if s.status.is_solved() {
                points.push(self.oracle.last_x().to_vec());
            }
            points.extend(self.polisher.dual_point(self.mesh.dirs[i], gap / 64.0));
            for x in points {
                if let Some(p) = super::polish::best_repair(&r, &x) {
                    if p.value > self.lb {
                        self.lb = p.value;
                        self.v_at_lb = p.v;
                        self.x_at_lb = p.x;
                    }
                }
            }
        }
        Ok(self.lb > before)
    }

    fn bound(&mut self, tri: [usize; 3]) -> std::result::Result<f64, Stop> {
        let h = [
            self.vertex(tri[0])?,
            self.vertex(tri[1])?,
            self.vertex(tri[2])?,
        ];
        self.cells += 1;
        Ok(cell_bound(tri.map(|i| self.mesh.dirs[i]), h))
    }
}

/// v = G x + g and ‖v‖.
pub(crate) fn image(p: &NormProblem, x: &[f64]) -> ([f64; 3], f64) {
    let v: [f64; 3] = [0, 1, 2].map(|i| {
        p.norm_rows[i]
            .iter()
            .zip(x)
            .map(|(g, x)| g * x)
            .sum::<f64>()
            + p.norm_offset[i]
    });
    (v, (v[0].powi(2) + v[1].powi(2) + v[2].powi(2)).sqrt())
}

/// `d` turned by `angle` toward a fixed direction perpendicular to it (unit result).
fn turned(d: [f64; 3], angle: f64) -> [f64; 3] {
    if angle == 0.0 {
        return d;
    }
    let d = Vector3::from(d).normalize();
    let helper = if d.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let p = d.cross(&helper).normalize();
    let t = d * angle.cos() + p * angle.sin();
    [t.x, t.y, t.z]
}

/// The dominant direction of G D² Gᵀ + g gᵀ (D = diag(scale)): where the set is
/// likely to be longest, so the first vertex looks there.
fn first_direction(p: &NormProblem) -> [f64; 3] {
    let mut m = Matrix3::zeros();
    for (j, d) in p.feasible.scale.iter().enumerate() {
        let c = Vector3::new(p.norm_rows[0][j], p.norm_rows[1][j], p.norm_rows[2][j]) * *d;
        m += c * c.transpose();
    }
    let g = Vector3::new(p.norm_offset[0], p.norm_offset[1], p.norm_offset[2]);
    m += g * g.transpose();
    let e = SymmetricEigen::new(m);
    let v = e.eigenvectors.column(e.eigenvalues.imax());
    [v[0], v[1], v[2]]
}

/// Certified bounds on max ‖G x + g‖ over F (see the module doc), to an absolute `gap`
/// (SI). `symmetric`: the caller guarantees F = −F and g = 0, so half the directions
/// suffice. `Err` for a malformed problem, a gap that is not > 0, or `symmetric` with
/// g ≠ 0; everything else is a [`BoundStatus`].
pub fn max_norm(
    problem: &NormProblem,
    gap: f64,
    symmetric: bool,
    settings: &SolveSettings,
) -> Result<NormBound> {
    max_norm_from(problem, gap, symmetric, settings, None)
}

/// [`max_norm`] with a point known to be feasible (e.g. the energy solution), which sets
/// the first lower bound when it meets every constraint to [`FEASIBLE_TOL`]: on a set
/// that is thin for the solver its SOCP points may all miss that test.
pub fn max_norm_from(
    problem: &NormProblem,
    gap: f64,
    symmetric: bool,
    settings: &SolveSettings,
    known: Option<&[f64]>,
) -> Result<NormBound> {
    max_norm_seeded(problem, gap, symmetric, settings, known, &[])
}

/// [`max_norm_from`] with further candidate points (e.g. the assembly solution inside the
/// assembly zone), each kept for the lower bound only if it meets every constraint to
/// [`FEASIBLE_TOL`]; unlike `known` they leave the starting mesh as it is.
pub fn max_norm_seeded(
    problem: &NormProblem,
    gap: f64,
    symmetric: bool,
    settings: &SolveSettings,
    known: Option<&[f64]>,
    seeds: &[Vec<f64>],
) -> Result<NormBound> {
    if !(gap.is_finite() && gap > 0.0) {
        return Err(Error::Usage(format!(
            "max_norm: the gap must be > 0, found {gap}"
        )));
    }
    if let Some(x) = super::point::single_point(problem) {
        return Ok(super::point::at_single_point(problem, x));
    }
    let mut oracle = SupportOracle::new(problem, settings)?;
    if settings.dedicated_support && known.is_none() {
        // A vertex's h enters every cell bound around it: an error well inside the gap.
        // A set seeded by a known point is the energy state's, whose loaded contacts only
        // touch their cones: no interior point, no barrier path, Clarabel's.
        oracle.set_target(gap / 64.0);
    }
    if symmetric && problem.norm_offset.iter().any(|&g| g != 0.0) {
        return Err(Error::Usage(
            "max_norm: a symmetric set needs a zero norm_offset".into(),
        ));
    }
    // A set seeded by a known point (the energy state, outside the assembly zone) is
    // thin: its loaded contacts only touch their cones, and its image is all but a point,
    // which the octahedron's six directions bound. Otherwise the icosahedron's cells,
    // smaller, split less.
    let first = turned(first_direction(problem), settings.mesh_turn);
    let (mesh, faces) = if known.is_some() {
        Mesh::octahedron(first)
    } else {
        Mesh::icosahedron(first)
    };
    let start = if symmetric {
        mesh.hemisphere(&faces)
    } else {
        faces
    };
    let mut search = Search {
        oracle,
        feasible: problem.feasible.clone(),
        repairer: Repairer::new(problem),
        polisher: super::polish::Polisher::new(problem),
        pending: Vec::new(),
        h: vec![None; mesh.dirs.len()],
        mesh,
        max_socps: settings.max_socps,
        lb: f64::NEG_INFINITY,
        x_at_lb: Vec::new(),
        v_at_lb: [f64::NAN; 3],
        cells: 0,
        symmetric,
        gap,
    };
    if let Some(r) = search.repairer.as_mut() {
        // The points a solver's point may be shrunk toward (each checked on entry).
        let n = problem.feasible.n();
        for x in known
            .iter()
            .copied()
            .chain(seeds.iter().map(|x| x.as_slice()))
        {
            r.add_reference(x);
        }
        r.add_reference(&vec![0.0; n]);
    }
    if let Some(x) = known.filter(|x| x.len() == problem.feasible.n()) {
        search.offer(x, problem);
    }
    // The origin and the least-norm closing state (checked like any point): LB is finite
    // whenever one of them is feasible, so no solver status can call the set empty.
    let n = problem.feasible.n();
    for x in seeds.iter().filter(|x| x.len() == n) {
        search.offer(x, problem);
    }
    for x in super::seed::candidates(&problem.feasible) {
        search.offer(&x, problem);
    }
    let mut heap = BinaryHeap::new();
    let mut ub_dropped = f64::NEG_INFINITY;
    let outcome = run(&mut search, start, gap, &mut heap, &mut ub_dropped);
    search.settle();
    let ub_live = heap.peek().map_or(f64::NEG_INFINITY, |c| c.bound);
    let (status, lb, ub) = match outcome {
        Ok(()) => (
            BoundStatus::Certified,
            search.lb,
            search.lb.max(ub_dropped).max(ub_live),
        ),
        Err(Stop::Singular) => (BoundStatus::Singular, search.lb, f64::INFINITY),
        // No value: see the convention of `status`.
        Err(Stop::Infeasible) => (BoundStatus::Infeasible, f64::NAN, f64::NAN),
        Err(Stop::NotConverged(why)) => (
            BoundStatus::NotConverged(why),
            search.lb,
            search.lb.max(ub_dropped).max(ub_live),
        ),
    };
    Ok(NormBound {
        status,
        lb,
        ub,
        x_at_lb: search.x_at_lb,
        v_at_lb: search.v_at_lb,
        socps: search.oracle.socps,
        cells: search.cells,
        fallbacks: search.oracle.fallbacks,
        newton_steps: search.oracle.dual_steps(),
    })
}

/// The loop: bound the start cells, then split the worst until UB − LB ≤ gap.
fn run(
    s: &mut Search,
    start: Vec<[usize; 3]>,
    gap: f64,
    heap: &mut BinaryHeap<Cell>,
    ub_dropped: &mut f64,
) -> std::result::Result<(), Stop> {
    for tri in start {
        match s.bound(tri) {
            Ok(bound) => heap.push(Cell { bound, tri }),
            Err(stop) => {
                // Directions not yet bounded: nothing is known there.
                *ub_dropped = f64::INFINITY;
                return Err(stop);
            }
        }
    }
    while let Some(top) = heap.peek() {
        if top.bound.max(*ub_dropped) - s.lb.max(s.pending_norm()) <= gap {
            s.settle();
        }
        if top.bound.max(*ub_dropped) - s.lb <= gap {
            return Ok(());
        }
        let Some(cell) = heap.pop() else { break };
        // A cell whose radius reads as 0 is split no further: the excess of its bound
        // over its vertices' support values, 1/cos r − 1 ≈ r²/2, already rounds away
        // against 1, so its children bound no less; what is left is the support values'
        // own accuracy.
        let radius = s.mesh.angular_radius(cell.tri);
        let too_small = radius < RADIUS_RESOLUTION;
        if too_small && s.polish(cell.tri, gap)? {
            // A better point was found: the loop decides again with the raised LB.
            heap.push(cell);
            continue;
        }
        if too_small {
            let why = NotCertifiedReason::AccuracyLimit {
                radius,
                cell_bound: cell.bound,
                lb: s.lb,
                gap,
            };
            heap.push(cell);
            return Err(Stop::NotConverged(why));
        }
        let children = s.mesh.split(cell.tri);
        let mut bounds = [0.0; 4];
        for (b, child) in bounds.iter_mut().zip(children) {
            match s.bound(child) {
                Ok(v) => *b = v,
                Err(stop) => {
                    // The parent's bound still covers its unbounded children.
                    heap.push(cell);
                    return Err(stop);
                }
            }
        }
        for (bound, tri) in bounds.into_iter().zip(children) {
            if bound > s.lb + gap {
                heap.push(Cell { bound, tri });
            } else {
                *ub_dropped = ub_dropped.max(bound);
            }
        }
    }
    // Every cell discarded: each bound ≤ LB + gap at the time, LB only grows.
    Ok(())
}
