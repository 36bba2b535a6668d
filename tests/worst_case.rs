//! The worst case over the geometric-error box against enumeration: t*_max and the
//! worst-case maximum errors against every vertex of the box analysed as a single robot
//! (`value:` errors), on the five-bar (6 bounded components) and on the 3-RRR spherical
//! manipulator of tests/fixtures/spm_3rrr_worst.yaml (9); the worst robot written out
//! as a file reproduces t*_max.

mod common;

use std::path::Path;

use nalgebra::{DVector, Vector6};
use paratol::analysis::worst::{EveryRobot, WorstPose, WorstStatus, MARGIN_GAP};
use paratol::analysis::{
    analyse_pose, assembly_margin, max_error, min_energy, PoseSettings, Robot,
};
use paratol::model::GeomMode;
use paratol::problem::worst::GeometricBox;
use paratol::problem::{ErrorPart, SourceSet};

fn load(rel: &str) -> Robot {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut model = paratol::model::load(&root.join(rel), None).expect("loads");
    model.population.mode = GeomMode::Worst;
    Robot::new(model)
}

/// The single robot at geometric stack `g` (mode single, `value:` errors).
fn single(robot: &Robot, g: &DVector<f64>) -> Robot {
    let mut m = robot.model.clone();
    m.population.mode = GeomMode::Single;
    for (i, s) in robot.layout.geometric.iter().enumerate() {
        m.geometric_error[s.at] = Some(Vector6::from_iterator(g.rows(6 * i, 6).iter().copied()));
        m.geometric_bounds[s.at] = None;
    }
    Robot::new(m)
}

/// Per vertex: (t*, orientation LB, UB, position LB, UB) of the single robot (errors
/// NaN where it does not assemble rigidly: the worst-case errors cover rigid robots).
fn enumerate(robot: &Robot, pose: &paratol::analysis::Pose) -> Vec<[f64; 5]> {
    let gbox = GeometricBox::of(&robot.model, &robot.layout);
    let n = gbox.components.len();
    let settings = PoseSettings::new(SourceSet::All);
    (0..1usize << n)
        .map(|m| {
            let s: Vec<f64> = (0..n)
                .map(|i| if m >> i & 1 == 1 { 1.0 } else { -1.0 })
                .collect();
            let one = single(robot, &gbox.vertex(&s));
            let p = one.pose(pose.assembly.clone());
            let margin = assembly_margin(&one, &p, &settings).expect("margin");
            if !margin.assembles() {
                return [margin.value, f64::NAN, f64::NAN, f64::NAN, f64::NAN];
            }
            let state = min_energy(&one, &p, &margin, &settings).expect("energy");
            let o = max_error(&one, &p, ErrorPart::Orientation, &margin, &state, &settings)
                .expect("orientation");
            let q = max_error(&one, &p, ErrorPart::Position, &margin, &state, &settings)
                .expect("position");
            assert!(o.status.is_certified() && q.status.is_certified());
            [margin.value, o.lb, o.ub, q.lb, q.ub]
        })
        .collect()
}

fn max_col(rows: &[[f64; 5]], k: usize) -> f64 {
    rows.iter()
        .map(|r| r[k])
        .filter(|v| !v.is_nan())
        .fold(f64::NEG_INFINITY, f64::max)
}

fn worst_at(robot: &Robot, pose: &paratol::analysis::Pose) -> WorstPose {
    let a = analyse_pose(robot, pose, &PoseSettings::new(SourceSet::All)).expect("analysis");
    *a.worst.expect("mode worst gives a worst case")
}

