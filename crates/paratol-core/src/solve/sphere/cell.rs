//! The bound of ‖v‖ over one cell of the branch and bound, proven whatever the cell's
//! size.
//!
//! # The quantity
//!
//! A = [a₀ a₁ a₂] (3 × 3, columns the cell's vertex directions, any frame) and h ∈ R³.
//! Every v = A μ with μ ≥ 0 and aₖ·v ≤ hₖ (k = 0..2) obeys ‖v‖ ≤ [`cell_bound`]. With
//! G = AᵀA (3 × 3, Gᵢⱼ = aᵢ·aⱼ), rₖ(μ) = √(μᵀGμ) / (Gμ)ₖ is ‖v‖ / (aₖ·v) at v = Aμ.
//!
//! # Why it is a bound
//!
//! Assumption: every Gᵢⱼ > 0 (the cell spans less than 90°). It is checked: Ĝᵢⱼ > 0
//! and κ ≤ 1e6 (below) imply it; otherwise the cell takes the orthant bound of
//! `orthant_bound` (an octant of the octahedron start has Gᵢⱼ = 0). Then aₖ·v > 0 on the cone
//! but at 0, so some hₖ < 0 means an empty polytope (−∞) and some hₖ = 0 means {0}.
//!
//! 1. *One piece, one plane.* Let Q = cone(μ¹ … μᵐ), μᵗ ≥ 0, and k any plane. For
//!    v = A Σ λₜ μᵗ (λ ≥ 0) with aₖ·v ≤ hₖ: ‖v‖ ≤ Σ λₜ ‖Aμᵗ‖ = Σ λₜ rₖ(μᵗ) (Gμᵗ)ₖ ≤
//!    maxₜ rₖ(μᵗ) · aₖ·v ≤ hₖ maxₜ rₖ(μᵗ). Every plane holds, so the bound of Q is the
//!    minimum over k. No μᵗ has to be a vertex of anything: it is exact input.
//! 2. *Pieces that cover.* In the simplex Σμ = 1 (a ray per point), the cell is the
//!    triangle e₀e₁e₂. Its boundary points are the eᵢ and points (1 − t, t) on an edge,
//!    whose third coordinate is exactly 0: they lie exactly on the boundary, and they
//!    are in exact cyclic order (fl(1 − t) does not increase with t). For ANY point m of
//!    the simplex, the triangles (m, bᵢ, bᵢ₊₁) over consecutive boundary points cover it
//!    (the ray from m through x leaves the triangle on some [bᵢ, bᵢ₊₁]). A convex
//!    polygon cut by a chord between two of its boundary points is exactly the union of
//!    the two sub-polygons. μ ↦ Aμ is linear, so pieces covering the simplex cover the
//!    cell's cone, however inexactly their points were placed: the placement only
//!    decides how tight the bound is. With the whole cell as its only piece, item 1 is
//!    the vertex bound min hₖ / cos dₖ (dₖ the largest angle from aₖ to a vertex); a
//!    piece inside the cell can only lower it.
//! 3. *Rounding.* Ĝ = fl(aᵢ·aⱼ) is within γ₃ Eᵢⱼ of G, Eᵢⱼ = Σ |aᵢₗ aⱼₗ|, so within
//!    δ = 4u κ of Ĝ relatively, κ = max Eᵢⱼ / Ĝᵢⱼ (u = 2⁻⁵³; κ ≈ 1 on small cells).
//!    μ ≥ 0 and Ĝ > 0 make every sum one of non-negative terms: the numerator μᵀĜμ
//!    carries γ₁₀, the denominator γ₃, the square root, division and product by hₖ one
//!    u each. So hₖ rₖ ≤ fl(hₖ r̂ₖ)(1 + 11u + 1.5δ + O(u²)); the margin m = 32u + 16uκ
//!    is twice that, and also covers the rounding of the final product. Max and min are
//!    exact. A result in the subnormal range may lose 2⁻¹⁰⁷⁴ per operation: 8 of those
//!    are added.
//!
//! # Why it is tight
//!
//! The bound is max over u of min over k of hₖ / (aₖ·u) on the triangle, and plane k
//! is the one that binds in the region where hⱼ aₖ·v ≤ hₖ aⱼ·v for all j. The regions
//! are cut by three "tie" planes s_ij(μ) = (hⱼ aᵢ − hᵢ aⱼ)·Aμ = 0 through the ray m where
//! all three tie. When m is inside the cell, the fan from m through every point where a
//! tie plane meets the boundary puts each piece in one region; when it is outside, the
//! tie chords do not cross and the pieces between them each lie in one region. A piece
//! in region k has bound hₖ max rₖ = the largest ‖v‖ over it, so in exact arithmetic the
//! bound is the maximum itself. The crossing points are off by δμ ~ u/θ² on a cell of
//! angular radius θ, a lateral angle ~ u/θ, over which hᵢ/aᵢ·u and hⱼ/aⱼ·u differ by
//! ~θ · u/θ: the excess stays O(u) at every size (tests/certificate_bounds.rs measures
//! it against vertices computed in double-double arithmetic).

