//! docs/design.md §6, linear against nonlinear: at IRSbot-2 poses with clearances only, the
//! certified worst-case configuration scaled by s is applied to the full nonlinear
//! kinematics (clearance screws through the SE(3) exponential at their aligned joint
//! frames), the loops are re-closed numerically with the actuators (and flexures) held
//! at their nominal values, and the platform displacement is compared with the linear
//! prediction s·(G x + g). The difference must be of second order in s.
//!
//! The loops are re-closed by Gauss–Newton on the passive joints (the crate's `assemble`
//! has no perturbed form). With the flexures held the IRSbot-2's distal loops are
//! over-constrained, so the nonlinear closures hold only in the least-squares sense: the
//! residual left is itself of second order (printed), like the displacement difference.

use std::path::Path;

use nalgebra::{DMatrix, DVector, Vector6};

use paratol::kin::{
    forward_kinematics, forward_kinematics_perturbed, jacobian, screw, Data, Perturbation,
    Prescribed,
};
use paratol::linear::fd::perturbation_of;
use paratol::linear::{linear_model, Layout, LinearModel, SourceKind};
use paratol::model::{load, JointRole, Model, PlatformCoord};
use paratol::problem::{self, ErrorPart, SourceSet};
use paratol::sweep::{analyse_pose, assemble_at, ErrorBound, PoseSettings};

/// The two scale factors and what the errors must do between them.
const SCALES: [f64; 2] = [0.1, 0.01];
/// e(0.1)/e(0.01) must be 100 within this factor (second order).
const RATIO_FACTOR: f64 = 3.0;
/// e(0.01) relative to the linear displacement at s = 0.01.
const RELATIVE_AT_SMALL: f64 = 1e-3;

/// The full layout vector of a max-error worst case (zero outside its columns).
fn layout_vector(layout: &Layout, cols: &[usize], worst: &[f64]) -> DVector<f64> {
    let mut x = DVector::zeros(layout.n);
    for (&c, &v) in cols.iter().zip(worst) {
        x[c] = v;
    }
    x
}

/// Re-closes the loops with the clearances of `x` scaled by `s` applied exactly: Gauss–Newton
/// over the passive joints only (SVD pseudo-inverse, the closures are redundant), from the
/// nominal `q` moved by the linear passive motions. Returns the platform displacement
/// [rotation vector; translation] (base axes) and the final closure residual norm.
fn reclose(
    model: &Model,
    layout: &Layout,
    q: &DVector<f64>,
    x: &DVector<f64>,
    s: f64,
) -> (Vector6<f64>, f64) {
    let mut p = Perturbation::none(model);
    let mut q1 = q.clone();
    for (src, &off) in layout.vars.iter().zip(&layout.offsets) {
        let value = Vector6::from_iterator(
            x.rows(off, src.width())
                .iter()
                .map(|v| v * s)
                .chain(std::iter::repeat(0.0)),
        );
        match src.kind {
            SourceKind::Clearance => {
                let (one, _) = perturbation_of(model, src, &value);
                p.joint[src.at] = one.joint[src.at];
            }
            SourceKind::Passive => {
                let (_, dq) = perturbation_of(model, src, &value);
                q1[model.tree.joints[src.at]
                    .q_index
                    .expect("passive joints move")] += dq;
            }
            _ => assert_eq!(x.rows(off, src.width()).amax(), 0.0, "clearances only"),
        }
    }
    let free: Vec<usize> = (0..model.tree.joints.len())
        .filter(|&j| model.roles[j] == JointRole::Passive)
        .map(|j| model.tree.joints[j].q_index.expect("passive joints move"))
        .collect();
    let mut data = Data::new(model);
    let mut residual = f64::INFINITY;
    for _ in 0..50 {
        forward_kinematics_perturbed(model, &mut data, &q1, Some(&p));
        let r = jacobian::closure_residual(model, &data);
        let full = jacobian::closure_jacobian(model, &data);
        let jac = DMatrix::from_fn(r.len(), free.len(), |i, k| full[(i, free[k])]);
        let svd = jac.svd(true, true);
        let tol = 1e-10 * svd.singular_values.max();
        let step = svd.solve(&r, tol).expect("u and v_t computed");
        for (k, &i) in free.iter().enumerate() {
            q1[i] -= step[k];
        }
        let done = step.amax() < 1e-15 || r.norm() >= residual;
        residual = residual.min(r.norm());
        if done {
            break;
        }
    }
    forward_kinematics_perturbed(model, &mut data, &q1, Some(&p));
    residual = residual.min(jacobian::closure_residual(model, &data).norm());
    let frame = model.platform.as_ref().expect("platform");
    let moved = data.frame(frame);
    forward_kinematics(model, &mut data, q);
    (screw::pose_difference(&data.frame(frame), &moved), residual)
}

