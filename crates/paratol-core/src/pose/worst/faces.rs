//! The certified branch and bound for t*_max = max over the box of t*(centre + e·s).
//!
//! t* is convex in s, so its maximum over the box is the larger of its maxima over the
//! two opposite faces sᵢ = ±1: a node fixes some components at a bound and leaves the
//! others free, and its children fix one more (the free one with the largest share of
//! the clearance budgets that bind in the node's bound). A node's bound is the
//! affine-rule bound ([`super::gauge::evaluate_affine`]): one conic solve whose clearance
//! states x⁽⁰⁾ + Σ sᵢx⁽ⁱ⁾ close every robot of the face within t·C. It is exact once every
//! component is fixed (one robot) and far tighter than adding the components' own
//! margins (it shares each clearance's budget between them). Every solve's multipliers
//! give a point ŷ of the polar set P and with it a robot, sᵢ = sign(eᵢᵀŷ) on the free
//! components, which the vertex ascent of [`super::vertex`] climbs from: the lower bound.
//! The node with the largest bound is split until the bounds are within the gap.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::gauge::evaluate_affine;
use super::vertex::{rhs_at, Incumbent};
use crate::problem::worst::GaugeData;
use crate::solve::SolveSettings;
use crate::Result;

/// A face on the heap, ordered by its bound.
struct Node {
    ub: f64,
    /// ±1 where fixed, 0 where free.
    fixed: Vec<f64>,
    /// The free component to fix next (None for a single robot).
    branch: Option<usize>,
}

impl PartialEq for Node {
    fn eq(&self, o: &Self) -> bool {
        self.ub.total_cmp(&o.ub) == Ordering::Equal
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Node {
    fn cmp(&self, o: &Self) -> Ordering {
        self.ub.total_cmp(&o.ub)
    }
}

/// How the search ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Search {
    /// UB − LB within the gap.
    Converged,
    /// Stopped with the bounds reached, for this reason.
    Stopped(StopReason),
}

/// Why the search over faces stopped short of its gap. The bounds reached stay proven in
/// every case; the variants differ in what would help. The figures are t* values
/// (dimensionless clearance scales).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum StopReason {
    /// The face to split next has no finite bound: its conic solve failed.
    FaceUnproven,
    /// The face to split next is a single robot whose own t* is proven only to
    /// [lb, ub], wider than the gap: the solver's accuracy, not the search, limits it.
    SingleRobot { lb: f64, ub: f64, gap: f64 },
    /// As many faces were bounded as one pose may.
    FaceCap {
        /// The cap: [`WORST_MAX_FACES`](super::WORST_MAX_FACES), or the sweep's cap of
        /// solves when lower.
        cap: usize,
        lb: f64,
        ub: f64,
        gap: f64,
    },
}

/// The message after `not_certified: ` in results.csv, with what to change.
impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // What shrinks the search: the box's free components are its branching variables.
        const FEWER: &str = "fewer bounded components (geometric_error entries with \
                             min < max) or narrower ranges need fewer faces";
        match self {
            StopReason::FaceUnproven => f.write_str(
                "a face's bound could not be proven (its solve failed); the bounds so far \
                 are proven, the pose's closures are badly scaled for the solver",
            ),
            StopReason::SingleRobot { lb, ub, gap } => write!(
                f,
                "a single robot's t* is bounded only to [{lb:e}, {ub:e}] against a gap of \
                 {gap:.1e}: the solver's accuracy limits the bound, and no setting of \
                 the file narrows it (the gap of t*_max is fixed at {} of LB)",
                super::MARGIN_GAP
            ),
            StopReason::FaceCap { cap, lb, ub, gap } => write!(
                f,
                "reached the cap of {cap} face bounds with t*_max in [{lb:e}, {ub:e}] \
                 against a gap of {gap:.1e}; {FEWER}"
            ),
        }
    }
}

/// The outcome: an upper bound and how the search ended (the lower bound and its robot
/// are in the incumbent).
#[derive(Debug, Clone)]
pub struct FaceBound {
    pub ub: f64,
    pub search: Search,
    /// Faces bounded.
    pub nodes: usize,
}

