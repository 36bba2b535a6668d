//! Populations of drawn robots (`geometric_errors: {mode: draws}`), on the five-bar:
//! each robot's figures are those of that robot analysed alone, the results do not
//! depend on the thread count, and the yield curve of one run agrees with separate runs
//! at three scales of the geometric tolerances.

use nalgebra::Vector6;

use paratol::analysis::{sweep_assembled, PoseSettings, Robot};
use paratol::kin::{assemble_grid, Assembly, Grid};
use paratol::model::{GeomMode, Model};
use paratol::population::curve::{yield_at, yield_curve};
use paratol::population::run::{population, PopulationResult, Sizes};
use paratol::problem::SourceSet;
use paratol::sweep::worker_pool;

fn five_bar() -> Robot {
    let mut model = paratol::model::load("tolerances/five_bar.yaml".as_ref(), None).unwrap();
    model.population.mode = GeomMode::Draws;
    Robot::new(model)
}

fn run(
    robot: &Robot,
    assemblies: &[Option<Assembly>],
    sizes: Sizes,
    threads: usize,
) -> PopulationResult {
    let pool = worker_pool(threads).unwrap();
    let settings = PoseSettings::new(SourceSet::All);
    population(robot, assemblies, sizes, &settings, &pool, &|| {}).unwrap()
}

/// The model of robot k alone: its draw as fixed geometric errors.
fn robot_alone(robot: &Robot, result: &PopulationResult, k: usize) -> Model {
    let g = result.robots.draw(k);
    let mut m = robot.model.clone();
    for (i, s) in robot.layout.geometric.iter().enumerate() {
        m.geometric_error[s.at] = Some(Vector6::from_iterator(g.rows(6 * i, 6).iter().copied()));
    }
    m.population.mode = GeomMode::Single;
    m
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    a == b || (a - b).abs() <= rel * a.abs().max(b.abs())
}

#[test]
fn each_robot_is_the_robot_analysed_alone_and_threads_change_nothing() {
    let robot = five_bar();
    let assemblies = assemble_grid(&robot.model, &Grid::new(&robot.model).unwrap());
    let sizes = Sizes {
        draws: 24,
        error_draws: 3,
    };
    let one = run(&robot, &assemblies, sizes, 1);
    let two = run(&robot, &assemblies, sizes, 2);
    assert_eq!(one.worst, two.worst);
    for (a, b) in one.poses.iter().zip(&two.poses) {
        let (a, b) = (a.as_ref().unwrap(), b.as_ref().unwrap());
        assert_eq!(a.margin, b.margin);
        assert_eq!(a.assembles, b.assembles);
        assert_eq!(a.margin_quantiles, b.margin_quantiles);
        assert_eq!(a.energy_quantiles, b.energy_quantiles);
        assert_eq!(a.full, b.full);
    }
    // Robots 0, 1, 2 (analysed in full) and 17 (assembly only), each analysed alone.
    let settings = PoseSettings::new(SourceSet::All);
    for k in [0, 1, 2, 17] {
        let alone = Robot::new(robot_alone(&robot, &one, k));
        let sweep = sweep_assembled(&alone, &assemblies, &settings, 2, &|| {}).unwrap();
        let mut worst = f64::NEG_INFINITY;
        for (p, rec) in sweep.records.iter().enumerate() {
            let a = rec.analysis.as_ref().unwrap();
            let d = one.poses[p].as_ref().unwrap();
            let t = a.assembly_margin;
            worst = worst.max(t);
            let b = d.margin[k];
            // Exact where solved, a bracket of the alone robot's t* where decided.
            assert!(
                b.lo <= t * (1.0 + 1e-9) && t <= b.hi * (1.0 + 1e-9),
                "pose {p} robot {k}: {t} not in {b:?}"
            );
            if b.lo == b.hi {
                assert!(close(b.lo, t, 1e-7), "pose {p} robot {k}: {} vs {t}", b.lo);
            }
            assert_eq!(d.assembles[k], Some(a.assembles), "pose {p} robot {k}");
            if k < 3 {
                let f = &d.full[k];
                assert!(close(f.margin, t, 1e-7));
                assert!(
                    close(f.energy, a.energy, 1e-6),
                    "{} vs {}",
                    f.energy,
                    a.energy
                );
                // Both certified to the gap: their upper bounds differ by at most the gap.
                let gaps = &robot.model.gaps;
                assert!((f.position_ub - a.position.ub).abs() <= gaps.position);
                assert!((f.orientation_ub - a.orientation.ub).abs() <= gaps.orientation);
                assert!(f.status.is_certified() && a.status().is_certified());
            }
        }
        assert!(
            close(one.worst[k], worst, 1e-7),
            "robot {k}: worst {} vs {worst}",
            one.worst[k]
        );
    }
}

