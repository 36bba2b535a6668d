//! Small-displacement screws (rotation first, σ = [δθ; δp]) and their transport.

use nalgebra::{Isometry3, Matrix3, Matrix6, Translation3, UnitQuaternion, Vector3, Vector6};

/// The cross-product matrix: `skew(a) * b = a × b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// M_{F←S}: 6 × 6, maps a screw expressed in frame S (S axes, at o_S) to the
/// displacement it gives frame F (base axes, at o_F):
/// `[[R_0S, 0], [−[o_F − o_S]× R_0S, R_0S]]` (docs/design.md §2, the paper's Eqs. 13–15).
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

/// Below this rotation angle (rad) [`exp`] and [`log`] use Taylor series: their closed
/// forms lose digits to cancellation as θ → 0 ((θ − sin θ)/θ³ has relative error
/// ~ε/θ², 1e-7 at θ = 1e-4). At 1e-2 the closed forms still hold 11 digits of the
/// coefficients and the dropped Taylor terms are below 1e-17.
const TAYLOR_BELOW: f64 = 1e-2;

/// The SE(3) exponential of a screw expressed in the frame it acts in:
/// rotation exp(\[δθ\]×), translation V(δθ)·δp, V = I + b\[θ\]× + c\[θ\]×²,
/// b = (1 − cos θ)/θ², c = (θ − sin θ)/θ³.
pub fn exp(sigma: &Vector6<f64>) -> Isometry3<f64> {
    let w = sigma.fixed_rows::<3>(0).into_owned();
    let v = sigma.fixed_rows::<3>(3).into_owned();
    let th = w.norm();
    let k = skew(&w);
    let t2 = th * th;
    let (b, c) = if th < TAYLOR_BELOW {
        (
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
            1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0,
        )
    } else {
        // 1 − cos θ = 2 sin²(θ/2) without cancellation.
        let s = (0.5 * th).sin();
        (2.0 * s * s / t2, (th - th.sin()) / (t2 * th))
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

/// The SE(3) logarithm, the inverse of [`exp`] for rotations of angle < π: the screw
/// σ = [θ; V(θ)⁻¹ p] (rotation first, in the frame it acts in) with exp(σ) = `t`.
/// V⁻¹ = I − ½\[θ\]× + d\[θ\]×², d = (1 − (θ/2) cot(θ/2))/θ², by its Taylor series
/// 1/12 + θ²/720 + θ⁴/30240 below the same angle as [`exp`].
pub fn log(t: &Isometry3<f64>) -> Vector6<f64> {
    let w = t.rotation.scaled_axis();
    let th = w.norm();
    let k = skew(&w);
    let t2 = th * th;
    let d = if th < TAYLOR_BELOW {
        1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
    } else {
        let half = 0.5 * th;
        (1.0 - half / half.tan()) / t2
    };
    let vinv = Matrix3::identity() - 0.5 * k + d * k * k;
    let v = vinv * t.translation.vector;
    Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z)
}

#[cfg(test)]
mod tests;
