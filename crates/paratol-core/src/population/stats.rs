//! Statistics of a population of drawn robots: the Wilson score interval of a
//! fraction, and sample quantiles with their exact distribution-free confidence
//! interval (order statistics and the binomial law, see docs/population.md).

/// The two-sided 95 % normal quantile z_{0.975}.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Confidence level of every interval the population reports.
pub const CONFIDENCE: f64 = 0.95;

/// A fraction of `n` robots with its 95 % Wilson score interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fraction {
    /// Robots counted.
    pub count: usize,
    /// Robots drawn.
    pub n: usize,
    /// count / n.
    pub value: f64,
    pub lo: f64,
    pub hi: f64,
}

impl Fraction {
    /// `count` of `n` (None when n = 0: no robot, no fraction).
    pub fn of(count: usize, n: usize) -> Option<Fraction> {
        let (lo, hi) = wilson(count, n, Z95)?;
        Some(Fraction {
            count,
            n,
            value: count as f64 / n as f64,
            lo,
            hi,
        })
    }
}

/// The Wilson score interval of `count` successes in `n` trials at normal quantile `z`
/// (Wilson 1927): the set of p whose score test does not reject, so it stays inside
/// [0, 1] and is not degenerate at 0 or n successes. None when n = 0.
pub fn wilson(count: usize, n: usize, z: f64) -> Option<(f64, f64)> {
    if n == 0 || count > n {
        return None;
    }
    let nf = n as f64;
    let p = count as f64 / nf;
    let z2 = z * z;
    let denom = 1.0 + z2 / nf;
    let centre = (p + z2 / (2.0 * nf)) / denom;
    let half = z / denom * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt();
    // At 0 or n successes the interval ends exactly at 0 or 1 (rounding aside).
    let lo = if count == 0 { 0.0 } else { centre - half };
    let hi = if count == n { 1.0 } else { centre + half };
    Some((lo.max(0.0), hi.min(1.0)))
}

/// A sample quantile at level `level` with its confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantile {
    /// The level q in (0, 1).
    pub level: f64,
    /// The order statistic X_(⌈q·n⌉) (NaN when the values at the unknown draws decide it).
    pub value: f64,
    /// X_(l) and X_(u) of [`order_interval`]: they hold the true q-quantile with
    /// probability ≥ 95 %; −∞ or +∞ when the sample is too small to bound that side.
    pub lo: f64,
    pub hi: f64,
}

/// 1-based rank of the order statistic that estimates the q-quantile of n values:
/// ⌈q·n⌉ (the inverse of the empirical distribution function), at least 1.
pub fn quantile_rank(level: f64, n: usize) -> usize {
    // q·n is computed in floating point: 0.9·1000 gives 900.0000000000001, whose
    // ceiling would be 901. Values within rounding of an integer count as it.
    let x = level * n as f64;
    let r = x.round();
    let rank = if (x - r).abs() <= 1e-9 * x.max(1.0) {
        r
    } else {
        x.ceil()
    };
    (rank as usize).clamp(1, n.max(1))
}

/// Ranks (l, u), 1-based, of the exact distribution-free confidence interval
/// [X_(l), X_(u)] of the q-quantile ξ_q of n draws: the number B of draws at or below
/// ξ_q is Binomial(n, q), and P(X_(l) ≤ ξ_q ≤ X_(u)) ≥ P(l ≤ B < u) ≥ `confidence`,
/// each tail at most (1 − confidence)/2. l = 0 means no lower order statistic is
/// low enough (the interval is open below), u = n + 1 likewise above.
pub fn order_interval(level: f64, n: usize, confidence: f64) -> (usize, usize) {
    let tail = 0.5 * (1.0 - confidence);
    let cdf = binomial_cdf(n, level);
    // l: the largest rank with P(B ≤ l − 1) ≤ tail.
    let mut l = 0;
    while l < n && cdf[l] <= tail {
        l += 1;
    }
    // u: the smallest rank with P(B ≥ u) = 1 − P(B ≤ u − 1) ≤ tail.
    let mut u = n + 1;
    while u > 1 && 1.0 - cdf[u - 2] <= tail {
        u -= 1;
    }
    (l, u)
}

