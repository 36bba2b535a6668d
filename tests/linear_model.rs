//! The linear error model of the project's robots against central finite
//! differences of the nonlinear forward kinematics with the error screws
//! injected (docs/design.md §6, first check), at assembled grid poses.
//!
//! Every source (clearance, passive, flexibility, elasticity, geometric) is
//! checked on the platform frame and on both frames of every closure, then the
//! assembled closure and platform matrices column by column, then the geometric
//! constant terms. Tolerance: ‖exact − fd‖ / max(‖exact‖, 1) ≤ 1e-6 with a step
//! h = 1e-6 (central differences: truncation O(h²), round-off O(ε/h) ≈ 1e-10).

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector, Vector6};

use paratol::kin::{forward_kinematics, Data};
use paratol::linear::fd::{fd_block, fd_closure_rows};
use paratol::linear::{linear_model, Layout, SourceKind};
use paratol::model::{load, Frame, Model};
use paratol::sweep::{assemble_at, Grid};

const H: f64 = 1e-6;
const TOL: f64 = 1e-6;

fn sidecar(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tolerances")
        .join(name)
}

fn rel(exact: &DMatrix<f64>, fd: &DMatrix<f64>) -> f64 {
    (exact - fd).norm() / exact.norm().max(1.0)
}

fn dense(m: &nalgebra::Matrix6xX<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(6, m.ncols(), m.as_slice())
}

/// The robot and the grid poses (given by their coordinates, SI) to test at,
/// each assembled with `assemble_at`.
fn case_data(file: &str, coords: &[[f64; 2]]) -> (Model, Vec<DVector<f64>>) {
    let model = load(&sidecar(file), None).expect("the tolerance file loads");
    let grid = Grid::new(&model).expect("the grid fits");
    let mut qs = Vec::new();
    for c in coords {
        let pose = grid
            .poses
            .iter()
            .find(|p| p.coords.iter().zip(c).all(|(a, b)| (a - b).abs() < 1e-12))
            .unwrap_or_else(|| panic!("{c:?} is not a pose of the {file} grid"));
        let mut data = Data::new(&model);
        let a = assemble_at(&model, &mut data, &grid.prescribed(pose));
        assert!(a.converged, "{file} at {c:?}: {a:?}");
        assert!(
            a.residual_m <= 1e-10 && a.residual_rad <= 1e-10,
            "{file} at {c:?}: {a:?}"
        );
        assert!(a.target_residual <= 1e-10, "{file} at {c:?}: {a:?}");
        qs.push(a.q);
    }
    (model, qs)
}

/// Every source's M block on every frame that matters, against `fd_block`.
fn check_blocks(model: &Model, q: &DVector<f64>) {
    let layout = Layout::new(model);
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q);
    let mut frames: Vec<Frame> = model.platform.iter().cloned().collect();
    for c in &model.closures {
        frames.push(c.a.clone());
        frames.push(c.b.clone());
    }
    let mut checked = [0usize; 5];
    for s in layout.vars.iter().chain(&layout.geometric) {
        for f in &frames {
            let o = data.frame(f).translation.vector;
            let exact = if s.moves(model, f.link) {
                dense(&s.block(model, &data, &o))
            } else {
                DMatrix::zeros(6, s.width())
            };
            let fd = dense(&fd_block(model, q, s, f, H));
            let r = rel(&exact, &fd);
            assert!(
                r <= TOL,
                "{} on {}: rel {r:e}\nexact {exact}\nfd {fd}",
                s.label(model),
                f.name
            );
        }
        checked[s.kind as usize] += 1;
    }
    // Every kind the tolerance file declares was exercised.
    for kind in [
        SourceKind::Clearance,
        SourceKind::Passive,
        SourceKind::Flexibility,
        SourceKind::Elasticity,
        SourceKind::Geometric,
    ] {
        assert!(checked[kind as usize] > 0, "no {} source", kind.name());
    }
}