/// t*_max and, where every robot assembles, the worst-case errors equal the vertices'
/// maxima within the gaps; the worst robot attains LB.
fn check_against_vertices(robot: &Robot, pose: &paratol::analysis::Pose) {
    let w = worst_at(robot, pose);
    let rows = enumerate(robot, pose);
    let t_max = max_col(&rows, 0);
    assert_eq!(w.margin.status, WorstStatus::Certified, "{:?}", w.margin);
    let slack = 1e-6 * t_max;
    assert!(
        w.margin.lb <= t_max + slack,
        "LB {} > vertices' max {t_max}",
        w.margin.lb
    );
    assert!(
        w.margin.ub >= t_max - slack,
        "UB {} < vertices' max {t_max}",
        w.margin.ub
    );
    assert!(w.margin.ub - w.margin.lb <= MARGIN_GAP * w.margin.lb + slack);
    let worst_robot = single(robot, &w.robot);
    let p = worst_robot.pose(pose.assembly.clone());
    let settings = PoseSettings::new(SourceSet::All);
    let t = assembly_margin(&worst_robot, &p, &settings)
        .expect("margin")
        .value;
    assert!(
        (t - w.margin.lb).abs() <= 1e-6 * t,
        "worst robot t* {t}, LB {}",
        w.margin.lb
    );
    if w.margin.every_robot() == EveryRobot::Yes {
        // Every robot assembles rigidly: the set of the worst case holds every vertex's
        // set, so its bounds cover the vertices' maxima, and its LB (a robot and a
        // clearance state that close the loops) stays within the vertices' UB.
        let gaps = [robot.model.gaps.orientation, robot.model.gaps.position];
        for (k, b) in [(1, &w.orientation), (3, &w.position)] {
            let (v_lb, v_ub) = (max_col(&rows, k), max_col(&rows, k + 1));
            let gap = gaps[k / 2];
            assert!(b.status.is_certified(), "{:?}", b.status);
            assert!(
                b.ub >= v_lb - 1e-12,
                "UB {} below a vertex's LB {v_lb}",
                b.ub
            );
            assert!(
                b.lb <= v_ub + gap,
                "LB {} above the vertices' UB {v_ub}",
                b.lb
            );
        }
    }
}

#[test]
fn five_bar_worst_case_equals_its_64_vertices() {
    let robot = load("tolerances/five_bar.yaml");
    let pose = robot.initial_pose();
    assert!(pose.assembly.converged);
    check_against_vertices(&robot, &pose);
}

#[test]
fn spherical_manipulator_worst_case_equals_its_512_vertices() {
    let robot = load("tests/fixtures/spm_3rrr_worst.yaml");
    assert_eq!(
        GeometricBox::of(&robot.model, &robot.layout)
            .components
            .len(),
        9
    );
    let pose = robot.initial_pose();
    assert!(pose.assembly.converged);
    check_against_vertices(&robot, &pose);
}