use nalgebra::Vector3;

use super::Dir;

/// Cone coordinates μ of a point Aμ.
type Mu = [f64; 3];

/// An upper bound of ‖v‖ over the polytope {v = Σ μᵢ aᵢ, μ ≥ 0, aₖ·v ≤ hₖ}, proven as
/// the module doc says (tight to a few units of rounding). −∞ when some hₖ < 0 (the
/// polytope is empty: aₖ·v ≥ 0 on the cone); +∞ when an hₖ is not finite. A triangle
/// that spans 90° or more (to rounding) gets `orthant_bound` (below).
pub fn cell_bound(a: [Dir; 3], h: [f64; 3]) -> f64 {
    let av = a.map(Vector3::from);
    let mut g = [[0.0; 3]; 3];
    let mut kappa: f64 = 1.0;
    for i in 0..3 {
        for j in 0..3 {
            g[i][j] = av[i].dot(&av[j]);
            let e = av[i].abs().dot(&av[j].abs());
            if g[i][j].is_nan() {
                return f64::INFINITY;
            }
            if g[i][j] <= 0.0 {
                return orthant_bound(&av, h);
            }
            kappa = kappa.max(e / g[i][j]);
        }
    }
    if kappa > 1e6 {
        return orthant_bound(&av, h);
    }
    // From here G > 0 (|Ĝ − G| ≤ 4uκĜ < Ĝ): aₖ·v > 0 on the cone but at v = 0.
    if h.iter().any(|&x| x < 0.0) {
        return f64::NEG_INFINITY;
    }
    if h.iter().any(|x| !x.is_finite()) {
        return f64::INFINITY;
    }
    let (points, pieces) = cover(&av, h);
    let ratios: Vec<[f64; 3]> = points.iter().map(|mu| ratios(&g, mu)).collect();
    let best = pieces
        .iter()
        .map(|piece| {
            (0..3)
                .map(|k| h[k] * piece.iter().map(|&p| ratios[p][k]).fold(0.0, f64::max))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    if best == 0.0 {
        // Some hₖ = 0 (r̂ ≥ ~1 cannot underflow a positive hₖ to 0): aₖ·v ≤ 0 on the
        // cone, where G > 0, leaves v = 0 only.
        return 0.0;
    }
    let u = 0.5 * f64::EPSILON;
    best * (1.0 + (32.0 + 16.0 * kappa) * u) + 8.0 * f64::from_bits(1)
}

/// The bound of a cell whose vertex directions are (nearly) orthogonal, where the
/// ratios of the module doc lose their proof (some Gᵢⱼ ≤ 0): an octant of the
/// octahedron start, or a cell just over 90°.
///
/// For v = Aμ, μ ≥ 0, (Gμ)ₖ ≤ hₖ, with d ≤ min Gₖₖ and δ ≥ the largest negative part
/// of an off-diagonal Gᵢⱼ: d μₖ − δ (S − μₖ) ≤ (Gμ)ₖ ≤ hₖ⁺ with S = Σ μ, so summing,
/// S ≤ Σ hₖ⁺ / (d − 3δ) =: S̄ and μₖ ≤ (hₖ⁺ + δ S̄) / d =: μ̄ₖ. Then
/// ‖v‖² = μᵀGμ = Σ μₖ (Gμ)ₖ ≤ Σ μₖ hₖ⁺ ≤ Σ μ̄ₖ hₖ⁺. For orthonormal directions this is
/// the box corner √Σ hₖ⁺², the exact maximum. Rounding: Ĝ is within 3.01u Eᵢⱼ of G
/// (Eᵢⱼ = Σ |aᵢₗ aⱼₗ|), which d and δ take in; every later operation is on non-negative
/// terms (at most ~20, each within u), covered by the factor 1 + 64u. +∞ when
/// d ≤ 3δ (a cell far over 90°, never made by the meshes).
pub fn orthant_bound(av: &[Vector3<f64>; 3], h: [f64; 3]) -> f64 {
    if h.iter().any(|x| !x.is_finite()) {
        return f64::INFINITY;
    }
    let u = 0.5 * f64::EPSILON;
    let err = |i: usize, j: usize| 3.01 * u * av[i].abs().dot(&av[j].abs());
    let d = (0..3)
        .map(|k| av[k].dot(&av[k]) - err(k, k))
        .fold(f64::INFINITY, f64::min)
        * (1.0 - 8.0 * u);
    let mut delta: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            if i != j {
                delta = delta.max(-av[i].dot(&av[j]) + err(i, j));
            }
        }
    }
    let delta = delta.max(0.0) * (1.0 + 8.0 * u);
    if d.is_nan() || d <= 3.0 * delta {
        return f64::INFINITY;
    }
    let hp = h.map(|x| x.max(0.0));
    let s_bar = (hp[0] + hp[1] + hp[2]) / (d - 3.0 * delta);
    let sq: f64 = (0..3).map(|k| hp[k] * (hp[k] + delta * s_bar) / d).sum();
    sq.sqrt() * (1.0 + 64.0 * u) + 8.0 * f64::from_bits(1)
}

