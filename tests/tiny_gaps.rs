//! Certified intervals are never upside down, even at gaps near the floating-point limit
//! (docs/tolerance-file.md, `branch_and_bound`). On the five-bar outside its assembly
//! zone the set is thin (the loaded translation clearances lie on their boundaries), and
//! a support SOCP's point, 4e-10 (relative) outside one of them, reached an orientation
//! error 2e-7 above the proven upper bound: LB > UB at 1e-15 rad. The lower bound's
//! points are now moved into the set before they count (`solve::repair`).

use std::path::Path;

use paratol::analysis::{analyse_pose, PoseSettings, Robot};
use paratol::kin::Prescribed;
use paratol::model::PlatformCoord::{X, Y};
use paratol::problem::SourceSet;

#[test]
fn lower_bounds_stay_below_upper_bounds_at_gaps_of_1e_15_rad_and_1e_16_m() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut robot =
        Robot::load(&root.join("tolerances/five_bar.yaml"), None).expect("five-bar loads");
    robot.model.gaps.orientation = 1e-15;
    robot.model.gaps.position = 1e-16;
    let settings = PoseSettings::new(SourceSet::All);
    // Two of the grid poses whose intervals came out inverted (by 2.2e-7 and 1.7e-7).
    for (x, y) in [(0.05, 0.45), (-0.025, 0.45)] {
        let pose = robot.pose_at(&[Prescribed::Platform(X, x), Prescribed::Platform(Y, y)]);
        assert!(pose.assembly.converged, "({x}, {y}) assembles nominally");
        let a = analyse_pose(&robot, &pose, &settings).expect("analyses");
        assert!(!a.assembles, "({x}, {y}) lies outside the assembly zone");
        for (name, b) in [("orientation", &a.orientation), ("position", &a.position)] {
            assert!(
                b.lb.is_finite() && b.ub.is_finite(),
                "({x}, {y}) {name}: [{}, {}]",
                b.lb,
                b.ub
            );
            assert!(
                b.lb <= b.ub,
                "({x}, {y}) {name}: LB {:.12e} > UB {:.12e} ({})",
                b.lb,
                b.ub,
                b.status
            );
        }
    }
}
