//! The initial assembly holds every actuator at its nominal value (docs/tolerance-file.md,
//! `workspace`): the `initial:` value, else 0. Before, an actuator the file did not name
//! was free in the solve: with `initial: {mot1: 0.1 rad}` the five-bar's `mot2` came out at
//! 0.0727 rad, without a word. Where holding it at 0 cannot close the loops, it is left
//! free and `check` says where it went.

use std::path::{Path, PathBuf};

use paratol::kin::poses::moved_actuators;
use paratol::kin::{assemble_initial, Data};
use paratol::model::{load_from_str, Model};

fn five_bar(initial: &str) -> Model {
    let path: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/five_bar.yaml");
    let text = std::fs::read_to_string(&path).expect("five_bar.yaml");
    let edited = text.replace("initial: {mot1: 0 rad, mot2: 0 rad}", initial);
    assert_ne!(edited, text, "the initial line is replaced");
    load_from_str(&edited, &path, None).expect("loads")
}

fn mot2_after_assembly(model: &Model) -> (f64, Vec<(usize, f64)>) {
    let mut data = Data::new(model);
    let a = assemble_initial(model, &mut data);
    assert!(a.converged);
    let j = model.tree.joint_index("mot2").expect("mot2");
    (
        a.q[model.tree.joints[j].q_index.expect("moves")],
        moved_actuators(model, &a.q),
    )
}

#[test]
fn an_actuator_that_initial_does_not_name_is_held_at_zero() {
    let model = five_bar("initial: {mot1: 0.1 rad}");
    let (mot2, moved) = mot2_after_assembly(&model);
    assert!(mot2.abs() <= 1e-12, "mot2 = {mot2}");
    assert!(moved.is_empty(), "{moved:?}");
}

#[test]
fn where_zero_does_not_assemble_the_actuator_is_freed_and_named() {
    // mot1 at 1.2 rad: no assembly has mot2 at 0 (the distal links do not reach).
    let model = five_bar("initial: {mot1: 1.2 rad}");
    let (mot2, moved) = mot2_after_assembly(&model);
    assert!(mot2 > 0.1, "mot2 = {mot2}");
    let j = model.tree.joint_index("mot2").expect("mot2");
    assert_eq!(moved.iter().map(|m| m.0).collect::<Vec<_>>(), vec![j]);
}
