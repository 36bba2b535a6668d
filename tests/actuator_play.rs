//! Actuator play: with nothing but axial play on the actuators, the
//! certified max pose error is max over the play box of |J δq|, J = d(platform)/d(actuators)
//! of the nonlinear model (loops closed numerically for perturbed actuator values, central
//! differences). The maximum of a convex norm over a box is at a vertex: all 2^k are tried.
//!
//! Before the fix the five-bar reported 0 µm (certified, 0 SOCPs): after the passive
//! elimination the closure rows left over the play were rounding (1e-16) and counted as full
//! rank, so the set became a point.

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector, Vector3};

use paratol::kin::assemble::rpy;
use paratol::kin::{assemble, mobility, AssemblyOptions, Data, Prescribed};
use paratol::model::{load, Model};
use paratol::problem::SourceSet;
use paratol::sweep::{assemble_grid, sweep, Grid, PoseSettings};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// The model, its one grid pose assembled (q) and the certified bounds there.
struct Case {
    model: Model,
    q: DVector<f64>,
    orientation: (f64, f64),
    position: (f64, f64),
}

fn case_data(name: &str) -> Case {
    let model = load(&fixture(name), None).unwrap_or_else(|e| panic!("{name}: {e}"));
    let grid = Grid::new(&model).expect("the grid fits");
    assert_eq!(grid.poses.len(), 1, "{name}: one pose");
    let q = assemble_grid(&model, &grid)[0]
        .as_ref()
        .filter(|a| a.converged)
        .expect("the pose assembles")
        .q
        .clone();
    let result = sweep(&model, &PoseSettings::new(SourceSet::All), 1, &|| {}).unwrap();
    let a = result.records[0].analysis.as_ref().expect("reachable");
    Case {
        model,
        q,
        orientation: (a.orientation.lb, a.orientation.ub),
        position: (a.position.lb, a.position.ub),
    }
}

/// Platform rotation vector (small, from the nominal) and position with the actuators at
/// `values`, loops closed from `q`.
fn platform_at(
    model: &Model,
    q: &DVector<f64>,
    values: &[(usize, f64)],
) -> (Vector3<f64>, Vector3<f64>) {
    let mut data = Data::new(model);
    let held: Vec<Prescribed> = values
        .iter()
        .map(|&(j, v)| Prescribed::Joint(j, v))
        .collect();
    let opts = AssemblyOptions {
        tolerance: 1e-13,
        ..AssemblyOptions::default()
    };
    let a = assemble(model, &mut data, q, &held, &opts);
    assert!(a.converged, "the perturbed loops close");
    let t = data.frame(model.platform.as_ref().expect("platform"));
    (rpy(&t.rotation), t.translation.vector)
}

/// J (6 × k, rotation rows as d rpy — equal to the rotation vector rate at rpy = 0 — then
/// position), central differences of the nonlinear model.
fn nonlinear_jacobian(model: &Model, q: &DVector<f64>, h: f64) -> DMatrix<f64> {
    let act: Vec<(usize, f64)> = model
        .actuated()
        .into_iter()
        .map(|j| (j, q[model.tree.joints[j].q_index.expect("moves")]))
        .collect();
    let mut jac = DMatrix::zeros(6, act.len());
    for i in 0..act.len() {
        let mut plus = act.clone();
        let mut minus = act.clone();
        plus[i].1 += h;
        minus[i].1 -= h;
        let (rp, pp) = platform_at(model, q, &plus);
        let (rm, pm) = platform_at(model, q, &minus);
        for k in 0..3 {
            jac[(k, i)] = (rp[k] - rm[k]) / (2.0 * h);
            jac[(3 + k, i)] = (pp[k] - pm[k]) / (2.0 * h);
        }
    }
    jac
}

/// max over the vertices of the box |δq_i| ≤ play of ‖rows · δq‖.
fn vertex_max(rows: &DMatrix<f64>, play: f64) -> f64 {
    let k = rows.ncols();
    (0..1usize << k)
        .map(|bits| {
            let dq = DVector::from_fn(k, |i, _| if bits >> i & 1 == 1 { play } else { -play });
            (rows * dq).norm()
        })
        .fold(0.0, f64::max)
}

fn assert_matches(what: &str, (lb, ub): (f64, f64), expected: f64, gap: f64) {
    let slack = gap + 1e-7 * expected;
    assert!(
        lb <= expected + slack && ub >= expected - slack,
        "{what}: [{lb}, {ub}] misses the vertex maximum {expected}"
    );
    assert!(ub - lb <= gap * (1.0 + 1e-9), "{what}: gap {}", ub - lb);
    assert!(
        expected > 100.0 * gap,
        "{what}: the play must show ({expected})"
    );
}

#[test]
fn five_bar_motor_play_is_the_vertex_maximum_of_the_nonlinear_jacobian() {
    let c = case_data("five_bar_motor_play.yaml");
    let jac = nonlinear_jacobian(&c.model, &c.q, 1e-6);
    let play = 1e-3;
    let position = vertex_max(&jac.rows(3, 3).into_owned(), play);
    let orientation = vertex_max(&jac.rows(0, 3).into_owned(), play);
    // The estimate: about 0.4 mm at (0, 400 mm).
    assert!((0.3e-3..0.5e-3).contains(&position), "{position}");
    assert_matches("position", c.position, position, c.model.gaps.position);
    assert_matches(
        "orientation",
        c.orientation,
        orientation,
        c.model.gaps.orientation,
    );
}

#[test]
fn hexapod_actuator_play_is_the_vertex_maximum_of_the_nonlinear_jacobian() {
    let c = case_data("hexapod_ups.yaml");
    let mut data = Data::new(&c.model);
    paratol::kin::forward_kinematics(&c.model, &mut data, &c.q);
    let m = mobility(&c.model, &data);
    assert_eq!(
        (m.dof, m.mobility, m.locked_mobility),
        (6, Some(6), Some(0))
    );
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    let jac = nonlinear_jacobian(&c.model, &c.q, 1e-6);
    let play = 10e-6;
    let position = vertex_max(&jac.rows(3, 3).into_owned(), play);
    let orientation = vertex_max(&jac.rows(0, 3).into_owned(), play);
    assert_matches("position", c.position, position, c.model.gaps.position);
    assert_matches(
        "orientation",
        c.orientation,
        orientation,
        c.model.gaps.orientation,
    );
}
