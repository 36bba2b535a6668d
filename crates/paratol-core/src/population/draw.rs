//! The manufacturing draws: robot k's geometric-error vector is a pure function of
//! (seed, k), so a population gives the same robots whatever the thread count and
//! however its draws are split into shards (docs/population.md).

use crate::model::rng::SplitMix64;

/// The SplitMix64 output function (a bijection of u64): decorrelates nearby inputs.
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The generator of draw `k` of a population seeded with `seed`: its own stream,
/// started at a state that mixes both (not seed + k, whose SplitMix64 streams would be
/// the same sequence shifted by one).
pub fn stream(seed: u64, k: u64) -> SplitMix64 {
    SplitMix64::new(mix64(seed ^ mix64(k.wrapping_add(0x9E37_79B9_7F4A_7C15))))
}

/// One component between `lo` and `hi`: uniform, or (`normal`) normal with mean
/// (lo + hi)/2 and σ = (hi − lo)/6, truncated at the bounds (±3σ). A fixed component
/// (lo = hi) is lo and uses no random number.
pub fn component(rng: &mut SplitMix64, lo: f64, hi: f64, normal: bool) -> f64 {
    if lo == hi {
        return lo;
    }
    if !normal {
        return rng.uniform(lo, hi);
    }
    let z = truncated_standard_normal(rng, 3.0);
    // z ∈ [−3, 3]; the clamp only guards the bounds against rounding of the affine map.
    (0.5 * (lo + hi) + z * (hi - lo) / 6.0).clamp(lo, hi)
}

/// A standard normal variate conditioned on |z| ≤ `cut`, by rejection from the
/// Box–Muller pair (exact; at cut = 3 a pair is rejected with probability 0.27 %).
pub fn truncated_standard_normal(rng: &mut SplitMix64, cut: f64) -> f64 {
    loop {
        // 1 − u ∈ (0, 1]: the logarithm is finite.
        let u = 1.0 - rng.next_f64();
        let v = rng.next_f64();
        let r = (-2.0 * u.ln()).sqrt();
        let angle = std::f64::consts::TAU * v;
        for z in [r * angle.cos(), r * angle.sin()] {
            if z.abs() <= cut {
                return z;
            }
        }
    }
}

/// Draw `k`: every component of `lo`/`hi` in order (`normal[i]` its law).
pub fn draw(seed: u64, k: u64, lo: &[f64], hi: &[f64], normal: &[bool]) -> Vec<f64> {
    let mut rng = stream(seed, k);
    lo.iter()
        .zip(hi)
        .zip(normal)
        .map(|((&l, &h), &n)| component(&mut rng, l, h, n))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mean and variance of many draws of one component.
    fn moments(normal: bool, lo: f64, hi: f64, n: u64) -> (f64, f64) {
        let xs: Vec<f64> = (0..n)
            .map(|k| draw(11, k, &[lo], &[hi], &[normal])[0])
            .collect();
        assert!(xs.iter().all(|x| (lo..=hi).contains(x)));
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        (mean, var)
    }

    #[test]
    fn uniform_and_truncated_normal_have_their_closed_form_moments() {
        let n = 200_000;
        let (mean, var) = moments(false, 1.0, 3.0, n);
        // Uniform on [1, 3]: mean 2, variance 4/12; the standard error of the mean is
        // sqrt(var/n) = 1.3e-3, of the variance about 9e-4 (5 of each allowed).
        assert!((mean - 2.0).abs() < 6.5e-3, "{mean}");
        assert!((var - 1.0 / 3.0).abs() < 4.5e-3, "{var}");
        // Truncated normal at ±3σ, σ = 1/3 on [1, 3]: variance σ²(1 − 2·3φ(3)/(2Φ(3) − 1))
        // with φ(3) = 4.431848e-3 and 2Φ(3) − 1 = 0.9973002.
        let (mean, var) = moments(true, 1.0, 3.0, n);
        let sigma2 = 1.0f64 / 9.0;
        let exact = sigma2 * (1.0 - 6.0 * 4.431_848e-3 / 0.997_300_2);
        assert!((mean - 2.0).abs() < 4e-3, "{mean}");
        assert!((var - exact).abs() < 1.5e-3, "{var} vs {exact}");
        assert!((exact - sigma2).abs() > 2e-3, "the truncation is visible");
    }

    #[test]
    fn a_draw_depends_on_seed_and_index_only() {
        let (lo, hi) = (vec![0.0, -1.0, 5.0], vec![1.0, 1.0, 5.0]);
        let normal = [false, true, false];
        let a = draw(3, 17, &lo, &hi, &normal);
        assert_eq!(a, draw(3, 17, &lo, &hi, &normal));
        assert_ne!(a, draw(3, 18, &lo, &hi, &normal));
        assert_ne!(a, draw(4, 17, &lo, &hi, &normal));
        assert_eq!(a[2], 5.0, "a fixed component stays fixed");
        // Draw k + 1 is not draw k's stream shifted by one output.
        let mut s = stream(3, 17);
        s.next_u64();
        assert_ne!(s.next_u64(), stream(3, 18).next_u64());
    }

    #[test]
    fn scaled_bounds_give_the_scaled_robot() {
        // The yield curve's check against separate runs relies on it: bounds × s give
        // the draws × s (same seed), to rounding.
        let (lo, hi) = ([1e-4, -2e-5], [2e-2, 2e-4]);
        for normal in [false, true] {
            let a = draw(9, 5, &lo, &hi, &[normal; 2]);
            let b = draw(
                9,
                5,
                &lo.map(|v| 0.25 * v),
                &hi.map(|v| 0.25 * v),
                &[normal; 2],
            );
            for (x, y) in a.iter().zip(&b) {
                assert!((0.25 * x - y).abs() <= 1e-15 * x.abs().max(1e-300) * 4.0);
            }
        }
    }
}
