//! `<mimic>` couplings (docs/tolerance-file.md): a one-motor gripper whose right finger
//! mimics the motor (tests/fixtures/mimic_gripper.*). The coupling is a row of the model:
//! dof 1, mobility 1, locked 0 and no warning; the motor's play moves the right tip (the
//! platform) by |J δq|, J = d(right tip)/d(motor) from central differences of the
//! nonlinear model with the loops — here the coupling — closed by the assembly solve; and
//! it equals the closed form of the fixture's header (87.517 µm for 1 mrad).

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use paratol::kin::{assemble, AssemblyOptions, Data, Prescribed};
use paratol::model::{load, Model};
use paratol::problem::SourceSet;
use paratol::sweep::{assemble_grid, sweep, Grid, PoseSettings};

mod common;
use common::{run, text};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// Right tip position and rotation about z with the motor held at `v`, closed from `q0`.
fn tip_at(model: &Model, q0: &nalgebra::DVector<f64>, v: f64) -> (Vector3<f64>, f64) {
    let motor = model.tree.joint_index("motor").expect("motor");
    let opts = AssemblyOptions {
        tolerance: 1e-14,
        ..AssemblyOptions::default()
    };
    let mut data = Data::new(model);
    let a = assemble(model, &mut data, q0, &[Prescribed::Joint(motor, v)], &opts);
    assert!(a.converged, "the coupling closes");
    let t = data.frame(model.platform.as_ref().expect("platform"));
    (t.translation.vector, t.rotation.scaled_axis().z)
}

#[test]
fn one_motor_drives_both_fingers_and_its_play_is_the_nonlinear_jacobian() {
    let model = load(&fixture("mimic_gripper.yaml"), None).expect("loads");
    assert!(
        model.warnings.iter().all(|w| !w.contains("mimic")),
        "{:?}",
        model.warnings
    );
    let grid = Grid::new(&model).expect("grid");
    let assemblies = assemble_grid(&model, &grid);
    let result = sweep(&model, &PoseSettings::new(SourceSet::All), 1, &|| {}).expect("sweep");
    let (motor, right) = (
        model.tree.joint_index("motor").expect("motor"),
        model.tree.joint_index("right_knuckle").expect("follower"),
    );
    let index = |j: usize| model.tree.joints[j].q_index.expect("moves");
    let play = 1e-3;
    for (a, record) in assemblies.iter().zip(&result.records) {
        let q = &a.as_ref().expect("assembled").q;
        // The assembly keeps the coupling: right = −1 · motor.
        assert!((q[index(right)] + q[index(motor)]).abs() < 1e-12, "{q}");
        let h = 1e-6;
        let (p_plus, r_plus) = tip_at(&model, q, q[index(motor)] + h);
        let (p_minus, r_minus) = tip_at(&model, q, q[index(motor)] - h);
        let j_p = (p_plus - p_minus) / (2.0 * h);
        let j_r = (r_plus - r_minus) / (2.0 * h);
        let an = record.analysis.as_ref().expect("reachable");
        let gaps = model.gaps;
        let expected = j_p.norm() * play;
        assert!(
            an.position.lb <= expected + gaps.position
                && an.position.ub >= expected - gaps.position,
            "position [{}, {}] against |J δq| = {expected}",
            an.position.lb,
            an.position.ub
        );
        // The fixture header's closed form, and the follower turning with the motor.
        let closed = (0.06f64.powi(2) + 0.03f64.powi(2) + 2.0 * 0.06 * 0.03 * 0.5f64.cos()).sqrt();
        assert!(
            (expected - closed * play).abs() < 1e-9 * closed,
            "{expected} vs {closed}"
        );
        assert!(
            (j_r + 1.0).abs() < 1e-6,
            "the right finger turns as −motor: {j_r}"
        );
        let o = j_r.abs() * play;
        assert!(
            an.orientation.lb <= o + gaps.orientation && an.orientation.ub >= o - gaps.orientation,
            "orientation [{}, {}] against {o}",
            an.orientation.lb,
            an.orientation.ub
        );
    }
}

#[test]
fn check_counts_the_coupling_and_without_it_the_gripper_is_not_controllable() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let urdf = std::fs::read_to_string(fixture("mimic_gripper.urdf")).expect("fixture");
    let yaml = std::fs::read_to_string(fixture("mimic_gripper.yaml")).expect("fixture");
    std::fs::write(dir.path().join("mimic_gripper.urdf"), &urdf).expect("write");
    std::fs::write(dir.path().join("g.yaml"), &yaml).expect("write");
    let out = run(dir.path(), &["check", "g.yaml", "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let p = &v["initial_pose"];
    assert_eq!(
        (
            p["dof"].as_u64(),
            p["mobility"].as_u64(),
            p["locked_mobility"].as_u64()
        ),
        (Some(1), Some(1), Some(0)),
        "{p}"
    );
    assert_eq!(v["closures"][0]["type"], "mimic", "{}", v["closures"]);
    assert!(
        v["warnings"].as_array().expect("warnings").is_empty(),
        "{}",
        v["warnings"]
    );
    // The same gripper with the <mimic> removed: the right finger turns freely.
    let free = urdf.replace(
        "    <mimic joint=\"motor\" multiplier=\"-1\" offset=\"0\"/>\n",
        "",
    );
    assert_ne!(free, urdf);
    std::fs::write(dir.path().join("mimic_gripper.urdf"), free).expect("write");
    let out = run(dir.path(), &["check", "g.yaml", "--json"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));
    // An actuated follower is refused at its `actuated:` entry.
    std::fs::write(dir.path().join("mimic_gripper.urdf"), &urdf).expect("write");
    let bad = yaml.replace("actuated: [motor]", "actuated: [motor, right_knuckle]");
    std::fs::write(dir.path().join("g.yaml"), bad).expect("write");
    let out = run(dir.path(), &["check", "g.yaml"]);
    assert_eq!(out.status.code(), Some(2));
    let e = text(&out.stderr);
    assert!(
        e.contains("g.yaml:7:") && e.contains("actuate the leader `motor`"),
        "{e}"
    );
}
