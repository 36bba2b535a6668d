//! Several end effectors (docs/tolerance-file.md, "Several end effectors"): a biped with
//! its torso fixed and both feet as end effectors (the vendored Gepetto Digit-like robot),
//! a four-legged robot on linear actuators with every foot one (`platform:` a pattern), and
//! a two-finger gripper, each analysed in one run.
//!
//! The per-frame figures are checked independently: each frame's bounds equal those of a
//! single-frame model of that frame; the pose's figures (the contract columns) are the
//! maxima over the frames; the biped's foot errors equal the vertex maximum of |J δq| over
//! its motors' play box, J from finite differences of the nonlinear model; the gripper's
//! equal the closed form of its URDF header.

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector, Vector3};

use paratol::analysis::{analyse_pose, PoseAnalysis, PoseSettings, Robot};
use paratol::kin::{assemble, mobility, AssemblyOptions, Data, Prescribed};
use paratol::model::{load, Model};
use paratol::problem::SourceSet;

mod common;
use common::{run, text};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// The model's initial pose analysed with every source.
fn analysed(model: Model) -> (Robot, PoseAnalysis, DVector<f64>) {
    let robot = Robot::new(model);
    let pose = robot.initial_pose();
    assert!(pose.assembly.converged, "the initial pose assembles");
    let a = analyse_pose(&robot, &pose, &PoseSettings::new(SourceSet::All)).expect("analysed");
    let q = pose.assembly.q.clone();
    (robot, a, q)
}

/// Each frame's bounds are those of the single-frame model of that frame, bit for bit,
/// and the pose's bounds are their maxima.
fn assert_per_frame_matches_single_runs(robot: &Robot, a: &PoseAnalysis) {
    let frames = robot.model.platforms().len();
    assert_eq!(a.effectors.len(), frames, "one entry per end effector");
    for (k, e) in a.effectors.iter().enumerate() {
        assert_eq!(e.name, robot.model.platforms()[k].name);
        let (_, single, _) = analysed(robot.model.with_platform(k));
        assert!(
            single.effectors.is_empty(),
            "a single frame has no per-frame entries"
        );
        for (what, per, one) in [
            ("orientation", &e.orientation, &single.orientation),
            ("position", &e.position, &single.position),
        ] {
            assert_eq!(
                (per.lb, per.ub, &per.status),
                (one.lb, one.ub, &one.status),
                "{}: {what} differs from the single-frame run",
                e.name
            );
        }
    }
    let max = |f: fn(&paratol::analysis::effectors::EffectorBounds) -> f64| {
        a.effectors.iter().map(f).fold(f64::NEG_INFINITY, f64::max)
    };
    assert_eq!(a.orientation.lb, max(|e| e.orientation.lb));
    assert_eq!(a.orientation.ub, max(|e| e.orientation.ub));
    assert_eq!(a.position.lb, max(|e| e.position.lb));
    assert_eq!(a.position.ub, max(|e| e.position.ub));
    assert!(a.status().is_certified(), "{}", a.status());
}

/// Each frame's rotation (from its nominal, base axes) and origin displacement with the
/// actuators at `values`, loops closed from `q`.
fn frames_at(model: &Model, q: &DVector<f64>, values: &[(usize, f64)]) -> Vec<[Vector3<f64>; 2]> {
    let nominal = {
        let mut data = Data::new(model);
        paratol::kin::forward_kinematics(model, &mut data, q);
        model
            .platforms()
            .iter()
            .map(|p| data.frame(p))
            .collect::<Vec<_>>()
    };
    let mut data = Data::new(model);
    let held: Vec<Prescribed> = values
        .iter()
        .map(|&(j, v)| Prescribed::Joint(j, v))
        .collect();
    let opts = AssemblyOptions {
        tolerance: 1e-13,
        ..AssemblyOptions::default()
    };
    assert!(
        assemble(model, &mut data, q, &held, &opts).converged,
        "the loops close"
    );
    model
        .platforms()
        .iter()
        .zip(&nominal)
        .map(|(p, t0)| {
            let t = data.frame(p);
            let turn = (t.rotation * t0.rotation.inverse()).scaled_axis();
            [turn, t.translation.vector - t0.translation.vector]
        })
        .collect()
}

