//! A Robotiq-2F-85-like gripper (tests/fixtures/four_bar_gripper.*): two four-bars, each
//! opened by a revolute cut with clearance at the pin between its inner knuckle and its
//! finger, both fingertips as end effectors, geometric errors on the cut pins and a beam
//! per inner knuckle. Every pose of its 3 × 3 grid lies outside the assembly zone: the
//! bounds hold the minimum-energy state, whose loaded clearances lie on their boundaries
//! (a thin set, docs/tolerance-file.md `branch_and_bound`).
//!
//! There the upper bounds agree across poses and retries while the lower bound falls
//! short: the solver's points of such a set are hard to move into it at their value.
//! At the cells the accuracy limit stops, `solve::polish` tries every repair and keeps
//! the best proven value, which certifies the orientation bound at 8 of the 9 poses (3
//! before). The position bound is still short at 6 poses: what this test holds is that
//! every interval is a valid one (LB ≤ UB, both finite) and that a bound left
//! uncertified says why, with the setting to change.

use std::path::Path;
use std::time::Instant;

use paratol::analysis::{analyse_pose, PoseSettings, Robot};
use paratol::kin::Prescribed;
use paratol::problem::SourceSet;
use paratol::solve::{BoundStatus, NotCertifiedReason};

#[test]
fn every_pose_has_an_honest_interval_and_a_reason_that_names_the_setting() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let robot =
        Robot::load(&root.join("tests/fixtures/four_bar_gripper.yaml"), None).expect("loads");
    let settings = PoseSettings::new(SourceSet::All);
    let joint = |name: &str| robot.model.tree.joint_index(name).expect("a motor");
    let (left, right) = (joint("left_motor"), joint("right_motor"));
    for l in [-0.2, 0.0, 0.2] {
        for r in [-0.2, 0.0, 0.2] {
            let pose = robot.pose_at(&[Prescribed::Joint(left, l), Prescribed::Joint(right, r)]);
            assert!(pose.assembly.converged, "({l}, {r}) assembles nominally");
            let clock = Instant::now();
            let a = analyse_pose(&robot, &pose, &settings).expect("analyses");
            let seconds = clock.elapsed().as_secs_f64();
            assert!(!a.assembles, "({l}, {r}) lies outside the assembly zone");
            for (name, b, gap) in [
                ("orientation", &a.orientation, robot.model.gaps.orientation),
                ("position", &a.position, robot.model.gaps.position),
            ] {
                eprintln!(
                    "({l:+.1}, {r:+.1}) {name}: [{:.10e}, {:.10e}] {} SOCPs, {seconds:.2} s: {}",
                    b.lb, b.ub, b.socps, b.status
                );
                assert!(b.lb.is_finite() && b.ub.is_finite(), "({l}, {r}) {name}");
                assert!(b.lb <= b.ub, "({l}, {r}) {name}: LB > UB");
                match &b.status {
                    BoundStatus::Certified => assert!(b.ub - b.lb <= gap),
                    BoundStatus::NotConverged(why) => {
                        assert!(
                            matches!(why, NotCertifiedReason::AccuracyLimit { .. }),
                            "({l}, {r}) {name}: {why}"
                        );
                        assert!(why.to_string().contains("position_gap"), "{why}");
                    }
                    s => panic!("({l}, {r}) {name}: {s}"),
                }
            }
        }
    }
}
