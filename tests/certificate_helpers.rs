//! The linear-algebra helpers the certificates rest on, through their public functions:
//! the SVD row reduction of the closures (`problem::select::reduce`), the passive
//! elimination (`problem::eliminate`), the projection of a dual iterate into K*
//! (`solve::support::project_dual`) and the one-point sets (`solve::point`). Each is
//! checked on behaviour — a rank-deficient system, a well-conditioned one, rows that
//! differ from a combination of others by 1e-16 relative (noise, to be taken as
//! dependent), and the identity of the reduced set with the original on sampled points —
//! not on any particular threshold.

use nalgebra::{DMatrix, DVector};

use paratol::kin::numeric_zero::ROUNDING;
use paratol::problem::eliminate::{eliminate_passive, onto_equalities, Elimination};
use paratol::problem::select::{reduce, Equalities, Weights};
use paratol::problem::{Cone, ConicProblem, Csc, NormProblem};
use paratol::solve::point::{at_single_point, single_point};
use paratol::solve::support::project_dual;
use paratol::solve::BoundStatus;

/// `reduce` on raw data: unit weights, the strictest zero line (rounding only).
fn reduce_raw(c: &DMatrix<f64>, rhs: &DVector<f64>) -> Equalities {
    let w = Weights {
        rows: vec![1.0; c.nrows()],
        cols: vec![1.0; c.ncols()],
        relative: ROUNDING,
        reference: None,
        amplification: 1.0,
    };
    reduce(c, rhs, &w)
}

/// `eliminate_passive` on raw data: unit weights, the scale of [A_p A_c] as reference.
fn eliminate_raw(a_p: &DMatrix<f64>, a_c: &DMatrix<f64>, b: &DVector<f64>) -> Option<Elimination> {
    let mut both = DMatrix::zeros(a_p.nrows(), a_p.ncols() + a_c.ncols());
    both.columns_mut(0, a_p.ncols()).copy_from(a_p);
    both.columns_mut(a_p.ncols(), a_c.ncols()).copy_from(a_c);
    let reference = if both.is_empty() {
        0.0
    } else {
        both.singular_values().max()
    };
    let (w_p, w_c) = (vec![1.0; a_p.ncols()], vec![1.0; a_c.ncols()]);
    eliminate_passive(a_p, a_c, b, (&w_p, &w_c), reference, ROUNDING)
}

/// A reproducible SplitMix64 with uniform deviates in [−1, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        2.0 * ((z >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }
    fn matrix(&mut self, r: usize, c: usize) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| self.next())
    }
    fn vector(&mut self, n: usize) -> DVector<f64> {
        DVector::from_fn(n, |_, _| self.next())
    }
}

/// Rows 0..3 random (5 columns); row 3 = row 0 + 2·row 1, row 4 = row 1 − row 2, each
/// plus `noise` × its norm in a random direction: rank 3 when the noise is rounding.
fn dependent_rows(rng: &mut Rng, noise: f64) -> DMatrix<f64> {
    let base = rng.matrix(3, 5);
    let mut c = DMatrix::zeros(5, 5);
    c.rows_mut(0, 3).copy_from(&base);
    let r3 = base.row(0) + base.row(1) * 2.0;
    let r4 = base.row(1) - base.row(2);
    for (i, r) in [(3, r3), (4, r4)] {
        let e = rng.matrix(1, 5);
        let row = &r + e * (noise * r.norm() / 5f64.sqrt());
        c.row_mut(i).copy_from(&row);
    }
    c
}

/// A basis of the null space of `a` (columns), from the SVD.
fn null_space(a: &DMatrix<f64>, rank: usize) -> DMatrix<f64> {
    let n = a.ncols();
    let mut padded = DMatrix::zeros(a.nrows().max(n), n);
    padded.rows_mut(0, a.nrows()).copy_from(a);
    let svd = padded.svd(false, true);
    let vt = svd.v_t.expect("v_t");
    // Singular values come sorted in decreasing order.
    DMatrix::from_fn(n, n - rank, |row, k| vt[(rank + k, row)])
}

