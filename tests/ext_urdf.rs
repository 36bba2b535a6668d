//! Extended-URDF `joint_name` / `joint_type` (Gepetto's loader): the chains the
//! loader builds, checked against closed-form rotations so that a wrong axis
//! order, a wrong frame or a wrong sign fails; the rules for roles and
//! clearances on the new joints; and the start continuation on a robot that the
//! direct solve cannot assemble from q = 0.

use std::path::Path;

use nalgebra::{DVector, Rotation3, Vector3};

use paratol::kin::start::{assemble_from, StartMethod};
use paratol::kin::{assemble, forward_kinematics, mobility, AssemblyOptions, Data};
use paratol::model::{load, load_from_str, JointKind, JointRole, Model};

/// base → (j1, revolute about z, origin turned by rpy) → arm → (tip_fix) → tip.
const URDF: &str = r#"<robot name="r">
  <link name="base"/><link name="arm"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.5"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="0" velocity="0"/></joint>
  <joint name="tip_fix" type="fixed"><parent link="arm"/><child link="tip"/>
    <origin xyz="0.5 0 0"/></joint>
</robot>"#;

fn model(sidecar: &str) -> Result<Model, String> {
    load_from_str(
        sidecar,
        Path::new("t.yaml"),
        Some((URDF, Path::new("t.urdf"))),
    )
    .map_err(|e| e.to_string())
}

/// Rotation of link `arm` in the base frame at q.
fn arm_rotation(m: &Model, q: &[f64]) -> Rotation3<f64> {
    let mut data = Data::new(m);
    forward_kinematics(m, &mut data, &DVector::from_column_slice(q));
    let arm = m.tree.link_index("arm").expect("arm");
    data.t_0_link[arm].rotation.to_rotation_matrix()
}

fn origin_rotation() -> Rotation3<f64> {
    Rotation3::from_euler_angles(0.3, -0.2, 0.5)
}

#[test]
fn universal_joint_turns_about_local_a_then_local_b() {
    let m = model("joint_name: [j1]\njoint_type: [UJOINT_ZY]\n").unwrap();
    assert_eq!(m.tree.n_q, 2);
    let names: Vec<&str> = m.tree.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["j1_Z", "j1", "tip_fix"]);
    let (a, b) = (0.4, -0.7);
    let expected = origin_rotation()
        * Rotation3::from_axis_angle(&Vector3::z_axis(), a)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), b);
    let found = arm_rotation(&m, &[a, b]);
    assert!((found.matrix() - expected.matrix()).amax() < 1e-14);
    // The other order is a different joint: the test above would catch a swap.
    let swapped = origin_rotation()
        * Rotation3::from_axis_angle(&Vector3::y_axis(), b)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), a);
    assert!((found.matrix() - swapped.matrix()).amax() > 1e-2);
    // Both rotations are about the joint origin: the arm origin does not move.
    let mut data = Data::new(&m);
    forward_kinematics(&m, &mut data, &DVector::from_column_slice(&[a, b]));
    let arm = m.tree.link_index("arm").unwrap();
    let o = data.t_0_link[arm].translation.vector;
    assert!((o - Vector3::new(0.1, 0.2, 0.3)).norm() < 1e-15);
}

#[test]
fn spherical_joint_spans_every_rotation_about_its_origin() {
    let m = model("joint_name: [j1]\njoint_type: [SPHERICAL]\n").unwrap();
    assert_eq!(m.tree.n_q, 3);
    let kinds: Vec<JointKind> = m.tree.joints.iter().map(|j| j.kind).collect();
    assert_eq!(kinds[..3], [JointKind::Continuous; 3]);
    let (x, y, z) = (0.2, -0.3, 0.9);
    let expected = origin_rotation()
        * Rotation3::from_axis_angle(&Vector3::x_axis(), x)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), y)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), z);
    assert!((arm_rotation(&m, &[x, y, z]).matrix() - expected.matrix()).amax() < 1e-14);
    // Mobility of the tip: three rotations, its origin moving on a sphere of radius 0.5.
    let mut m = m;
    m.platform = Some(m.link_frame(m.tree.link_index("tip").unwrap()));
    let mut data = Data::new(&m);
    forward_kinematics(&m, &mut data, &DVector::from_column_slice(&[x, y, z]));
    let mob = mobility(&m, &data);
    assert_eq!((mob.dof, mob.mobility), (3, Some(3)));
    // The joint name still names the child side at the joint origin.
    let j = m.tree.joint_index("j1").unwrap();
    assert_eq!(m.tree.joints[j].child, m.tree.link_index("arm").unwrap());
}

