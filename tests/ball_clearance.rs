//! Ball clearance (docs/tolerance-file.md, `clearance`): `{ball: c}` is the set ‖t‖ ≤ c of
//! the joint's translations, the same in every frame. On the 6-UPS hexapod
//! (tests/fixtures/hexapod_ups.*) with a ball of c = 5 µm at both ends of legs 2..6 (the
//! universal joint's centre and the point closure at the platform), axial play 2c on leg 1
//! (whose top is no sphere, see below) and nothing else, each leg is a two-force member whose length error is u·(t_top − t_bottom),
//! anywhere in [−2c, 2c]: the maximum pose error is the maximum of ‖J δL‖ over the box
//! |δL_k| ≤ 2c, J = d(platform)/d(leg lengths) of the nonlinear model (central differences,
//! loops closed), attained at a vertex. And the bound does not move when the frames the
//! balls are written in are turned by random rotations; the cylinder
//! `{radial_translation: c, axial_translation: c}` does.

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector, Vector3};

use paratol::kin::assemble::rpy;
use paratol::kin::{assemble, AssemblyOptions, Data, Prescribed};
use paratol::model::rng::SplitMix64;
use paratol::model::{load_from_str, Model};
use paratol::problem::SourceSet;
use paratol::sweep::{assemble_grid, sweep, Grid, PoseSettings};

