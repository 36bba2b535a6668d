//! The feasible set of a support problem read as an affine slice of a product of simple
//! sets: {x : A_eq x = b_eq, x ∈ S₁ × … × S_k}, each Sᵢ a ball ‖(aⱼ xⱼ)ⱼ‖ ≤ r over its
//! own variables (a disc, a cylinder's radial part, a 3-D ball) or an interval
//! lo ≤ xⱼ ≤ hi (an axial clearance, a bounded geometric error). This is what the
//! problem builder writes (equality rows, then a cone block per clearance); a set
//! that is not of this form (a shared variable, a free one, a cone row over several
//! variables) is not recognised and its callers keep their general path.

use crate::problem::{Cone, ConicProblem};

/// One simple set over its own variables.
#[derive(Debug, Clone, PartialEq)]
pub enum Simple {
    /// ‖(coefₖ · x_colsₖ)ₖ‖ ≤ radius.
    Ball {
        cols: Vec<usize>,
        coef: Vec<f64>,
        radius: f64,
    },
    /// lo ≤ x_col ≤ hi.
    Interval { col: usize, lo: f64, hi: f64 },
}

/// The recognised structure of a [`ConicProblem`]'s constraints.
#[derive(Debug, Clone, PartialEq)]
pub struct Product {
    /// The equality rows: indices into the problem's rows.
    pub eq_rows: Vec<usize>,
    /// The simple sets; every variable is in exactly one.
    pub sets: Vec<Simple>,
    /// For each variable, the index of its set.
    pub set_of: Vec<usize>,
}

/// The single (column, value) of row `i` of a CSC matrix stored by rows in `by_row`.
fn single(by_row: &[Vec<(usize, f64)>], i: usize) -> Option<(usize, f64)> {
    match by_row[i].as_slice() {
        [(c, v)] if *v != 0.0 => Some((*c, *v)),
        _ => None,
    }
}

