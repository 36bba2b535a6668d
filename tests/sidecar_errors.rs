//! The tolerance file: every class of bad input is an `Err` naming the culprit
//! (and its line), and the good inputs resolve to the values they mean.

use std::path::Path;

use nalgebra::{Matrix6, Vector6};
use paratol::model::{
    load, load_from_str, Clearance, ClosureKind, GridAxis, JointRole, Model, PlatformCoord,
};

const URDF: &str = r#"<robot name="two_legs">
  <link name="base"/><link name="leg1_a"/><link name="leg1_b"/><link name="platform"/>
  <link name="leg2_a"/><link name="leg2_b"/><link name="leg2_tip"/><link name="slider"/>
  <joint name="leg1_q1" type="revolute"><parent link="base"/><child link="leg1_a"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="0" velocity="0"/></joint>
  <joint name="leg1_inner_a" type="revolute"><parent link="leg1_a"/><child link="leg1_b"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="0" velocity="0"/></joint>
  <joint name="leg1_tool" type="fixed"><parent link="leg1_b"/><child link="platform"/>
    <origin xyz="0.2 0 0"/></joint>
  <joint name="leg2_q1" type="continuous"><parent link="base"/><child link="leg2_a"/>
    <origin xyz="0 0.5 0"/><axis xyz="0 0 1"/></joint>
  <joint name="leg2_inner_a" type="continuous"><parent link="leg2_a"/><child link="leg2_b"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/></joint>
  <joint name="leg2_b" type="fixed"><parent link="leg2_b"/><child link="leg2_tip"/>
    <origin xyz="0.2 0 0"/></joint>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="slider"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="0" velocity="0"/></joint>
</robot>"#;

const GOOD: &str = "platform: platform
closures:
  - {a: leg2_tip, b: platform, type: point}
actuated: [leg1_q1, leg2_q1]
joints:
  \"leg?_inner_*\":
    clearance: {radial_rotation: 1 mrad, radial_translation: 29 um}
";

fn load_str(sidecar: &str) -> paratol::Result<Model> {
    load_from_str(
        sidecar,
        Path::new("t.yaml"),
        Some((URDF, Path::new("t.urdf"))),
    )
}

fn err(sidecar: &str) -> String {
    match load_str(sidecar) {
        Ok(_) => panic!("expected an error for:\n{sidecar}"),
        Err(e) => e.to_string(),
    }
}

/// `message` names every `needle`.
fn names(message: &str, needles: &[&str]) {
    println!("{message}");
    for n in needles {
        assert!(message.contains(n), "`{n}` missing from: {message}");
    }
}

fn joint(m: &Model, name: &str) -> usize {
    m.tree.joint_index(name).expect("fixture joint")
}

#[test]
fn the_good_file_loads() {
    let m = load_str(GOOD).unwrap();
    assert_eq!(m.closures.len(), 1);
    assert_eq!(m.closures[0].name, "leg2_tip~platform");
    assert_eq!(m.closures[0].kind, ClosureKind::Point);
    assert_eq!(m.roles[joint(&m, "leg1_q1")], JointRole::Actuated);
    assert_eq!(m.roles[joint(&m, "leg1_inner_a")], JointRole::Passive);
    assert_eq!(m.roles[joint(&m, "leg1_tool")], JointRole::Fixed);
    assert!(m.clearance[joint(&m, "leg2_inner_a")].is_some());
    assert!(m.clearance[joint(&m, "leg1_q1")].is_none());
}

#[test]
fn malformed_yaml_gives_the_parser_position() {
    let e = err("joints:\n  leg1_q1: {clearance: [1, 2\n");
    names(&e, &["t.yaml:", "did not find expected"]);
}

#[test]
fn misspelt_keys_are_located_and_suggested() {
    let e = err(&GOOD.replace("radial_translation", "radial_translaton"));
    names(
        &e,
        &[
            "t.yaml:7:",
            "radial_translaton",
            "did you mean `radial_translation`",
        ],
    );
    let e = err(&GOOD.replace("actuated", "actuatd"));
    names(&e, &["t.yaml:4:", "actuatd", "did you mean `actuated`"]);
}