/// The bound of one face and the free component to fix next (the one with the largest
/// share of the binding clearance budgets), offering the robots its solve points at to
/// `inc`.
fn bound_face(
    data: &GaugeData,
    fixed: &[f64],
    inc: &mut Incumbent,
    settings: &SolveSettings,
) -> Result<(f64, Option<usize>)> {
    let free: Vec<usize> = (0..fixed.len()).filter(|&i| fixed[i] == 0.0).collect();
    if free.is_empty() {
        // One robot: its own t*, exact to the solver's accuracy.
        return Ok((inc.evaluate_vertex(data, fixed, settings)?.ub, None));
    }
    let b0 = rhs_at(data, fixed);
    let value = evaluate_affine(
        data,
        &b0,
        &data.e.select_columns(free.iter()),
        None,
        settings,
    )?;
    inc.socps += 1;
    if value.y.len() == data.a.nrows() {
        let ey = data.e.transpose() * &value.y;
        let start: Vec<f64> = (0..fixed.len())
            .map(|i| match fixed[i] {
                0.0 if ey[i] < 0.0 => -1.0,
                0.0 => 1.0,
                s => s,
            })
            .collect();
        inc.offer_vertex(data, start, &value.y, settings)?;
    }
    let size = |k: usize| data.e.column(free[k]).norm();
    let branch = (0..free.len())
        .max_by(|&a, &b| {
            let share = |k: usize| value.shares.get(k).copied().unwrap_or(0.0);
            share(a)
                .total_cmp(&share(b))
                .then(size(a).total_cmp(&size(b)))
        })
        .map(|k| free[k]);
    Ok((value.ub, branch))
}

/// Runs the branch and bound to an absolute gap `gap(lb)` (a function of the current LB),
/// with at most `max_nodes` face bounds.
pub fn branch_and_bound(
    data: &GaugeData,
    inc: &mut Incumbent,
    gap: &dyn Fn(f64) -> f64,
    max_nodes: usize,
    settings: &SolveSettings,
) -> Result<FaceBound> {
    let root = vec![0.0; data.e.ncols()];
    let (ub, branch) = bound_face(data, &root, inc, settings)?;
    let mut nodes = 1;
    let mut heap = BinaryHeap::new();
    let mut dropped = f64::NEG_INFINITY;
    heap.push(Node {
        ub,
        fixed: root,
        branch,
    });
    let finish = |heap: &BinaryHeap<Node>, dropped: f64, lb: f64, search, nodes| FaceBound {
        ub: heap
            .peek()
            .map_or(f64::NEG_INFINITY, |n| n.ub)
            .max(dropped)
            .max(lb),
        search,
        nodes,
    };
    while let Some(top) = heap.peek() {
        if top.ub.max(dropped) - inc.lb <= gap(inc.lb) {
            return Ok(finish(&heap, dropped, inc.lb, Search::Converged, nodes));
        }
        if !top.ub.is_finite() {
            let why = StopReason::FaceUnproven;
            return Ok(finish(&heap, dropped, inc.lb, Search::Stopped(why), nodes));
        }
        let Some(branch) = top.branch else {
            // A single robot whose proven t* interval is wider than the gap.
            let why = StopReason::SingleRobot {
                lb: inc.lb,
                ub: top.ub,
                gap: gap(inc.lb),
            };
            return Ok(finish(&heap, dropped, inc.lb, Search::Stopped(why), nodes));
        };
        if nodes + 2 > max_nodes {
            let why = StopReason::FaceCap {
                cap: max_nodes,
                lb: inc.lb,
                ub: top.ub.max(dropped),
                gap: gap(inc.lb),
            };
            return Ok(finish(&heap, dropped, inc.lb, Search::Stopped(why), nodes));
        }
        let Some(node) = heap.pop() else { break };
        for s in [1.0, -1.0] {
            let mut fixed = node.fixed.clone();
            fixed[branch] = s;
            // A child's bound is proven for the child only; the parent's still covers it.
            let (ub, next) = bound_face(data, &fixed, inc, settings)?;
            let ub = ub.min(node.ub);
            nodes += 1;
            if ub - inc.lb > gap(inc.lb) {
                heap.push(Node {
                    ub,
                    fixed,
                    branch: next,
                });
            } else {
                dropped = dropped.max(ub);
            }
        }
    }
    Ok(finish(&heap, dropped, inc.lb, Search::Converged, nodes))
}
