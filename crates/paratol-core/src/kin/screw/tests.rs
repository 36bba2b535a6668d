//! Property tests of the screw algebra (nalgebra's `tests/proptest` habit): exp against
//! the matrix exponential of the twist on both sides of its Taylor switch, exp∘log and
//! log∘exp, transport along a path and back, and transport as the derivative of a
//! perturbed placement, with a step at which the second-order term is visible.

use super::*;
use nalgebra::Matrix4;
use proptest::prelude::*;

fn iso() -> impl Strategy<Value = Isometry3<f64>> {
    (
        prop::array::uniform3(-2.0..2.0f64),
        prop::array::uniform3(-1.5..1.5f64),
    )
        .prop_map(|(t, w)| {
            Isometry3::from_parts(
                Translation3::new(t[0], t[1], t[2]),
                UnitQuaternion::from_scaled_axis(Vector3::from(w)),
            )
        })
}

fn screw6() -> impl Strategy<Value = Vector6<f64>> {
    prop::array::uniform6(-1.0..1.0f64).prop_map(Vector6::from)
}

/// A screw whose rotation has an angle drawn log-uniformly in [10^lo, 10^hi] rad, any
/// axis, and a translation part in [−1, 1]³.
fn screw_with_angle(lo: f64, hi: f64) -> impl Strategy<Value = Vector6<f64>> {
    (
        prop::array::uniform3(-1.0..1.0f64),
        lo..hi,
        prop::array::uniform3(-1.0..1.0f64),
    )
        .prop_filter_map("axis too short", |(axis, e, v)| {
            let a = Vector3::from(axis);
            (a.norm() > 1e-3).then(|| {
                let w = a.normalize() * 10f64.powf(e);
                Vector6::new(w.x, w.y, w.z, v[0], v[1], v[2])
            })
        })
}

/// Angles from the Taylor switch up to 3 rad (< π, where log is the inverse of exp):
/// the closed-form branch.
fn large_screw() -> impl Strategy<Value = Vector6<f64>> {
    screw_with_angle(TAYLOR_BELOW.log10(), 3f64.log10())
}

/// Angles in [1e-12 rad, the switch): the Taylor branch of exp and log.
fn tiny_screw() -> impl Strategy<Value = Vector6<f64>> {
    screw_with_angle(-12.0, TAYLOR_BELOW.log10() - 1e-9)
}

/// exp of the 4 × 4 twist [[θ×, v], [0, 0]] by nalgebra's general matrix exponential:
/// a reference independent of the closed form and of its Taylor switch.
fn exp_reference(sigma: &Vector6<f64>) -> Matrix4<f64> {
    let mut t = Matrix4::zeros();
    t.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&skew(&sigma.fixed_rows::<3>(0).into_owned()));
    t.fixed_view_mut::<3, 1>(0, 3)
        .copy_from(&sigma.fixed_rows::<3>(3));
    t.exp()
}

fn exp_matches_reference(sigma: &Vector6<f64>) -> Result<(), TestCaseError> {
    let got = exp(sigma).to_homogeneous();
    let want = exp_reference(sigma);
    let err = (got - want).norm();
    prop_assert!(err < 1e-13 * (1.0 + sigma.norm()), "{sigma:?}: {err:e}");
    Ok(())
}

fn log_inverts_exp(sigma: &Vector6<f64>) -> Result<(), TestCaseError> {
    let back = log(&exp(sigma));
    let err = (back - sigma).norm();
    prop_assert!(err < 1e-12 * (1.0 + sigma.norm()), "{sigma:?}: {err:e}");
    Ok(())
}

