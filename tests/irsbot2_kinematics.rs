//! IRSbot-2 kinematics against the closed form of docs/irsbot2_geometry.md §3 (each leg
//! is a planar RR dyad: crank L1 about B_i, projected distal link L2' to the
//! effective point C_i), and its mobility: 2 translations (x0, z0), none locked.

use std::f64::consts::PI;
use std::path::Path;

use nalgebra::{DMatrix, DVector, Vector3};

use paratol::kin::jacobian::{closure_jacobian, platform_jacobian};
use paratol::kin::mobility::rank_and_null;
use paratol::kin::{forward_kinematics, mobility, Data, Prescribed};
use paratol::model::{load, JointRole, Model, PlatformCoord};
use paratol::sweep::{assemble_at, assemble_grid, Grid};

/// Angle tolerance of the closed-form comparison (rad).
const Q_TOL: f64 = 1e-9;

// irsbot2.md §1 parameters (mm): base offset b, fixed side d, U offsets [f g e],
// platform offsets [p a 0], crank L1, distal L2, and the angle α of the fixed side.
const B: f64 = 83.0;
const D: f64 = 106.0;
const F: f64 = 80.0;
const G: f64 = 166.0;
const E: f64 = 3.342;
const P: f64 = 50.0;
const A: f64 = 50.0;
const L1: f64 = 321.0;
const L2: f64 = 452.0;
const ALPHA: f64 = PI / 6.0;

/// Leg side sign s_i and working-mode sign m_i ("elbows outward").
const LEGS: [(f64, f64); 2] = [(-1.0, -1.0), (1.0, 1.0)];

/// Closed-form actuator angles (rad) at the platform position (x, z) in mm.
fn closed_form(x: f64, z: f64) -> [f64; 2] {
    let l2p = (L2 * L2 - (G - A) * (G - A)).sqrt();
    LEGS.map(|(s, m)| {
        let (dx, dz) = (x + s * (F + P - B), z - E);
        let r = dx.hypot(dz);
        let k = (L1 * L1 + r * r - l2p * l2p) / (2.0 * L1 * r);
        assert!(k.abs() <= 1.0, "({x}, {z}) mm is out of reach (K = {k})");
        dz.atan2(dx) + m * k.acos()
    })
}

/// Difference of two angles, wrapped to (−π, π].
fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0 * PI);
    if d > PI {
        d - 2.0 * PI
    } else {
        d
    }
}

fn case_data() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/irsbot2.yaml");
    load(&path, None).expect("tolerances/irsbot2.yaml loads")
}

fn q_of(model: &Model, q: &DVector<f64>, joint: &str) -> f64 {
    let j = model
        .tree
        .joint_index(joint)
        .unwrap_or_else(|| panic!("no joint {joint}"));
    q[model.tree.joints[j].q_index.expect("a moving joint")]
}

fn actuators(model: &Model, q: &DVector<f64>) -> [f64; 2] {
    [q_of(model, q, "leg1_q1"), q_of(model, q, "leg2_q1")]
}

fn origin(model: &Model, data: &Data, link: &str) -> Vector3<f64> {
    let l = model
        .tree
        .link_index(link)
        .unwrap_or_else(|| panic!("no link {link}"));
    data.t_0_link[l].translation.vector
}

/// The four check poses of irsbot2.md §3 (mm) and their printed angles (degrees, 4 decimals).
const CHECKS: [([f64; 2], [f64; 2]); 4] = [
    ([0.0, -500.0], [-154.2111, -25.7889]),
    ([0.0, -450.0], [-161.7243, -18.2757]),
    ([-400.0, -550.0], [-152.6233, -87.0214]),
    ([400.0, -450.0], [-101.0278, -6.3761]),
];

#[test]
fn closed_form_reproduces_the_printed_check_values() {
    for ([x, z], deg) in CHECKS {
        let q = closed_form(x, z);
        for i in 0..2 {
            let d = q[i].to_degrees() - deg[i];
            assert!(
                d.abs() <= 0.5e-4,
                "leg {} at ({x}, {z}): {}° vs {}°",
                i + 1,
                q[i].to_degrees(),
                deg[i]
            );
        }
    }
}

