//! Designs that share a geometry share the nominal grid assembly. The key is derived
//! from the loaded model — everything `sweep::assemble_grid` reads: the tree (joint
//! placements, axes, kinds, limits), base and platform frames, closures, joint roles,
//! workspace grid and initial configuration, closure tolerance, characteristic length —
//! never from file names, so two files that describe the same robot share, and two that
//! differ in any of these never do. Tolerances (clearances, stiffnesses, geometric
//! errors, beams) are not part of it: the nominal assembly does not see them.

use std::sync::{Arc, Mutex, OnceLock};

use crate::kin::Assembly;
use crate::kin::{assemble_grid, Grid};
use crate::model::digest::sha256_hex;
use crate::model::Model;

/// The nominal assembly of every grid pose, in grid order.
pub type Assemblies = Arc<Vec<Option<Assembly>>>;

/// The geometry key of a model (a SHA-256 of the exact text of what the assembly reads;
/// `{:?}` prints every f64 in its shortest round-trip form, so equal keys mean equal
/// values).
pub fn geometry_key(model: &Model) -> String {
    let text = format!(
        "{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}",
        model
            .tree
            .links
            .iter()
            .map(|l| (&l.name, l.parent_joint))
            .collect::<Vec<_>>(),
        model.tree.joints,
        model.base,
        model.platform,
        model.closures,
        model.roles,
        model.workspace.axes,
        model.workspace.initial,
        model.closure_tolerance,
        model.length.to_bits(),
    );
    sha256_hex(text.as_bytes())
}

struct Entry {
    key: String,
    cell: Arc<OnceLock<Assemblies>>,
    bytes: usize,
    last_use: u64,
}

#[derive(Default)]
struct State {
    entries: Vec<Entry>,
    clock: u64,
    computed: usize,
    reused: usize,
}

/// A bounded cache of grid assemblies by geometry key, shared by the batch's workers.
/// A worker asking for a geometry another is assembling waits for it. Over the budget,
/// the least recently used entries are dropped (they are recomputed, identically, if
/// needed again: the results never depend on what the cache held).
pub struct AssemblyCache {
    budget: usize,
    state: Mutex<State>,
}

/// Bytes one pose's assembly takes in memory (its q and the struct).
fn pose_bytes(a: &Option<Assembly>) -> usize {
    std::mem::size_of::<Option<Assembly>>() + a.as_ref().map_or(0, |a| 8 * a.q.len())
}

impl AssemblyCache {
    /// A cache holding at most about `budget` bytes of assemblies.
    pub fn new(budget: usize) -> AssemblyCache {
        AssemblyCache {
            budget,
            state: Mutex::new(State::default()),
        }
    }

    fn state(&self) -> std::sync::MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The grid assembly of `model`'s geometry: computed once, then shared.
    pub fn assemblies(&self, model: &Model, grid: &Grid) -> Assemblies {
        let key = geometry_key(model);
        let cell = {
            let mut s = self.state();
            s.clock += 1;
            let now = s.clock;
            match s.entries.iter_mut().find(|e| e.key == key) {
                Some(e) => {
                    e.last_use = now;
                    e.cell.clone()
                }
                None => {
                    let cell = Arc::new(OnceLock::new());
                    s.entries.push(Entry {
                        key: key.clone(),
                        cell: cell.clone(),
                        bytes: 0,
                        last_use: now,
                    });
                    cell
                }
            }
        };
        let mut fresh = false;
        let value = cell
            .get_or_init(|| {
                fresh = true;
                Arc::new(assemble_grid(model, grid))
            })
            .clone();
        let mut s = self.state();
        if fresh {
            s.computed += 1;
        } else {
            s.reused += 1;
        }
        let bytes = value.iter().map(pose_bytes).sum();
        if let Some(e) = s.entries.iter_mut().find(|e| e.key == key) {
            e.bytes = bytes;
        }
        self.evict(&mut s, &key);
        value
    }

    /// Drop the least recently used entries (never `keep`) until within the budget.
    fn evict(&self, s: &mut State, keep: &str) {
        while s.entries.iter().map(|e| e.bytes).sum::<usize>() > self.budget {
            let oldest = s
                .entries
                .iter()
                .enumerate()
                .filter(|(_, e)| e.key != keep)
                .min_by_key(|(_, e)| e.last_use)
                .map(|(i, _)| i);
            match oldest {
                Some(i) => drop(s.entries.remove(i)),
                None => break,
            }
        }
    }

    /// (grid assemblies computed, reused) so far.
    pub fn counts(&self) -> (usize, usize) {
        let s = self.state();
        (s.computed, s.reused)
    }
}