/// Per frame, J (6 × actuators: rotation rows, then position) by central differences.
fn nonlinear_jacobians(model: &Model, q: &DVector<f64>, h: f64) -> Vec<DMatrix<f64>> {
    let act: Vec<(usize, f64)> = model
        .actuated()
        .into_iter()
        .map(|j| (j, q[model.tree.joints[j].q_index.expect("moves")]))
        .collect();
    let mut jac = vec![DMatrix::zeros(6, act.len()); model.platforms().len()];
    for i in 0..act.len() {
        let (mut plus, mut minus) = (act.clone(), act.clone());
        plus[i].1 += h;
        minus[i].1 -= h;
        let (fp, fm) = (frames_at(model, q, &plus), frames_at(model, q, &minus));
        for (k, j) in jac.iter_mut().enumerate() {
            for r in 0..6 {
                j[(r, i)] = (fp[k][r / 3][r % 3] - fm[k][r / 3][r % 3]) / (2.0 * h);
            }
        }
    }
    jac
}

/// max over the vertices of the box |δq_i| ≤ play of ‖rows · δq‖, over the columns that
/// move the frame (the other leg's motors do not).
fn vertex_max(rows: &DMatrix<f64>, play: f64) -> f64 {
    let scale = rows.amax();
    let cols: Vec<usize> = (0..rows.ncols())
        .filter(|&c| rows.column(c).amax() > 1e-6 * scale)
        .collect();
    let m = rows.select_columns(cols.iter());
    (0..1usize << cols.len())
        .map(|bits| {
            let dq = DVector::from_fn(
                cols.len(),
                |i, _| {
                    if bits >> i & 1 == 1 {
                        play
                    } else {
                        -play
                    }
                },
            );
            (&m * dq).norm()
        })
        .fold(0.0, f64::max)
}

fn assert_within(what: &str, (lb, ub): (f64, f64), expected: f64, gap: f64) {
    // Central differences at h = 1e-6 rad: O(h²) truncation, O(1e-13 / h) rounding.
    let slack = gap + 1e-6 * expected;
    assert!(
        lb <= expected + slack && ub >= expected - slack,
        "{what}: [{lb}, {ub}] misses {expected}"
    );
}

#[test]
fn biped_feet_are_certified_per_frame_and_match_the_nonlinear_model() {
    let model = load(&fixture("digit_2legs_feet.yaml"), None).expect("loads");
    let (robot, a, q) = analysed(model);
    let model = &robot.model;
    let mut data = Data::new(model);
    paratol::kin::forward_kinematics(model, &mut data, &q);
    let m = mobility(model, &data);
    // robots/EXPECTED.md: dof 12, 6 at each foot.
    assert_eq!(
        (m.dof, m.mobility, m.locked_mobility),
        (12, Some(12), Some(0))
    );
    assert!(m.idle_actuators.is_empty(), "{:?}", m.idle_actuators);
    assert_per_frame_matches_single_runs(&robot, &a);
    let play = 1e-3;
    for (e, jac) in a.effectors.iter().zip(nonlinear_jacobians(model, &q, 1e-6)) {
        let position = vertex_max(&jac.rows(3, 3).into_owned(), play);
        let orientation = vertex_max(&jac.rows(0, 3).into_owned(), play);
        let (o, p) = (&e.orientation, &e.position);
        assert_within(&e.name, (p.lb, p.ub), position, model.gaps.position);
        assert_within(&e.name, (o.lb, o.ub), orientation, model.gaps.orientation);
        assert!(position > 1e3 * model.gaps.position, "the play shows");
    }
}