#[test]
fn unknown_joint_link_and_frame_are_suggested() {
    let e = err(&GOOD.replace("[leg1_q1, leg2_q1]", "[leg1_q1, leg2_q2]"));
    names(&e, &["t.yaml:4:", "`leg2_q2`", "did you mean `leg2_q1`"]);
    let e = err("links:\n  leg1_aa: {beam: {radius: 1 mm, young: 60 GPa, poisson: 0.3}}\n");
    names(&e, &["t.yaml:2:", "`leg1_aa`", "did you mean `leg1_a`"]);
    let e = err(&GOOD.replace("platform: platform", "platform: platfrom"));
    names(&e, &["t.yaml:1:", "`platfrom`", "did you mean `platform`"]);
    let e = err("joints:\n  leg1_a: {compliant: true}\n");
    names(&e, &["`leg1_a` is a link", "links:"]);
}

#[test]
fn a_pattern_matching_nothing_is_an_error() {
    let e = err(&GOOD.replace("leg?_inner_*", "arm?_inner_*"));
    names(&e, &["t.yaml:6:", "`arm?_inner_*`", "matches no joint"]);
}

#[test]
fn a_unit_of_the_wrong_kind_is_named() {
    let e = err(&GOOD.replace("1 mrad", "29 um"));
    names(&e, &["t.yaml:7:", "`29 um` is a length, expected an angle"]);
    let e = err(&GOOD.replace("1 mrad", "1 mradd"));
    names(&e, &["t.yaml:7:", "unknown unit `mradd`"]);
    let e = err("workspace:\n  initial: {slide: 1 deg}\n");
    names(&e, &["t.yaml:2:", "`1 deg` is an angle, expected a length"]);
}

#[test]
fn nan_and_infinity_are_rejected() {
    for bad in [".nan", ".inf", "-.inf", "nan um", "inf"] {
        let e = err(&GOOD.replace("29 um", bad));
        names(&e, &["t.yaml:7:", "finite"]);
    }
}

#[test]
fn negative_clearance_is_rejected() {
    let e = err(&GOOD.replace("29 um", "-29 um"));
    names(&e, &["t.yaml:7:", "`-29 um` is negative"]);
    let e = err("joints:\n  slide:\n    clearance: [0, 0, 0, 1 um, -1 um, 0]\n");
    names(&e, &["t.yaml:3:", "`-1 um` is negative"]);
}

#[test]
fn non_positive_stiffness_is_rejected() {
    let e = err("joints:\n  slide:\n    stiffness: [1, 1, 0, 1, 1, 1]\n");
    names(&e, &["t.yaml:3:", "not positive"]);
    let e = err("joints:\n  slide:\n    stiffness: {radial_rotation: 1, axial_rotation: -2 N*m/rad,\n      radial_translation: 1, axial_translation: 1}\n");
    names(&e, &["t.yaml:3:", "`-2 N*m/rad` is not positive"]);
}

#[test]
fn a_stiffness_matrix_that_is_not_spd_is_rejected() {
    // Symmetric, eigenvalues 3 and −1 in the RX–RY block.
    let rows = "[[1, 2, 0, 0, 0, 0], [2, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0],\n      [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]";
    let e = err(&format!("joints:\n  slide:\n    stiffness: {rows}\n"));
    names(&e, &["t.yaml:3:", "not positive definite"]);
    let e = err(&format!(
        "joints:\n  slide:\n    stiffness: {}\n",
        rows.replacen("[2, 1", "[2.5, 1", 1)
    ));
    names(&e, &["t.yaml:3:", "not symmetric"]);
}

#[test]
fn a_missing_robot_file_names_every_path_tried() {
    let dir = tempfile::tempdir().unwrap();
    let sidecar = dir.path().join("design.yaml");
    std::fs::write(&sidecar, "platform: x\n").unwrap();
    let e = load(&sidecar, None).unwrap_err().to_string();
    names(&e, &["design.urdf", "robot.urdf", "not found"]);
    let e = load_from_str("robot: ../nowhere/r.urdf\n", &sidecar, None)
        .unwrap_err()
        .to_string();
    names(&e, &["design.yaml:1:", "nowhere/r.urdf", "not found"]);
    let e = load(&sidecar, Some(&dir.path().join("given.urdf")))
        .unwrap_err()
        .to_string();
    names(&e, &["given.urdf", "--robot"]);
}