/// P(B ≤ k) for k = 0..=n, B ~ Binomial(n, q), 0 < q < 1. Summed in log space from
/// the recursion pmf(k+1) = pmf(k)·(n−k)/(k+1)·q/(1−q): no underflow of (1−q)ⁿ.
pub fn binomial_cdf(n: usize, q: f64) -> Vec<f64> {
    let (lq, lp) = (q.ln(), (1.0 - q).ln());
    let mut log_pmf = Vec::with_capacity(n + 1);
    let mut lk = n as f64 * lp;
    log_pmf.push(lk);
    for k in 0..n {
        lk += ((n - k) as f64).ln() - ((k + 1) as f64).ln() + lq - lp;
        log_pmf.push(lk);
    }
    let top = log_pmf.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let weights: Vec<f64> = log_pmf.iter().map(|&l| (l - top).exp()).collect();
    let total: f64 = weights.iter().sum();
    let mut acc = 0.0;
    weights
        .iter()
        .map(|w| {
            acc += w;
            (acc / total).min(1.0)
        })
        .collect()
}

/// The q-quantile of `values` with its 95 % interval; None for an empty sample. A NaN
/// value (a draw whose figure is unknown) may lie anywhere: an order statistic it could
/// move is NaN, and the interval is widened to hold it either way.
pub fn quantile(values: &[f64], level: f64) -> Option<Quantile> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let (low, high) = unknown_as_extremes(values);
    let rank = quantile_rank(level, n);
    let at = |sorted: &[f64], r: usize| sorted[r - 1];
    let (va, vb) = (at(&low, rank), at(&high, rank));
    let value = if va == vb { va } else { f64::NAN };
    let (l, u) = order_interval(level, n, CONFIDENCE);
    let lo = if l == 0 {
        f64::NEG_INFINITY
    } else {
        at(&low, l)
    };
    let hi = if u > n { f64::INFINITY } else { at(&high, u) };
    Some(Quantile {
        level,
        value,
        lo,
        hi,
    })
}

