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

    /// The result of a tightening towards `goal` to relative width `width`: one the goal
    /// decided while still wider stays open to another tightening (a later goal, another
    /// rank, may need it narrower, and tightening again is far cheaper than solving);
    /// otherwise the next evaluation solves it.
    pub fn tightened_towards(lo: f64, hi: f64, goal: Goal, width: f64) -> Bracket {
        if goal.decides(lo, hi) && hi - lo > width * hi.abs() {
            Bracket::between(lo, hi)
        } else {
            Bracket::tightened(lo, hi)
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

/// Relative slack by which a bracket not yet solved is widened before it is compared with
/// others: 10× the solver's accuracy on t* (`pose::DECIDE_MARGIN`), so a robot left out
/// of an order statistic or of a worst pose is one whose solver value is left out too,
/// and a run and its merged shards (every robot solved) pick the same value.
pub const SLACK: f64 = super::pose::DECIDE_MARGIN;

/// What an evaluation works towards: it may stop as soon as its bracket lies wholly below
/// `below` or wholly above `above` (after the [`Goal::slack`] widening), since the caller
/// then no longer needs the value. [`Goal::NONE`] asks for the full narrowing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Goal {
    pub below: f64,
    pub above: f64,
    /// Relative widening of the bracket before the comparison.
    pub slack: f64,
}

impl Goal {
    /// No early stop: every bracket meets the range.
    pub const NONE: Goal = Goal {
        below: f64::NEG_INFINITY,
        above: f64::INFINITY,
        slack: 0.0,
    };

    /// Whether bracket [lo, hi] lies outside the range (the evaluation may stop).
    pub fn decides(&self, lo: f64, hi: f64) -> bool {
        hi + self.slack * hi.abs() < self.below || lo - self.slack * lo.abs() > self.above
    }
}

/// The bracket's ends widened by [`SLACK`] when it is not solved (a solved value is the
/// value itself).
fn widened(b: &Bracket) -> (f64, f64) {
    if b.done {
        (b.lo, b.hi)
    } else {
        (b.lo - SLACK * b.lo.abs(), b.hi + SLACK * b.hi.abs())
    }
}

/// The r-th smallest (1-based) of `values`.
fn rth(values: impl Iterator<Item = f64>, r: usize) -> f64 {
    let mut v: Vec<f64> = values.collect();
    let (_, x, _) = v.select_nth_unstable_by(r - 1, f64::total_cmp);
    *x
}

/// The range [a, b] that holds the r-th smallest value: a the r-th smallest lower end, b
/// the r-th smallest upper end (of the widened brackets).
fn range(items: &[Bracket], rank: usize) -> (f64, f64) {
    (
        rth(items.iter().map(|b| widened(b).0), rank),
        rth(items.iter().map(|b| widened(b).1), rank),
    )
}

/// The items not solved whose widened bracket meets [a, b]: only they can be the r-th.
fn candidates(items: &[Bracket], (a, b): (f64, f64)) -> Vec<usize> {
    (0..items.len())
        .filter(|&k| {
            let (lo, hi) = widened(&items[k]);
            !items[k].done && lo <= b && hi >= a
        })
        .collect()
}

/// The r-th smallest value (1-based rank) of `items`, evaluating with `eval` the
/// brackets that could hold it: given item k's bracket and the range the r-th value is
/// known to lie in (a [`Goal`]: the evaluation may stop once the bracket is outside it),
/// `eval` returns a narrower one (tightened, or exact: NaN's bracket when it cannot).
///
/// First every candidate not yet tightened is tightened in full, in index order; then the tightened candidates are solved one at a time, the one
/// nearest the middle of the range first, the range recomputed after each solve — a
/// solved value usually leaves the others out, so few solves beyond the r-th itself are
/// needed. Each evaluation makes progress (a tightened bracket is then solved), so this
/// ends. NaN when values that could not be evaluated leave it undecided. The value does
/// not depend on the order of the evaluations: it is the r-th of the solved values once
/// no other bracket can hold it.
pub fn order_statistic(
    items: &mut [Bracket],
    rank: usize,
    eval: &mut dyn FnMut(usize, Bracket, Goal) -> Bracket,
) -> f64 {
    assert!(rank >= 1 && rank <= items.len(), "rank within the sample");
    loop {
        let (a, b) = range(items, rank);
        let open = candidates(items, (a, b));
        if open.is_empty() {
            return if a == b { a } else { f64::NAN };
        }
        let goal = Goal {
            below: a,
            above: b,
            slack: SLACK,
        };
        let loose: Vec<usize> = open.iter().copied().filter(|&k| !items[k].tight).collect();
        if !loose.is_empty() {
            // Tightened in full, not towards this range: a bracket stopped at the range's
            // edge would be tightened again from its start for the next rank, which costs
            // more than the solves it saves (measured on the IRSbot-2).
            for k in loose {
                items[k] = eval(k, items[k], Goal::NONE);
            }
            continue;
        }
        let centre = 0.5 * (a + b);
        let distance = |k: usize| {
            let it = &items[k];
            let mid = 0.5 * (it.lo + it.hi);
            if mid.is_finite() && centre.is_finite() {
                (mid - centre).abs()
            } else {
                f64::INFINITY
            }
        };
        let next = open
            .iter()
            .copied()
            .min_by(|&x, &y| distance(x).total_cmp(&distance(y)).then(x.cmp(&y)))
            .expect("open is not empty");
        items[next] = eval(next, items[next], goal);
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
        let mut eval = |k: usize, _: Bracket, _: Goal| {
            calls += 1;
            Bracket::exact(truth[k])
        };
        let v = order_statistic(&mut items, 90, &mut eval);
        assert_eq!(v, 89.0);
        assert!(calls <= 13, "{calls} evaluations");
        // Another rank reuses what is known.
        let w = order_statistic(&mut items, 50, &mut |k, _, _| Bracket::exact(truth[k]));
        assert_eq!(w, 49.0);
        // Exact values everywhere need no evaluation.
        let mut exact: Vec<Bracket> = truth.iter().map(|&v| Bracket::exact(v)).collect();
        assert_eq!(order_statistic(&mut exact, 1, &mut |_, _, _| panic!()), 0.0);
        // A tightening step first, then a solve: both counted, the result exact.
        let mut items: Vec<Bracket> = truth
            .iter()
            .map(|&v| Bracket::between(v - 3.0, v + 3.0))
            .collect();
        let (mut tightened, mut solved) = (0, 0);
        let mut two_step = |k: usize, b: Bracket, _: Goal| {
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
            order_statistic(&mut items, 2, &mut |k, _, _| Bracket::exact(truth[k])),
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
        let v = order_statistic(&mut items, 2, &mut |_, _, _| Bracket::exact(f64::NAN));
        assert!(v.is_nan());
        // Where the unknown value cannot matter, the statistic is still exact.
        let mut items = vec![
            Bracket::exact(1.0),
            Bracket::between(10.0, 50.0),
            Bracket::exact(3.0),
        ];
        assert_eq!(
            order_statistic(&mut items, 1, &mut |_, _, _| Bracket::exact(f64::NAN)),
            1.0
        );
    }
}