/// Points x = x_p + N z of {a x = b}: the reduced set, sampled.
fn samples(a: &DMatrix<f64>, b: &DVector<f64>, rng: &mut Rng) -> Vec<DVector<f64>> {
    let xp = a.clone().svd(true, true).solve(b, 0.0).expect("svd solve");
    let basis = null_space(a, a.nrows());
    (0..20)
        .map(|_| &xp + &basis * rng.vector(basis.ncols()))
        .collect()
}

#[test]
fn reduce_keeps_the_independent_rows_of_a_rank_deficient_system_and_its_set() {
    let mut rng = Rng(1);
    for noise in [0.0, 1e-16] {
        let c = dependent_rows(&mut rng, noise);
        let x_true = rng.vector(5);
        let rhs = &c * &x_true;
        let e = reduce_raw(&c, &rhs);
        assert_eq!(
            e.a.nrows(),
            3,
            "noise {noise}: rank 3, kept {}",
            e.a.nrows()
        );
        assert_eq!(e.map.shape(), (5, 3));
        // The map has orthonormal columns: the duals of the original rows are map · z.
        let gram = e.map.transpose() * &e.map;
        assert!((gram - DMatrix::identity(3, 3)).norm() < 1e-14);
        assert!(e.inconsistency < 1e-14, "{}", e.inconsistency);
        // The same set: every point of the reduced system meets the original rows.
        for x in samples(&e.a, &e.b, &mut rng) {
            let r = (&c * &x - &rhs).norm();
            assert!(
                r < 1e-13 * (1.0 + x.norm()),
                "noise {noise}: residual {r:e}"
            );
        }
        assert!((&e.a * &x_true - &e.b).norm() < 1e-14);
    }
}

#[test]
fn reduce_measures_how_far_the_right_hand_side_is_from_the_range() {
    let mut rng = Rng(2);
    let c = dependent_rows(&mut rng, 0.0);
    // A right-hand side with a known part outside range(C): the left null vector of the
    // exact dependency row 3 = row 0 + 2 row 1 is (1, 2, 0, −1, 0)/√6.
    let outside = DVector::from_vec(vec![1.0, 2.0, 0.0, -1.0, 0.0]) / 6f64.sqrt();
    let inside = &c * rng.vector(5);
    let inside = inside.clone() / inside.norm();
    let rhs = &inside + &outside * 0.3;
    let e = reduce_raw(&c, &rhs);
    let want = 0.3 / rhs.norm();
    assert!(
        (e.inconsistency - want).abs() < 1e-12,
        "inconsistency {} vs {want}",
        e.inconsistency
    );
}

#[test]
fn reduce_keeps_every_row_of_a_well_conditioned_system() {
    let mut rng = Rng(3);
    let c = rng.matrix(4, 7);
    let rhs = rng.vector(4);
    let e = reduce_raw(&c, &rhs);
    assert_eq!(e.a.nrows(), 4);
    // U_r is square orthogonal: the residuals have equal norms at any x.
    for _ in 0..10 {
        let x = rng.vector(7);
        let full = (&c * &x - &rhs).norm();
        let reduced = (&e.a * &x - &e.b).norm();
        assert!(
            (full - reduced).abs() < 1e-13 * (1.0 + full),
            "{full} vs {reduced}"
        );
    }
    // No rows: nothing to reduce, nothing inconsistent.
    let none = reduce_raw(&DMatrix::zeros(0, 3), &DVector::zeros(0));
    assert_eq!(
        (none.a.nrows(), none.a.ncols(), none.inconsistency),
        (0, 3, 0.0)
    );
}

