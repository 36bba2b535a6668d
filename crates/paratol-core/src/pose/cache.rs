//! What the designs of a batch share, computed once: the analyses' solver results memoised
//! in a [`Cache`] passed through [`PoseSettings::cache`](super::parts::PoseSettings::cache).
//!
//! Each key covers every input its computation reads (see [`crate::solve::cache`]):
//!
//! - the assembly margin: the assembly problem and the solver settings (a design that
//!   changes only stiffnesses poses the same problem);
//! - the energy solve and its proven state: the energy problem, its clearance blocks, the
//!   reduced closure rows, the stiffness blocks and the settings;
//! - a certified bound: the max-error problem (feasible set, G, g, proven variable
//!   bounds), its symmetry, the gap, the settings, the known point and the seeds (a
//!   clearance-only study does not see the stiffnesses or the geometric errors).
//!
//! Only solver results are kept; what is derived from them and the design's own model
//! (closure wrenches, the worst-case state completed with the held values, names) is
//! recomputed, so the results with and without a cache are the same bit for bit
//! (`tests/batch_cache.rs`).

use std::sync::Arc;

use nalgebra::Matrix6;

use super::parts::{Margin, PoseSettings};
use crate::problem::{EnergyProblem, MaxErrorProblem};
use crate::solve::cache::{vec_bytes, Cache, Footprint, Key, KeyHasher};
use crate::solve::{NormBound, Status};
use crate::Result;

/// The default bound of a batch's cache: the results of ~20 IRSbot-2 designs (each
/// design's two source sets keep ~3 MB of results over its 561 poses).
pub const DEFAULT_CACHE_BYTES: usize = 64 << 20;

/// A cache of [`DEFAULT_CACHE_BYTES`], to put in [`PoseSettings::cache`].
pub fn new_cache() -> Arc<Cache> {
    Arc::new(Cache::new(DEFAULT_CACHE_BYTES))
}

/// `compute()`, or the result stored under `key` when the settings carry a cache.
pub(crate) fn memo<T>(
    settings: &PoseSettings,
    key: impl FnOnce() -> Key,
    compute: impl FnOnce() -> Result<T>,
) -> Result<T>
where
    T: Clone + Send + Sync + Footprint + 'static,
{
    match &settings.cache {
        Some(cache) => cache.get_or_compute(key(), compute),
        None => compute(),
    }
}

/// The key of an assembly margin solve.
pub(crate) fn margin_key(problem: &crate::problem::ConicProblem, settings: &PoseSettings) -> Key {
    KeyHasher::new("assembly_margin")
        .problem(problem)
        .settings(&settings.solve)
        .finish()
}

/// The key of an energy solve with its proven state.
pub(crate) fn energy_key(
    en: &EnergyProblem,
    blocks: &[(usize, Matrix6<f64>)],
    settings: &PoseSettings,
) -> Key {
    let mut h = KeyHasher::new("min_energy");
    h.problem(&en.problem).settings(&settings.solve);
    h.matrix(&en.equalities.a).f64s(en.equalities.b.as_slice());
    h.usize(en.clearances.len());
    for (b, row) in &en.clearances {
        h.usizes(&b.cols).f64(b.bound).usize(*row);
    }
    h.usize(blocks.len());
    for (first, k) in blocks {
        h.usize(*first).f64s(k.as_slice());
    }
    h.finish()
}

/// The key of a certified bound.
pub(crate) fn bound_key(
    me: &MaxErrorProblem,
    gap: f64,
    seeds: &[Vec<f64>],
    settings: &PoseSettings,
) -> Key {
    let mut h = KeyHasher::new("max_error");
    h.norm_problem(&me.problem).bool(me.symmetric).f64(gap);
    h.settings(&settings.solve);
    h.bool(me.known_feasible.is_some())
        .f64s(me.known_feasible.as_deref().unwrap_or(&[]));
    h.usize(seeds.len());
    for s in seeds {
        h.f64s(s);
    }
    h.finish()
}

/// What an energy solve leaves for the elastic state: the last solve's status, primal
/// and dual, its objective, the solves it took, and the proven state (x̃, its error bound)
/// when one could be built.
#[derive(Debug, Clone)]
pub(crate) struct EnergySolution {
    pub status: Status,
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    pub primal_objective: f64,
    pub socps: usize,
    pub proven: Option<(Vec<f64>, f64)>,
}

impl Footprint for EnergySolution {
    fn footprint(&self) -> usize {
        vec_bytes(&self.x)
            + vec_bytes(&self.z)
            + self.proven.as_ref().map_or(0, |p| vec_bytes(&p.0))
    }
}

impl Footprint for Margin {
    fn footprint(&self) -> usize {
        vec_bytes(&self.point) + vec_bytes(&self.layout_col)
    }
}

impl Footprint for NormBound {
    fn footprint(&self) -> usize {
        vec_bytes(&self.x_at_lb)
            + match self.status.reason() {
                Some(crate::solve::NotCertifiedReason::SolverError(message)) => message.len(),
                _ => 0,
            }
    }
}
