//! An exact, thread-safe memo of analysis results, shared by the designs of a batch.
//!
//! Two designs of one robot often pose the very same conic problem at a pose: a
//! clearance-only study does not see the stiffnesses or the geometric errors, an
//! assembly margin does not see the stiffnesses. The analyses are deterministic functions
//! of their problem data (Clarabel is run single-threaded on the same input), so a result
//! keyed by *all* the data a computation reads can be handed back instead of recomputed,
//! bit for bit.
//!
//! * [`Key`]: the exact bit patterns of the data (P, q, A, b, cones, the variable scales,
//!   the solver settings, gaps, seeds…), built with a [`KeyHasher`]. The caller feeds
//!   everything the computation reads besides the key's tag. A 128-bit digest of the words
//!   (two independent 64-bit SipHash-1-3 states) indexes the map, but two keys are equal
//!   only when all their words are: a hit, a certified bound among them, never rests on a
//!   digest that merely collides.
//! * [`Cache`]: key → value (any `Clone + Send + Sync` type), bounded in bytes (oldest
//!   entries evicted first). [`Cache::get_or_compute`] runs a computation at most once per
//!   key at a time: a second thread asking for a key in progress waits for the first.
//!
//! A hit returns the stored value unchanged, so the counts it carries (SOCPs solved) are
//! those of the computation that produced it.

use std::any::Any;
use std::collections::hash_map::DefaultHasher;
use std::collections::{HashMap, VecDeque};
use std::hash::Hasher;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};

use super::SolveSettings;
use crate::problem::{Cone, ConicProblem, Csc, NormProblem};

/// A computation's inputs, word for word, with their 128-bit digest (the map's hash).
#[derive(Debug, Clone)]
pub struct Key {
    digest: u128,
    words: Arc<[u64]>,
}

impl PartialEq for Key {
    fn eq(&self, other: &Key) -> bool {
        self.digest == other.digest && self.words == other.words
    }
}

impl Eq for Key {}

impl std::hash::Hash for Key {
    fn hash<H: Hasher>(&self, state: &mut H) {
        state.write_u128(self.digest);
    }
}

impl Key {
    /// Bytes the key's words take in the cache.
    fn bytes(&self) -> usize {
        vec_bytes(&self.words)
    }
}

/// Builds a [`Key`]: every value is fed with its length first (prefix-free), floats by
/// their bit patterns (−0.0 ≠ 0.0, each NaN payload its own).
pub struct KeyHasher {
    a: DefaultHasher,
    b: DefaultHasher,
    /// Every word fed, compared in full on a hit.
    words: Vec<u64>,
}

impl KeyHasher {
    /// A hasher for computations of one kind (`tag` keeps kinds apart).
    pub fn new(tag: &str) -> KeyHasher {
        let mut h = KeyHasher {
            a: DefaultHasher::new(),
            b: DefaultHasher::new(),
            words: Vec::new(),
        };
        // Different first words: the two states never see the same stream.
        h.a.write_u64(0x9e37_79b9_7f4a_7c15);
        h.b.write_u64(0xc2b2_ae3d_27d4_eb4f);
        h.str(tag);
        h
    }

    pub fn u64(&mut self, v: u64) -> &mut Self {
        self.a.write_u64(v);
        self.b.write_u64(v.rotate_left(29) ^ 0x5851_f42d_4c95_7f2d);
        self.words.push(v);
        self
    }

    pub fn usize(&mut self, v: usize) -> &mut Self {
        self.u64(v as u64)
    }