/// The assembled closure and platform matrices and their geometric constants.
fn check_rows(model: &Model, q: &DVector<f64>) {
    let layout = Layout::new(model);
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q);
    let lin = linear_model(model, &data, &layout);
    let platform = model.platform.as_ref().expect("the robot has a platform");
    for (s, &col) in layout.vars.iter().zip(&layout.offsets) {
        let exact = lin.closure.columns(col, s.width()).into_owned();
        let fd = fd_closure_rows(model, q, s, H);
        let r = rel(&exact, &fd);
        assert!(
            r <= TOL,
            "closure rows of {}: rel {r:e}\nexact {exact}\nfd {fd}",
            s.label(model)
        );
        let exact = lin.platform.columns(col, s.width()).into_owned();
        let fd = dense(&fd_block(model, q, s, platform, H));
        let r = rel(&exact, &fd);
        assert!(
            r <= TOL,
            "platform rows of {}: rel {r:e}\nexact {exact}\nfd {fd}",
            s.label(model)
        );
    }
    // Geometric errors are data: the constants are the FD rows times the screws.
    let mut g_closure = DVector::zeros(lin.closure_geometric.len());
    let mut g_platform = Vector6::zeros();
    for s in &layout.geometric {
        let l = model.geometric_error[s.at].expect("a geometric source has a screw");
        g_closure += fd_closure_rows(model, q, s, H) * l;
        g_platform += fd_block(model, q, s, platform, H) * l;
    }
    let d = (&g_closure - &lin.closure_geometric).norm();
    assert!(
        g_closure.norm() > 0.0,
        "the geometric errors do not open any closure"
    );
    assert!(
        d <= TOL * g_closure.norm(),
        "closure_geometric: |Δ| = {d:e}, |fd| = {:e}",
        g_closure.norm()
    );
    let d = (g_platform - lin.platform_geometric).norm();
    if layout
        .geometric
        .iter()
        .any(|s| s.moves(model, platform.link))
    {
        assert!(
            g_platform.norm() > 0.0,
            "the geometric errors on the platform path have no effect"
        );
    } else {
        assert_eq!(
            lin.platform_geometric,
            Vector6::zeros(),
            "no geometric error is on the platform path"
        );
    }
    assert!(
        d <= TOL * g_platform.norm(),
        "platform_geometric: |Δ| = {d:e}, |fd| = {:e}",
        g_platform.norm()
    );
}

/// IRSbot-2 grid poses: a corner, the middle of the box, and a pose toward the
/// other corner that stays below z = −340 mm (away from the flat parallelograms).
const IRSBOT2_POSES: [[f64; 2]; 3] = [[-0.4, -0.59], [0.0, -0.49], [0.375, -0.34]];

/// Five-bar grid poses: both corners and the centre (tip at (0, 0.4) m).
const FIVE_BAR_POSES: [[f64; 2]; 3] = [[-0.05, 0.35], [0.0, 0.4], [0.05, 0.45]];

#[test]
fn irsbot2_blocks_match_finite_differences() {
    let (model, qs) = case_data("irsbot2.yaml", &IRSBOT2_POSES);
    for q in &qs {
        check_blocks(&model, q);
    }
}

#[test]
fn irsbot2_closure_and_platform_rows_match_finite_differences() {
    let (model, qs) = case_data("irsbot2.yaml", &IRSBOT2_POSES);
    for q in &qs {
        check_rows(&model, q);
    }
}

#[test]
fn five_bar_blocks_match_finite_differences() {
    let (model, qs) = case_data("five_bar.yaml", &FIVE_BAR_POSES);
    for q in &qs {
        check_blocks(&model, q);
    }
}

#[test]
fn five_bar_closure_and_platform_rows_match_finite_differences() {
    let (model, qs) = case_data("five_bar.yaml", &FIVE_BAR_POSES);
    for q in &qs {
        check_rows(&model, q);
    }
}

/// The identity behind dropping a passive joint's axial play from the problems
/// (`problem::select`): its clearance column along the joint axis (RZ of a revolute in
/// the aligned frame) is the same screw as the joint's passive motion, in the closure
/// rows and the platform rows, so the free motion absorbs any value of it. A clearance
/// frame whose z were not the joint axis would break this.
#[test]
fn axial_play_of_a_passive_joint_is_its_motion() {
    let (model, qs) = case_data("irsbot2.yaml", &IRSBOT2_POSES);
    let layout = Layout::new(&model);
    let mut data = Data::new(&model);
    let mut compared = 0;
    for q in &qs {
        forward_kinematics(&model, &mut data, q);
        let lin = linear_model(&model, &data, &layout);
        let column = |kind: SourceKind, joint: usize, k: usize| {
            let (_, &off) = layout
                .vars
                .iter()
                .zip(&layout.offsets)
                .find(|(s, _)| s.kind == kind && s.at == joint)?;
            let mut c = lin.closure.column(off + k).into_owned();
            c.extend(lin.platform.column(off + k).iter().copied());
            Some(c)
        };
        for j in 0..model.tree.joints.len() {
            let (Some(play), Some(motion)) = (
                column(SourceKind::Clearance, j, 2),
                column(SourceKind::Passive, j, 0),
            ) else {
                continue;
            };
            let d = (&play - &motion).norm() / motion.norm().max(1e-300);
            assert!(
                d <= 1e-12,
                "{}: axial play and passive motion differ by {d:e}",
                model.tree.joints[j].name
            );
            compared += 1;
        }
    }
    assert!(compared >= 8 * qs.len(), "compared {compared} joints");
}
