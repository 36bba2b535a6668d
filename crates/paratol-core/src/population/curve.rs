//! The yield curve: the fraction of robots that assemble everywhere when every
//! geometric tolerance is multiplied by one scale s, from one population's draws.
//!
//! With the clearances fixed, t* is positively homogeneous of degree 1 in the
//! geometric errors (the assembly problem's right-hand side is linear in them and t*
//! is a gauge of it), so robot k scaled by s needs s·r_k at its worst pose, where r_k
//! is its largest t* over the grid: it assembles everywhere iff s·r_k ≤ 1
//! (docs/population.md). This holds only when no closure mismatch enters the
//! right-hand side (it does not scale with the tolerances).

use super::stats::Fraction;
use crate::analysis::ASSEMBLY_TOLERANCE;

/// One point of the curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// The scale s of every geometric bound (1 = the tolerances of the file).
    pub scale: f64,
    /// Robots that assemble at every reachable pose at that scale, with the interval.
    pub yield_: Fraction,
}

/// Robot k assembles everywhere at scale s: s·r_k within the assembly tolerance of 1.
/// An unknown r_k (NaN) never counts as assembling.
pub fn assembles_at(r: f64, scale: f64) -> bool {
    scale * r <= 1.0 + ASSEMBLY_TOLERANCE || (r == 0.0 && scale.is_finite())
}

/// The yield at `scale` of the robots whose worst t* are `worst`.
pub fn yield_at(worst: &[f64], scale: f64) -> Option<Fraction> {
    let count = worst.iter().filter(|&&r| assembles_at(r, scale)).count();
    Fraction::of(count, worst.len())
}

/// The curve at every scale where it steps (s = (1 + tol)/r_k for each finite r_k > 0,
/// where robot k stops assembling), at s = 1, and at `extra` scales, ascending. The
/// yield is right-continuous from above: at its step scale robot k still assembles.
pub fn yield_curve(worst: &[f64], extra: &[f64]) -> Vec<CurvePoint> {
    let mut scales: Vec<f64> = worst
        .iter()
        .filter(|r| r.is_finite() && **r > 0.0)
        .map(|&r| step_scale(r))
        .chain(std::iter::once(1.0))
        .chain(extra.iter().copied().filter(|s| s.is_finite() && *s >= 0.0))
        .collect();
    scales.sort_by(f64::total_cmp);
    scales.dedup();
    scales
        .into_iter()
        .filter_map(|scale| {
            Some(CurvePoint {
                scale,
                yield_: yield_at(worst, scale)?,
            })
        })
        .collect()
}

/// The largest scale at which at least `target` of the robots assemble everywhere
/// (the q-th smallest r_k inverted), None when even s → 0 does not reach it.
pub fn scale_for_yield(worst: &[f64], target: f64) -> Option<f64> {
    let n = worst.len();
    if n == 0 {
        return None;
    }
    let need = (target * n as f64 - 1e-9 * n as f64).ceil().max(1.0) as usize;
    let mut r: Vec<f64> = worst
        .iter()
        .map(|&v| if v.is_nan() { f64::INFINITY } else { v })
        .collect();
    r.sort_by(f64::total_cmp);
    let worst_needed = r[need.min(n) - 1];
    if worst_needed.is_infinite() {
        None
    } else if worst_needed == 0.0 {
        Some(f64::INFINITY)
    } else {
        Some(step_scale(worst_needed))
    }
}

/// The largest scale at which a robot of worst t* `r` (finite, > 0) still assembles
/// everywhere: (1 + tol)/r, stepped down past rounding of the product s·r.
pub fn step_scale(r: f64) -> f64 {
    let mut s = (1.0 + ASSEMBLY_TOLERANCE) / r;
    while s > 0.0 && !assembles_at(r, s) {
        s = f64::from_bits(s.to_bits() - 1);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_curve_steps_where_each_robot_stops_assembling() {
        let worst = [0.5, 2.0, 1.0, f64::INFINITY, 0.0, 4.0];
        let curve = yield_curve(&worst, &[]);
        let at = |s: f64| curve.iter().find(|p| p.scale == s).unwrap().yield_.count;
        // At s = 1: r ≤ 1 → 0.5, 1.0, 0.0 (the tolerance keeps r = 1 in).
        assert_eq!(at(1.0), 3);
        assert_eq!(yield_at(&worst, 1.0).unwrap().count, 3);
        // At its own step robot k still assembles, just above it no longer.
        for &r in &[0.5, 2.0, 4.0] {
            let s = step_scale(r);
            let here = yield_at(&worst, s).unwrap().count;
            let above = yield_at(&worst, s * (1.0 + 1e-6)).unwrap().count;
            assert_eq!(here, above + 1, "step at r = {r}");
        }
        // Never more than the robots with a finite r (the infinite one never assembles).
        assert!(curve.iter().all(|p| p.yield_.count <= 5));
        assert_eq!(curve.first().unwrap().yield_.count, 5);
        // Monotone non-increasing in s.
        assert!(curve
            .windows(2)
            .all(|w| w[0].yield_.count >= w[1].yield_.count));
        assert!(curve.windows(2).all(|w| w[0].scale < w[1].scale));
    }

    #[test]
    fn scale_for_yield_inverts_the_curve() {
        let worst: Vec<f64> = (1..=100).map(|i| i as f64 / 50.0).collect();
        let s = scale_for_yield(&worst, 0.9).unwrap();
        assert_eq!(yield_at(&worst, s).unwrap().count, 90);
        assert_eq!(yield_at(&worst, s * 1.001).unwrap().count, 89);
        assert!(scale_for_yield(&[f64::INFINITY, 1.0], 1.0).is_none());
        assert_eq!(scale_for_yield(&[0.0, 0.0], 1.0), Some(f64::INFINITY));
    }
}