#[test]
fn passive_elimination_gives_back_the_full_closures() {
    // A_p q + A_c y = b with A_p 6 × 2 of full column rank: any (q, y) of the original
    // set has a y = b in the reduced one and q = q0 + Q y, and every y of the reduced set
    // completes to a point of the original.
    let mut rng = Rng(4);
    let a_p = rng.matrix(6, 2);
    let a_c = rng.matrix(6, 5);
    let (q_true, y_true) = (rng.vector(2), rng.vector(5));
    let b = &a_p * &q_true + &a_c * &y_true;
    let el = eliminate_raw(&a_p, &a_c, &b).expect("A_p has full column rank");
    assert_eq!(el.a.nrows(), 4, "6 rows − 2 used by q");
    assert!((&el.a * &y_true - &el.b).norm() < 1e-13);
    assert!((&el.q0 + &el.q * &y_true - &q_true).norm() < 1e-13);
    for y in samples(&el.a, &el.b, &mut rng) {
        let q = &el.q0 + &el.q * &y;
        let r = (&a_p * &q + &a_c * &y - &b).norm();
        assert!(r < 1e-12 * (1.0 + y.norm()), "residual {r:e}");
    }
}

#[test]
fn passive_elimination_declines_a_free_passive_motion() {
    let mut rng = Rng(5);
    let a_c = rng.matrix(6, 3);
    let b = rng.vector(6);
    let col = rng.vector(6);
    let other = rng.vector(6);
    for noise in [0.0, 1e-16] {
        // Two passive columns that are the same motion up to rounding: q1 − q2 is free.
        let e = rng.vector(6);
        let twin = &col + e * (noise * col.norm());
        let a_p = DMatrix::from_columns(&[col.clone(), twin]);
        assert!(
            eliminate_raw(&a_p, &a_c, &b).is_none(),
            "noise {noise}: a rank-deficient A_p was eliminated"
        );
    }
    let a_p = DMatrix::from_columns(&[col, other]);
    assert!(eliminate_raw(&a_p, &a_c, &b).is_some());
    assert!(eliminate_raw(&DMatrix::zeros(6, 0), &a_c, &b).is_none());
    assert!(eliminate_raw(&rng.matrix(2, 3), &rng.matrix(2, 3), &rng.vector(2)).is_none());
}

#[test]
fn onto_equalities_is_the_least_norm_correction() {
    let mut rng = Rng(6);
    let a = rng.matrix(3, 6);
    let b = rng.vector(3);
    let y = rng.vector(6);
    let fixed = DVector::from_vec(onto_equalities(&a, &b, y.iter().copied()));
    assert!((&a * &fixed - &b).norm() < 1e-14);
    // Least norm: the correction lies in range(aᵀ), orthogonal to the null space.
    let d = &fixed - &y;
    let basis = null_space(&a, 3);
    assert!((basis.transpose() * d).norm() < 1e-14);
    // No rows: y unchanged.
    let same = onto_equalities(&DMatrix::zeros(0, 6), &DVector::zeros(0), y.iter().copied());
    assert_eq!(same, y.iter().copied().collect::<Vec<_>>());
}