    pub fn bool(&mut self, v: bool) -> &mut Self {
        self.u64(v as u64)
    }

    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.u64(v.to_bits())
    }

    pub fn str(&mut self, s: &str) -> &mut Self {
        self.usize(s.len());
        for chunk in s.as_bytes().chunks(8) {
            let mut w = [0u8; 8];
            w[..chunk.len()].copy_from_slice(chunk);
            self.u64(u64::from_le_bytes(w));
        }
        self
    }

    pub fn f64s(&mut self, v: &[f64]) -> &mut Self {
        self.usize(v.len());
        v.iter().for_each(|&x| {
            self.f64(x);
        });
        self
    }

    pub fn usizes(&mut self, v: &[usize]) -> &mut Self {
        self.usize(v.len());
        v.iter().for_each(|&x| {
            self.usize(x);
        });
        self
    }

    /// A dense matrix: shape, then its entries column by column.
    pub fn matrix(&mut self, m: &nalgebra::DMatrix<f64>) -> &mut Self {
        self.usize(m.nrows()).usize(m.ncols()).f64s(m.as_slice())
    }

    pub fn csc(&mut self, c: &Csc) -> &mut Self {
        self.usize(c.m).usize(c.n);
        self.usizes(&c.colptr).usizes(&c.rowval).f64s(&c.nzval)
    }

    pub fn cones(&mut self, cones: &[Cone]) -> &mut Self {
        self.usize(cones.len());
        for c in cones {
            let kind = match c {
                Cone::Zero(_) => 0,
                Cone::Nonneg(_) => 1,
                Cone::Soc(_) => 2,
            };
            self.u64(kind).usize(c.dim());
        }
        self
    }

    /// Everything of a problem a solve reads: P, q, A, b, the cones and the scales (the
    /// variable names are labels only).
    pub fn problem(&mut self, p: &ConicProblem) -> &mut Self {
        self.csc(&p.p).f64s(&p.q).csc(&p.a).f64s(&p.b);
        self.cones(&p.cones).f64s(&p.scale)
    }

    /// The feasible set, G, g and the proven variable bounds.
    pub fn norm_problem(&mut self, p: &NormProblem) -> &mut Self {
        self.problem(&p.feasible);
        self.usize(p.norm_rows.len());
        for r in &p.norm_rows {
            self.f64s(r);
        }
        self.f64s(&p.norm_offset).f64s(&p.variable_bounds)
    }

    /// Every field of the settings.
    pub fn settings(&mut self, s: &SolveSettings) -> &mut Self {
        let SolveSettings {
            tol_gap_abs,
            tol_gap_rel,
            tol_feas,
            max_iter,
            time_limit_s,
            verbose,
            max_socps,
            variable_bound,
            mesh_turn,
            max_step_fraction,
            support_tol,
            refinement,
            dedicated_support,
        } = s;
        self.f64(*tol_gap_abs).f64(*tol_gap_rel).f64(*tol_feas);
        self.u64(u64::from(*max_iter));
        self.bool(time_limit_s.is_some())
            .f64(time_limit_s.unwrap_or(0.0));
        self.bool(*verbose).usize(*max_socps).f64(*variable_bound);
        self.f64(*mesh_turn).f64(*max_step_fraction);
        self.f64(*support_tol).bool(*refinement);
        self.bool(*dedicated_support)
    }

    pub fn finish(&self) -> Key {
        Key {
            digest: u128::from(self.a.finish()) << 64 | u128::from(self.b.finish()),
            words: self.words.as_slice().into(),
        }
    }
}

/// What one cached value costs in memory, roughly (bytes): the bound of a [`Cache`] counts it.
pub trait Footprint {
    fn footprint(&self) -> usize;
}

/// Bytes of a vector's heap part.
pub fn vec_bytes<T>(v: &[T]) -> usize {
    std::mem::size_of_val(v)
}

/// Hits, misses and size of a [`Cache`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CacheStats {
    pub hits: u64,
    pub misses: u64,
    pub entries: usize,
    pub bytes: usize,
    pub evicted: u64,
}

type Value = Arc<dyn Any + Send + Sync>;

enum Slot {
    Ready(Value, usize),
    /// Being computed by another thread; it notifies the cache's condition variable.
    Pending,
}

#[derive(Default)]
struct Inner {
    map: HashMap<Key, Slot>,
    /// Ready keys, oldest first.
    order: VecDeque<Key>,
    stats: CacheStats,
}

/// A bounded, thread-safe memo of computations keyed by their inputs (see the module doc).
pub struct Cache {
    inner: Mutex<Inner>,
    ready: Condvar,
    capacity: usize,
}