const C: f64 = 5e-6;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// The hexapod's tolerance file with `set` (a clearance in flow YAML) at both ends of every
/// leg instead of the actuator play; the point closures' cut frames turned by `rpy[k]`.
fn hexapod(set: &str, rpy: &[[f64; 3]; 5]) -> Model {
    let base = std::fs::read_to_string(fixture("hexapod_ups.yaml")).expect("fixture");
    let mut text = String::new();
    let mut k = 0;
    for line in base.lines() {
        if line.starts_with("joints:") {
            break;
        }
        if line.contains("type: point") {
            let [r, p, y] = rpy[k];
            k += 1;
            let with = line.replace(
                "]}}",
                &format!("], rpy: [{r}, {p}, {y}]}}, clearance: {set}}}"),
            );
            text.push_str(&with);
        } else {
            text.push_str(line);
        }
        text.push('\n');
    }
    assert_eq!(k, 5, "five point closures");
    // Leg 1 carries the platform through s1_x, s1_y at P_1 and s1_z about the platform's
    // own z axis: not a sphere at P_1, so not a two-force member. Its length error is
    // given directly: axial play 2c on its slide.
    text.push_str(&format!(
        "joints:\n  leg1_p: {{clearance: {{axial_translation: {}}}}}\n",
        2.0 * C
    ));
    for k in 2..=6 {
        text.push_str(&format!("  leg{k}_u2: {{clearance: {set}}}\n"));
    }
    text.push_str(
        "workspace:\n  prescribe: {x: 0 mm, y: 0 mm, z: 400 mm, roll: 0 rad, pitch: 0 rad, yaw: 0 rad}\n\
         branch_and_bound: {orientation_gap: 1e-8 rad, position_gap: 0.01 um}\n",
    );
    let path = fixture("hexapod_ups_ball.yaml");
    let urdf_path = fixture("hexapod_ups.urdf");
    let urdf = std::fs::read_to_string(&urdf_path).expect("fixture");
    load_from_str(&text, &path, Some((&urdf, &urdf_path))).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// (orientation [lb, ub], position [lb, ub]) at the one pose.
fn bounds(model: &Model) -> ((f64, f64), (f64, f64)) {
    let result = sweep(model, &PoseSettings::new(SourceSet::All), 1, &|| {}).expect("sweep");
    let a = result.records[0].analysis.as_ref().expect("reachable");
    assert!(a.orientation.status.is_certified() && a.position.status.is_certified());
    (
        (a.orientation.lb, a.orientation.ub),
        (a.position.lb, a.position.ub),
    )
}

/// d(rpy, position)/d(leg length) with the loops closed (6 × 6), central differences.
fn leg_jacobian(model: &Model) -> DMatrix<f64> {
    let grid = Grid::new(model).expect("grid");
    let q = assemble_grid(model, &grid)[0]
        .as_ref()
        .expect("assembled")
        .q
        .clone();
    let legs = model.actuated();
    let at = |j: usize, dv: f64| -> (Vector3<f64>, Vector3<f64>) {
        let held: Vec<Prescribed> = legs
            .iter()
            .map(|&k| {
                let v = q[model.tree.joints[k].q_index.expect("moves")];
                Prescribed::Joint(k, if k == j { v + dv } else { v })
            })
            .collect();
        let mut data = Data::new(model);
        let opts = AssemblyOptions {
            tolerance: 1e-13,
            ..AssemblyOptions::default()
        };
        assert!(assemble(model, &mut data, &q, &held, &opts).converged);
        let t = data.frame(model.platform.as_ref().expect("platform"));
        (rpy(&t.rotation), t.translation.vector)
    };
    let h = 1e-6;
    let mut jac = DMatrix::zeros(6, legs.len());
    for (i, &j) in legs.iter().enumerate() {
        let ((rp, pp), (rm, pm)) = (at(j, h), at(j, -h));
        for k in 0..3 {
            jac[(k, i)] = (rp[k] - rm[k]) / (2.0 * h);
            jac[(3 + k, i)] = (pp[k] - pm[k]) / (2.0 * h);
        }
    }
    jac
}

fn vertex_max(rows: &DMatrix<f64>, half_width: f64) -> f64 {
    (0..1usize << rows.ncols())
        .map(|bits| {
            let d = DVector::from_fn(rows.ncols(), |i, _| {
                if bits >> i & 1 == 1 {
                    half_width
                } else {
                    -half_width
                }
            });
            (rows * d).norm()
        })
        .fold(0.0, f64::max)
}

fn contains(what: &str, (lb, ub): (f64, f64), expected: f64, gap: f64) {
    let slack = gap + 1e-7 * expected;
    assert!(
        lb <= expected + slack && ub >= expected - slack,
        "{what}: [{lb}, {ub}] misses {expected}"
    );
}

fn random_rotations(seed: u64) -> [[f64; 3]; 5] {
    let mut rng = SplitMix64::new(seed);
    let mut angle = || (rng.next_f64() * 2.0 - 1.0) * std::f64::consts::PI;
    std::array::from_fn(|_| [angle(), angle() / 2.0, angle()])
}

#[test]
fn hexapod_balls_are_two_force_member_legs_whatever_the_frame() {
    let ball = format!("{{ball: {C}}}");
    let model = hexapod(&ball, &[[0.0; 3]; 5]);
    let (orientation, position) = bounds(&model);
    // The closed form: each leg's length error in [−2c, 2c], through the nonlinear model.
    let jac = leg_jacobian(&model);
    let expected_p = vertex_max(&jac.rows(3, 3).into_owned(), 2.0 * C);
    let expected_o = vertex_max(&jac.rows(0, 3).into_owned(), 2.0 * C);
    assert!(expected_p > 100.0 * model.gaps.position, "{expected_p}");
    contains("position", position, expected_p, model.gaps.position);
    contains(
        "orientation",
        orientation,
        expected_o,
        model.gaps.orientation,
    );
    // Turned cut frames: the same set, the same bounds (to the gaps).
    for seed in [1, 2, 3] {
        let turned = hexapod(&ball, &random_rotations(seed));
        let (o, p) = bounds(&turned);
        contains("turned position", p, expected_p, model.gaps.position);
        contains("turned orientation", o, expected_o, model.gaps.orientation);
    }
}

#[test]
fn a_cylinder_depends_on_the_frame_a_ball_does_not() {
    let cylinder = format!("{{radial_translation: {C}, axial_translation: {C}}}");
    let (_, straight) = bounds(&hexapod(&cylinder, &[[0.0; 3]; 5]));
    let (_, turned) = bounds(&hexapod(&cylinder, &random_rotations(1)));
    assert!(
        (straight.1 - turned.1).abs() > 1e-3 * straight.1,
        "the cylinder's bound moves with its frame: {straight:?} vs {turned:?}"
    );
}

#[test]
fn a_ball_with_cylinder_translations_is_an_error_at_its_line() {
    let urdf_path = fixture("hexapod_ups.urdf");
    let urdf = std::fs::read_to_string(&urdf_path).expect("fixture");
    let text = "joints:\n  leg2_u2:\n    clearance: {ball: 5 um, radial_translation: 1 um}\n";
    let e = load_from_str(text, &fixture("x.yaml"), Some((&urdf, &urdf_path)))
        .expect_err("both forms at once")
        .to_string();
    assert!(e.contains(":3:") && e.contains("give `ball`"), "{e}");
    let text = "joints:\n  leg2_u2:\n    clearance: {ball: 5 deg}\n";
    let e = load_from_str(text, &fixture("x.yaml"), Some((&urdf, &urdf_path)))
        .expect_err("an angle")
        .to_string();
    assert!(e.contains("is an angle, expected a length"), "{e}");
}