/// fl(rₖ(μ)) = √(μᵀĜμ) / (Ĝμ)ₖ for k = 0..2 (μ ≥ 0, not all zero).
fn ratios(g: &[[f64; 3]; 3], mu: &Mu) -> [f64; 3] {
    let gm: [f64; 3] = [0, 1, 2].map(|k| g[k][0] * mu[0] + g[k][1] * mu[1] + g[k][2] * mu[2]);
    let q = (mu[0] * gm[0] + mu[1] * gm[1] + mu[2] * gm[2]).sqrt();
    gm.map(|d| q / d)
}

/// The points (cone coordinates) and the pieces (index lists into them) that cover the
/// cell, placed along the tie planes.
fn cover(av: &[Vector3<f64>; 3], h: [f64; 3]) -> (Vec<Mu>, Vec<Vec<usize>>) {
    const PAIRS: [(usize, usize); 3] = [(0, 1), (0, 2), (1, 2)];
    // s_ij at the three vertices: (hⱼ aᵢ − hᵢ aⱼ)·a_l.
    let ties = PAIRS.map(|(i, j)| {
        let n = av[i] * h[j] - av[j] * h[i];
        [0, 1, 2].map(|l| n.dot(&av[l]))
    });
    let (points, ends) = boundary(&ties);
    let n_boundary = points.len();
    let apex = apex(&ties);
    let inside = apex.iter().all(|&x| x > 0.0);
    if !inside {
        let mut pieces = vec![(0..n_boundary).collect::<Vec<_>>()];
        let placed = ends
            .iter()
            .filter(|e| e.len() == 2)
            .all(|e| split(&mut pieces, e[0], e[1]));
        if placed {
            return (points, pieces);
        }
    }
    // The fan from the apex (clamped into the cell when it is just outside).
    let mut points = points;
    let m = apex.map(|x| x.max(0.0));
    points.push(if m.iter().any(|&x| x > 0.0) {
        m
    } else {
        [1.0; 3]
    });
    let pieces = (0..n_boundary)
        .map(|b| vec![n_boundary, b, (b + 1) % n_boundary])
        .collect();
    (points, pieces)
}

