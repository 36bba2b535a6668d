//! Small-displacement screws (rotation first, σ = [δθ; δp]) and their transport.

use nalgebra::{Isometry3, Matrix3, Matrix6, Translation3, UnitQuaternion, Vector3, Vector6};

/// The cross-product matrix: `skew(a) * b = a × b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// M_{F←S}: 6 × 6, maps a screw expressed in frame S (S axes, at o_S) to the
/// displacement it gives frame F (base axes, at o_F):
/// `[[R_0S, 0], [−[o_F − o_S]× R_0S, R_0S]]` (DESIGN §2, the paper's Eqs. 13–15).
pub fn transport(t_0_s: &Isometry3<f64>, o_f: &Vector3<f64>) -> Matrix6<f64> {
    let r = t_0_s.rotation.to_rotation_matrix().into_inner();
    let d = o_f - t_0_s.translation.vector;
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-skew(&d) * r));
    m
}

/// Moves a screw given in base axes at point `from` to base axes at point `to`
/// (rigid transport, no rotation): δp_to = δp_from + δθ × (to − from).
pub fn shift(sigma: &Vector6<f64>, from: &Vector3<f64>, to: &Vector3<f64>) -> Vector6<f64> {
    let w = sigma.fixed_rows::<3>(0).into_owned();
    let v = sigma.fixed_rows::<3>(3).into_owned() + w.cross(&(to - from));
    Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z)
}

/// The SE(3) exponential of a screw expressed in the frame it acts in:
/// rotation exp([δθ]×), translation V(δθ)·δp.
pub fn exp(sigma: &Vector6<f64>) -> Isometry3<f64> {
    let w = sigma.fixed_rows::<3>(0).into_owned();
    let v = sigma.fixed_rows::<3>(3).into_owned();
    let th = w.norm();
    let k = skew(&w);
    let (b, c) = if th < 1e-6 {
        (0.5 - th * th / 24.0, 1.0 / 6.0 - th * th / 120.0)
    } else {
        (
            (1.0 - th.cos()) / (th * th),
            (th - th.sin()) / (th * th * th),
        )
    };
    let vmat = Matrix3::identity() + b * k + c * k * k;
    Isometry3::from_parts(
        Translation3::from(vmat * v),
        UnitQuaternion::from_scaled_axis(w),
    )
}

/// The displacement of frame `b` relative to frame `a`, in base axes at o_a:
/// `[rotation vector of R_0a⁻¹R_0b in base axes; o_b − o_a]`. Zero when they coincide.
pub fn pose_difference(t_0_a: &Isometry3<f64>, t_0_b: &Isometry3<f64>) -> Vector6<f64> {
    let rel = t_0_a.rotation.inverse() * t_0_b.rotation;
    let w = t_0_a.rotation * rel.scaled_axis();
    let p = t_0_b.translation.vector - t_0_a.translation.vector;
    Vector6::new(w.x, w.y, w.z, p.x, p.y, p.z)
}

/// Block-diagonal [[R, 0], [0, R]]: re-expresses a screw in rotated axes at the same point.
pub fn rotate6(r: &Matrix3<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
    m
}

/// X_{F←S}: 6 × 6, re-expresses a screw given in frame S (S axes, at o_S) in
/// frame F (F axes, at o_F): `rotate6(R_0F)ᵀ · transport(T_0S, o_F)`.
pub fn change_frame(t_0_s: &Isometry3<f64>, t_0_f: &Isometry3<f64>) -> Matrix6<f64> {
    let r_0f = t_0_f.rotation.to_rotation_matrix().into_inner();
    rotate6(&r_0f).transpose() * transport(t_0_s, &t_0_f.translation.vector)
}

#[cfg(test)]
mod tests {
    use super::*;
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

    proptest! {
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
        fn transport_is_the_derivative_of_a_perturbed_placement(s in iso(), rel in iso(), x in screw6()) {
            // F rigidly attached downstream of S: T_0F(ε) = T_0S exp(εx) T_SF.
            let h = 1e-6;
            let moved = |e: f64| s * exp(&(x * e)) * rel;
            let fd = pose_difference(&moved(-h), &moved(h)) / (2.0 * h);
            let exact = transport(&s, &(s * rel).translation.vector) * x;
            prop_assert!((fd - exact).norm() < 1e-6 * (1.0 + exact.norm()));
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

        #[test]
        fn exp_of_small_rotation_screws_matches_its_first_order(x in screw6()) {
            let h = 1e-7;
            let t = exp(&(x * h));
            let first = Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0) + x * h;
            let got = pose_difference(&Isometry3::identity(), &t);
            prop_assert!((got - first).norm() < 1e-12);
        }
    }
}