/// Checks one part (rows `r0..r0 + 3` of the displacement) of one worst case.
fn check_part(
    what: &str,
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    q: &DVector<f64>,
    bound: &ErrorBound,
    part: ErrorPart,
) {
    let me = problem::max_error(model, layout, lin, SourceSet::Clearances, part, None);
    assert_eq!(
        me.all.names, bound.names,
        "{what}: the problem's columns are the bound's"
    );
    let x = layout_vector(layout, &me.all.layout_col, &bound.worst);
    let r0 = if part == ErrorPart::Orientation { 0 } else { 3 };
    let linear = (&lin.platform * &x).rows(r0, 3).into_owned();
    assert!(
        (linear.norm() - bound.lb).abs() <= 1e-9 * bound.lb,
        "{what}: ‖Gx‖ {} ≠ LB {}",
        linear.norm(),
        bound.lb
    );
    let mut errors = Vec::new();
    for s in SCALES {
        let (d, residual) = reclose(model, layout, q, &x, s);
        let e = (d.rows(r0, 3) - &linear * s).norm();
        eprintln!(
            "{what}, s = {s}: linear {:.6e}, nonlinear {:.6e}, |difference| {e:.3e} ({:.3e} relative), closure residual {residual:.1e}",
            s * linear.norm(),
            d.rows(r0, 3).norm(),
            e / (s * linear.norm())
        );
        errors.push((e, s * linear.norm()));
    }
    let ratio = errors[0].0 / errors[1].0;
    let expected = (SCALES[0] / SCALES[1]).powi(2);
    assert!(
        ratio >= expected / RATIO_FACTOR && ratio <= expected * RATIO_FACTOR,
        "{what}: the error ratio {ratio:.2} is not second order ({expected} within a factor {RATIO_FACTOR})"
    );
    let relative = errors[1].0 / errors[1].1;
    assert!(
        relative < RELATIVE_AT_SMALL,
        "{what}: relative difference {relative:e} at s = {}",
        SCALES[1]
    );
}

#[test]
fn the_linear_worst_case_agrees_with_the_nonlinear_model_to_second_order() {
    let sidecar = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/irsbot2.yaml");
    let model = load(&sidecar, None).expect("IRSbot-2 loads");
    let graph = paratol::graph::build(&model);
    let layout = Layout::new(&model);
    let mut data = Data::new(&model);
    let settings = PoseSettings {
        sources: SourceSet::Clearances,
        solve: Default::default(),
        cache: None,
    };
    for (x, z) in [(-0.1, -0.5), (0.0, -0.44), (0.25, -0.54)] {
        let target = [
            Prescribed::Platform(PlatformCoord::X, x),
            Prescribed::Platform(PlatformCoord::Z, z),
        ];
        let a = assemble_at(&model, &mut data, &target);
        assert!(a.converged, "({x}, {z}) assembles");
        let lin = linear_model(&model, &data, &layout);
        let analysis =
            analyse_pose(&model, &graph, &layout, &data, &settings).expect("pose analysis");
        for (part, bound) in [
            (ErrorPart::Position, &analysis.position),
            (ErrorPart::Orientation, &analysis.orientation),
        ] {
            assert_eq!(bound.status, paratol::solve::BoundStatus::Certified);
            check_part(
                &format!("({x}, {z}) {part:?}"),
                &model,
                &layout,
                &lin,
                &a.q,
                bound,
                part,
            );
        }
    }
}
