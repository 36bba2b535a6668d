use nalgebra::DVector;

use super::*;
use crate::analysis::{parts, PoseSettings, Robot};
use crate::model::rng::SplitMix64;
use crate::population::refine::Goal;
use crate::problem::{self, select, SourceSet};

/// Random right-hand sides around the pose's own: each bound brackets the solver's t*,
/// and a kept reference makes the bounds tight at its own right-hand side.
fn brackets_the_solver(path: &str, samples: usize) {
    let robot = Robot::load(path.as_ref(), None).unwrap();
    let pose = robot.initial_pose();
    assert!(pose.assembly.converged);
    let settings = PoseSettings::new(SourceSet::All);
    let (model, layout) = (&robot.model, &robot.layout);
    let mut asm = problem::assembly(model, layout, &pose.lin, SourceSet::All);
    let (_, clearances) = select::select(model, layout, false);
    let rows = asm.equalities.a.nrows();
    let mut mb = MarginBounds::new(&asm.equalities.a, &clearances);
    let mut rng = SplitMix64::new(5);
    let base = -&pose.lin.closure_geometric;
    let scale = base.amax();
    for i in 0..samples {
        let rhs = DVector::from_fn(base.len(), |j, _| {
            base[j] * rng.uniform(-2.0, 2.0) + scale * rng.uniform(-0.1, 0.1)
        });
        let b = asm.equalities.map.transpose() * &rhs;
        asm.problem.b[..rows].copy_from_slice(b.as_slice());
        let (margin, duals) = parts::solve_margin_with_duals(&asm, &settings).unwrap();
        let t = margin.value;
        assert!(t.is_finite() && t > 0.0, "{path}: t* {t}");
        let (lo, hi) = mb.bounds(&b);
        assert!(
            lo <= t * (1.0 + 1e-6),
            "{path} #{i}: lower {lo} above t* {t}"
        );
        assert!(
            t <= hi * (1.0 + 1e-6),
            "{path} #{i}: upper {hi} below t* {t}"
        );
        if i < samples / 2 {
            let z = duals.expect("a verified margin has duals");
            mb.add_reference(&b, &z, &margin.point);
            // Tight at a reference's own right-hand side (and at a multiple of it).
            for s in [1.0, 3.0] {
                let (lo, hi) = mb.bounds(&(&b * s));
                assert!(
                    lo >= s * t * (1.0 - 1e-6),
                    "{path}: reference lower {lo} vs {t}"
                );
                assert!(
                    hi <= s * t * (1.0 + 1e-6),
                    "{path}: reference upper {hi} vs {t}"
                );
            }
        }
    }
    assert!(mb.references() > 0);
}

#[test]
fn margin_bounds_bracket_the_solver_on_the_five_bar_and_the_irsbot2() {
    brackets_the_solver("../../tolerances/five_bar.yaml", 16);
    brackets_the_solver("../../tolerances/irsbot2.yaml", 16);
}

/// The dense solver's bracket on random right-hand sides of the five-bar and the
/// IRSbot-2: it holds the interior-point solver's t* (a wrong sign in either bound, or a
/// primal point off M u = c, puts t* outside), and it is as tight as asked.
fn tightened_brackets_hold_the_solver(path: &str, samples: usize) {
    let robot = Robot::load(path.as_ref(), None).unwrap();
    let pose = robot.initial_pose();
    let settings = PoseSettings::new(SourceSet::All);
    let (model, layout) = (&robot.model, &robot.layout);
    let mut asm = problem::assembly(model, layout, &pose.lin, SourceSet::All);
    let (_, clearances) = select::select(model, layout, false);
    let rows = asm.equalities.a.nrows();
    let mb = MarginBounds::new(&asm.equalities.a, &clearances);
    let mut rng = SplitMix64::new(11);
    let base = -&pose.lin.closure_geometric;
    let scale = base.amax();
    let (mut steps, mut reached, mut coarse) = (0, 0, 0);
    for i in 0..samples {
        let rhs = DVector::from_fn(base.len(), |j, _| {
            base[j] * rng.uniform(-2.0, 2.0) + scale * rng.uniform(-0.3, 0.3)
        });
        let b = asm.equalities.map.transpose() * &rhs;
        asm.problem.b[..rows].copy_from_slice(b.as_slice());
        let t = parts::solve_margin_with_duals(&asm, &settings)
            .unwrap()
            .0
            .value;
        let c = mb.c_of(&b);
        let acc = 1e-7 * t;
        for rel in [1e-2, 1e-6] {
            let mut best = None;
            let got = mb.tighten(&c, None, rel, Goal::NONE, &mut best);
            let ok = got.is_some();
            reached += usize::from(ok);
            let br = got.or(best).expect("a bracket");
            steps += br.steps;
            assert!(br.lo <= br.hi, "{path} #{i}: {br:?}");
            assert!(
                br.lo <= t + acc && t <= br.hi + acc,
                "{path} #{i}: t* {t} outside [{}, {}]",
                br.lo,
                br.hi
            );
            if !ok {
                continue;
            }
            assert!(br.hi - br.lo <= rel * br.hi, "{path} #{i}: {br:?}");
        }
        // The cheap bounds (with the dense solver's coarse tightening) hold t* and are
        // as tight as promised.
        let (lo, hi) = mb.tightened(&b, Goal::NONE);
        assert!(
            lo <= t + acc && t <= hi + acc,
            "{path} #{i}: {t} not in [{lo}, {hi}]"
        );
        coarse += usize::from(hi - lo <= COARSE * hi);
    }
    // Nearly every bracket reaches the requested width (the rest are solved).
    assert!(
        reached >= 2 * samples * 3 / 4,
        "{path}: {reached} of {}",
        2 * samples
    );
    assert!(
        coarse >= samples * 9 / 10,
        "{path}: {coarse} of {samples} coarse"
    );
    assert!(steps > 0);
}

#[test]
fn tightened_brackets_hold_the_solver_on_the_five_bar_and_the_irsbot2() {
    tightened_brackets_hold_the_solver("../../tolerances/five_bar.yaml", 200);
    tightened_brackets_hold_the_solver("../../tolerances/irsbot2.yaml", 200);
}
