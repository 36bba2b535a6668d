//! The linear model against finite differences of the nonlinear model, on a
//! small spatial tree with every source kind (robot files are tested in tests/).

use std::path::Path;

use nalgebra::{DVector, Isometry3, Matrix6, Rotation3, Translation3, UnitQuaternion, Vector3};

use super::fd::{fd_block, fd_closure_rows};
use super::{linear_model, Layout};
use crate::kin::{assemble, forward_kinematics, Data, Prescribed};
use crate::model::{Beam, Clearance, Closure, ClosureKind, Frame, Model, PlatformCoord, Tree};

const URDF: &str = r#"<robot name="spatial">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tip"/>
  <link name="m1"/><link name="m2"/><link name="tip2"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.3 0.05 0" rpy="0.1 0.2 0.3"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.2 0 0.1"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="jf" type="fixed"><parent link="l3"/><child link="tip"/><origin xyz="0.1 0.02 0.03" rpy="0.3 0 0.2"/></joint>
  <joint name="k1" type="revolute"><parent link="base"/><child link="m1"/>
    <origin xyz="0 0.2 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="k2" type="continuous"><parent link="m1"/><child link="m2"/>
    <origin xyz="0.25 0 0.1" rpy="0 0.4 0"/><axis xyz="1 1 0"/></joint>
  <joint name="kf" type="fixed"><parent link="m2"/><child link="tip2"/><origin xyz="0.2 -0.1 0"/></joint>
</robot>"#;

fn beam_to(model: &Model, joint: &str) -> Beam {
    let j = model.tree.joint_index(joint).unwrap();
    let d = model.tree.joints[j].origin.translation.vector;
    let r = Rotation3::rotation_between(&Vector3::x(), &d).unwrap();
    Beam {
        to: j,
        length: d.norm(),
        tip: Isometry3::from_parts(
            Translation3::from(d),
            UnitQuaternion::from_rotation_matrix(&r),
        ),
        stiffness: Matrix6::identity(),
        section: None,
    }
}

/// Every source kind on every joint, beams on l2 and m1, a weld and a point closure.
fn case_model() -> Model {
    let tree = Tree::from_urdf_str(URDF, Path::new("spatial.urdf")).unwrap();
    let mut m = Model::from_tree(tree);
    let nj = m.tree.joints.len();
    for j in 0..nj {
        m.clearance[j] = Some(Clearance::Box([1e-3; 6]));
        m.joint_stiffness[j] = Some(Matrix6::identity());
        m.geometric_error[j] = Some(nalgebra::Vector6::new(1e-3, -2e-3, 3e-3, 1e-4, 2e-4, -3e-4));
    }
    let (l2, m1) = (
        m.tree.link_index("l2").unwrap(),
        m.tree.link_index("m1").unwrap(),
    );
    m.beams[l2] = Some(beam_to(&m, "j3"));
    m.beams[m1] = Some(beam_to(&m, "k2"));
    let tip = m.tree.link_index("tip").unwrap();
    let tip2 = m.tree.link_index("tip2").unwrap();
    m.platform = Some(Frame {
        name: "tip".into(),
        link: tip,
        offset: Isometry3::translation(0.01, 0.0, 0.02),
    });
    m.closures.push(Closure {
        name: "tip~tip2".into(),
        a: m.link_frame(tip),
        b: m.link_frame(tip2),
        kind: ClosureKind::Point,
        axis: nalgebra::Vector3::z_axis(),
        coupling: None,
    });
    m
}

/// Make the closure frames coincide at `q` by choosing the weld offset on side b.
fn weld_at(m: &mut Model, q: &DVector<f64>) {
    let mut data = Data::new(m);
    forward_kinematics(m, &mut data, q);
    let (l3, m2) = (
        m.tree.link_index("l3").unwrap(),
        m.tree.link_index("m2").unwrap(),
    );
    let offset = data.t_0_link[m2].inverse() * data.t_0_link[l3];
    m.closures.push(Closure {
        name: "l3~m2".into(),
        a: m.link_frame(l3),
        b: Frame {
            name: "m2'".into(),
            link: m2,
            offset,
        },
        kind: ClosureKind::Weld,
        axis: nalgebra::Vector3::z_axis(),
        coupling: None,
    });
}

fn rel(a: &nalgebra::DMatrix<f64>, b: &nalgebra::DMatrix<f64>) -> f64 {
    (a - b).norm() / a.norm().max(1.0)
}

