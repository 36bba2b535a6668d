//! The library calls of `paratol::analysis` give what `paratol analyze` prints: the same
//! results.csv bytes for the whole grid, and at one pose the same figures whether the
//! three analyses are called one by one or through `analyse_pose`.

mod common;

use std::path::Path;

use paratol::analysis::{
    analyse_pose, assembly_margin, max_error, min_energy, sweep, PoseSettings, Robot,
};
use paratol::problem::{ErrorPart, SourceSet};
use paratol::report::results::results_csv;

fn five_bar() -> Robot {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    Robot::load(&root.join("tolerances/five_bar.yaml"), None).expect("five-bar loads")
}

#[test]
fn library_sweep_writes_the_cli_results() {
    let robot = five_bar();
    let out = tempfile::tempdir().expect("temp dir");
    let dir = out.path().join("five_bar");
    let root = env!("CARGO_MANIFEST_DIR");
    let sidecar = format!("{root}/tolerances/five_bar.yaml");
    let run = common::run(
        out.path(),
        &["analyze", &sidecar, "--out", dir.to_str().expect("utf-8")],
    );
    assert!(run.status.code().is_some(), "{}", common::text(&run.stderr));
    let cli = std::fs::read_to_string(dir.join("results.csv")).expect("results.csv written");
    let result = sweep(&robot, &PoseSettings::new(SourceSet::All), 2, &|| ()).expect("sweep");
    assert!(result.records.iter().any(|r| r.analysis.is_some()));
    assert_eq!(results_csv(&robot.model, &result).expect("csv"), cli);
}

#[test]
fn the_three_calls_equal_analyse_pose() {
    let robot = five_bar();
    let pose = robot.initial_pose();
    assert!(pose.assembly.converged);
    for sources in [SourceSet::All, SourceSet::Clearances] {
        let settings = PoseSettings::new(sources);
        let all = analyse_pose(&robot, &pose, &settings).expect("analysis");
        let margin = assembly_margin(&robot, &pose, &settings).expect("margin");
        let state = min_energy(&robot, &pose, &margin, &settings).expect("energy");
        let o = max_error(
            &robot,
            &pose,
            ErrorPart::Orientation,
            &margin,
            &state,
            &settings,
        );
        let p = max_error(
            &robot,
            &pose,
            ErrorPart::Position,
            &margin,
            &state,
            &settings,
        );
        let (o, p) = (o.expect("orientation"), p.expect("position"));
        assert_eq!(margin.value.to_bits(), all.assembly_margin.to_bits());
        assert_eq!(state.energy.to_bits(), all.energy.to_bits());
        assert_eq!(
            (o.lb.to_bits(), o.ub.to_bits()),
            (all.orientation.lb.to_bits(), all.orientation.ub.to_bits())
        );
        assert_eq!(
            (p.lb.to_bits(), p.ub.to_bits()),
            (all.position.lb.to_bits(), all.position.ub.to_bits())
        );
        assert!(
            p.status.is_certified() && p.ub > 0.0,
            "{sources:?}: {:?}",
            p.status
        );
    }
}