#[test]
fn the_projected_dual_is_in_the_dual_cone_exactly_and_moves_no_further_than_needed() {
    let cones = [Cone::Zero(2), Cone::Nonneg(3), Cone::Soc(4), Cone::Soc(2)];
    let mut rng = Rng(7);
    for trial in 0..2000 {
        let mut z: Vec<f64> = (0..11)
            .map(|_| 10f64.powf(3.0 * rng.next()) * rng.next())
            .collect();
        let before = z.clone();
        project_dual(&cones, &mut z);
        // Zero cone: free, untouched. Non-negative: clipped.
        assert_eq!(&z[..2], &before[..2]);
        for i in 2..5 {
            assert_eq!(z[i], before[i].max(0.0));
        }
        // SOC blocks (self-dual): inside in floating point, as the bound's sᵀz ≥ 0 needs.
        for (at, d) in [(5, 4), (9, 2)] {
            let (t, w) = (z[at], &z[at + 1..at + d]);
            let nw = w.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!(t >= nw, "trial {trial}: t {t} < ‖w‖ {nw}");
            // No further than the Euclidean projection (to a relative 1e-14).
            let (t0, w0) = (before[at], &before[at + 1..at + d]);
            let n0 = w0.iter().map(|v| v * v).sum::<f64>().sqrt();
            let proj_dist = if n0 <= t0 {
                0.0
            } else if n0 <= -t0 {
                (t0 * t0 + n0 * n0).sqrt()
            } else {
                (n0 - t0) / 2f64.sqrt()
            };
            let moved = (0..d)
                .map(|i| (z[at + i] - before[at + i]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(
                moved <= proj_dist + 1e-14 * (t0.abs() + n0),
                "trial {trial}: moved {moved:e}, projection distance {proj_dist:e}"
            );
        }
    }
}

/// {x ∈ R³ : E x = e (the given rows), x₀ ≤ cap}, ‖x‖ as the norm.
fn pinned(rows: &DMatrix<f64>, e: &DVector<f64>, cap: f64) -> NormProblem {
    let (m, n) = rows.shape();
    let mut dense = DMatrix::zeros(m + 1, n);
    dense.rows_mut(0, m).copy_from(rows);
    dense[(m, 0)] = 1.0;
    let mut b: Vec<f64> = e.iter().copied().collect();
    b.push(cap);
    NormProblem {
        feasible: ConicProblem {
            p: Csc::zeros(n, n),
            q: vec![0.0; n],
            a: Csc::from_dense(&dense),
            b,
            cones: vec![Cone::Zero(m), Cone::Nonneg(1)],
            variables: (0..n).map(|j| format!("x{j}")).collect(),
            scale: vec![1.0; n],
        },
        norm_rows: (0..3)
            .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
            .collect(),
        norm_offset: vec![0.0; 3],
        variable_bounds: Vec::new(),
    }
}

#[test]
fn a_one_point_set_is_its_point_and_its_norm_when_it_meets_the_cones() {
    let mut rng = Rng(8);
    let e_mat = rng.matrix(3, 3) + DMatrix::identity(3, 3) * 2.0;
    let x_true = DVector::from_vec(vec![0.3, -0.7, 0.2]);
    let e = &e_mat * &x_true;
    let p = pinned(&e_mat, &e, 1.0);
    let x = single_point(&p).expect("three independent rows fix x");
    assert!((DVector::from_vec(x.clone()) - &x_true).norm() < 1e-14);
    let bound = at_single_point(&p, x);
    assert_eq!(bound.status, BoundStatus::Certified);
    assert!((bound.lb - x_true.norm()).abs() < 1e-14 && bound.ub == bound.lb);
    // The same point with the inequality x₀ ≤ 0.1 violated: the set is empty.
    let p = pinned(&e_mat, &e, 0.1);
    let bound = at_single_point(&p, single_point(&p).expect("still one point"));
    assert_eq!(bound.status, BoundStatus::Infeasible);
    // With five rows, two dependent up to 1e-16 noise: still one point.
    let mut tall = DMatrix::zeros(5, 3);
    tall.rows_mut(0, 3).copy_from(&e_mat);
    let r3 = e_mat.row(0) + e_mat.row(1) + rng.matrix(1, 3) * 1e-16;
    tall.row_mut(3).copy_from(&r3);
    let r4 = e_mat.row(2) * 2.0;
    tall.row_mut(4).copy_from(&r4);
    let p = pinned(&tall, &(&tall * &x_true), 1.0);
    let x = single_point(&p).expect("rank 3");
    assert!((DVector::from_vec(x) - &x_true).norm() < 1e-13);
}

#[test]
fn a_set_with_a_free_direction_is_not_taken_for_a_point() {
    // Three rows of rank 2 (the third = sum of the first two + 1e-16 relative noise): a
    // line of solutions, so no single point, whatever the noise.
    let mut rng = Rng(9);
    let two = rng.matrix(2, 3);
    let mut rows = DMatrix::zeros(3, 3);
    rows.rows_mut(0, 2).copy_from(&two);
    let r2 = two.row(0) + two.row(1);
    let noisy = &r2 + rng.matrix(1, 3) * (1e-16 * r2.norm());
    rows.row_mut(2).copy_from(&noisy);
    let e = &rows * DVector::from_vec(vec![0.1, 0.2, 0.3]);
    assert!(single_point(&pinned(&rows, &e, 1.0)).is_none());
    // Fewer rows than variables: never a point.
    assert!(single_point(&pinned(&two, &rng.vector(2), 1.0)).is_none());
}
