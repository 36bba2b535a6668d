//! Colour map, colour scale and tick labels for the heat maps.
//!
//! The map is viridis (perceptually uniform, monotonic in lightness), sampled
//! at eleven stops and interpolated linearly in sRGB.

use plotters::style::RGBColor;

/// Viridis at fractions 0, 0.1, …, 1 (dark purple → yellow).
const VIRIDIS: [(u8, u8, u8); 11] = [
    (0x44, 0x01, 0x54),
    (0x48, 0x24, 0x75),
    (0x41, 0x44, 0x87),
    (0x35, 0x5f, 0x8d),
    (0x2a, 0x78, 0x8e),
    (0x21, 0x91, 0x8c),
    (0x22, 0xa8, 0x84),
    (0x44, 0xbf, 0x70),
    (0x7a, 0xd1, 0x51),
    (0xbd, 0xdf, 0x26),
    (0xfd, 0xe7, 0x25),
];

/// Cells with no value (unreachable poses).
pub const UNREACHABLE: RGBColor = RGBColor(190, 190, 190);
/// Cells whose value is +∞ when `Panel::infinite_colour` is set (not in viridis).
pub const INFINITE: RGBColor = RGBColor(231, 41, 138);

/// The colour map at `t` ∈ [0, 1] (clamped; NaN gives the lowest colour).
pub fn viridis(t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let s = t * (VIRIDIS.len() - 1) as f64;
    let i = (s.floor() as usize).min(VIRIDIS.len() - 2);
    let f = s - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + f * (f64::from(q) - f64::from(p))).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Relative luminance in [0, 1] (Rec. 709 weights on sRGB), to pick marks that show.
pub fn luminance(c: RGBColor) -> f64 {
    (0.2126 * f64::from(c.0) + 0.7152 * f64::from(c.1) + 0.0722 * f64::from(c.2)) / 255.0
}

/// The map from values to colours: `lo`, `hi` in display units (log10 of the
/// value when `log`), taken from the finite (and, for log, positive) values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

impl Scale {
    /// The range of the finite values; a single value or none gets a padded range.
    pub fn from_values(values: &[Option<f64>], log: bool) -> Scale {
        let shown = values
            .iter()
            .flatten()
            .copied()
            .filter(|v| v.is_finite() && (!log || *v > 0.0))
            .map(|v| if log { v.log10() } else { v });
        let (lo, hi) = shown.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        let (lo, hi) = if lo > hi {
            (0.0, 1.0)
        } else if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
            let pad = if log || lo == 0.0 {
                0.5
            } else {
                0.1 * lo.abs()
            };
            (lo - pad, hi + pad)
        } else {
            (lo, hi)
        };
        Scale { lo, hi, log }
    }

    /// Where `v` sits on the colour bar, in [0, 1]; non-positive values on a log
    /// scale and −∞ give 0, +∞ gives 1.
    pub fn fraction(&self, v: f64) -> f64 {
        let d = if self.log {
            if v > 0.0 {
                v.log10()
            } else {
                f64::NEG_INFINITY
            }
        } else {
            v
        };
        ((d - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0)
    }

    /// Colour-bar ticks: (fraction in [0, 1], label).
    pub fn ticks(&self) -> Vec<(f64, String)> {
        let at = |d: f64| (d - self.lo) / (self.hi - self.lo);
        if !self.log {
            let step = nice_step((self.hi - self.lo) / 5.0);
            let count = (self.hi - self.lo) / step;
            if !count.is_finite() || count > 50.0 {
                let ends = [self.lo, self.hi];
                return ends.map(|v| (at(v), format!("{v:.3e}"))).into();
            }
            let mut out = Vec::new();
            let mut k = (self.lo / step - 1e-9).ceil();
            while k * step <= self.hi + 1e-9 * step {
                let v = k * step;
                out.push((at(v), format_number(v, step)));
                k += 1.0;
            }
            return out;
        }
        let (first, last) = (
            (self.lo - 1e-9).ceil() as i32,
            (self.hi + 1e-9).floor() as i32,
        );
        let decades = last - first + 1;
        let mantissas: &[f64] = if decades >= 2 {
            &[1.0]
        } else {
            &[1.0, 2.0, 5.0]
        };
        let every = (decades / 7 + 1).max(1);
        let mut out = Vec::new();
        for e in (first - 1..=last).filter(|e| (e - first).rem_euclid(every) == 0) {
            for m in mantissas {
                let d = m.log10() + f64::from(e);
                if d >= self.lo - 1e-9 && d <= self.hi + 1e-9 {
                    out.push((at(d), format_power(*m, e)));
                }
            }
        }
        out
    }
}