/// The values sorted with each NaN read as −∞, and again with each NaN read as +∞.
fn unknown_as_extremes(values: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let with = |fill: f64| {
        let mut v: Vec<f64> = values
            .iter()
            .map(|&x| if x.is_nan() { fill } else { x })
            .collect();
        v.sort_by(f64::total_cmp);
        v
    };
    (with(f64::NEG_INFINITY), with(f64::INFINITY))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_its_closed_form_and_the_textbook_case() {
        // Newcombe (1998), Table I, case 81/263: Wilson 0.2553 to 0.3662.
        let (lo, hi) = wilson(81, 263, Z95).unwrap();
        assert!(
            (lo - 0.2553).abs() < 5e-5 && (hi - 0.3662).abs() < 5e-5,
            "{lo} {hi}"
        );
        // The interval is the set of p where |p̂ − p| = z·sqrt(p(1 − p)/n): both ends solve it.
        for (x, n) in [(3usize, 10usize), (81, 263), (999, 1000)] {
            let (lo, hi) = wilson(x, n, Z95).unwrap();
            let p = x as f64 / n as f64;
            for e in [lo, hi] {
                let score = (p - e).abs() / (e * (1.0 - e) / n as f64).sqrt();
                assert!((score - Z95).abs() < 1e-9, "score {score} at {e}");
            }
        }
        assert_eq!(wilson(0, 20, Z95).unwrap().0, 0.0);
        assert_eq!(wilson(20, 20, Z95).unwrap().1, 1.0);
        assert!(wilson(0, 0, Z95).is_none());
        // Newcombe's 0/20 case: upper end 0.1611.
        assert!((wilson(0, 20, Z95).unwrap().1 - 0.1611).abs() < 5e-5);
    }

    #[test]
    fn binomial_cdf_matches_direct_sums() {
        // n = 10, q = 0.3: P(B ≤ 2) = 0.3827827864 (direct sum of the pmf).
        let cdf = binomial_cdf(10, 0.3);
        assert!((cdf[2] - 0.382_782_786_4).abs() < 1e-9, "{}", cdf[2]);
        assert!((cdf[10] - 1.0).abs() < 1e-15);
        // Large n does not underflow: the median of Binomial(20000, 0.5) has CDF ≈ ½.
        let big = binomial_cdf(20000, 0.5);
        assert!((big[10000] - 0.5).abs() < 0.01 && big[10000] > 0.5);
    }

    #[test]
    fn order_interval_has_the_exact_coverage_it_promises() {
        for (n, q) in [(100usize, 0.5), (1000, 0.9), (1000, 0.99), (50, 0.1)] {
            let (l, u) = order_interval(q, n, CONFIDENCE);
            let cdf = binomial_cdf(n, q);
            let below = if l == 0 { 0.0 } else { cdf[l - 1] };
            let above = if u > n { 0.0 } else { 1.0 - cdf[u - 1] };
            assert!(
                below <= 0.025 && above <= 0.025,
                "n {n} q {q}: {below} {above}"
            );
            // Tight: one rank further in on either side breaks the tail bound.
            assert!(l == n || cdf[l] > 0.025);
            assert!(u <= 1 || 1.0 - cdf[u - 2] > 0.025);
            assert!(l <= quantile_rank(q, n) && quantile_rank(q, n) <= u);
        }
        // 99 % of 100 draws: no order statistic bounds it above at 95 %.
        assert_eq!(order_interval(0.99, 100, CONFIDENCE).1, 101);
    }

    #[test]
    fn quantile_is_the_order_statistic_and_its_interval_covers() {
        let values: Vec<f64> = (1..=1000).map(|i| i as f64).collect();
        let q = quantile(&values, 0.9).unwrap();
        assert_eq!(q.value, 900.0);
        assert!(q.lo < 900.0 && q.hi > 900.0);
        assert_eq!(quantile(&[3.0, 1.0, 2.0], 0.5).unwrap().value, 2.0);
        // Coverage by simulation: the interval of 200 uniform draws holds 0.9 in ≥ 95 % of
        // 400 repetitions (binomial count: a 93 % floor leaves room for sampling noise).
        let mut rng = crate::model::rng::SplitMix64::new(7);
        let covered = (0..400)
            .filter(|_| {
                let v: Vec<f64> = (0..200).map(|_| rng.next_f64()).collect();
                let q = quantile(&v, 0.9).unwrap();
                q.lo <= 0.9 && 0.9 <= q.hi
            })
            .count();
        assert!(covered >= 372, "covered {covered} of 400");
    }

    #[test]
    fn unknown_values_widen_instead_of_guessing() {
        let q = quantile(&[1.0, 2.0, f64::NAN, 4.0, 5.0], 0.5).unwrap();
        assert!(q.value.is_nan());
        let q = quantile(&[1.0, 2.0, 3.0, 4.0, f64::NAN], 0.2).unwrap();
        // The lowest value is 1 unless the unknown one is lower: the rank-1 statistic moves.
        assert!(q.value.is_nan());
        // Where every known value around the rank is equal, the unknown one cannot move it.
        let q = quantile(&[1.0, 1.0, 1.0, f64::NAN, 1.0], 0.5).unwrap();
        assert_eq!(q.value, 1.0);
        assert_eq!(q.hi, f64::INFINITY);
        assert_eq!(quantile_rank(0.9, 1000), 900);
        assert_eq!(quantile_rank(0.99, 1000), 990);
        assert_eq!(quantile_rank(0.5, 7), 4);
    }
}
