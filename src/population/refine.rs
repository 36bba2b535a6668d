//! Order statistics of values known only as intervals, made exact by evaluating as few
//! of them as possible: the r-th smallest value lies between the r-th smallest lower
//! bound and the r-th smallest upper bound, and only the values whose interval meets
//! that range can be it.

/// One value: exact (lo = hi) or bracketed; `tight` once its cheap bracket was tightened
/// (the next evaluation solves it), `done` once solved (a solve that failed leaves it
/// unknown: −∞ to +∞, and it is not tried again).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket {
    pub lo: f64,
    pub hi: f64,
    pub tight: bool,
    pub done: bool,
}

impl Bracket {
    pub fn exact(v: f64) -> Bracket {
        if v.is_nan() {
            Bracket {
                lo: f64::NEG_INFINITY,
                hi: f64::INFINITY,
                tight: true,
                done: true,
            }
        } else {
            Bracket {
                lo: v,
                hi: v,
                tight: true,
                done: true,
            }
        }
    }

    /// Bounds on a value that is not yet evaluated. Bounds that meet stay a bracket: the
    /// value a population reports is the solver's (or a structural ∞ or 0, which are
    /// [`Bracket::exact`]), never a bound that happens to meet the other, so a run and
    /// its merged shards report the same bits (docs/population.md, "Shards").
    pub fn between(lo: f64, hi: f64) -> Bracket {
        // Bounds that meet can cross by rounding (lo a few ulps above hi): the interval
        // between them still holds the value, and stays a candidate for evaluation.
        let (lo, hi) = if lo > hi { (hi, lo) } else { (lo, hi) };
        Bracket {
            lo,
            hi,
            tight: false,
            done: false,
        }
    }

    /// A bracket already tightened: the next evaluation solves it.
    pub fn tightened(lo: f64, hi: f64) -> Bracket {
        Bracket {
            tight: true,
            ..Bracket::between(lo, hi)
        }
    }

    /// The exact value, NaN when unknown.
    pub fn value(&self) -> f64 {
        if self.lo == self.hi {
            self.lo
        } else {
            f64::NAN
        }
    }
}

/// The r-th smallest (1-based) of `lo` values.
fn rth(values: impl Iterator<Item = f64>, r: usize) -> f64 {
    let mut v: Vec<f64> = values.collect();
    let (_, x, _) = v.select_nth_unstable_by(r - 1, f64::total_cmp);
    *x
}

/// The r-th smallest value (1-based rank) of `items`, evaluating with `eval` the
/// brackets that could hold it, in index order: given item k's bracket, `eval` returns a
/// narrower one (tightened, or exact: NaN's bracket when it cannot). Each evaluation must
/// make progress (a tightened bracket is then solved), so this ends. NaN when values that
/// could not be evaluated leave it undecided.
pub fn order_statistic(
    items: &mut [Bracket],
    rank: usize,
    eval: &mut dyn FnMut(usize, Bracket) -> Bracket,
) -> f64 {
    assert!(rank >= 1 && rank <= items.len(), "rank within the sample");
    loop {
        let a = rth(items.iter().map(|b| b.lo), rank);
        let b = rth(items.iter().map(|b| b.hi), rank);
        let candidates: Vec<usize> = (0..items.len())
            .filter(|&k| {
                let it = &items[k];
                !it.done && it.lo <= b && it.hi >= a
            })
            .collect();
        if a == b && candidates.is_empty() {
            return a;
        }
        if candidates.is_empty() {
            return f64::NAN;
        }
        for k in candidates {
            items[k] = eval(k, items[k]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluates_only_what_can_be_the_order_statistic() {
        // True values 0..100, known to ±3 (and a few exactly).
        let truth: Vec<f64> = (0..100).map(|i| i as f64).collect();
        let mut items: Vec<Bracket> = truth
            .iter()
            .map(|&v| Bracket::between(v - 3.0, v + 3.0))
            .collect();
        let mut calls = 0;
        let mut eval = |k: usize, _: Bracket| {
            calls += 1;
            Bracket::exact(truth[k])
        };
        let v = order_statistic(&mut items, 90, &mut eval);
        assert_eq!(v, 89.0);
        assert!(calls <= 13, "{calls} evaluations");
        // Another rank reuses what is known.
        let w = order_statistic(&mut items, 50, &mut |k, _| Bracket::exact(truth[k]));
        assert_eq!(w, 49.0);
        // Exact values everywhere need no evaluation.
        let mut exact: Vec<Bracket> = truth.iter().map(|&v| Bracket::exact(v)).collect();
        assert_eq!(order_statistic(&mut exact, 1, &mut |_, _| panic!()), 0.0);
        // A tightening step first, then a solve: both counted, the result exact.
        let mut items: Vec<Bracket> = truth
            .iter()
            .map(|&v| Bracket::between(v - 3.0, v + 3.0))
            .collect();
        let (mut tightened, mut solved) = (0, 0);
        let mut two_step = |k: usize, b: Bracket| {
            if b.tight {
                solved += 1;
                Bracket::exact(truth[k])
            } else {
                tightened += 1;
                Bracket::tightened(truth[k] - 0.1, truth[k] + 0.1)
            }
        };
        assert_eq!(order_statistic(&mut items, 90, &mut two_step), 89.0);
        assert!(
            tightened <= 13 && solved <= 3,
            "{tightened} tightened, {solved} solved"
        );
    }

    #[test]
    fn bounds_crossed_by_rounding_are_still_evaluated() {
        let truth = [1.0, 2.0 + 1e-15, 3.0];
        let mut items = vec![
            Bracket::exact(1.0),
            Bracket::between(2.0 + 2e-15, 2.0),
            Bracket::exact(3.0),
        ];
        assert_eq!(
            order_statistic(&mut items, 2, &mut |k, _| Bracket::exact(truth[k])),
            truth[1]
        );
    }

    #[test]
    fn a_value_that_cannot_be_evaluated_leaves_the_statistic_undecided() {
        let mut items = vec![
            Bracket::exact(1.0),
            Bracket::between(0.0, 5.0),
            Bracket::exact(3.0),
        ];
        let v = order_statistic(&mut items, 2, &mut |_, _| Bracket::exact(f64::NAN));
        assert!(v.is_nan());
        // Where the unknown value cannot matter, the statistic is still exact.
        let mut items = vec![
            Bracket::exact(1.0),
            Bracket::between(10.0, 50.0),
            Bracket::exact(3.0),
        ];
        assert_eq!(
            order_statistic(&mut items, 1, &mut |_, _| Bracket::exact(f64::NAN)),
            1.0
        );
    }
}