#[test]
fn the_robot_is_found_beside_the_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("robot.urdf"), URDF).unwrap();
    let sidecar = dir.path().join("robot.yaml");
    std::fs::write(&sidecar, GOOD).unwrap();
    let m = load(&sidecar, None).unwrap();
    assert_eq!(m.sources.urdf, dir.path().join("robot.urdf"));
    assert_eq!(m.tree.name, "two_legs");
}

#[test]
fn an_ambiguous_frame_is_rejected() {
    let e = err(&GOOD.replace("a: leg2_tip", "a: leg2_b"));
    names(&e, &["t.yaml:3:", "`leg2_b` is ambiguous"]);
}

#[test]
fn compliant_actuated_and_compliant_fixed_are_rejected() {
    let e = err(&format!("{GOOD}  leg1_q1: {{compliant: true}}\n"));
    names(&e, &["t.yaml:8:", "`leg1_q1` is actuated", "compliant"]);
    let e = err("joints:\n  leg1_tool: {compliant: true}\n");
    names(&e, &["`leg1_tool` is a fixed joint"]);
}

#[test]
fn prescribe_and_actuators_are_exclusive() {
    let e = err(&format!(
        "{GOOD}workspace:\n  prescribe: {{x: 0}}\n  actuators: {{leg1_q1: 0}}\n"
    ));
    names(&e, &["t.yaml:10:", "not both"]);
}

#[test]
fn units_convert_to_si() {
    let text = format!(
        "{GOOD}  leg1_q1:\n    clearance: {{axial_rotation: 1 deg}}\nlinks:\n  leg1_a:\n    beam: {{radius: 2 mm, young: 60 GPa, poisson: 0.3}}\n"
    );
    let m = load_str(&text).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    match m.clearance[joint(&m, "leg1_inner_a")] {
        Some(Clearance::Axisymmetric {
            radial_rotation,
            radial_translation,
            axial_rotation,
            axial_translation,
        }) => {
            assert!(close(radial_translation, 2.9e-5) && close(radial_rotation, 1e-3));
            assert_eq!((axial_rotation, axial_translation), (0.0, 0.0));
        }
        other => panic!("{other:?}"),
    }
    match m.clearance[joint(&m, "leg1_q1")] {
        Some(Clearance::Axisymmetric { axial_rotation, .. }) => {
            assert!(close(axial_rotation, std::f64::consts::PI / 180.0))
        }
        other => panic!("{other:?}"),
    }
    let beam = m.beams[m.tree.link_index("leg1_a").unwrap()]
        .as_ref()
        .unwrap();
    let s = beam.section.unwrap();
    assert!(close(s.young, 6e10) && close(s.radius, 2e-3));
}

#[test]
fn three_stiffness_forms_agree_on_an_x_axis_joint() {
    // leg1_inner_a turns about URDF x. The aligned frame has z on x; align_z
    // (the rotation about y by +90°) sends aligned x to URDF −z and y to y,
    // so aligned diag(k1 … k6) reads diag(k3, k2, k1, k6, k5, k4) in the URDF
    // frame, and an RX–TX coupling in the URDF frame is RZ–TZ once aligned.
    let forms = [
        "[100, 100, 1, 3e8, 3e8, 4e8]".to_string(),
        "{radial_rotation: 100, axial_rotation: 1 N*m/rad, radial_translation: 3e5 N/mm, axial_translation: 4e8}".to_string(),
        "[[1, 0, 0, 0, 0, 0], [0, 100, 0, 0, 0, 0], [0, 0, 100, 0, 0, 0], [0, 0, 0, 4e8, 0, 0], [0, 0, 0, 0, 3e8, 0], [0, 0, 0, 0, 0, 3e8]]".to_string(),
    ];
    let expected = Matrix6::from_diagonal(&Vector6::new(100.0, 100.0, 1.0, 3e8, 3e8, 4e8));
    for f in &forms {
        let m = load_str(&format!("joints:\n  leg1_inner_a:\n    stiffness: {f}\n")).unwrap();
        let k = m.joint_stiffness[joint(&m, "leg1_inner_a")].unwrap();
        assert!((k - expected).amax() <= 1e-9 * expected.amax(), "{f}:\n{k}");
    }
    let general = "[[3, 0, 0, 7, 0, 0], [0, 2, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0], [7, 0, 0, 6e8, 0, 0], [0, 0, 0, 0, 5e8, 0], [0, 0, 0, 0, 0, 4e8]]";
    let m = load_str(&format!(
        "joints:\n  leg1_inner_a:\n    stiffness: {general}\n"
    ))
    .unwrap();
    let k = m.joint_stiffness[joint(&m, "leg1_inner_a")].unwrap();
    let mut want = Matrix6::from_diagonal(&Vector6::new(1.0, 2.0, 3.0, 4e8, 5e8, 6e8));
    want[(2, 5)] = 7.0;
    want[(5, 2)] = 7.0;
    assert!((k - want).amax() <= 1e-9 * want.amax(), "{k}");
}