impl Product {
    /// Reads `p`'s rows as a product of simple sets, or None when they are not one.
    pub fn recognise(p: &ConicProblem) -> Option<Product> {
        let n = p.n();
        let mut by_row: Vec<Vec<(usize, f64)>> = vec![Vec::new(); p.m()];
        for j in 0..n {
            for k in p.a.colptr[j]..p.a.colptr[j + 1] {
                by_row[p.a.rowval[k]].push((j, p.a.nzval[k]));
            }
        }
        let mut eq_rows = Vec::new();
        let mut sets = Vec::new();
        let mut interval: Vec<Option<(f64, f64)>> = vec![None; n];
        let mut set_of = vec![usize::MAX; n];
        let mut row = 0;
        for cone in &p.cones {
            let d = cone.dim();
            match cone {
                Cone::Zero(_) => eq_rows.extend(row..row + d),
                Cone::Nonneg(_) => {
                    // a x + s = b, s ≥ 0: a x ≤ b, one variable per row.
                    for i in row..row + d {
                        let (c, a) = single(&by_row, i)?;
                        let lim = p.b[i] / a;
                        let (lo, hi) =
                            interval[c].get_or_insert((f64::NEG_INFINITY, f64::INFINITY));
                        if a > 0.0 {
                            *hi = hi.min(lim);
                        } else {
                            *lo = lo.max(lim);
                        }
                    }
                }
                Cone::Soc(_) => {
                    if !by_row[row].is_empty() || p.b[row] < 0.0 {
                        return None;
                    }
                    let mut cols = Vec::with_capacity(d - 1);
                    let mut coef = Vec::with_capacity(d - 1);
                    for i in row + 1..row + d {
                        // −a x + s = b with b = 0: the tail entry is a·x (up to sign).
                        let (c, a) = single(&by_row, i)?;
                        if p.b[i] != 0.0 || set_of[c] != usize::MAX || cols.contains(&c) {
                            return None;
                        }
                        cols.push(c);
                        coef.push(a.abs());
                    }
                    for &c in &cols {
                        set_of[c] = sets.len();
                    }
                    sets.push(Simple::Ball {
                        cols,
                        coef,
                        radius: p.b[row],
                    });
                }
            }
            row += d;
        }
        for (c, iv) in interval.into_iter().enumerate() {
            if let Some((lo, hi)) = iv {
                if set_of[c] != usize::MAX || !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                    return None;
                }
                set_of[c] = sets.len();
                sets.push(Simple::Interval { col: c, lo, hi });
            }
        }
        if set_of.contains(&usize::MAX) {
            // A free variable: its support is infinite unless the dual cancels it.
            return None;
        }
        Some(Product {
            eq_rows,
            sets,
            set_of,
        })
    }

    /// max over the product of wᵀx (w of length n), and the sum of the absolute terms
    /// (for the rounding margin of the caller).
    pub fn support(&self, w: &[f64]) -> (f64, f64) {
        let (mut s, mut abs) = (0.0, 0.0);
        for set in &self.sets {
            let t = match set {
                Simple::Ball { cols, coef, radius } => {
                    let q: f64 = cols
                        .iter()
                        .zip(coef)
                        .map(|(&c, a)| (w[c] / a).powi(2))
                        .sum();
                    radius * q.sqrt()
                }
                Simple::Interval { col, lo, hi } => {
                    let v = w[*col];
                    if v >= 0.0 {
                        v * hi
                    } else {
                        v * lo
                    }
                }
            };
            s += t;
            abs += t.abs();
        }
        (s, abs)
    }

    /// The maximiser of wᵀx over the product (a vertex of each interval, the ball's
    /// boundary point along w; the centre of a ball where w vanishes on it).
    pub fn argmax(&self, w: &[f64], x: &mut [f64]) {
        for set in &self.sets {
            match set {
                Simple::Ball { cols, coef, radius } => {
                    let q: f64 = cols
                        .iter()
                        .zip(coef)
                        .map(|(&c, a)| (w[c] / a).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    for (&c, a) in cols.iter().zip(coef) {
                        x[c] = if q > 0.0 {
                            radius * w[c] / (a * a * q)
                        } else {
                            0.0
                        };
                    }
                }
                Simple::Interval { col, lo, hi } => {
                    x[*col] = if w[*col] >= 0.0 { *hi } else { *lo };
                }
            }
        }
    }

    /// Moves every set's part of `x` into its set (a ball's part scaled onto a radius a
    /// few roundings inside, an interval's clamped); returns for each set whether it
    /// moved.
    pub fn pull_inside(&self, x: &mut [f64]) -> Vec<bool> {
        self.sets
            .iter()
            .map(|set| match set {
                Simple::Ball { cols, coef, radius } => {
                    let norm = ball_norm(cols, coef, x);
                    if norm <= *radius {
                        return false;
                    }
                    let f = radius / norm * (1.0 - 8.0 * f64::EPSILON);
                    cols.iter().for_each(|&c| x[c] *= f);
                    true
                }
                Simple::Interval { col, lo, hi } => {
                    let v = x[*col].clamp(*lo, *hi);
                    let moved = v != x[*col];
                    x[*col] = v;
                    moved
                }
            })
            .collect()
    }

    /// The largest λ ≥ 0 (+∞ when none binds) with c + λd in every simple set, for c in
    /// every set (closed form: a quadratic per ball, a ratio per interval).
    pub fn reach(&self, c: &[f64], d: &[f64]) -> f64 {
        let mut lambda = f64::INFINITY;
        for set in &self.sets {
            let l = match set {
                Simple::Ball { cols, coef, radius } => {
                    let (mut dd, mut cd, mut cc) = (0.0, 0.0, 0.0);
                    for (&j, a) in cols.iter().zip(coef) {
                        let (cj, dj) = (a * c[j], a * d[j]);
                        dd += dj * dj;
                        cd += cj * dj;
                        cc += cj * cj;
                    }
                    if dd == 0.0 {
                        f64::INFINITY
                    } else {
                        // |c + λd|² = r²: λ = (−c·d + √((c·d)² + |d|²(r² − |c|²))) / |d|².
                        let disc = cd * cd + dd * (radius * radius - cc).max(0.0);
                        (disc.sqrt() - cd) / dd
                    }
                }
                Simple::Interval { col, lo, hi } => {
                    let (cv, dv) = (c[*col], d[*col]);
                    if dv > 0.0 {
                        (hi - cv) / dv
                    } else if dv < 0.0 {
                        (lo - cv) / dv
                    } else {
                        f64::INFINITY
                    }
                }
            };
            lambda = lambda.min(l.max(0.0));
        }
        lambda
    }

    /// For each set, whether `x` lies outside it or within `frac` of its size (radius,
    /// interval length) of its boundary.
    pub fn near_boundary(&self, x: &[f64], frac: f64) -> Vec<bool> {
        self.sets
            .iter()
            .map(|set| match set {
                Simple::Ball { cols, coef, radius } => {
                    let norm = ball_norm(cols, coef, x);
                    norm >= radius * (1.0 - frac)
                }
                Simple::Interval { col, lo, hi } => {
                    let room = frac * (hi - lo);
                    x[*col] <= lo + room || x[*col] >= hi - room
                }
            })
            .collect()
    }

    /// Whether `x` lies in every simple set (exactly, in floating point).
    pub fn inside(&self, x: &[f64]) -> bool {
        self.sets.iter().all(|set| match set {
            Simple::Ball { cols, coef, radius } => ball_norm(cols, coef, x) <= *radius,
            Simple::Interval { col, lo, hi } => *lo <= x[*col] && x[*col] <= *hi,
        })
    }
}

