//! Actuators keep the values the tolerance file gives them:
//! in the initial assembly (`workspace.initial`), and at every pose of a joint-space grid
//! that does not sweep them; the "held at 0" warning is given exactly when it is true.

use std::path::PathBuf;

use paratol::model::{load_from_str, Model};
use paratol::sweep::{assemble_grid, assemble_initial, Grid};

fn five_bar(workspace: &str) -> Model {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let sidecar = root.join("tests/fixtures/held.yaml");
    let text = format!(
        "robot: ../../robots/five_bar.urdf\nplatform: tip\n\
         closures:\n  - {{a: tip, b: distal_2_end, type: weld}}\n\
         actuated: [mot1, mot2]\n{workspace}"
    );
    load_from_str(&text, &sidecar, None).unwrap_or_else(|e| panic!("{e}"))
}

fn value(model: &Model, q: &nalgebra::DVector<f64>, joint: &str) -> f64 {
    let j = model.tree.joint_index(joint).expect("joint");
    q[model.tree.joints[j].q_index.expect("moves")]
}

#[test]
fn initial_actuator_values_are_held_in_the_initial_assembly() {
    // Free, the minimum-norm solve would spread the change over every joint.
    let model = five_bar("workspace:\n  initial: {mot1: 0.2 rad, mot2: -0.1 rad}\n");
    let mut data = paratol::kin::Data::new(&model);
    let init = assemble_initial(&model, &mut data);
    assert!(init.converged);
    assert!((value(&model, &init.q, "mot1") - 0.2).abs() < 1e-12);
    assert!((value(&model, &init.q, "mot2") + 0.1).abs() < 1e-12);
    assert!(init.residual_m < 1e-12 && init.residual_rad < 1e-12);
    // A passive joint did move to close the loop.
    assert!(value(&model, &init.q, "pass1").abs() > 1e-3);
}

#[test]
fn actuators_off_a_joint_grid_are_held_at_their_initial_value_else_at_zero() {
    let grid = "workspace:\n  actuators: {mot1: {from: 0 rad, to: 0.1 rad, step: 0.05 rad}}\n";
    let unset = five_bar(grid);
    let warned: Vec<&String> = unset
        .warnings
        .iter()
        .filter(|w| w.contains("mot2"))
        .collect();
    assert_eq!(warned.len(), 1, "{:?}", unset.warnings);
    assert!(warned[0].contains("held at 0"));
    let set = five_bar(&format!("{grid}  initial: {{mot2: 0.05 rad}}\n"));
    assert!(
        set.warnings.iter().all(|w| !w.contains("mot2")),
        "{:?}",
        set.warnings
    );
    for (model, mot2) in [(&unset, 0.0), (&set, 0.05)] {
        let g = Grid::new(model).expect("the grid fits");
        let assemblies = assemble_grid(model, &g);
        assert_eq!(assemblies.len(), 3);
        for (pose, a) in g.poses.iter().zip(&assemblies) {
            let a = a.as_ref().filter(|a| a.converged).expect("assembles");
            assert!((value(model, &a.q, "mot1") - pose.coords[0]).abs() < 1e-12);
            assert!(
                (value(model, &a.q, "mot2") - mot2).abs() < 1e-12,
                "mot2 = {} at {:?}",
                value(model, &a.q, "mot2"),
                pose.coords
            );
        }
    }
}