#[test]
fn fixed_freezes_the_joint_at_zero() {
    let m = model("joint_name: [j1]\njoint_type: [FIXED]\n").unwrap();
    assert_eq!(m.tree.n_q, 0);
    assert_eq!(m.roles[0], JointRole::Fixed);
    assert!((arm_rotation(&m, &[]).matrix() - origin_rotation().matrix()).amax() < 1e-15);
}

#[test]
fn roles_and_tolerances_on_multi_axis_joints() {
    // A ball joint turns freely: rotation clearance is refused, translation kept.
    let e = model(
        "joint_name: [j1]\njoint_type: [SPHERICAL]\n\
         joints: {j1: {clearance: {radial_rotation: 1 mrad}}}\n",
    )
    .unwrap_err();
    assert!(
        e.contains("SPHERICAL") && e.contains("translations only"),
        "{e}"
    );
    let m = model(
        "joint_name: [j1]\njoint_type: [SPHERICAL]\n\
         joints: {j1: {clearance: {radial_translation: 10 um, axial_translation: 5 um},\n\
           geometric_error: {value: [0, 0, 0, 1 um, 0, 0]}, compliant: true}}\n",
    )
    .unwrap();
    let last = m.tree.joint_index("j1").unwrap();
    let first = m.tree.joint_index("j1_X").unwrap();
    assert!(m.clearance[last].is_some() && m.clearance[first].is_none());
    // The mounting error sits before the first rotation, in the URDF joint frame.
    assert!(m.geometric_error[first].is_some() && m.geometric_error[last].is_none());
    assert!(m.roles[..3].iter().all(|&r| r == JointRole::Compliant));
    // The intermediate axes are not names of the file.
    let e = model("joint_name: [j1]\njoint_type: [SPHERICAL]\njoints: {j1_X: {compliant: true}}\n")
        .unwrap_err();
    assert!(e.contains("j1_X"), "{e}");
    let e = model("joint_name: [j1]\njoint_type: [UJOINT_XY]\nactuated: [j1]\n").unwrap_err();
    assert!(e.contains("UJOINT_XY") && e.contains("cannot be"), "{e}");
}

#[test]
fn bad_overrides_are_named() {
    let e = model("joint_name: [j1]\njoint_type: [UJOINT_XX]\n").unwrap_err();
    assert!(e.contains("UJOINT_XX") && e.contains("t.yaml:2"), "{e}");
    let e = model("joint_name: [j1, tip_fix]\njoint_type: [FIXED]\n").unwrap_err();
    assert!(e.contains("1 types") && e.contains("2 joints"), "{e}");
    let e = model("joint_name: [j1, j1]\njoint_type: [FIXED, FIXED]\n").unwrap_err();
    assert!(e.contains("listed twice"), "{e}");
    // A name the URDF does not have is skipped with a warning, as Gepetto's loader does.
    let m = model("joint_name: [j2]\njoint_type: [SPHERICAL]\n").unwrap();
    assert_eq!(m.tree.n_q, 1);
    assert!(m
        .warnings
        .iter()
        .any(|w| w.contains("`j2`") && w.contains("ignored")));
}

/// The Omnid delta without its `initial`: at q = 0 the legs hang straight, the
/// direct solve stalls at once (0.69 m open), and a nudged start assembles it with
/// the counts of robots/EXPECTED.md (dof 6, mobility 3, locked 0).
#[test]
fn a_robot_that_does_not_close_from_zero_assembles_from_a_nudged_start() {
    let dir = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/third_party"
    ));
    let ours = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/third_party/omnid_delta_ruu.yaml"
    ))
    .unwrap();
    let cut = ours.find("\njoints:").expect("a joints section");
    let tmp = tempfile::tempdir().unwrap();
    let sidecar = tmp.path().join("omnid.yaml");
    std::fs::write(&sidecar, &ours[..cut]).unwrap();
    let m = load(&sidecar, Some(&dir.join("omnid_delta_ruu.urdf"))).unwrap();
    assert!(m.workspace.initial.is_empty());
    let q0 = DVector::zeros(m.tree.n_q);
    let opts = AssemblyOptions::default();
    let mut data = Data::new(&m);
    assert!(!assemble(&m, &mut data, &q0, &[], &opts).converged);
    let started = assemble_from(&m, &mut data, &q0, &[], &opts);
    assert!(started.assembly.converged, "{:?}", started.method);
    assert_ne!(started.method, StartMethod::Failed);
    assert!(started.assembly.residual_m < 1e-10);
    let mob = mobility(&m, &data);
    assert_eq!(
        (mob.dof, mob.mobility, mob.locked_mobility),
        (6, Some(3), Some(0))
    );
}