proptest! {
    #[test]
    fn exp_is_the_matrix_exponential_of_the_twist_at_large_angles(x in large_screw()) {
        exp_matches_reference(&x)?;
    }

    #[test]
    fn exp_is_the_matrix_exponential_of_the_twist_at_tiny_angles(x in tiny_screw()) {
        exp_matches_reference(&x)?;
    }

    #[test]
    fn exp_is_continuous_across_its_taylor_switch(
        x in screw_with_angle(TAYLOR_BELOW.log10() - 1e-3, TAYLOR_BELOW.log10() + 1e-3)
    ) {
        // Both sides of the switch, against the same reference: no jump there.
        exp_matches_reference(&x)?;
        log_inverts_exp(&x)?;
    }

    #[test]
    fn log_of_exp_is_identity_at_large_angles(x in large_screw()) {
        log_inverts_exp(&x)?;
    }

    #[test]
    fn log_of_exp_is_identity_at_tiny_angles(x in tiny_screw()) {
        log_inverts_exp(&x)?;
    }

    #[test]
    fn exp_of_log_is_identity(t in iso()) {
        // iso() draws rotation angles up to 1.5·√3 ≈ 2.6 rad < π.
        let back = exp(&log(&t));
        prop_assert!(pose_difference(&t, &back).norm() < 1e-12);
    }

    #[test]
    fn transport_composes_along_a_path(s in iso(), g in iso(), f in iso()) {
        let direct = change_frame(&s, &f);
        let composed = change_frame(&g, &f) * change_frame(&s, &g);
        prop_assert!((direct - composed).norm() < 1e-12 * (1.0 + direct.norm()));
        // The base-axes form: shift the screw from o_G to o_F.
        let x = Vector6::new(0.3, -0.2, 0.1, 0.5, 0.4, -0.6);
        let at_g = transport(&s, &g.translation.vector) * x;
        let at_f = shift(&at_g, &g.translation.vector, &f.translation.vector);
        prop_assert!((at_f - transport(&s, &f.translation.vector) * x).norm() < 1e-12);
    }

    #[test]
    fn transport_there_and_back_is_identity(s in iso(), f in iso()) {
        let round = change_frame(&s, &f) * change_frame(&f, &s);
        prop_assert!((round - Matrix6::identity()).norm() < 1e-12);
    }

    #[test]
    fn transports_add_along_a_serial_chain(
        s in iso(), sg in iso(), gf in iso(), x in screw6(), y in screw6()
    ) {
        // T_0F(ε) = T_0S exp(εx) T_SG exp(εy) T_GF: the displacement of F is the sum of
        // each joint's screw transported from its own frame, M_{F←S} x + M_{F←G} y.
        let h = 1e-6;
        let moved = |e: f64| s * exp(&(x * e)) * sg * exp(&(y * e)) * gf;
        let fd = pose_difference(&moved(-h), &moved(h)) / (2.0 * h);
        let o_f = (s * sg * gf).translation.vector;
        let exact = transport(&s, &o_f) * x + transport(&(s * sg), &o_f) * y;
        prop_assert!((fd - exact).norm() < 1e-6 * (1.0 + exact.norm()));
    }

    #[test]
    fn transport_is_the_derivative_of_a_perturbed_placement(s in iso(), rel in iso(), x in screw6()) {
        // F rigidly attached downstream of S: T_0F(ε) = T_0S exp(εx) T_SF.
        let h = 1e-6;
        let moved = |e: f64| s * exp(&(x * e)) * rel;
        let fd = pose_difference(&moved(-h), &moved(h)) / (2.0 * h);
        let exact = transport(&s, &(s * rel).translation.vector) * x;
        prop_assert!((fd - exact).norm() < 1e-6 * (1.0 + exact.norm()));
    }

    #[test]
    fn the_forward_difference_error_of_the_transport_is_its_second_order_term(
        s in iso(), rel in iso(), x in screw_with_angle(-1.0, 3f64.log10())
    ) {
        // o_F(ε) = o_S + R_0S (V(εw) εv + exp(εw) p_SF), so the forward difference
        // (o_F(h) − o_F(0))/h misses M x by h·a₂ + O(h²), a₂ = ½ R_0S (w × v + w × (w × p_SF)),
        // while the rotation part is exactly linear in ε. Steps of 1e-3 make a₂ visible far
        // above rounding: halving the step must halve the error, and the error must be
        // h·a₂. A transport wrong at first order fails both. The third-order coefficient
        // is at most ‖x‖³(1 + ‖p‖)/6 = scale/6; draws where it could rival a₂ are skipped.
        let w = x.fixed_rows::<3>(0).into_owned();
        let v = x.fixed_rows::<3>(3).into_owned();
        let p = rel.translation.vector;
        let a2 = 0.5 * (s.rotation * (w.cross(&v) + w.cross(&w.cross(&p))));
        let scale = x.norm().powi(3) * (1.0 + p.norm());
        prop_assume!(a2.norm() > 1e-2 * scale);
        let moved = |e: f64| s * exp(&(x * e)) * rel;
        let exact = transport(&s, &(s * rel).translation.vector) * x;
        let error = |h: f64| pose_difference(&moved(0.0), &moved(h)) / h - exact;
        let (e1, e2) = (error(1e-3), error(5e-4));
        let position = |e: &Vector6<f64>| e.fixed_rows::<3>(3).into_owned();
        let rotation = |e: &Vector6<f64>| e.fixed_rows::<3>(0).norm();
        prop_assert!(rotation(&e1) < 1e-9, "rotation error {:e}", rotation(&e1));
        let ratio = position(&e1).norm() / position(&e2).norm();
        prop_assert!((ratio - 2.0).abs() < 0.05, "error ratio {ratio}");
        // The leading term itself: |e(h) − h a₂| ≤ h²·scale/6 (+ rounding).
        prop_assert!((position(&e1) - 1e-3 * a2).norm() < 1e-6 * scale,
            "{:e} vs h·a₂ = {:e}", position(&e1).norm(), 1e-3 * a2.norm());
    }

    #[test]
    fn weld_residual_is_zero_when_coincident_and_its_jacobian_is_exact(a in iso(), x in screw6(), y in screw6()) {
        prop_assert!(pose_difference(&a, &a).norm() < 1e-15);
        // Displace b by x and a by y (base axes at the common origin): the
        // residual pose_difference(a, b) changes by x − y to first order.
        let o = a.translation.vector;
        let base_move = |v: &Vector6<f64>, e: f64| {
            let w = v.fixed_rows::<3>(0) * e;
            let p = v.fixed_rows::<3>(3) * e;
            let r = UnitQuaternion::from_scaled_axis(w.into_owned());
            Isometry3::from_parts(Translation3::from(o + p + r * (-o)), r) * a
        };
        let h = 1e-6;
        let fd = (pose_difference(&base_move(&y, h), &base_move(&x, h))
            - pose_difference(&base_move(&y, -h), &base_move(&x, -h)))
            / (2.0 * h);
        prop_assert!((fd - (x - y)).norm() < 1e-6);
    }
}