/// The pose's status is that of the maximum's own interval, on a real pair of feet: a
/// foot that stopped short of its gap no longer matters once its UB is below the other
/// foot's LB, and decides the status when it is above LB + gap.
#[test]
fn an_unfinished_foot_below_the_other_leaves_the_maximum_certified() {
    use paratol::analysis::effectors::max_over;
    use paratol::solve::{BoundStatus, NotCertifiedReason};
    let model = load(&fixture("digit_2legs_feet.yaml"), None).expect("loads");
    let (robot, a, _) = analysed(model);
    let gap = robot.model.gaps.position;
    let bounds: Vec<_> = a.effectors.iter().map(|e| &e.position).collect();
    let max = max_over(&bounds, gap);
    assert_eq!(
        (max.lb, max.ub, &max.status),
        (a.position.lb, a.position.ub, &a.position.status)
    );
    let top = (0..bounds.len())
        .max_by(|&i, &j| bounds[i].lb.total_cmp(&bounds[j].lb))
        .expect("two feet");
    let (high, other) = (bounds[top], bounds[1 - top]);
    assert!(high.status.is_certified() && high.ub - high.lb <= gap);
    let capped = BoundStatus::NotConverged(NotCertifiedReason::SocpCap { cap: 5 });
    // The other foot as a run stopped at a cap would leave it: a valid but wide interval.
    let mut stopped = other.clone();
    stopped.status = capped.clone();
    stopped.lb = 0.5 * other.lb;
    stopped.ub = high.lb;
    let m = max_over(&[high, &stopped], gap);
    assert_eq!((m.lb, m.ub), (high.lb, high.ub));
    assert_eq!(m.status, BoundStatus::Certified);
    assert_eq!(m.worst, high.worst, "the worst case is the higher foot's");
    // Above the higher foot's LB by more than the gap: undecided, with the stopped status.
    stopped.ub = high.lb + 2.0 * gap;
    let m = max_over(&[high, &stopped], gap);
    assert_eq!((m.lb, m.ub), (high.lb, stopped.ub));
    assert_eq!(m.status, capped);
}

#[test]
fn biped_check_passes_with_both_feet_and_names_the_fix_with_one() {
    let dir = fixture("");
    let both = run(&dir, &["check", "digit_2legs_feet.yaml"]);
    assert_eq!(both.status.code(), Some(0), "{}", text(&both.stdout));
    assert!(text(&both.stdout).contains("dof 12, mobility 12 (actuators free), 0 (locked)"));
    // The same robot with one foot: the other leg's motors move no end effector at all.
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let urdf = fixture("../data/third_party/gepetto/digit_like_2legs/robot.urdf");
    let yaml = std::fs::read_to_string(fixture("digit_2legs_feet.yaml")).expect("reads");
    let one = yaml
        .replace("platform: [foot, foot_left]", "platform: foot")
        .replace(
            "robot: ../data/third_party/gepetto/digit_like_2legs/robot.urdf",
            &format!("robot: {}", urdf.display()),
        );
    std::fs::write(tmp.path().join("one.yaml"), one).expect("writes");
    let out = run(tmp.path(), &["check", "one.yaml"]);
    let said = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{said}");
    assert!(said.contains("`motor_knee_left`"), "{said}");
    assert!(said.contains("they move no end effector at all"), "{said}");
    assert!(said.contains("list them all in `platform:`"), "{said}");
}

