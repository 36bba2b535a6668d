//! Iso-lines of a grid field by marching squares.
//!
//! The grid points are the square corners; a square with a missing (`None` or
//! NaN) corner draws nothing. Crossings are interpolated linearly (in log10 of
//! the value on a log scale); a crossing towards an infinite corner sits at the
//! middle of the edge. Saddles are resolved by the mean of the four corners.

/// A line segment in grid (data) coordinates: ((x0, y0), (x1, y1)).
pub type Segment = ((f64, f64), (f64, f64));

/// Segments of the iso-line `value = level` of the field `values`
/// (index `ix * ys.len() + iy`), interpolated in log10 when `log`.
/// A non-positive level on a log scale has no iso-line.
pub fn iso_segments(
    xs: &[f64],
    ys: &[f64],
    values: &[Option<f64>],
    level: f64,
    log: bool,
) -> Vec<Segment> {
    let shown = |v: f64| match (log, v > 0.0) {
        (false, _) => v,
        (true, true) => v.log10(),
        (true, false) => f64::NEG_INFINITY,
    };
    if !level.is_finite() || (log && level <= 0.0) || values.len() != xs.len() * ys.len() {
        return Vec::new();
    }
    let level = shown(level);
    let at = |ix: usize, iy: usize| {
        values[ix * ys.len() + iy]
            .filter(|v| !v.is_nan())
            .map(shown)
    };
    let mut out = Vec::new();
    for ix in 0..xs.len().saturating_sub(1) {
        for iy in 0..ys.len().saturating_sub(1) {
            // Corners counter-clockwise from the lower left: a, b, c, d.
            let p = [(ix, iy), (ix + 1, iy), (ix + 1, iy + 1), (ix, iy + 1)];
            let v = [
                at(p[0].0, p[0].1),
                at(p[1].0, p[1].1),
                at(p[2].0, p[2].1),
                at(p[3].0, p[3].1),
            ];
            let [Some(a), Some(b), Some(c), Some(d)] = v else {
                continue;
            };
            let v = [a, b, c, d];
            let xy = p.map(|(i, j)| (xs[i], ys[j]));
            square(&xy, &v, level, &mut out);
        }
    }
    out
}

/// Segments inside one square with corner positions `xy` and values `v`
/// (counter-clockwise); edge k joins corner k and corner k + 1.
fn square(xy: &[(f64, f64); 4], v: &[f64; 4], level: f64, out: &mut Vec<Segment>) {
    let inside = v.map(|x| x >= level);
    let crossing = |k: usize| {
        let (i, j) = (k, (k + 1) % 4);
        let t = if v[i].is_finite() && v[j].is_finite() {
            ((level - v[i]) / (v[j] - v[i])).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let (p, q) = (xy[i], xy[j]);
        (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1))
    };
    let edges: Vec<usize> = (0..4)
        .filter(|&k| inside[k] != inside[(k + 1) % 4])
        .collect();
    match edges.len() {
        2 => out.push((crossing(edges[0]), crossing(edges[1]))),
        4 => {
            let mean = v.iter().sum::<f64>() / 4.0;
            let centre_inside = if mean.is_nan() { true } else { mean >= level };
            // Cut off the corners that differ from the centre: corner k sits
            // between edges k − 1 and k.
            for k in (0..4).filter(|&k| inside[k] != centre_inside) {
                out.push((crossing((k + 3) % 4), crossing(k)));
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect()
    }

    #[test]
    fn linear_field_gives_a_straight_line() {
        let (xs, ys) = (grid(11, 0.0, 1.0), grid(7, -1.0, 1.0));
        let values: Vec<Option<f64>> = xs
            .iter()
            .flat_map(|x| ys.iter().map(move |_| Some(2.0 * x)))
            .collect();
        let segs = iso_segments(&xs, &ys, &values, 0.73, false);
        assert_eq!(segs.len(), ys.len() - 1);
        for (p, q) in segs {
            assert!((p.0 - 0.365).abs() < 1e-12 && (q.0 - 0.365).abs() < 1e-12);
        }
    }

    #[test]
    fn circle_on_log_scale_and_holes() {
        let (xs, ys) = (grid(41, -2.0, 2.0), grid(41, -2.0, 2.0));
        let mut values = Vec::new();
        for x in &xs {
            for y in &ys {
                // 10^(r²): the level 10 is the unit circle, linear in log10.
                let hole = *x > 1.5 && *y > 1.5;
                values.push((!hole).then(|| 10f64.powf(x * x + y * y)));
            }
        }
        let segs = iso_segments(&xs, &ys, &values, 10.0, true);
        assert!(segs.len() > 30);
        for (p, q) in &segs {
            for (x, y) in [p, q] {
                assert!((x.hypot(*y) - 1.0).abs() < 0.01, "({x}, {y})");
            }
        }
        // Nothing at all when the level is off the field or not positive in log.
        assert!(iso_segments(&xs, &ys, &values, -1.0, true).is_empty());
        assert!(iso_segments(&xs, &ys, &values, 1e-9, true).is_empty());
    }

    #[test]
    fn saddle_splits_by_the_centre() {
        let xy = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
        let mut out = Vec::new();
        // a, c high; centre mean 0.5 + 0.3 ≥ level 0.5: b and d are cut off.
        square(&xy, &[1.6, 0.0, 1.6, 0.0], 0.5, &mut out);
        assert_eq!(out.len(), 2);
        let near = |p: (f64, f64), c: (f64, f64)| (p.0 - c.0).hypot(p.1 - c.1) < 0.8;
        assert!(out
            .iter()
            .any(|s| near(s.0, (1.0, 0.0)) && near(s.1, (1.0, 0.0))));
        assert!(out
            .iter()
            .any(|s| near(s.0, (0.0, 1.0)) && near(s.1, (0.0, 1.0))));
    }
}
