//! The branch and bound against enumeration on small gauges with closed-form t*.

use nalgebra::{DMatrix, DVector};

use super::faces::{branch_and_bound, Search, StopReason};
use super::margin::{worst_margin, WorstStatus};
use super::vertex::rhs_at;
use super::vertex::Incumbent;
use crate::problem::select::Bound;
use crate::problem::worst::GaugeData;
use crate::solve::SolveSettings;

/// Data with identity rows over `bounds`; `e` r × n_b.
fn data(bounds: Vec<Bound>, n: usize, centre: DVector<f64>, e: DMatrix<f64>) -> GaugeData {
    let r = centre.len();
    let a = DMatrix::identity(r, n);
    let nb = e.ncols();
    let min_bound = bounds.iter().map(|b| b.bound).fold(f64::INFINITY, f64::min);
    GaugeData {
        a,
        bounds,
        scale: vec![1.0; n],
        centre,
        e,
        unreachable: vec![0.0; nb + 1],
        polar_radius: 1.0 / min_bound,
        out_of_range: vec![DVector::zeros(r); nb + 1],
    }
}

/// Every vertex's t* by `t_star`, maximised.
fn enumerate(d: &GaugeData, t_star: &dyn Fn(&DVector<f64>) -> f64) -> f64 {
    let nb = d.e.ncols();
    (0..1usize << nb)
        .map(|m| {
            let s: Vec<f64> = (0..nb)
                .map(|i| if m >> i & 1 == 1 { 1.0 } else { -1.0 })
                .collect();
            t_star(&rhs_at(d, &s))
        })
        .fold(0.0, f64::max)
}

fn check(d: &GaugeData, t_star: &dyn Fn(&DVector<f64>) -> f64) {
    let exact = enumerate(d, t_star);
    let w = worst_margin(d, &SolveSettings::default(), 2000).unwrap();
    assert_eq!(w.status, WorstStatus::Certified, "{w:?}");
    assert!(w.lb <= exact * (1.0 + 1e-7), "lb {} exact {exact}", w.lb);
    assert!(w.ub >= exact * (1.0 - 1e-9), "ub {} exact {exact}", w.ub);
    assert!(w.ub - w.lb <= 1.01e-3 * w.lb, "{w:?}");
    // The robot written out attains the lower bound.
    let at = t_star(&rhs_at(d, &w.signs));
    assert!((at - w.lb).abs() <= 1e-6 * at, "at {at}, lb {}", w.lb);
}

#[test]
fn box_clearances_give_the_enumerated_maximum_of_a_max_norm() {
    // Three 1-D clearances of bounds 1, 2, 0.5 on three rows: t*(b) = max |bᵢ|/βᵢ.
    let beta = [1.0, 2.0, 0.5];
    let bounds = (0..3)
        .map(|i| Bound {
            cols: vec![i],
            bound: beta[i],
        })
        .collect();
    let e = DMatrix::from_row_slice(
        3,
        6,
        &[
            0.3, -0.2, 0.1, 0.05, 0.4, -0.1, //
            0.1, 0.5, -0.3, 0.2, 0.0, 0.3, //
            -0.05, 0.1, 0.1, -0.2, 0.1, 0.02,
        ],
    );
    let d = data(bounds, 3, DVector::from_vec(vec![0.2, -0.4, 0.1]), e);
    check(&d, &|b| {
        (0..3).map(|i| b[i].abs() / beta[i]).fold(0.0, f64::max)
    });
}

#[test]
fn a_capped_search_says_which_cap_with_proven_bounds_around_the_maximum() {
    let beta = [1.0, 2.0, 0.5];
    let bounds = (0..3)
        .map(|i| Bound {
            cols: vec![i],
            bound: beta[i],
        })
        .collect();
    let e = DMatrix::from_fn(3, 8, |i, j| {
        0.1 * (((i * 8 + j) * 7 % 11) as f64 - 5.0) / 5.0
    });
    let d = data(bounds, 3, DVector::from_vec(vec![0.2, -0.4, 0.1]), e);
    let t_star = |b: &DVector<f64>| (0..3).map(|i| b[i].abs() / beta[i]).fold(0.0, f64::max);
    let exact = enumerate(&d, &t_star);
    let settings = SolveSettings::default();
    let mut inc = Incumbent::new();
    inc.ascend(&d, vec![1.0; 8], &settings).unwrap();
    // A zero gap no rounded bound meets: the search splits until its cap of one face.
    let bound = branch_and_bound(&d, &mut inc, &|_| 0.0, 1, &settings).unwrap();
    let Search::Stopped(why) = &bound.search else {
        panic!("a zero gap is met: {bound:?}");
    };
    let StopReason::FaceCap { cap, lb, ub, gap } = why else {
        panic!("{why}");
    };
    assert_eq!((*cap, *gap), (1, 0.0));
    assert_eq!(
        (*lb, *ub),
        (inc.lb, bound.ub),
        "the reason gives the bounds reached"
    );
    assert!(
        *lb <= exact * (1.0 + 1e-7) && *ub >= exact * (1.0 - 1e-9),
        "{why} {exact}"
    );
    let text = WorstStatus::NotCertified(why.clone()).to_string();
    assert!(
        text.starts_with("not_certified: reached the cap of 1 face bounds")
            && text.contains("geometric_error"),
        "{text}"
    );
}

#[test]
fn disc_clearances_give_the_enumerated_maximum_of_a_sum_of_norms() {
    // Rows (2) over two discs of radii 1 and 3 with the same directions: x₁ + x₂ = b,
    // t*(b) = ‖b‖ / (1 + 3).
    let bounds = vec![
        Bound {
            cols: vec![0, 1],
            bound: 1.0,
        },
        Bound {
            cols: vec![2, 3],
            bound: 3.0,
        },
    ];
    let e = DMatrix::from_row_slice(
        2,
        7,
        &[
            0.3, -0.2, 0.1, 0.05, 0.4, -0.1, 0.2, //
            0.1, 0.5, -0.3, 0.2, 0.0, 0.3, -0.25,
        ],
    );
    let mut d = data(bounds, 4, DVector::from_vec(vec![0.7, -0.1]), e);
    d.a = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0]);
    d.polar_radius = 1.0 / 10f64.sqrt();
    check(&d, &|b| b.norm() / 4.0);
}