#[test]
fn the_yield_curve_agrees_with_separate_runs_at_three_scales() {
    let robot = five_bar();
    let assemblies = assemble_grid(&robot.model, &Grid::new(&robot.model).unwrap());
    let n = 120;
    let sizes = Sizes {
        draws: n,
        error_draws: 0,
    };
    let base = run(&robot, &assemblies, sizes, 2);
    assert!(base.homogeneous, "the five-bar has no closure mismatch");
    let curve = yield_curve(&base.worst, &[0.6, 0.7, 0.8]);
    for s in [0.6, 0.7, 0.8] {
        let from_curve = curve.iter().find(|p| p.scale == s).unwrap().yield_;
        assert!(
            from_curve.count > 0 && from_curve.count < n,
            "scale {s}: the curve's yield is not trivial there"
        );
        // The same robots scaled: the same yield (up to a robot within rounding of s·r = 1).
        let scaled = Robot::new(robot.model.with_tolerance_scales(s, 1.0));
        let same = run(&scaled, &assemblies, sizes, 2);
        let direct = yield_at(&same.worst, 1.0).unwrap();
        assert!(
            direct.count.abs_diff(from_curve.count) <= 1,
            "scale {s}: {} vs {}",
            direct.count,
            from_curve.count
        );
        // Other robots (another seed): within the Monte Carlo interval of the difference of
        // two independent proportions (z = 3.29, two-sided 99.9 %).
        let mut other = robot.model.with_tolerance_scales(s, 1.0);
        other.population.seed += 1000;
        let fresh = run(&Robot::new(other), &assemblies, sizes, 2);
        let y = yield_at(&fresh.worst, 1.0).unwrap();
        let p = 0.5 * (y.value + from_curve.value);
        let sd = (p * (1.0 - p) * 2.0 / n as f64).sqrt();
        assert!(
            (y.value - from_curve.value).abs() <= 3.29 * sd,
            "scale {s}: separate run {} vs curve {} (sd {sd})",
            y.value,
            from_curve.value
        );
    }
}

#[path = "common/mod.rs"]
mod common;

#[test]
fn analyze_writes_the_population_and_refuses_what_makes_no_sense() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("pop");
    let file = root.join("tolerances/five_bar.yaml");
    let (file, out_s) = (file.to_str().unwrap(), out.to_str().unwrap());
    // Clearances only: the draws would change nothing.
    let bad = common::run(
        root,
        &[
            "analyze",
            file,
            "--draws",
            "8",
            "--sources",
            "clearances",
            "--out",
            out_s,
        ],
    );
    assert_eq!(bad.status.code(), Some(2), "{}", common::text(&bad.stderr));
    assert!(common::text(&bad.stderr).contains("--sources clearances"));
    assert!(!out.exists(), "nothing written on bad input");
    let ok = common::run(
        root,
        &[
            "analyze",
            file,
            "--draws",
            "8",
            "--error-draws",
            "2",
            "--no-plots",
            "--out",
            out_s,
        ],
    );
    // The five-bar misses its position requirement: exit 1, with every file written.
    assert_eq!(ok.status.code(), Some(1), "{}", common::text(&ok.stderr));
    let csv = std::fs::read_to_string(out.join("population.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert!(header.contains(&"assemble_fraction_lo") && header.contains(&"t_star_q99_hi"));
    assert_eq!(csv.lines().count(), 1 + 25, "one row per grid pose");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["geometric_errors"], "draws");
    assert_eq!(summary["draws"], 8);
    assert_eq!(summary["yield"]["n"], 8);
    let curve = std::fs::read_to_string(out.join("yield_curve.csv")).unwrap();
    assert!(curve.starts_with("scale,yield,yield_lo,yield_hi"));
}
