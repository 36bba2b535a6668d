//! The cantilever beam model against closed forms and an independent
//! composition: two half beams in series equal the whole beam.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Matrix3, Matrix6, Vector6};
use paratol::model::beam::{cantilever_compliance, cantilever_stiffness, peak_von_mises};
use paratol::model::{Beam, Section};

const L: f64 = 0.7;
const R: f64 = 0.012;
const E: f64 = 6e10;
const NU: f64 = 0.3;

struct Case {
    ea: f64,
    ei: f64,
    gj: f64,
    a: f64,
    i: f64,
}

fn case_data() -> Case {
    let a = PI * R * R;
    let i = PI * R.powi(4) / 4.0;
    let g = E / (2.0 * (1.0 + NU));
    Case {
        ea: E * a,
        ei: E * i,
        gj: g * 2.0 * i,
        a,
        i,
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Tip screw [θ; δ] under the unit tip wrench number `k` ([mx my mz fx fy fz]).
fn response(k: usize) -> Vector6<f64> {
    cantilever_compliance(L, R, E, NU) * Vector6::from_fn(|i, _| f64::from(u8::from(i == k)))
}

#[test]
fn unit_loads_give_the_closed_form_deflections() {
    let c = case_data();
    let tol = 1e-12;
    // Tip force +y: δy = L³/(3EI), θz = +L²/(2EI).
    let s = response(4);
    assert!(rel(s[4], L.powi(3) / (3.0 * c.ei)) < tol);
    assert!(rel(s[2], L * L / (2.0 * c.ei)) < tol);
    // Tip force +z: δz = L³/(3EI), θy = −L²/(2EI).
    let s = response(5);
    assert!(rel(s[5], L.powi(3) / (3.0 * c.ei)) < tol);
    assert!(rel(s[1], -L * L / (2.0 * c.ei)) < tol);
    // Tip moments about y and z: θ = L/(EI).
    assert!(rel(response(1)[1], L / c.ei) < tol);
    assert!(rel(response(2)[2], L / c.ei) < tol);
    // Axial force and torsion.
    assert!(rel(response(3)[3], L / c.ea) < tol);
    assert!(rel(response(0)[0], L / c.gj) < tol);
}

#[test]
fn stiffness_is_the_inverse_of_compliance() {
    let k = cantilever_stiffness(L, R, E, NU);
    let c = cantilever_compliance(L, R, E, NU);
    let err = (k * c - Matrix6::identity()).amax();
    assert!(err < 1e-12, "{err}");
    assert!((c - c.transpose()).amax() == 0.0);
}

/// Rigid transport of a screw from a frame at `d` before the tip to the tip
/// (same axes): θ unchanged, δ += θ × d, i.e. M = [[I, 0], [−[d]×, I]].
fn transport(d: nalgebra::Vector3<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::identity();
    let cross = Matrix3::new(0.0, -d.z, d.y, d.z, 0.0, -d.x, -d.y, d.x, 0.0);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-cross));
    m
}

#[test]
fn two_half_beams_in_series_equal_the_whole_beam() {
    // Segment 1 (root half) has its tip at L/2: its deflection is carried
    // rigidly by segment 2 to the beam tip, d = (L/2) x. Segment 2 ends at the tip.
    // A tip wrench w at the beam tip is, at the segment-1 tip, Mᵀ w; so
    // C = M C₁ Mᵀ + C₂.
    let half = cantilever_compliance(L / 2.0, R, E, NU);
    let m1 = transport(nalgebra::Vector3::new(L / 2.0, 0.0, 0.0));
    let series = m1 * half * m1.transpose() + half;
    let whole = cantilever_compliance(L, R, E, NU);
    for i in 0..6 {
        for j in 0..6 {
            let scale = (whole[(i, i)] * whole[(j, j)]).sqrt();
            assert!(
                (series[(i, j)] - whole[(i, j)]).abs() <= 1e-12 * scale,
                "({i},{j}): {} vs {}",
                series[(i, j)],
                whole[(i, j)]
            );
        }
    }
}

fn beam() -> Beam {
    Beam {
        to: 0,
        length: L,
        tip: Isometry3::identity(),
        stiffness: cantilever_stiffness(L, R, E, NU),
        section: Some(Section {
            radius: R,
            young: E,
            poisson: NU,
        }),
    }
}

#[test]
fn von_mises_matches_hand_formulas() {
    let c = case_data();
    let b = beam();
    let c_tip = cantilever_compliance(L, R, E, NU);
    // Pure axial force F: σ = F / A.
    let f = 1000.0;
    let de = c_tip * Vector6::new(0.0, 0.0, 0.0, f, 0.0, 0.0);
    assert!(rel(peak_von_mises(&b, &de), f / c.a) < 1e-9);
    // Tip force F along z: the root moment F L gives σ = F L r / I.
    let de = c_tip * Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, f);
    assert!(rel(peak_von_mises(&b, &de), f * L * R / c.i) < 1e-9);
    // Pure torque T: τ = T r / J, von Mises √3 τ.
    let t = 50.0;
    let de = c_tip * Vector6::new(t, 0.0, 0.0, 0.0, 0.0, 0.0);
    assert!(rel(peak_von_mises(&b, &de), 3f64.sqrt() * t * R / (2.0 * c.i)) < 1e-9);
    // A tip moment and an opposing force can cancel at the root, not at the tip.
    let (m, fy) = (30.0, 30.0 / L);
    let de = c_tip * Vector6::new(0.0, 0.0, -m, 0.0, fy, 0.0);
    assert!(rel(peak_von_mises(&b, &de), m * R / c.i) < 1e-9);
}
