//! Euler–Bernoulli cantilever of circular section (the paper's VJM link
//! flexibility), clamped at its root, loaded at its tip. Everything is in the
//! tip frame: origin at the tip, x along the beam (root → tip), rotation first:
//! a tip wrench [m; f] gives a tip screw [θ; δ].
//!
//! A = πr², I = πr⁴/4, J = πr⁴/2, G = E / (2(1 + ν)).

use std::f64::consts::PI;

use nalgebra::{Matrix6, Vector3, Vector6};

use super::Beam;

/// Section constants (A, I, J) of a full circle of radius `r`.
fn section(radius: f64) -> (f64, f64, f64) {
    let a = PI * radius * radius;
    let i = PI * radius.powi(4) / 4.0;
    (a, i, 2.0 * i)
}

/// 6 × 6 tip compliance in the tip frame (wrench [m; f] → screw [θ; δ]):
/// axial L/(EA), torsion L/(GJ), bending L³/(3EI) under a tip force and
/// L/(EI) under a tip moment, coupling L²/(2EI) with the geometric sign
/// (force +y turns the tip by +θz, force +z by −θy). Symmetric.
pub fn cantilever_compliance(length: f64, radius: f64, young: f64, poisson: f64) -> Matrix6<f64> {
    let (a, i, j) = section(radius);
    let g = young / (2.0 * (1.0 + poisson));
    let l = length;
    let ei = young * i;
    let mut c = Matrix6::zeros();
    c[(0, 0)] = l / (g * j);
    c[(1, 1)] = l / ei;
    c[(2, 2)] = l / ei;
    c[(3, 3)] = l / (young * a);
    c[(4, 4)] = l.powi(3) / (3.0 * ei);
    c[(5, 5)] = l.powi(3) / (3.0 * ei);
    let k = l * l / (2.0 * ei);
    // θz from f_y (and δy from m_z); θy from f_z (and δz from m_y) with a minus.
    c[(2, 4)] = k;
    c[(4, 2)] = k;
    c[(1, 5)] = -k;
    c[(5, 1)] = -k;
    c
}

/// 6 × 6 tip stiffness in the tip frame (screw [θ; δ] → wrench [m; f]), the
/// inverse of [`cantilever_compliance`], written in closed form:
/// GJ/L, EA/L, and per bending plane [[4EI/L, ∓6EI/L²], [∓6EI/L², 12EI/L³]].
pub fn cantilever_stiffness(length: f64, radius: f64, young: f64, poisson: f64) -> Matrix6<f64> {
    let (a, i, j) = section(radius);
    let g = young / (2.0 * (1.0 + poisson));
    let l = length;
    let ei = young * i;
    let mut k = Matrix6::zeros();
    k[(0, 0)] = g * j / l;
    k[(1, 1)] = 4.0 * ei / l;
    k[(2, 2)] = 4.0 * ei / l;
    k[(3, 3)] = young * a / l;
    k[(4, 4)] = 12.0 * ei / l.powi(3);
    k[(5, 5)] = 12.0 * ei / l.powi(3);
    let c = 6.0 * ei / (l * l);
    k[(2, 4)] = -c;
    k[(4, 2)] = -c;
    k[(1, 5)] = c;
    k[(5, 1)] = c;
    k
}

/// Peak von Mises stress (Pa) along a beam whose tip is displaced by the
/// screw `deflection` (tip frame, [θ; δ]).
///
/// The tip wrench is w = K δe = [m; f]. At abscissa s from the root the
/// section carries M(s) = m + (L − s) x̂ × f and the force f, so the normal
/// force N = f_x and the torque T = m_x are constant and the bending moment
/// M_b = (M_y, M_z) is affine in s: its norm peaks at the root or the tip.
/// At each end σ = |N|/A + |M_b| r / I, τ = |T| r / J, and the stress is
/// √(σ² + 3τ²). Transverse shear (f_y, f_z over the area) is neglected, as
/// in slender-beam theory. NaN when the beam has no section (explicit stiffness).
pub fn peak_von_mises(beam: &Beam, deflection: &Vector6<f64>) -> f64 {
    let Some(sec) = beam.section else {
        return f64::NAN;
    };
    let (a, i, j) = section(sec.radius);
    let r = sec.radius;
    let w = beam.stiffness * deflection;
    let m = Vector3::new(w[0], w[1], w[2]);
    let f = Vector3::new(w[3], w[4], w[5]);
    let tau = m.x.abs() * r / j;
    // `arm` = L − s: the distance from the section to the tip.
    let at = |arm: f64| {
        let mb = m + Vector3::x().cross(&f) * arm;
        let sigma = f.x.abs() / a + mb.y.hypot(mb.z) * r / i;
        (sigma * sigma + 3.0 * tau * tau).sqrt()
    };
    at(beam.length).max(at(0.0))
}