#[test]
fn assembled_check_poses_match_the_closed_form() {
    let model = case_data();
    let mut data = Data::new(&model);
    for ([x, z], deg) in CHECKS {
        let target = [
            Prescribed::Platform(PlatformCoord::X, x / 1e3),
            Prescribed::Platform(PlatformCoord::Z, z / 1e3),
        ];
        let a = assemble_at(&model, &mut data, &target);
        assert!(
            a.converged && a.residual_m <= 1e-10 && a.residual_rad <= 1e-10,
            "({x}, {z}): {a:?}"
        );
        let (q, cf) = (actuators(&model, &a.q), closed_form(x, z));
        for i in 0..2 {
            let d = angle_diff(q[i], cf[i]);
            assert!(
                d.abs() <= Q_TOL,
                "leg {} at ({x}, {z}) mm: {} vs closed form {} rad",
                i + 1,
                q[i],
                cf[i]
            );
            let d = angle_diff(q[i], deg[i].to_radians()).to_degrees();
            assert!(
                d.abs() <= 0.5e-4,
                "leg {} at ({x}, {z}): {}° vs printed {}°",
                i + 1,
                q[i].to_degrees(),
                deg[i]
            );
        }
        // Points of irsbot2.md §2.2 from their definitions: the elbow E = B + L1 (cos q, 0, sin q),
        // the elbow U centres U_e,σ = E + (−s f, σ g, e), the platform U centres
        // U_p,σ = P + (s p, σ a, 0), the crank copy E' = E + d w (w = (s cos α, 0, sin α)).
        forward_kinematics(&model, &mut data, &a.q);
        for (i, (s, _)) in LEGS.iter().enumerate() {
            let leg = i + 1;
            let b = Vector3::new(s * B, 0.0, 0.0);
            let e = b + L1 * Vector3::new(q[i].cos(), 0.0, q[i].sin());
            let w = Vector3::new(s * ALPHA.cos(), 0.0, ALPHA.sin());
            let expected = [
                (format!("leg{leg}_crank"), b),
                (format!("leg{leg}_elbow"), e),
                (format!("leg{leg}_elbow_copy"), e + D * w),
                (
                    format!("leg{leg}_elbow_u_1"),
                    e + Vector3::new(-s * F, G, E),
                ),
                (
                    format!("leg{leg}_elbow_u_2"),
                    e + Vector3::new(-s * F, -G, E),
                ),
                (format!("leg{leg}_cross_p1"), Vector3::new(x + s * P, A, z)),
                (format!("leg{leg}_cross_p2"), Vector3::new(x + s * P, -A, z)),
            ];
            for (link, at) in expected {
                let got = origin(&model, &data, &link) * 1e3;
                assert!(
                    (got - at).norm() <= 1e-8,
                    "{link} at ({x}, {z}): {got:?} vs {at:?} mm"
                );
            }
        }
    }
}

#[test]
fn every_grid_pose_matches_the_closed_form() {
    let model = case_data();
    let grid = Grid::new(&model).expect("the grid fits");
    assert_eq!(grid.poses.len(), 33 * 17, "the default grid is x 33 × z 17");
    let assemblies = assemble_grid(&model, &grid);
    let mut worst: f64 = 0.0;
    for (pose, a) in grid.poses.iter().zip(&assemblies) {
        let (x, z) = (pose.coords[0] * 1e3, pose.coords[1] * 1e3);
        let a = a
            .as_ref()
            .unwrap_or_else(|| panic!("({x}, {z}) mm was never tried"));
        assert!(
            a.converged && a.residual_m <= 1e-10 && a.residual_rad <= 1e-10,
            "({x}, {z}) mm: {a:?}"
        );
        let (q, cf) = (actuators(&model, &a.q), closed_form(x, z));
        for i in 0..2 {
            let d = angle_diff(q[i], cf[i]);
            worst = worst.max(d.abs());
            assert!(
                d.abs() <= Q_TOL,
                "leg {} at ({x}, {z}) mm: {} vs closed form {} rad",
                i + 1,
                q[i],
                cf[i]
            );
        }
    }
    eprintln!("largest |q − closed form| over the grid: {worst:e} rad");
}