/// The boundary points in cyclic order (each vertex eᵢ, then the tie crossings on edge
/// eᵢ → eᵢ₊₁ by increasing t) and, for each tie, the indices where it meets the boundary.
fn boundary(ties: &[[f64; 3]; 3]) -> (Vec<Mu>, [Vec<usize>; 3]) {
    let mut points = Vec::with_capacity(9);
    let mut ends: [Vec<usize>; 3] = Default::default();
    for i in 0..3 {
        let j = (i + 1) % 3;
        let mut vertex = [0.0; 3];
        vertex[i] = 1.0;
        for (t, s) in ties.iter().enumerate() {
            if s[i] == 0.0 {
                ends[t].push(points.len());
            }
        }
        points.push(vertex);
        let mut cross: Vec<(f64, usize)> = ties
            .iter()
            .enumerate()
            .filter(|(_, s)| s[i] != 0.0 && s[j] != 0.0 && (s[i] < 0.0) != (s[j] < 0.0))
            .map(|(t, s)| ((s[i] / (s[i] - s[j])).clamp(0.0, 1.0), t))
            .collect();
        cross.sort_by(|x, y| x.0.total_cmp(&y.0));
        for (t, tie) in cross {
            let mut mu = [0.0; 3];
            mu[i] = 1.0 - t;
            mu[j] = t;
            ends[tie].push(points.len());
            points.push(mu);
        }
    }
    (points, ends)
}

/// The ray where all three ties vanish, as cone coordinates scaled to a largest
/// component of 1 and a positive sum (NaN when the ties are parallel).
fn apex(ties: &[[f64; 3]; 3]) -> Mu {
    let t = ties.map(Vector3::from);
    let m = [t[0].cross(&t[1]), t[0].cross(&t[2]), t[1].cross(&t[2])]
        .into_iter()
        .max_by(|x, y| x.norm().total_cmp(&y.norm()))
        .unwrap_or_else(Vector3::zeros);
    let m = if m.sum() < 0.0 { -m } else { m };
    let s = m.amax();
    [m.x / s, m.y / s, m.z / s]
}