#[test]
fn glob_rules_exact_beats_pattern_and_patterns_may_not_collide() {
    let text = format!("{GOOD}  leg1_inner_a:\n    clearance: [0, 0, 0, 1 um, 1 um, 1 um]\n  \"*_q1\":\n    geometric_error: [0, 0, 0, 1 mm, 0, 0]\n");
    let m = load_str(&text).unwrap();
    assert_eq!(
        m.clearance[joint(&m, "leg1_inner_a")],
        Some(Clearance::Box([0.0, 0.0, 0.0, 1e-6, 1e-6, 1e-6]))
    );
    assert!(matches!(
        m.clearance[joint(&m, "leg2_inner_a")],
        Some(Clearance::Axisymmetric { .. })
    ));
    for j in ["leg1_q1", "leg2_q1"] {
        assert_eq!(
            m.geometric_error[joint(&m, j)],
            Some(Vector6::new(0.0, 0.0, 0.0, 1e-3, 0.0, 0.0))
        );
    }
    let clash = format!("{GOOD}  \"*_inner_a\":\n    clearance: [0, 0, 0, 1 um, 1 um, 1 um]\n");
    let e = err(&clash);
    names(
        &e,
        &["t.yaml:8:", "`leg?_inner_*`", "`*_inner_a`", "clearance"],
    );
    // Different properties from two patterns merge.
    let merge = format!("{GOOD}  \"*_inner_a\":\n    stiffness: [1, 1, 1, 1, 1, 1]\n");
    let m = load_str(&merge).unwrap();
    let j = joint(&m, "leg2_inner_a");
    assert!(m.clearance[j].is_some() && m.joint_stiffness[j].is_some());
}

#[test]
fn sampled_geometric_errors_follow_the_seed() {
    let text = |seed: u64| {
        format!("{GOOD}  \"leg?_q1\":\n    geometric_error:\n      min: [0, 0, 0, -1 mm, -1 mm, -1 mm]\n      max: [1 mrad, 1 mrad, 1 mrad, 1 mm, 1 mm, 1 mm]\ngeometric_errors: {{seed: {seed}}}\n")
    };
    let errors = |m: &Model| {
        [
            m.geometric_error[joint(m, "leg1_q1")].unwrap(),
            m.geometric_error[joint(m, "leg2_q1")].unwrap(),
        ]
    };
    let a = load_str(&text(7)).unwrap();
    let b = load_str(&text(7)).unwrap();
    let c = load_str(&text(8)).unwrap();
    assert_eq!(a.seed, Some(7));
    assert_eq!(errors(&a), errors(&b));
    assert_ne!(errors(&a), errors(&c));
    assert_ne!(errors(&a)[0], errors(&a)[1]);
    for e in errors(&a).iter().chain(errors(&c).iter()) {
        assert!((0..3).all(|i| (0.0..=1e-3).contains(&e[i])), "{e}");
        assert!((3..6).all(|i| (-1e-3..=1e-3).contains(&e[i])), "{e}");
    }
    let e = err(&text(1).replace("min: [0,", "min: [2 mrad,"));
    names(&e, &["min is above max", "RX"]);
}