/// ‖(coef_i · x[cols_i])_i‖: the norm a ball set bounds by its radius.
fn ball_norm(cols: &[usize], coef: &[f64], x: &[f64]) -> f64 {
    cols.iter()
        .zip(coef)
        .map(|(&c, a)| (a * x[c]).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::Csc;

    /// x₀ + 2x₁ + 0.5x₂ − x₃ = 0.1, ‖(x₀, x₁)‖ ≤ 2, |x₂| ≤ 0.5, |x₃| ≤ 1.5, in the
    /// builder's row layout.
    fn sample() -> ConicProblem {
        let triplets = vec![
            (0, 0, 1.0),
            (0, 1, 2.0),
            (0, 2, 0.5),
            (0, 3, -1.0),
            (2, 0, -1.0),
            (3, 1, -1.0),
            (4, 2, 1.0),
            (5, 2, -1.0),
            (6, 3, 1.0),
            (7, 3, -1.0),
        ];
        ConicProblem {
            p: Csc::zeros(4, 4),
            q: vec![0.0; 4],
            a: Csc::from_triplets(8, 4, triplets),
            b: vec![0.1, 2.0, 0.0, 0.0, 0.5, 0.5, 1.5, 1.5],
            cones: vec![Cone::Zero(1), Cone::Soc(3), Cone::Nonneg(4)],
            variables: Vec::new(),
            scale: vec![1.0; 4],
        }
    }

    #[test]
    fn the_clearance_rows_are_recognised_and_their_support_is_the_closed_form() {
        let p = sample();
        let prod = Product::recognise(&p).expect("a product");
        assert_eq!(prod.eq_rows, vec![0]);
        assert_eq!(prod.sets.len(), 3);
        let w = [3.0, -4.0, -2.0, 1.0];
        let (s, _) = prod.support(&w);
        assert!((s - (2.0 * 5.0 + 0.5 * 2.0 + 1.5)).abs() < 1e-12, "{s}");
        let mut x = [0.0; 4];
        prod.argmax(&w, &mut x);
        let wx: f64 = w.iter().zip(&x).map(|(a, b)| a * b).sum();
        assert!((wx - s).abs() < 1e-12);
        assert!(((x[0] * x[0] + x[1] * x[1]).sqrt() - 2.0).abs() < 1e-15);
        assert_eq!((x[2], x[3]), (-0.5, 1.5));
        let mut y = [3.0, 0.0, -0.7, 0.2];
        assert_eq!(prod.pull_inside(&mut y), vec![true, true, false]);
        assert!(prod.inside(&y));
    }

    #[test]
    fn a_variable_in_two_sets_or_in_none_is_not_a_product() {
        let mut p = sample();
        // A fifth, free variable.
        p.a.n = 5;
        p.a.colptr.push(*p.a.colptr.last().unwrap());
        p.q.push(0.0);
        p.scale.push(1.0);
        assert!(Product::recognise(&p).is_none());
    }
}