/// The smallest of 1, 2, 5 × 10ᵏ at least `raw` (raw > 0).
pub fn nice_step(raw: f64) -> f64 {
    let raw = if raw.is_finite() && raw > 0.0 {
        raw
    } else {
        1.0
    };
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * mag)
}

/// `v` printed with as many decimals as the tick spacing `step` needs.
pub fn format_number(v: f64, step: f64) -> String {
    let v = if v.abs() < 1e-9 * step.abs() { 0.0 } else { v };
    if v != 0.0 && (v.abs() >= 1e6 || step.abs() < 1e-4) {
        return format!("{v:.1e}");
    }
    let decimals = (-step.abs().log10().floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

/// `m·10^e` written for a log axis: plain for moderate powers, else with superscripts.
fn format_power(m: f64, e: i32) -> String {
    if (-3..=4).contains(&e) {
        let v = m * 10f64.powi(e);
        return format_number(v, 10f64.powi(e));
    }
    let sup: String = e
        .to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect();
    if m == 1.0 {
        format!("10{sup}")
    } else {
        format!("{m}·10{sup}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_ends_and_lightness_grow() {
        assert_eq!(viridis(0.0), RGBColor(0x44, 0x01, 0x54));
        assert_eq!(viridis(1.0), RGBColor(0xfd, 0xe7, 0x25));
        let l: Vec<f64> = (0..=50)
            .map(|i| luminance(viridis(i as f64 / 50.0)))
            .collect();
        assert!(l.windows(2).all(|w| w[1] > w[0]), "{l:?}");
    }

    #[test]
    fn linear_scale_and_ticks() {
        let s = Scale::from_values(&[Some(0.3), None, Some(2.7), Some(f64::INFINITY)], false);
        assert_eq!((s.lo, s.hi), (0.3, 2.7));
        assert!((s.fraction(1.5) - 0.5).abs() < 1e-12);
        let labels: Vec<String> = s.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(labels, ["0.5", "1.0", "1.5", "2.0", "2.5"]);
    }

    #[test]
    fn log_scale_and_ticks() {
        let s = Scale::from_values(&[Some(1e-6), Some(-1.0), Some(1e-2)], true);
        assert!((s.lo + 6.0).abs() < 1e-12 && (s.hi + 2.0).abs() < 1e-12);
        assert_eq!(s.fraction(-1.0), 0.0);
        assert!((s.fraction(1e-4) - 0.5).abs() < 1e-12);
        let labels: Vec<String> = s.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(labels, ["10⁻⁶", "10⁻⁵", "10⁻⁴", "0.001", "0.01"]);
    }

    #[test]
    fn huge_range_still_has_few_ticks() {
        let s = Scale::from_values(&[Some(-1e308), Some(1e308)], false);
        assert_eq!(s.ticks().len(), 2);
    }

    #[test]
    fn constant_field_gets_a_range() {
        let s = Scale::from_values(&[Some(4.0), Some(4.0)], false);
        assert!(s.lo < 4.0 && s.hi > 4.0);
        assert!((s.fraction(4.0) - 0.5).abs() < 1e-12);
    }
}