/// Joint-selection rows (one per joint) appended below `rows`.
fn with_held(model: &Model, rows: &DMatrix<f64>, held: &[usize]) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(rows.nrows() + held.len(), rows.ncols());
    m.rows_mut(0, rows.nrows()).copy_from(rows);
    for (k, &j) in held.iter().enumerate() {
        m[(
            rows.nrows() + k,
            model.tree.joints[j].q_index.expect("moving"),
        )] = 1.0;
    }
    m
}

/// At the pose `data` holds: the platform twist space with the actuators free is
/// exactly {x0, z0 translations}; with them locked, and with the compliant joints
/// also held, nothing moves.
fn check_twist_space(model: &Model, data: &Data, at: &str) {
    let mob = mobility(model, data);
    assert_eq!(mob.dof, 2, "{at}: {mob:?}");
    assert_eq!(mob.mobility, Some(2), "{at}: {mob:?}");
    assert_eq!(mob.locked_mobility, Some(0), "{at}: {mob:?}");
    assert_eq!(mob.redundant_rows, 8, "{at}: {mob:?}");
    assert_eq!(mob.idle_dof, Some(0), "{at}: {mob:?}");
    assert!(mob.idle_joints.is_empty(), "{at}: {mob:?}");

    let jc = closure_jacobian(model, data);
    let (_, null) = rank_and_null(&jc);
    assert_eq!(null.ncols(), 2, "{at}");
    let jp = platform_jacobian(model, data, model.platform.as_ref().expect("platform"));
    let twists = &jp * &null; // 6 × 2: rotation first, base axes at the platform origin
    let scale = twists.norm();
    for (row, name) in [(0, "RX"), (1, "RY"), (2, "RZ"), (4, "TY")] {
        let v = twists.row(row).norm();
        assert!(
            v <= 1e-9 * scale,
            "{at}: the platform moves along {name} ({v:e} of {scale:e})"
        );
    }
    let xz = DMatrix::from_fn(2, 2, |r, c| twists[(if r == 0 { 3 } else { 5 }, c)]);
    let s = xz.singular_values();
    assert!(
        s.min() >= 1e-3 * s.max(),
        "{at}: x and z are not both reachable, singular values {s}"
    );

    let actuated = model.actuated();
    let (_, locked) = rank_and_null(&with_held(model, &jc, &actuated));
    assert!(
        locked.ncols() == 0 || (&jp * &locked).norm() <= 1e-9,
        "{at}: the locked platform moves"
    );
    let mut held = actuated.clone();
    held.extend(model.joints_with(JointRole::Compliant));
    let (_, rigid) = rank_and_null(&with_held(model, &jc, &held));
    assert_eq!(
        rigid.ncols(),
        0,
        "{at}: joint motions remain with actuators and flexures held"
    );
}

#[test]
fn mobility_at_the_check_poses_and_over_the_grid() {
    let model = case_data();
    let mut data = Data::new(&model);
    for ([x, z], _) in CHECKS {
        let target = [
            Prescribed::Platform(PlatformCoord::X, x / 1e3),
            Prescribed::Platform(PlatformCoord::Z, z / 1e3),
        ];
        let a = assemble_at(&model, &mut data, &target);
        assert!(a.converged, "({x}, {z}): {a:?}");
        forward_kinematics(&model, &mut data, &a.q);
        check_twist_space(&model, &data, &format!("({x}, {z}) mm"));
    }
    let grid = Grid::new(&model).expect("the grid fits");
    for (pose, a) in grid.poses.iter().zip(assemble_grid(&model, &grid)) {
        let at = format!("({}, {}) mm", pose.coords[0] * 1e3, pose.coords[1] * 1e3);
        let a = a.unwrap_or_else(|| panic!("{at} was never tried"));
        assert!(a.converged, "{at}: {a:?}");
        forward_kinematics(&model, &mut data, &a.q);
        check_twist_space(&model, &data, &at);
    }
}
