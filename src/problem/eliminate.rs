//! Passive motions eliminated through the closures before the support SOCPs: with
//! A_p of full column rank (no free motion with the actuators held), q = A_p⁺(b − A_c y)
//! and what is left of the closures is their part outside range(A_p). The reduced problem
//! is the original one up to the rounding of A_p⁺ (relative ~1e-15 × cond(A_p), ~1e-11 on
//! the IRSbot-2), far below any useful gap; `tests/sampling.rs` and `tests/nonlinear.rs`
//! check the recovered full states against the unreduced constraints and the nonlinear
//! model.

use nalgebra::{DMatrix, DVector};

use super::select::reduce;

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
pub fn eliminate_passive(
    a_p: &DMatrix<f64>,
    a_c: &DMatrix<f64>,
    b: &DVector<f64>,
) -> Option<Elimination> {
    let p = a_p.ncols();
    if p == 0 || a_p.nrows() < p {
        return None;
    }
    let svd = a_p.clone().svd(true, true);
    let s = &svd.singular_values;
    if s.min() <= 1e-10 * s.max() {
        return None;
    }
    let pinv = svd.pseudo_inverse(0.0).ok()?;
    // M = I − A_p A_p⁺ projects onto the complement of range(A_p).
    let m = DMatrix::identity(a_p.nrows(), a_p.nrows()) - a_p * &pinv;
    let rest = beyond_noise(reduce(&(&m * a_c), &(&m * b)), a_p, a_c, b);
    Some(Elimination {
        q0: &pinv * b,
        q: -(&pinv * a_c),
        a: rest.a,
        b: rest.b,
    })
}

/// What is left of the closures once the passive motions are eliminated, without the
/// rows that are rounding of the projection. `reduce` judges rank against the projected
/// rows themselves; when the passive motions absorb every closure direction (an
/// isostatic loop: Gepetto's 5bar_linkage_iso6d) those rows are all noise (~1e-16 of the
/// closure Jacobian) and were kept as real equalities, a set without interior on which
/// no support SOCP met the feasibility test. A row is dropped when its coefficients are
/// below 1e-10 of the unprojected closure rows [A_p A_c] (the same relative level as
/// `reduce`) and its right-hand side below 1e-10 of b's: it then constrains nothing
/// beyond rounding. A row with a real right-hand side is kept, so an inconsistent
/// system stays inconsistent.
fn beyond_noise(
    rest: super::select::Equalities,
    a_p: &DMatrix<f64>,
    a_c: &DMatrix<f64>,
    b: &DVector<f64>,
) -> super::select::Equalities {
    let reference = a_p.amax().max(a_c.amax());
    let keep: Vec<usize> = (0..rest.a.nrows())
        .filter(|&i| rest.a.row(i).amax() > 1e-10 * reference || rest.b[i].abs() > 1e-10 * b.amax())
        .collect();
    if keep.len() == rest.a.nrows() {
        return rest;
    }
    super::select::Equalities {
        a: rest.a.select_rows(keep.iter()),
        b: rest.b.select_rows(keep.iter()),
        map: rest.map.select_columns(keep.iter()),
        inconsistency: rest.inconsistency,
    }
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
        .solve(&r, 1e-12 * a.amax())
        .unwrap_or_else(|_| DVector::zeros(a.ncols()));
    (y + fix).iter().copied().collect()
}