#[test]
fn every_block_matches_finite_differences() {
    let m = case_model();
    let layout = Layout::new(&m);
    for q in [
        DVector::from_vec(vec![0.0, 0.0, 0.0, 0.0, 0.0]),
        DVector::from_vec(vec![0.4, -0.7, 0.05, 1.1, -0.3]),
        DVector::from_vec(vec![-1.2, 0.9, -0.1, -0.5, 2.0]),
    ] {
        let mut data = Data::new(&m);
        forward_kinematics(&m, &mut data, &q);
        let frames = [
            m.platform.clone().unwrap(),
            m.closures[0].a.clone(),
            m.closures[0].b.clone(),
        ];
        for s in layout.vars.iter().chain(&layout.geometric) {
            for f in &frames {
                let o = data.frame(f).translation.vector;
                let exact = if s.moves(&m, f.link) {
                    s.block(&m, &data, &o)
                } else {
                    nalgebra::Matrix6xX::zeros(s.width())
                };
                let fd = fd_block(&m, &q, s, f, 1e-6);
                let (e, d) = (
                    exact.resize(6, s.width(), 0.0),
                    fd.resize(6, s.width(), 0.0),
                );
                let e = nalgebra::DMatrix::from_column_slice(6, s.width(), e.as_slice());
                let d = nalgebra::DMatrix::from_column_slice(6, s.width(), d.as_slice());
                assert!(
                    rel(&e, &d) <= 1e-6,
                    "{} on {}: {e} vs {d}",
                    s.label(&m),
                    f.name
                );
            }
        }
    }
}

#[test]
fn closure_and_platform_rows_match_finite_differences_at_an_assembled_pose() {
    let mut m = case_model();
    // Close the point closure from a start pose (5 joints, 3 equations, 1 prescribed).
    let q0 = DVector::from_vec(vec![0.4, -0.7, 0.05, 1.1, -0.3]);
    let mut data = Data::new(&m);
    let out = assemble(
        &m,
        &mut data,
        &q0,
        &[Prescribed::Joint(0, 0.5)],
        &Default::default(),
    );
    assert!(out.converged, "{out:?}");
    assert!(out.residual_m < 1e-11 && (out.q[0] - 0.5).abs() < 1e-11);
    weld_at(&mut m, &out.q);
    forward_kinematics(&m, &mut data, &out.q);
    let layout = Layout::new(&m);
    let lin = linear_model(&m, &data, &layout);
    for (s, &col) in layout.vars.iter().zip(&layout.offsets) {
        let fd = fd_closure_rows(&m, &out.q, s, 1e-6);
        let exact = lin.closure.columns(col, s.width()).into_owned();
        assert!(rel(&exact, &fd) <= 1e-6, "{}: {exact} vs {fd}", s.label(&m));
    }
    // Geometric errors: the constant terms are the closure rows times the screws.
    let mut g = nalgebra::DVector::zeros(lin.closure_geometric.len());
    for s in &layout.geometric {
        g += fd_closure_rows(&m, &out.q, s, 1e-6) * m.geometric_error[s.at].unwrap();
    }
    assert!((&g - &lin.closure_geometric).norm() <= 1e-6 * g.norm().max(1e-9));
    // The geometric columns, one finite-difference block per source: the matrix a
    // population of robots reuses.
    for (i, s) in layout.geometric.iter().enumerate() {
        let fd = fd_closure_rows(&m, &out.q, s, 1e-6);
        let exact = lin.closure_geometric_matrix.columns(6 * i, 6).into_owned();
        assert!(rel(&exact, &fd) <= 1e-6, "{}: {exact} vs {fd}", s.label(&m));
    }
    let _ = PlatformCoord::X;
}

#[test]
fn the_geometric_matrices_give_the_right_hand_sides_of_any_draw() {
    let mut m = case_model();
    m.platform = Some(m.link_frame(m.tree.link_index("tip").unwrap()));
    let q = DVector::from_vec(vec![0.4, -0.7, 0.05, 1.1, -0.3]);
    weld_at(&mut m, &q);
    let mut data = Data::new(&m);
    forward_kinematics(&m, &mut data, &q);
    let layout = Layout::new(&m);
    let lin = linear_model(&m, &data, &layout);
    let g = layout.geometric_stack(&m);
    assert_eq!(g.len(), 6 * layout.geometric.len());
    let rhs = &lin.closure_geometric_matrix * &g + &lin.closure_mismatch;
    assert!((&rhs - &lin.closure_geometric).amax() <= 1e-15 * (1.0 + rhs.amax()));
    let p = &lin.platform_geometric_matrix * &g;
    assert!((p - DVector::from_column_slice(lin.platform_geometric.as_slice())).amax() <= 1e-15);
    // Another robot: its own model's linear model equals `with_geometric`.
    let mut other = m.clone();
    for (j, e) in other.geometric_error.iter_mut().enumerate() {
        if let Some(e) = e {
            *e = e.map(|v| -0.5 * v + 1e-4 * j as f64);
        }
    }
    let direct = linear_model(&other, &data, &layout);
    let reused = lin.with_geometric(&layout.geometric_stack(&other));
    let scale = 1.0 + direct.closure_geometric.amax();
    assert!((&direct.closure_geometric - &reused.closure_geometric).amax() <= 1e-14 * scale);
    assert!((direct.platform_geometric - reused.platform_geometric).amax() <= 1e-14 * scale);
    assert!(
        reused.platform_geometric.amax() > 1e-6,
        "the draw moves the platform"
    );
    // A fixed error is a degenerate interval of the box.
    let (lo, hi) = layout.geometric_box(&m);
    assert_eq!(lo, hi);
    assert_eq!(lo, g);
}