/// Splits the piece holding both boundary indices `p` and `q` along the chord p–q;
/// false when no piece holds both.
fn split(pieces: &mut Vec<Vec<usize>>, p: usize, q: usize) -> bool {
    let Some((k, a, b)) = pieces.iter().enumerate().find_map(|(k, piece)| {
        let a = piece.iter().position(|&x| x == p)?;
        let b = piece.iter().position(|&x| x == q)?;
        Some((k, a.min(b), a.max(b)))
    }) else {
        return false;
    };
    let piece = pieces.swap_remove(k);
    let mut other = piece[b..].to_vec();
    other.extend_from_slice(&piece[..=a]);
    pieces.push(piece[a..=b].to_vec());
    pieces.push(other);
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_orthant_bound_is_the_box_corner_and_above_every_admissible_point() {
        // Rotated octants (Gᵢⱼ ≈ 0, either sign to rounding) and cells a little over 90°:
        // never below a point v = Aμ (μ ≥ 0) scaled onto the polytope's boundary.
        let mut rng = crate::model::rng::SplitMix64::new(0x9e37_79b9_7f4a_7c15);
        let mut uniform = move || rng.next_f64();
        for case in 0..60 {
            let r = nalgebra::Rotation3::from_euler_angles(
                6.0 * uniform(),
                6.0 * uniform(),
                6.0 * uniform(),
            );
            let spread = if case % 2 == 0 { 0.0 } else { 0.05 * uniform() };
            let a: [Vector3<f64>; 3] = [0, 1, 2].map(|i| {
                let mut e = Vector3::zeros();
                e[i] = 1.0;
                // A little over 90°: tilt each direction away from the others.
                e -= spread * Vector3::repeat(1.0);
                e[i] += spread * 3.0;
                r * e.normalize()
            });
            let h = [0, 1, 2].map(|k| {
                if case % 7 == k {
                    -0.1
                } else {
                    0.1 + 3.0 * uniform()
                }
            });
            let bound = orthant_bound(&a, h);
            assert!(bound.is_finite(), "case {case}");
            if spread == 0.0 {
                let corner = h.iter().map(|x| x.max(0.0).powi(2)).sum::<f64>().sqrt();
                assert!(
                    bound >= corner && bound <= corner * (1.0 + 1e-13),
                    "case {case}"
                );
            }
            for _ in 0..2000 {
                let mu = [uniform(), uniform(), uniform()];
                let v: Vector3<f64> = (0..3).map(|i| mu[i] * a[i]).sum();
                let s = (0..3)
                    .filter(|&k| a[k].dot(&v) > 0.0)
                    .map(|k| h[k].max(0.0) / a[k].dot(&v))
                    .fold(f64::INFINITY, f64::min);
                if s.is_finite() && (0..3).all(|k| s * a[k].dot(&v) <= h[k]) {
                    assert!(
                        s * v.norm() <= bound,
                        "case {case}: {} > {bound}",
                        s * v.norm()
                    );
                }
            }
        }
    }

    /// Whether the simplex point x (Σ = 1) is in the hull of the piece, up to `tol` in
    /// barycentric terms (fan triangles from the piece's first point).
    fn in_piece(points: &[Mu], piece: &[usize], x: [f64; 2], tol: f64) -> bool {
        let p = |i: usize| {
            let m = points[piece[i]];
            let s = m[0] + m[1] + m[2];
            [m[1] / s, m[2] / s]
        };
        (1..piece.len().saturating_sub(1)).any(|k| {
            let (a, b, c) = (p(0), p(k), p(k + 1));
            let det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
            if det.abs() < 1e-15 {
                return false;
            }
            let l1 = ((x[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (x[1] - a[1])) / det;
            let l2 = ((b[0] - a[0]) * (x[1] - a[1]) - (x[0] - a[0]) * (b[1] - a[1])) / det;
            l1 >= -tol && l2 >= -tol && l1 + l2 <= 1.0 + tol
        })
    }

    #[test]
    fn the_pieces_cover_the_cell_and_each_lies_on_one_side_of_every_tie() {
        // Cells of 0.3 and 1e-4 rad with support values that put the apex inside (equal
        // h), outside (one hₖ much larger) and on an edge: every point of the simplex is
        // in some piece, and no piece has points strictly on both sides of a tie by more
        // than rounding (that is what makes the bound tight).
        let mut seed = 0x1234_5678_9abc_def1u64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut seen = [0usize; 2];
        for radius in [0.3f64, 1e-4] {
            let c = Vector3::new(0.3, -0.4, 0.8).normalize();
            let e1 = c.cross(&Vector3::x()).normalize();
            let e2 = c.cross(&e1);
            let av = [0.0, 2.1, 4.0].map(|ang: f64| {
                (c * radius.cos() + (e1 * ang.cos() + e2 * ang.sin()) * radius.sin()).normalize()
            });
            let r2 = radius * radius;
            for h in [
                [1.0; 3],
                [1.0, 1.0 + 0.3 * r2, 1.0 - 0.2 * r2],
                [1.0, 1.2, 1.1],
            ] {
                let (points, pieces) = cover(&av, h);
                let fan = pieces
                    .iter()
                    .all(|p| p.len() == 3 && p[0] == points.len() - 1);
                seen[usize::from(fan)] += 1;
                for _ in 0..2000 {
                    let (x, y) = (uniform(), uniform());
                    let (x, y) = if x + y > 1.0 {
                        (1.0 - x, 1.0 - y)
                    } else {
                        (x, y)
                    };
                    assert!(
                        pieces.iter().any(|p| in_piece(&points, p, [x, y], 1e-12)),
                        "radius {radius}, h {h:?}: ({x}, {y}) in no piece {pieces:?}"
                    );
                }
                for (i, j) in [(0, 1), (0, 2), (1, 2)] {
                    let n = av[i] * h[j] - av[j] * h[i];
                    let s = |m: &Mu| n.dot(&(av[0] * m[0] + av[1] * m[1] + av[2] * m[2]));
                    // s is known to ~u·h at a point placed to ~u/θ² in μ.
                    let tol = 16.0 * f64::EPSILON * h.iter().fold(0.0, |m: f64, x| m.max(*x));
                    for piece in &pieces {
                        let (lo, hi) = piece.iter().fold((0.0, 0.0), |(lo, hi): (f64, f64), &p| {
                            (lo.min(s(&points[p])), hi.max(s(&points[p])))
                        });
                        assert!(
                            lo.abs().min(hi) <= tol,
                            "radius {radius}, h {h:?}: piece {piece:?} straddles tie {i}{j} \
                             ({lo:e}, {hi:e})"
                        );
                    }
                }
            }
        }
        assert!(
            seen[0] > 0 && seen[1] > 0,
            "fan and chord covers both tried: {seen:?}"
        );
    }
}