#[test]
fn quadruped_every_foot_in_one_run_with_per_frame_columns() {
    let model = load(&fixture("quadruped_linear.yaml"), None).expect("loads");
    let names: Vec<String> = model.platforms().iter().map(|p| p.name.clone()).collect();
    assert_eq!(names, ["foot_fl", "foot_fr", "foot_hl", "foot_hr"]);
    let (robot, a, q) = analysed(model);
    let mut data = Data::new(&robot.model);
    paratol::kin::forward_kinematics(&robot.model, &mut data, &q);
    let m = mobility(&robot.model, &data);
    // The URDF header's count: 2 per leg.
    assert_eq!(
        (m.dof, m.mobility, m.locked_mobility, m.redundant_rows),
        (8, Some(8), Some(0), 8)
    );
    assert_per_frame_matches_single_runs(&robot, &a);

    // The CLI: check exits 0; results.csv keeps the contract columns as the maxima and
    // adds six per frame; summary.json has one object per frame.
    let dir = fixture("");
    assert_eq!(
        run(&dir, &["check", "quadruped_linear.yaml"]).status.code(),
        Some(0)
    );
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let out_dir = tmp.path().join("out");
    let out_arg = out_dir.to_str().expect("utf-8");
    let analyze = run(
        &dir,
        &["analyze", "quadruped_linear.yaml", "--out", out_arg],
    );
    assert_eq!(analyze.status.code(), Some(0), "{}", text(&analyze.stderr));
    let csv = std::fs::read_to_string(out_dir.join("results.csv")).expect("results.csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let row: Vec<f64> = lines
        .next()
        .expect("one row")
        .split(',')
        .map(|c| c.parse().unwrap_or(f64::NAN))
        .collect();
    let col = |name: &str| {
        let i = header.iter().position(|h| *h == name);
        row[i.unwrap_or_else(|| panic!("no column {name}"))]
    };
    for part in [
        "orientation_error_lb_rad",
        "orientation_error_ub_rad",
        "position_error_lb_m",
        "position_error_ub_m",
    ] {
        let per: Vec<f64> = names
            .iter()
            .map(|f| col(&format!("ee_{f}_{part}")))
            .collect();
        assert_eq!(
            col(part),
            per.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        );
    }
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out_dir.join("summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    let frames = summary["end_effectors"].as_array().expect("end_effectors");
    assert_eq!(frames.len(), 4);
    for (f, e) in names.iter().zip(frames) {
        assert_eq!(e["name"], *f);
        assert_eq!(e["certified"], 1);
        assert_eq!(
            e["max_position_error_ub_m"].as_f64(),
            Some(col(&format!("ee_{f}_position_error_ub_m")))
        );
    }
}

#[test]
fn gripper_fingertips_meet_the_closed_form() {
    let model = load(&fixture("mimic_gripper_fingers.yaml"), None).expect("loads");
    let (robot, a, q) = analysed(model);
    let mut data = Data::new(&robot.model);
    paratol::kin::forward_kinematics(&robot.model, &mut data, &q);
    let m = mobility(&robot.model, &data);
    assert_eq!(
        (m.dof, m.mobility, m.locked_mobility),
        (1, Some(1), Some(0))
    );
    assert_per_frame_matches_single_runs(&robot, &a);
    // The URDF header: play c on the motor moves each tip by c·|tip − pivot|.
    let (l1, l2, bend): (f64, f64, f64) = (0.06, 0.03, 0.5);
    let expected = 1e-3 * (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * bend.cos()).sqrt();
    for e in &a.effectors {
        let p = &e.position;
        assert_within(&e.name, (p.lb, p.ub), expected, robot.model.gaps.position);
        assert!(p.ub - p.lb <= robot.model.gaps.position);
    }
    let dir = fixture("");
    assert_eq!(
        run(&dir, &["check", "mimic_gripper_fingers.yaml"])
            .status
            .code(),
        Some(0)
    );
}

#[test]
fn contributions_are_taken_at_the_frame_of_the_maximum() {
    use paratol::contributors::{contributions, Figure};
    let model = load(&fixture("digit_2legs_feet.yaml"), None).expect("loads");
    let robot = Robot::new(model);
    let settings = PoseSettings::new(SourceSet::All);
    let sweep = paratol::analysis::sweep(&robot, &settings, 1, &|| {}).expect("sweep");
    let a = sweep.records[0].analysis.as_ref().expect("reachable");
    // The left foot's position error is the larger (robots differ left and right).
    let left = &a.effectors[1].position;
    assert!(left.ub > a.effectors[0].position.ub + robot.model.gaps.position);
    let c = contributions(&robot, &sweep, &settings).expect("contributions");
    let f = c.figure(Figure::Position);
    assert_eq!(f.end_effector.as_deref(), Some("foot_left"));
    // h(û) at s = 1 is the left foot's maximum (within its gap): the support solves range
    // over that frame's error, not the first frame's.
    let h = f.support.expect("a support value");
    assert!(
        (left.lb - 1e-9 * left.ub..=left.ub + 1e-9 * left.ub).contains(&h),
        "h = {h}, left foot in [{}, {}]",
        left.lb,
        left.ub
    );
}

#[test]
fn export_without_at_gives_the_initial_pose_problem_of_each_end_effector() {
    use paratol::problem::NormProblem;
    use paratol::solve::max_norm;
    // The biped file has no workspace: `export` without --at takes its initial pose.
    let model = load(&fixture("digit_2legs_feet.yaml"), None).expect("loads");
    let (robot, a, _) = analysed(model);
    let dir = fixture("");
    let export = |extra: &[&str]| {
        let mut args = vec!["export", "digit_2legs_feet.yaml", "--problem", "position"];
        args.extend_from_slice(extra);
        run(&dir, &args)
    };
    let none = export(&[]);
    assert_eq!(none.status.code(), Some(2));
    assert!(
        text(&none.stderr).contains("--effector NAME"),
        "{}",
        text(&none.stderr)
    );
    let gap = robot.model.gaps.position;
    let settings = PoseSettings::new(SourceSet::All).solve;
    for e in &a.effectors {
        let out = export(&["--effector", &e.name]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        let symmetric = json["symmetric"].as_bool().expect("`symmetric`");
        let p: NormProblem = serde_json::from_value(json).expect("a norm problem");
        let b = max_norm(&p, gap, symmetric, &settings).expect("bound");
        // Both pairs are certified to the gap around the same maximum.
        assert!(
            b.lb <= e.position.ub + gap && e.position.lb <= b.ub + gap,
            "{}",
            e.name
        );
    }
}

/// A population cell or JSON number: None for an empty cell or null, ±∞ for an open end.
fn cell(s: &str) -> Option<f64> {
    (!s.is_empty()).then(|| s.parse().expect("a number"))
}

/// The q-quantile of `values` and its exact 95 % interval, from the sorted sample
/// (docs/population.md: X₍⌈q·n⌉₎ and [X₍l₎, X₍u₎], an open end beyond the sample).
fn order_statistics(values: &[f64], level: f64) -> [f64; 3] {
    use paratol::population::stats::{order_interval, CONFIDENCE};
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let rank = (level * n as f64 - 1e-9).ceil() as usize;
    let (l, u) = order_interval(level, n, CONFIDENCE);
    let lo = if l == 0 { f64::NEG_INFINITY } else { v[l - 1] };
    let hi = if u > n { f64::INFINITY } else { v[u - 1] };
    [v[rank - 1], lo, hi]
}

/// Two quantiles of samples whose entries differ by at most `gap` each (both certified to
/// it) differ by at most `gap`; infinite ends must agree.
fn assert_quantile(what: &str, got: [Option<f64>; 3], expected: [f64; 3], gap: f64) {
    for (g, e) in got.iter().zip(expected) {
        let g = g.unwrap_or_else(|| panic!("{what}: a quantile is missing"));
        let same = if e.is_finite() {
            (g - e).abs() <= gap + 1e-6 * e.abs()
        } else {
            g == e
        };
        assert!(same, "{what}: {got:?} against {expected:?}");
    }
}

#[test]
fn population_quantiles_per_foot_are_those_of_each_robot_analysed_alone() {
    use paratol::analysis::sweep_assembled;
    use paratol::kin::{assemble_grid, Grid};
    use paratol::model::GeomMode;
    use paratol::population::robots::Robots;

    let model = load(&fixture("quadruped_linear_draws.yaml"), None).expect("loads");
    let names: Vec<String> = model.platforms().iter().map(|p| p.name.clone()).collect();
    let gaps = model.gaps;
    let robot = Robot::new(model);
    let n = 6;
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let out_dir = tmp.path().join("pop");
    let out_arg = out_dir.to_str().expect("utf-8");
    let analyze = run(
        &fixture(""),
        &[
            "analyze",
            "quadruped_linear_draws.yaml",
            "--no-plots",
            "--out",
            out_arg,
        ],
    );
    assert!(
        matches!(analyze.status.code(), Some(0 | 1)),
        "{}",
        text(&analyze.stderr)
    );

    // The oracle: robot k's draw as fixed `value:` errors, swept as a single robot.
    let assemblies = assemble_grid(&robot.model, &Grid::new(&robot.model).expect("grid"));
    let robots = Robots::of(&robot.model, &robot.layout, n);
    let settings = PoseSettings::new(SourceSet::All);
    // alone[k][p][frame] = (orientation UB, position UB); None where p is unreachable.
    let mut alone: Vec<Vec<Option<Vec<[f64; 2]>>>> = Vec::new();
    for k in 0..n {
        let g = robots.draw(k);
        let mut m = robot.model.clone();
        for (i, s) in robot.layout.geometric.iter().enumerate() {
            let v = nalgebra::Vector6::from_iterator(g.rows(6 * i, 6).iter().copied());
            m.geometric_error[s.at] = Some(v);
        }
        m.population.mode = GeomMode::Single;
        let sweep = sweep_assembled(&Robot::new(m), &assemblies, &settings, 2, &|| {})
            .expect("the robot alone");
        alone.push(
            sweep
                .records
                .iter()
                .map(|r| {
                    let a = r.analysis.as_ref()?;
                    assert!(a.status().is_certified(), "robot {k}: {}", a.status());
                    Some(
                        a.effectors
                            .iter()
                            .map(|e| [e.orientation.ub, e.position.ub])
                            .collect(),
                    )
                })
                .collect(),
        );
    }
    let reachable: Vec<usize> = (0..assemblies.len())
        .filter(|&p| alone[0][p].is_some())
        .collect();
    assert!(reachable.len() >= 2, "a grid of several poses");

    // population.csv: per pose, each foot's quantiles over the robots analysed there.
    let csv = std::fs::read_to_string(out_dir.join("population.csv")).expect("population.csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), assemblies.len(), "one row per grid pose");
    let at = |row: &[&str], name: &str| {
        let i = header.iter().position(|h| *h == name);
        cell(row[i.unwrap_or_else(|| panic!("no column {name}"))])
    };
    let parts = [
        ("orientation_error_ub_rad", gaps.orientation),
        ("position_error_ub_m", gaps.position),
    ];
    let levels = [(0.5, "q50"), (0.9, "q90"), (0.99, "q99")];
    let mut spread = false;
    for &p in &reachable {
        let row = &rows[p];
        for (i, frame) in names.iter().enumerate() {
            for (j, (part, gap)) in parts.iter().enumerate() {
                let values: Vec<f64> = (0..n)
                    .map(|k| alone[k][p].as_ref().expect("reachable")[i][j])
                    .collect();
                spread |= values.iter().any(|&v| (v - values[0]).abs() > 10.0 * gap);
                for (level, tag) in levels {
                    let col = format!("ee_{frame}_{part}_{tag}");
                    let got = [
                        at(row, &col),
                        at(row, &format!("{col}_lo")),
                        at(row, &format!("{col}_hi")),
                    ];
                    let what = format!("pose {p} {col}");
                    assert_quantile(&what, got, order_statistics(&values, level), *gap);
                    // The maximum over the frames is at least each frame's, robot by robot,
                    // so its order statistics are too.
                    let all = at(row, &format!("{part}_{tag}")).expect("all frames");
                    assert!(all >= got[0].expect("value"), "{what}: {all} below it");
                }
            }
        }
    }
    assert!(
        spread,
        "the drawn robots differ beyond the gaps: the check can fail"
    );

    // summary.json: each foot's quantiles of every robot's worst bound over the grid.
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out_dir.join("summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    let frames = summary["end_effectors"].as_array().expect("end_effectors");
    assert_eq!(frames.len(), names.len());
    let json = |v: &serde_json::Value, open: f64| match v {
        serde_json::Value::Null => Some(open),
        v => v.as_f64(),
    };
    for (i, (frame, e)) in names.iter().zip(frames).enumerate() {
        assert_eq!(e["name"], *frame);
        for (j, (part, gap)) in parts.iter().enumerate() {
            let worst: Vec<f64> = (0..n)
                .map(|k| {
                    reachable
                        .iter()
                        .map(|&p| alone[k][p].as_ref().expect("reachable")[i][j])
                        .fold(f64::NEG_INFINITY, f64::max)
                })
                .collect();
            let key = format!("worst_{part}");
            let (per, all) = (
                e[&key].as_array().expect("quantiles"),
                summary[&key].as_array().expect("quantiles"),
            );
            for (l, (level, _)) in levels.iter().enumerate() {
                let q = &per[l];
                assert_eq!(q["level"].as_f64(), Some(*level));
                let got = [
                    json(&q["value"], f64::NAN),
                    json(&q["lo"], f64::NEG_INFINITY),
                    json(&q["hi"], f64::INFINITY),
                ];
                let what = format!("{frame} {key} q{level}");
                assert_quantile(&what, got, order_statistics(&worst, *level), *gap);
                let total = all[l]["value"].as_f64().expect("all frames");
                assert!(total >= got[0].expect("value"), "{what}: {total} below it");
            }
        }
    }
}

/// Three shards of the four-footed population merged give the unsharded per-foot columns
/// and objects: each shard's records carry every frame's bounds.
#[test]
fn population_shards_merged_keep_the_per_foot_quantiles() {
    let dir = fixture("");
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let out = |name: &str| tmp.path().join(name).to_str().expect("utf-8").to_string();
    let yaml = "quadruped_linear_draws.yaml";
    let whole = run(
        &dir,
        &["analyze", yaml, "--no-plots", "--out", &out("whole")],
    );
    assert!(
        matches!(whole.status.code(), Some(0 | 1)),
        "{}",
        text(&whole.stderr)
    );
    let mut shards = vec!["merge".to_string()];
    for k in 1..=3 {
        let name = format!("s{k}");
        let shard = format!("{k}/3");
        let args = [
            "analyze",
            yaml,
            "--no-plots",
            "--shard",
            &shard,
            "--out",
            &out(&name),
        ];
        let r = run(&dir, &args);
        assert!(
            matches!(r.status.code(), Some(0 | 1)),
            "{}",
            text(&r.stderr)
        );
        shards.push(out(&name));
    }
    shards.extend(["--out".to_string(), out("merged")]);
    let args: Vec<&str> = shards.iter().map(String::as_str).collect();
    let merged = run(&dir, &args);
    assert!(
        matches!(merged.status.code(), Some(0 | 1)),
        "{}",
        text(&merged.stderr)
    );
    let read = |name: &str, file: &str| {
        std::fs::read_to_string(tmp.path().join(name).join(file)).expect("written")
    };
    // Every column but the last two (the solve counts, which count the shards' work).
    let cut = |csv: String| -> Vec<Vec<String>> {
        csv.lines()
            .map(|l| {
                let cells: Vec<String> = l.split(',').map(String::from).collect();
                cells[..cells.len() - 2].to_vec()
            })
            .collect()
    };
    let (a, b) = (
        cut(read("whole", "population.csv")),
        cut(read("merged", "population.csv")),
    );
    assert!(a[0].iter().any(|h| h.starts_with("ee_foot_hr_position")));
    assert_eq!(a, b);
    let json = |name: &str| -> serde_json::Value {
        serde_json::from_str(&read(name, "summary.json")).expect("JSON")
    };
    let (a, b) = (json("whole"), json("merged"));
    assert_eq!(a["end_effectors"].as_array().map(Vec::len), Some(4));
    assert_eq!(a["end_effectors"], b["end_effectors"]);
}