impl std::fmt::Debug for Cache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Cache({:?}, capacity {} B)", self.stats(), self.capacity)
    }
}

/// Removes a pending slot when its computation fails or unwinds, and wakes the waiters.
struct PendingGuard<'a> {
    cache: &'a Cache,
    key: Key,
    armed: bool,
}

impl Drop for PendingGuard<'_> {
    fn drop(&mut self) {
        if self.armed {
            let mut inner = self.cache.lock();
            if matches!(inner.map.get(&self.key), Some(Slot::Pending)) {
                inner.map.remove(&self.key);
            }
            drop(inner);
            self.cache.ready.notify_all();
        }
    }
}

impl Cache {
    /// An empty cache holding at most about `capacity_bytes` of values.
    pub fn new(capacity_bytes: usize) -> Cache {
        Cache {
            inner: Mutex::new(Inner::default()),
            ready: Condvar::new(),
            capacity: capacity_bytes,
        }
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        // A panic while the lock was held leaves only counters half-updated.
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    pub fn stats(&self) -> CacheStats {
        self.lock().stats
    }

    /// The value stored for `key`, or `compute()`'s, stored when it is `Ok` (an error is
    /// never stored). While one thread computes a key, others asking for it wait.
    pub fn get_or_compute<T, E>(
        &self,
        key: Key,
        compute: impl FnOnce() -> Result<T, E>,
    ) -> Result<T, E>
    where
        T: Clone + Send + Sync + Footprint + 'static,
    {
        let mut inner = self.lock();
        loop {
            match inner.map.get(&key) {
                Some(Slot::Ready(v, _)) => {
                    if let Some(t) = v.downcast_ref::<T>() {
                        let t = t.clone();
                        inner.stats.hits += 1;
                        return Ok(t);
                    }
                    // Another type under this key (a tag clash): compute, never trust it.
                    break;
                }
                Some(Slot::Pending) => {
                    inner = self.ready.wait(inner).unwrap_or_else(|e| e.into_inner());
                }
                None => {
                    inner.map.insert(key.clone(), Slot::Pending);
                    break;
                }
            }
        }
        let owns_slot = matches!(inner.map.get(&key), Some(Slot::Pending));
        inner.stats.misses += 1;
        drop(inner);
        let mut guard = PendingGuard {
            cache: self,
            key: key.clone(),
            armed: owns_slot,
        };
        let value = compute()?;
        if owns_slot {
            guard.armed = false;
            self.store(key, &value);
            self.ready.notify_all();
        }
        Ok(value)
    }

    fn store<T: Clone + Send + Sync + Footprint + 'static>(&self, key: Key, value: &T) {
        let bytes = value.footprint() + std::mem::size_of::<T>() + 64 + key.bytes();
        let mut inner = self.lock();
        if bytes > self.capacity {
            inner.map.remove(&key);
            return;
        }
        inner
            .map
            .insert(key.clone(), Slot::Ready(Arc::new(value.clone()), bytes));
        inner.order.push_back(key);
        inner.stats.bytes += bytes;
        while inner.stats.bytes > self.capacity {
            let Some(old) = inner.order.pop_front() else {
                break;
            };
            if let Some(Slot::Ready(_, b)) = inner.map.remove(&old) {
                inner.stats.bytes -= b;
                inner.stats.evicted += 1;
            }
        }
        inner.stats.entries = inner.order.len();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[derive(Clone, Debug, PartialEq)]
    struct Blob(Vec<f64>);
    impl Footprint for Blob {
        fn footprint(&self) -> usize {
            vec_bytes(&self.0)
        }
    }

    fn key(tag: &str, v: &[f64]) -> Key {
        KeyHasher::new(tag).f64s(v).finish()
    }

    #[test]
    fn keys_see_every_bit_and_the_boundaries_between_values() {
        assert_eq!(key("a", &[1.0, 2.0]), key("a", &[1.0, 2.0]));
        assert_ne!(key("a", &[1.0, 2.0]), key("b", &[1.0, 2.0]));
        assert_ne!(key("a", &[0.0]), key("a", &[-0.0]));
        assert_ne!(
            key("a", &[1.0]),
            key("a", &[f64::from_bits(1.0f64.to_bits() + 1)])
        );
        // Prefix-free: ([1], [2, 3]) is not ([1, 2], [3]).
        let split = |a: &[f64], b: &[f64]| KeyHasher::new("t").f64s(a).f64s(b).finish();
        assert_ne!(split(&[1.0], &[2.0, 3.0]), split(&[1.0, 2.0], &[3.0]));
        let s = SolveSettings::default();
        let t = SolveSettings {
            mesh_turn: 0.3,
            ..s.clone()
        };
        let ks = |s: &SolveSettings| KeyHasher::new("s").settings(s).finish();
        assert_eq!(ks(&s), ks(&s.clone()));
        assert_ne!(ks(&s), ks(&t));
    }

    #[test]
    fn computes_once_per_key_and_evicts_the_oldest_past_the_bound() {
        let key_bytes = key("x", &[1.0]).bytes();
        let cache = Cache::new(3 * (8 * 100 + std::mem::size_of::<Blob>() + 64 + key_bytes));
        let runs = AtomicUsize::new(0);
        let get = |k: f64| {
            cache
                .get_or_compute(key("x", &[k]), || {
                    runs.fetch_add(1, Ordering::SeqCst);
                    Ok::<_, ()>(Blob(vec![k; 100]))
                })
                .unwrap()
        };
        assert_eq!(get(1.0), Blob(vec![1.0; 100]));
        assert_eq!(get(1.0), Blob(vec![1.0; 100]));
        assert_eq!(runs.load(Ordering::SeqCst), 1);
        for k in [2.0, 3.0, 4.0] {
            get(k);
        }
        let s = cache.stats();
        assert_eq!((s.entries, s.evicted, s.hits, s.misses), (3, 1, 1, 4));
        get(1.0); // evicted: computed again
        assert_eq!(runs.load(Ordering::SeqCst), 5);
        // An error is returned and never stored.
        let k = key("x", &[9.0]);
        assert_eq!(
            cache.get_or_compute::<Blob, _>(k.clone(), || Err("bad")),
            Err("bad")
        );
        assert_eq!(
            cache.get_or_compute(k, || Ok::<_, ()>(Blob(vec![]))),
            Ok(Blob(vec![]))
        );
    }

    #[test]
    fn a_digest_collision_is_not_a_hit() {
        let cache = Cache::new(1 << 20);
        let a = key("x", &[1.0]);
        // Another input under the same digest (as a collision would give).
        let forged = Key {
            digest: a.digest,
            words: key("x", &[2.0]).words,
        };
        assert_ne!(a, forged);
        let get = |k: Key, v: f64| cache.get_or_compute(k, || Ok::<_, ()>(Blob(vec![v])));
        assert_eq!(get(a.clone(), 1.0), Ok(Blob(vec![1.0])));
        assert_eq!(get(forged, 2.0), Ok(Blob(vec![2.0])));
        assert_eq!(get(a, 3.0), Ok(Blob(vec![1.0])));
        assert_eq!((cache.stats().hits, cache.stats().misses), (1, 2));
    }

    #[test]
    fn concurrent_requests_for_one_key_run_it_once() {
        let cache = Cache::new(1 << 20);
        let runs = AtomicUsize::new(0);
        std::thread::scope(|s| {
            for _ in 0..4 {
                s.spawn(|| {
                    let v = cache
                        .get_or_compute(key("c", &[1.0]), || {
                            runs.fetch_add(1, Ordering::SeqCst);
                            std::thread::sleep(std::time::Duration::from_millis(50));
                            Ok::<_, ()>(Blob(vec![7.0]))
                        })
                        .unwrap();
                    assert_eq!(v, Blob(vec![7.0]));
                });
            }
        });
        assert_eq!(runs.load(Ordering::SeqCst), 1);
    }
}