#[test]
fn workspace_keeps_file_order_and_includes_the_end() {
    let text = format!("{GOOD}workspace:\n  prescribe:\n    z: {{from: -550 mm, to: -450 mm, step: 25 mm}}\n    x: {{from: -400 mm, to: 0 mm, step: 25 mm}}\n    yaw: 10 deg\n  initial: {{leg1_q1: -2.69 rad, slide: 10 mm}}\n");
    let m = load_str(&text).unwrap();
    let axes = &m.workspace.axes;
    assert_eq!(axes.len(), 3);
    match (&axes[0], &axes[1], &axes[2]) {
        (
            GridAxis::Platform(PlatformCoord::Z, z),
            GridAxis::Platform(PlatformCoord::X, x),
            GridAxis::Platform(PlatformCoord::Yaw, yaw),
        ) => {
            assert_eq!(z.len(), 5);
            assert_eq!(x.len(), 17);
            assert_eq!(*x.last().unwrap(), 0.0);
            assert!((x[1] - (-0.375)).abs() < 1e-15);
            assert!((yaw[0] - 10f64.to_radians()).abs() < 1e-15);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        m.workspace.initial,
        vec![(joint(&m, "leg1_q1"), -2.69), (joint(&m, "slide"), 0.01)]
    );
    let e = err(&text.replace("step: 25 mm}\n    x", "step: -25 mm}\n    x"));
    names(&e, &["t.yaml:10:", "step must be > 0"]);
}

#[test]
fn beams_take_length_and_direction_from_the_urdf() {
    let beam = "beam: {radius: 10 mm, young: 200 GPa, poisson: 0.3}";
    let m = load_str(&format!("links:\n  leg1_a: {{{beam}}}\n")).unwrap();
    let b = m.beams[m.tree.link_index("leg1_a").unwrap()]
        .as_ref()
        .unwrap();
    assert_eq!(b.to, joint(&m, "leg1_inner_a"));
    assert!((b.length - 0.3).abs() < 1e-15);
    assert!((b.tip.translation.vector - nalgebra::Vector3::new(0.3, 0.0, 0.0)).norm() < 1e-15);
    let k = paratol::model::beam::cantilever_stiffness(0.3, 0.01, 2e11, 0.3);
    assert!((b.stiffness - k).amax() <= 1e-12 * k.amax());
    // The tip frame's x is along the beam even when the child is off the x axis.
    let m = load_str(&format!(
        "links:\n  leg1_b: {{{beam}, to: leg1_tool}}\n  leg2_a: {{{}}}\n",
        beam.replace("0.3}", "0.3, length: 1 m}")
    ))
    .unwrap();
    let b = m.beams[m.tree.link_index("leg2_a").unwrap()]
        .as_ref()
        .unwrap();
    assert_eq!(b.length, 1.0);
    let e = err(&format!("links:\n  base: {{{beam}}}\n"));
    names(&e, &["t.yaml:2:", "`base` has 3 child joints", "to:"]);
    let e = err(&format!("links:\n  platform: {{{beam}}}\n"));
    names(&e, &["`platform` has no child joint"]);
    let e = err(&format!(
        "links:\n  leg1_a: {{{}}}\n",
        beam.replace("0.3}", "0.5}")
    ));
    names(&e, &["t.yaml:2:", "poisson"]);
}

#[test]
fn extended_urdf_sidecars_load_unchanged() {
    let shared = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/third_party"
    ));
    let cases = [
        (
            "gepetto_5bar_iso3d.urdf",
            "closed_loop: [['closedloop3D_1B', 'closedloop3D_1A']]\ntype: ['3d']\nname_mot: ['mot2', 'mot1']\n",
            vec![ClosureKind::Point],
            ["mot1", "mot2"],
        ),
        (
            "gepetto_planar_delta.urdf",
            "closed_loop: [['closedloop1_A', 'closedloop1_B'], ['closedloop2_B', 'closedloop2_A'], ['closedloop3_A', 'closedloop3_B']]\ntype: ['6d', '6d', '6d']\nname_mot: ['mot1_rod1', 'mot1_rod2']\n",
            vec![ClosureKind::Weld; 3],
            ["mot1_rod1", "mot1_rod2"],
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (urdf, yaml, kinds, motors) in cases {
        let sidecar = dir.path().join("robot.yaml");
        std::fs::write(&sidecar, yaml).unwrap();
        let m = load(&sidecar, Some(&shared.join(urdf))).unwrap();
        assert_eq!(
            m.closures.iter().map(|c| c.kind).collect::<Vec<_>>(),
            kinds,
            "{urdf}"
        );
        let actuated: Vec<&str> = m
            .actuated()
            .iter()
            .map(|&j| m.tree.joints[j].name.as_str())
            .collect();
        assert_eq!(actuated.len(), 2);
        assert!(
            motors.iter().all(|n| actuated.contains(n)),
            "{urdf}: {actuated:?}"
        );
        for c in &m.closures {
            // A joint name resolves to the joint's child link.
            for f in [&c.a, &c.b] {
                let link = match m.tree.joint_index(&f.name) {
                    Some(j) => m.tree.joints[j].child,
                    None => m.tree.link_index(&f.name).unwrap(),
                };
                assert_eq!(f.link, link, "{urdf}: {}", f.name);
            }
        }
    }
}

#[test]
fn prescribed_platform_coordinates_need_a_platform() {
    let urdf = r#"<robot name="r"><link name="b"/><link name="l"/>
      <joint name="j" type="prismatic"><parent link="b"/><child link="l"/><axis xyz="1 0 0"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    let text = "workspace:\n  prescribe: {x: 1 mm}\n";
    let e = paratol::model::load_from_str(
        text,
        std::path::Path::new("w.yaml"),
        Some((urdf, std::path::Path::new("w.urdf"))),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("w.yaml:") && e.contains("platform"), "{e}");
}

// ---- Issue 10, findings 7, 8 and 10: the reproducers, generated here ----

/// The error of `load_from_str` on a URDF text.
fn urdf_err(urdf: &str) -> String {
    match paratol::model::Tree::from_urdf_str(urdf, Path::new("r.urdf")) {
        Ok(_) => panic!("expected an error for:\n{urdf}"),
        Err(e) => e.to_string(),
    }
}

/// A chain robot of `n` links `l0 … l{n-1}` joined by revolute joints 0.1 m apart.
fn chain_urdf(n: usize) -> String {
    let mut t = String::from("<robot name=\"chain\">\n");
    for i in 0..n {
        t.push_str(&format!("<link name=\"l{i}\"/>\n"));
    }
    for i in 1..n {
        t.push_str(&format!(
            "<joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"0.1 0 0\"/><axis xyz=\"0 0 1\"/>\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n",
            i - 1
        ));
    }
    t + "</robot>\n"
}

#[test]
fn absurd_initial_values_are_input_errors() {
    // Finding 7: `initial: {motor: 1e200}` made the mobility SVD spin.
    let e = err("workspace:\n  initial: {leg1_q1: 1e200}\n");
    names(&e, &["t.yaml:2:", "leg1_q1", "beyond any sensible angle"]);
    // A slide's value is a length, judged against the robot's extent (here 1.5 m).
    let e = err("workspace:\n  initial: {slide: 1e200}\n");
    names(
        &e,
        &[
            "t.yaml:2:",
            "workspace.initial.slide",
            "beyond any sensible length",
        ],
    );
    let e = err("workspace:\n  prescribe:\n    x: {from: 0, to: 1e155, step: 1e150}\n");
    names(&e, &["t.yaml:3:", "workspace.prescribe.x"]);
    // Well inside the limits: loads.
    load_str("workspace:\n  initial: {leg1_q1: 30 deg, slide: 100 mm}\n").unwrap();
}

#[test]
fn absurd_clearances_and_offsets_are_input_errors() {
    // Finding 7: a clearance of 1.7e308 m took 16 s and 2652 SOCPs at one pose.
    let e = err(&GOOD.replace("29 um", "1.7e308"));
    names(
        &e,
        &[
            "t.yaml:7:",
            "radial_translation",
            "beyond any sensible length",
        ],
    );
    let e = err("closures:\n  - {a: leg2_tip, b: platform, offset_a: {xyz: [0, 1e9 km, 0]}}\n");
    names(&e, &["t.yaml:2:", "unknown unit `km`"]);
    let e = err("closures:\n  - {a: leg2_tip, b: platform, offset_a: {xyz: [0, 1e9, 0]}}\n");
    names(&e, &["t.yaml:2:", "closures.leg2_tip.offset_a.xyz"]);
    let e = err(&GOOD.replace("1 mrad", "1e9 rad"));
    names(&e, &["t.yaml:7:", "beyond any sensible angle"]);
}

#[test]
fn overflow_after_unit_conversion_is_rejected_at_its_line() {
    // Finding 8: `young: 1e300 GPa` passed check and failed later as
    // `conic problem: P.nzval[0]: not finite`, with no file, line or key.
    let e = err("links:\n  leg1_a:\n    beam: {radius: 1 mm, young: 1e300 GPa, poisson: 0.3}\n");
    names(
        &e,
        &[
            "t.yaml:3:",
            "links.leg1_a.beam.young",
            "`1e300 GPa` overflows",
        ],
    );
    let e = err("joints:\n  slide:\n    stiffness: [1, 1, 1, 1e305 kN/mm, 1, 1]\n");
    names(&e, &["t.yaml:3:", "overflows"]);
    // Finite but absurd material values, and section constants that underflow.
    let e = err("joints:\n  slide:\n    stiffness: [1, 1, 1, 1e40, 1, 1]\n");
    names(&e, &["t.yaml:3:", "beyond any sensible"]);
    let e = err("links:\n  leg1_a:\n    beam: {radius: 1e-100 m, young: 60 GPa, poisson: 0.3}\n");
    names(
        &e,
        &["t.yaml:2:", "link `leg1_a`", "not a finite positive matrix"],
    );
}

#[test]
fn urdf_limits_are_validated_with_the_joint_and_its_line() {
    let bad = URDF.replace(
        r#"<limit lower="-3" upper="3" effort="0" velocity="0"/></joint>
  <joint name="leg1_inner_a""#,
        r#"<limit lower="nan" upper="3" effort="0" velocity="0"/></joint>
  <joint name="leg1_inner_a""#,
    );
    let e = urdf_err(&bad);
    names(&e, &["r.urdf: line 4:", "joint `leg1_q1`", "finite"]);
    let bad = URDF.replace(
        r#"<axis xyz="0 1 0"/><limit lower="-1" upper="1""#,
        r#"<axis xyz="0 1 0"/><limit lower="1" upper="-1""#,
    );
    let e = urdf_err(&bad);
    names(
        &e,
        &[
            "line 16:",
            "joint `slide`",
            "lower limit 1 above its upper limit -1",
        ],
    );
}

#[test]
fn large_inputs_are_linear() {
    // Finding 7: each of these was quadratic (seconds to minutes); they must now
    // load or fail at once. No time is asserted; the scaling is measured by hand
    // (tests/fuzz_inputs.rs, `scaling_of_large_inputs`).
    // 1. A quantity of n digits then n letters (a number, then a unit that is not).
    let n = 200_000;
    let digits = format!("{}7", "0".repeat(n - 1));
    let e = err(&GOOD.replace("29 um", &format!("\"{digits}{}\"", "q".repeat(n))));
    names(&e, &["t.yaml:7:", "unknown unit", "bytes)"]);
    let e = err(&GOOD.replace("29 um", &format!("\"{}{}\"", "7".repeat(n), "q".repeat(n))));
    names(&e, &["t.yaml:7:", "not a finite number"]);
    assert!(
        e.len() < 1000,
        "the message quotes the whole value: {} bytes",
        e.len()
    );
    // 2. 99 999 joint keys (the most a map may have is 100 000), the first repeated
    // at the end: found at the repeat.
    let mut text = String::from("joints:\n");
    for i in 0..99_999 {
        text.push_str(&format!("  \"leg*_{i}\": {{}}\n"));
    }
    text.push_str("  \"leg*_0\": {}\n");
    let e = err(&text);
    names(&e, &["t.yaml:100001:3:", "appears twice"]);
    // 3. A tree of 16 000 links.
    let urdf = chain_urdf(16_000);
    let t = paratol::model::Tree::from_urdf_str(&urdf, Path::new("c.urdf")).unwrap();
    assert_eq!(t.links.len(), 16_000);
    assert_eq!(t.link_index("l15999"), Some(15_999));
    assert!(t.joints.iter().all(|j| j.parent < j.child));
    // 4. "Did you mean" with a 10 MB name: refused before any comparison, a short
    // message; a long name under the limit gets no suggestion either.
    let e = err(&format!("platform: {}\n", "p".repeat(10 << 20)));
    names(
        &e,
        &["t.yaml:1:", "platform: the name", "longer than 1024 bytes"],
    );
    assert!(
        e.len() < 1000 && !e.contains("did you mean"),
        "{} bytes",
        e.len()
    );
    let e = err(&format!("platform: {}\n", "p".repeat(1000)));
    names(&e, &["t.yaml:1:", "no link or joint named"]);
    assert!(!e.contains("did you mean"), "{e}");
}

#[test]
fn every_yaml_error_has_a_line() {
    // Finding 10: a repeated top-level key was reported at the mapping's start.
    let e = err(&format!("{GOOD}platform: leg1_b\n"));
    names(&e, &["t.yaml:8:1:", "duplicate field `platform`"]);
    let e = err("joints:\n  slide: {}\n  leg1_q1: {}\n  slide: {}\n");
    names(&e, &["t.yaml:4:3:", "appears twice"]);
    // A second YAML document.
    let e = err(&format!("{GOOD}---\nplatform: leg1_b\n"));
    names(&e, &["t.yaml:8:", "more than one document"]);
    // Two closures with one name.
    let e = err("closures:\n  - {a: leg2_tip, b: platform}\n  - {a: leg1_a, b: leg2_a}\n  - {a: leg2_tip, b: platform}\n");
    names(
        &e,
        &["t.yaml:4:", "two closures are named `leg2_tip~platform`"],
    );
    // Invalid UTF-8 (from a file).
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("r.urdf"), URDF).unwrap();
    let sidecar = dir.path().join("r.yaml");
    std::fs::write(&sidecar, b"platform: platform\nbase: b\xffse\n").unwrap();
    let e = load(&sidecar, None).unwrap_err().to_string();
    names(&e, &["r.yaml:2:8:", "invalid UTF-8"]);
}