/// `analyze --geometric-errors worst` writes the worst robot; analysed again at its pose
/// (mode single, from the file alone) it has t* = the worst case's LB.
#[test]
fn the_worst_robot_file_reproduces_the_lower_bound() {
    let root = env!("CARGO_MANIFEST_DIR");
    let tmp = tempfile::tempdir().expect("temp dir");
    let out = tmp.path().join("worst");
    let sidecar = format!("{root}/tolerances/five_bar.yaml");
    let run = common::run(
        tmp.path(),
        &[
            "analyze",
            &sidecar,
            "--geometric-errors",
            "worst",
            "--no-plots",
            "--out",
            out.to_str().expect("utf-8"),
        ],
    );
    assert_eq!(
        run.status.code(),
        Some(1),
        "the five-bar misses its requirement: {}",
        common::text(&run.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("json");
    let at = &summary["worst_case"]["worst_robot_at"];
    let lb = at["value"].as_f64().expect("LB");
    let (x, y) = (
        at["at"]["x_m"].as_f64().expect("x"),
        at["at"]["y_m"].as_f64().expect("y"),
    );
    assert!(lb > 1.0, "some five-bar robot must be forced: {lb}");
    let robot_file = out.join("worst_robot.yaml");
    let again = tmp.path().join("again");
    let run = common::run(
        tmp.path(),
        &[
            "analyze",
            robot_file.to_str().expect("utf-8"),
            "--at",
            &format!("x={x}m,y={y}m"),
            "--out",
            again.to_str().expect("utf-8"),
        ],
    );
    assert!(run.status.code().is_some(), "{}", common::text(&run.stderr));
    let csv = std::fs::read_to_string(again.join("results.csv")).expect("results.csv");
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().expect("header").split(',').collect();
    let row: Vec<&str> = lines.next().expect("row").split(',').collect();
    let k = head
        .iter()
        .position(|h| *h == "assembly_margin")
        .expect("column");
    let t: f64 = row[k].parse().expect("t*");
    assert!((t - lb).abs() <= 1e-7 * lb, "worst robot t* {t}, LB {lb}");
    assert!(
        !head.contains(&"worst_assembly_margin_lb"),
        "the robot file is a single draw"
    );
}

#[test]
fn worst_case_with_clearances_only_is_a_usage_error() {
    let root = env!("CARGO_MANIFEST_DIR");
    let tmp = tempfile::tempdir().expect("temp dir");
    let sidecar = format!("{root}/tolerances/five_bar.yaml");
    let run = common::run(
        tmp.path(),
        &[
            "analyze",
            &sidecar,
            "--geometric-errors",
            "worst",
            "--sources",
            "clearances",
        ],
    );
    assert_eq!(run.status.code(), Some(2));
    assert!(
        common::text(&run.stderr).contains("no worst case"),
        "{}",
        common::text(&run.stderr)
    );
}

fn requirement(summary: &serde_json::Value) -> &serde_json::Value {
    summary["requirements"]
        .as_array()
        .expect("requirements")
        .iter()
        .find(|r| r["name"] == "assemble_every_robot")
        .expect("assemble_every_robot checked")
}

/// `assemble: every_robot`: met on the spherical manipulator (t*_max ≈ 0.14), failed on
/// the five-bar (LB > 1), and a usage error without mode worst.
#[test]
fn every_robot_requirement_is_met_failed_or_refused() {
    let root = env!("CARGO_MANIFEST_DIR");
    let tmp = tempfile::tempdir().expect("temp dir");
    let spm = format!("{root}/tests/fixtures/spm_3rrr_worst.yaml");
    let out = tmp.path().join("spm");
    let run = common::run(
        tmp.path(),
        &[
            "analyze",
            &spm,
            "--no-plots",
            "--out",
            out.to_str().expect("utf-8"),
        ],
    );
    assert_eq!(run.status.code(), Some(0), "{}", common::text(&run.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("json");
    let r = requirement(&s);
    assert_eq!(r["met"], true);
    assert!(r["value"].as_f64().expect("UB") < 1.0);

    let five = tmp.path().join("five_every.yaml");
    std::fs::write(
        &five,
        format!(
            "extends: {root}/tolerances/five_bar.yaml\ngeometric_errors: {{mode: worst}}\n\
             requirements: {{assemble: every_robot}}\n"
        ),
    )
    .expect("write");
    let out = tmp.path().join("five");
    let run = common::run(
        tmp.path(),
        &[
            "analyze",
            five.to_str().expect("utf-8"),
            "--no-plots",
            "--out",
            out.to_str().expect("utf-8"),
        ],
    );
    assert_eq!(run.status.code(), Some(1));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("json");
    let r = requirement(&s);
    assert_eq!(r["met"], false);
    assert!(
        r.get("undecided").is_none(),
        "LB > 1 somewhere: failed, not undecided"
    );

    let run = common::run(
        tmp.path(),
        &[
            "analyze",
            five.to_str().expect("utf-8"),
            "--geometric-errors",
            "single",
        ],
    );
    assert_eq!(run.status.code(), Some(2));
    assert!(
        common::text(&run.stderr).contains("every_robot"),
        "{}",
        common::text(&run.stderr)
    );
}
