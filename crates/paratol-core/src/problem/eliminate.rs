//! Passive motions eliminated through the closures before the support SOCPs: with
//! A_p of full column rank (no free motion with the actuators held), q = A_p⁺(b − A_c y)
//! and what is left of the closures is their part outside range(A_p). The reduced problem
//! is the original one up to the rounding of A_p⁺ (relative ~1e-15 × cond(A_p), ~1e-11 on
//! the IRSbot-2), far below any useful gap; `tests/sampling.rs` and `tests/nonlinear.rs`
//! check the recovered full states against the unreduced constraints and the nonlinear
//! model.
//!
//! Both decisions (is A_p of full rank, which rows of the remainder are left) compare with
//! σ_ref of the unprojected closure rows, carried by [`super::select::reduce`]: a remainder
//! made of rounding (the play of an actuator that the passive motions absorb exactly,
//! 1e-16) is dropped, never counted as constraints of its own scale.

use nalgebra::{DMatrix, DVector};

use super::select::{reduce, Weights};

/// The closures `A_p q + A_c y = b` with q eliminated.
pub struct Elimination {
    /// q = q0 + Q y.
    pub q0: DVector<f64>,
    pub q: DMatrix<f64>,
    /// What is left: a y = b, independent rows.
    pub a: DMatrix<f64>,
    pub b: DVector<f64>,
}

/// None when there is no passive column or A_p is rank deficient (a passive motion the
/// closures leave free: the support SOCPs then keep q and may find it unbounded).
/// `a_p`, `a_c`, `b`: rows from [`reduce`], whose unprojected weighted scale is
/// `reference` ([`super::select::Equalities::reference`]); `w_p`, `w_c`: the column
/// weights of the passive and clearance columns; `relative`: the model's zero line.
pub fn eliminate_passive(
    a_p: &DMatrix<f64>,
    a_c: &DMatrix<f64>,
    b: &DVector<f64>,
    w: (&[f64], &[f64]),
    reference: f64,
    relative: f64,
) -> Option<Elimination> {
    let (w_p, w_c) = w;
    let p = a_p.ncols();
    if p == 0 || a_p.nrows() < p {
        return None;
    }
    let ones = vec![1.0; a_p.nrows()];
    let weighted = crate::kin::numeric_zero::weighted(a_p, &ones, w_p);
    let s = weighted.singular_values();
    let zero = crate::kin::numeric_zero::Zero {
        length: 1.0,
        relative,
    };
    if s.min() <= zero.line(reference, 1.0) {
        return None;
    }
    let svd = a_p.clone().svd(true, true);
    let pinv = svd.pseudo_inverse(0.0).ok()?;
    // M = I − A_p A_p⁺ projects onto the complement of range(A_p).
    let m = DMatrix::identity(a_p.nrows(), a_p.nrows()) - a_p * &pinv;
    let rest = reduce(
        &(&m * a_c),
        &(&m * b),
        &Weights {
            rows: ones,
            cols: w_c.to_vec(),
            relative,
            reference: Some(reference),
            amplification: s.max() / s.min(),
        },
    );
    Some(Elimination {
        q0: &pinv * b,
        q: -(&pinv * a_c),
        a: rest.a,
        b: rest.b,
    })
}

/// y moved onto {a y = b} by the least-squares correction: the energy solution meets the
/// closures to its solver's accuracy, which the elimination can amplify.
pub fn onto_equalities(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    y: impl Iterator<Item = f64>,
) -> Vec<f64> {
    let y = DVector::from_iterator(a.ncols(), y);
    if a.nrows() == 0 {
        return y.iter().copied().collect();
    }
    let r = b - a * &y;
    let fix = a
        .clone()
        .svd(true, true)
        .solve(&r, crate::kin::numeric_zero::ROUNDING * a.amax())
        .unwrap_or_else(|_| DVector::zeros(a.ncols()));
    (y + fix).iter().copied().collect()
}