#[test]
fn every_urdf_error_has_a_line() {
    // Finding 10: parse errors, cycles and two roots came without a line.
    let e = urdf_err(&URDF.replace(
        "</joint>\n  <joint name=\"leg1_tool\"",
        "</jiont>\n  <joint name=\"leg1_tool\"",
    ));
    names(&e, &["line 7:", "not a readable URDF"]);
    let e = urdf_err(&URDF.replace(
        r#"<origin xyz="0.3 0 0"/>"#,
        r#"<origin xyz="0.3 zero 0"/>"#,
    ));
    names(&e, &["line 7:", "not a readable URDF"]);
    // A cycle: leg2_a → leg2_b → leg2_tip → leg2_a, beside the root.
    let cycle = URDF.replace(
        r#"<parent link="base"/><child link="leg2_a"/>"#,
        r#"<parent link="leg2_tip"/><child link="leg2_a"/>"#,
    );
    let e = urdf_err(&cycle);
    names(
        &e,
        &[
            "line ",
            "`leg2_q1`",
            "`leg2_b`",
            "`leg2_inner_a`",
            "form a cycle",
        ],
    );
    let e = urdf_err(&URDF.replace(
        r#"<link name="slider"/>"#,
        r#"<link name="slider"/><link name="stray"/>"#,
    ));
    names(&e, &["line 3:", "2 root links", "stray"]);
    let e = urdf_err(&URDF.replace(
        r#"<child link="leg2_tip"/>"#,
        r#"<child link="leg2_tipp"/>"#,
    ));
    names(&e, &["line 14:", "`leg2_tipp`", "did you mean `leg2_tip`"]);
}
