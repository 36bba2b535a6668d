//! The certified branch and bound for t*_max = max over the box of t*(centre + e·s).
//!
//! t* is the support function of the polar set P (see [`super::gauge`]), so
//!
//! ```text
//! t*_max = max_{s ∈ [−1,1]^n} max_{y ∈ P} yᵀ(centre + e s) = max_{y ∈ P} φ(y),
//! φ(y) = yᵀcentre + Σᵢ |eᵢᵀy|,
//! ```
//!
//! a maximum over the r' dimensions of the closure rows, not over the 2^n vertices. φ is
//! sublinear (convex, positively homogeneous), so on a simplicial cone K = {Vλ : λ ≥ 0}
//! it lies below the linear function ℓ_K(y) = wᵀy with ℓ_K(vⱼ) = φ(vⱼ) (w = V⁻ᵀφ(V)),
//! equal to it where no plane eᵢᵀy = 0 crosses K. The cone's bound is
//! max { wᵀy : y ∈ P ∩ K } ≤ t*(w + V⁻ᵀμ) for every μ ≥ 0 (μᵀV⁻¹y ≥ 0 on K): one
//! gauge solve with the multipliers as variables, certified as in [`super::gauge`].
//! Every ŷ ∈ P met gives the robot sᵢ = sign(eᵢᵀŷ), with t*(s) ≥ ŷᵀ(centre + e s) =
//! φ(ŷ): a vertex of the box and a proven lower bound, improved by the vertex ascent of
//! [`super::vertex`]. The r' + 1 cones over the faces of a simplex cover R^r'; the cone
//! with the largest bound is split at the midpoint of its widest edge until the bounds
//! are within the gap.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use nalgebra::{DMatrix, DVector};

use super::gauge::evaluate;
use super::vertex::{phi, Incumbent};
use crate::problem::worst::GaugeData;
use crate::solve::SolveSettings;
use crate::Result;

/// A cone on the heap, ordered by its bound.
struct Cell {
    ub: f64,
    gens: Vec<DVector<f64>>,
}

impl PartialEq for Cell {
    fn eq(&self, o: &Self) -> bool {
        self.ub.total_cmp(&o.ub) == Ordering::Equal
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
        self.ub.total_cmp(&o.ub)
    }
}

/// How the search ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Search {
    /// UB − LB within the gap.
    Converged,
    /// Stopped with the bounds reached (the reason).
    Stopped(String),
}

/// The outcome: an upper bound and how the search ended (the lower bound and its robot
/// are in the incumbent).
#[derive(Debug, Clone)]
pub struct ConeBound {
    pub ub: f64,
    pub search: Search,
    /// Cones bounded.
    pub cones: usize,
}

/// The r' + 1 simplicial cones over the faces of the simplex {e₁, …, e_r', −𝟙/√r'}.
fn start_cones(r: usize) -> Vec<Vec<DVector<f64>>> {
    let unit = |j: usize| DVector::from_fn(r, |i, _| if i == j { 1.0 } else { 0.0 });
    let minus = DVector::from_element(r, -1.0 / (r as f64).sqrt());
    let mut cones = vec![(0..r).map(unit).collect::<Vec<_>>()];
    for j in 0..r {
        cones.push(
            (0..r)
                .map(|i| if i == j { minus.clone() } else { unit(i) })
                .collect(),
        );
    }
    cones
}

/// The bound of one cone (module doc), offering the point of P it finds to `inc`.
fn bound_cone(
    data: &GaugeData,
    gens: &[DVector<f64>],
    inc: &mut Incumbent,
    settings: &SolveSettings,
) -> Result<f64> {
    let r = gens.len();
    let v = DMatrix::from_columns(gens);
    let phis = DVector::from_iterator(r, gens.iter().map(|g| phi(data, g).0));
    let Some(vt_inv) = v.transpose().try_inverse() else {
        return Ok(f64::INFINITY);
    };
    let w = &vt_inv * phis;
    let k = -&vt_inv;
    let value = evaluate(data, &w, Some(&k), settings)?;
    inc.socps += 1;
    if value.y.len() == r {
        inc.offer_dual(data, &value.y, settings)?;
    }
    Ok(value.ub)
}

/// The widest edge of a cone (angle between generators) and its two ends.
fn widest_edge(gens: &[DVector<f64>]) -> (f64, usize, usize) {
    let mut best = (0.0, 0, 0);
    for i in 0..gens.len() {
        for j in i + 1..gens.len() {
            let c = gens[i].dot(&gens[j]) / (gens[i].norm() * gens[j].norm());
            let angle = c.clamp(-1.0, 1.0).acos();
            if angle > best.0 {
                best = (angle, i, j);
            }
        }
    }
    best
}

/// Runs the branch and bound to an absolute gap `gap(lb)` (a function of the current LB),
/// with at most `max_cones` cone bounds.
pub fn branch_and_bound(
    data: &GaugeData,
    inc: &mut Incumbent,
    gap: &dyn Fn(f64) -> f64,
    max_cones: usize,
    settings: &SolveSettings,
) -> Result<ConeBound> {
    let r = data.a.nrows();
    let mut heap = BinaryHeap::new();
    let mut dropped = f64::NEG_INFINITY;
    let mut cones = 0;
    for gens in start_cones(r) {
        let ub = bound_cone(data, &gens, inc, settings)?;
        cones += 1;
        heap.push(Cell { ub, gens });
    }
    let result = |heap: &BinaryHeap<Cell>, dropped: f64, inc: &Incumbent, search, cones| {
        let live = heap.peek().map_or(f64::NEG_INFINITY, |c: &Cell| c.ub);
        ConeBound {
            ub: live.max(dropped).max(inc.lb),
            search,
            cones,
        }
    };
    while let Some(top) = heap.peek() {
        if top.ub.max(dropped) - inc.lb <= gap(inc.lb) {
            return Ok(result(&heap, dropped, inc, Search::Converged, cones));
        }
        if !top.ub.is_finite() {
            let why = "a cone's bound could not be proven (its gauge solve failed)".to_string();
            return Ok(result(&heap, dropped, inc, Search::Stopped(why), cones));
        }
        let (angle, i, j) = widest_edge(&top.gens);
        if cones + 2 > max_cones || angle < 1e-9 {
            let why = if angle < 1e-9 {
                format!(
                    "a cone of angle < 1e-9 rad still bounds {:e} against {:e}: the solver's \
                     accuracy limits the bound",
                    top.ub, inc.lb
                )
            } else {
                format!("reached the cap of {max_cones} cone bounds")
            };
            return Ok(result(&heap, dropped, inc, Search::Stopped(why), cones));
        }
        let Some(cell) = heap.pop() else { break };
        let mid =
            (&cell.gens[i] / cell.gens[i].norm() + &cell.gens[j] / cell.gens[j].norm()).normalize();
        for end in [i, j] {
            let mut gens = cell.gens.clone();
            gens[end] = mid.clone();
            // A child's bound is proven for the child only; the parent's still covers it.
            let ub = bound_cone(data, &gens, inc, settings)?.min(cell.ub);
            cones += 1;
            if ub - inc.lb > gap(inc.lb) {
                heap.push(Cell { ub, gens });
            } else {
                dropped = dropped.max(ub);
            }
        }
    }
    Ok(result(&heap, dropped, inc, Search::Converged, cones))
}
