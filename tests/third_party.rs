//! Other people's parallel robots (tests/data/third_party, see SOURCES.md there)
//! load, assemble and give the mobility numbers of robots/EXPECTED.md.
//!
//! The Gepetto models are loaded with their own Extended-URDF sidecars, quoted
//! verbatim in SOURCES.md: each text is written into a temporary folder as
//! `robot.yaml` and the vendored URDF (byte-for-byte the origin's, tests/data/third_party)
//! is passed as the `robot` argument. The Omnid delta uses our
//! tests/third_party/omnid_delta_ruu.yaml.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector};

use paratol::kin::jacobian::{closure_jacobian, closure_residual, platform_jacobian};
use paratol::kin::mobility::rank_and_null;
use paratol::kin::{assemble, forward_kinematics, mobility, AssemblyOptions, Data, Prescribed};
use paratol::linear::{Layout, SourceKind};
use paratol::model::{load, ClosureKind, JointKind, JointRole, Model};
use paratol::sweep::{assemble_grid, assemble_initial, Grid};

mod common;

/// The vendored third-party robots: see `common::third_party`.
fn shared() -> PathBuf {
    common::third_party("")
}

/// Closure residual of an assembled pose (m and rad).
const RESIDUAL_TOL: f64 = 1e-10;

/// The solve for the joint values compared to 1e-9 rad: the default residual
/// tolerance (1e-11) leaves joint errors up to ~1e-8 rad on the planar delta,
/// whose closure Jacobian has a smallest nonzero singular value of 9e-4.
const TIGHT: AssemblyOptions = AssemblyOptions {
    max_iterations: 200,
    tolerance: 1e-14,
    polish: 1e-15,
    max_step: 0.3,
};

/// `robots/5bar_linkage_iso3d/robot.yaml` of Gepetto/example-parallel-robots.
const FIVE_BAR_YAML: &str = "closed_loop: [['closedloop3D_1B', 'closedloop3D_1A']]
type: ['3d']
name_mot: ['mot2', 'mot1']
";

/// `robots/robot_delta/robot.yaml` of Gepetto/example-parallel-robots.
const PLANAR_DELTA_YAML: &str = "closed_loop: [['closedloop1_A', 'closedloop1_B'], ['closedloop2_B', 'closedloop2_A'], ['closedloop3_A', 'closedloop3_B']]
type: ['6d', '6d', '6d']
name_mot: ['mot1_rod1', 'mot1_rod2']
";

/// Load a quoted sidecar (checked to be verbatim in SOURCES.md) on a shared URDF.
fn load_quoted(dir: &Path, yaml: &str, urdf: &str) -> Model {
    let sources = std::fs::read_to_string(dir.join("SOURCES.md")).expect("SOURCES.md is readable");
    for line in yaml.lines() {
        assert!(
            sources.contains(line),
            "`{line}` is not quoted in SOURCES.md"
        );
    }
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let sidecar = tmp.path().join("robot.yaml");
    std::fs::write(&sidecar, yaml).expect("the sidecar is written");
    load(&sidecar, Some(&dir.join(urdf))).unwrap_or_else(|e| panic!("{urdf}: {e}"))
}

fn joint(model: &Model, name: &str) -> usize {
    model
        .tree
        .joint_index(name)
        .unwrap_or_else(|| panic!("no joint {name}"))
}

fn q_index(model: &Model, name: &str) -> usize {
    model.tree.joints[joint(model, name)]
        .q_index
        .expect("a moving joint")
}

fn count_kind(model: &Model, kind: JointKind) -> usize {
    model.tree.joints.iter().filter(|j| j.kind == kind).count()
}

fn names(model: &Model, joints: &[usize]) -> Vec<String> {
    joints
        .iter()
        .map(|&j| model.tree.joints[j].name.clone())
        .collect()
}

/// Null space (n_q × k) of the closure Jacobian with the given joints held.
fn null_with_held(model: &Model, data: &Data, held: &[usize]) -> DMatrix<f64> {
    let jc = closure_jacobian(model, data);
    let mut m = DMatrix::zeros(jc.nrows() + held.len(), jc.ncols());
    m.rows_mut(0, jc.nrows()).copy_from(&jc);
    for (k, &j) in held.iter().enumerate() {
        m[(
            jc.nrows() + k,
            model.tree.joints[j].q_index.expect("moving"),
        )] = 1.0;
    }
    rank_and_null(&m).1
}

/// Translation and rotation residual of each closure at `q` (m, rad).
fn gaps(model: &Model, q: &DVector<f64>) -> Vec<(f64, DVector<f64>)> {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q);
    let r = closure_residual(model, &data);
    let mut k = 0;
    let mut out = Vec::new();
    for c in &model.closures {
        let block = r.rows(k, c.kind.rows()).into_owned();
        k += c.kind.rows();
        out.push((block.rows(c.kind.rows() - 3, 3).norm(), block));
    }
    out
}

fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0 * PI);
    if d > PI {
        d - 2.0 * PI
    } else {
        d
    }
}

fn assert_assembled(what: &str, a: &paratol::kin::Assembly) {
    assert!(a.converged, "{what}: {a:?}");
    assert!(
        a.residual_m <= RESIDUAL_TOL && a.residual_rad <= RESIDUAL_TOL,
        "{what}: {a:?}"
    );
}

#[test]
fn gepetto_five_bar_iso3d() {
    let dir = shared();
    let mut model = load_quoted(&dir, FIVE_BAR_YAML, "gepetto_5bar_iso3d.urdf");
    assert_eq!((model.tree.links.len(), model.tree.joints.len()), (9, 8));
    assert_eq!(
        (
            count_kind(&model, JointKind::Revolute),
            count_kind(&model, JointKind::Fixed)
        ),
        (5, 3)
    );
    assert_eq!(model.closures.len(), 1);
    assert_eq!(model.closures[0].kind, ClosureKind::Point);
    let mut act = names(&model, &model.actuated());
    act.sort();
    assert_eq!(act, ["mot1", "mot2"]);
    assert!(model.platform.is_none());

    // q = 0: the pin points are (4.263, 0, 0.524) mm apart (EXPECTED.md, printed to 1 µm).
    let (d, r) = &gaps(&model, &DVector::zeros(model.tree.n_q))[0];
    assert!(
        (d * 1e3 - 4.263f64.hypot(0.524)).abs() <= 0.001,
        "gap at q = 0: {d} m"
    );
    for (got, want) in r.iter().zip([4.263, 0.0, 0.524]) {
        assert!(
            (got.abs() * 1e3 - want).abs() <= 0.0005,
            "gap at q = 0: {r} m"
        );
    }

    // From q = 0 with the actuators free, then the first-order counts.
    let mut data = Data::new(&model);
    let a = assemble_initial(&model, &mut data);
    assert_assembled("gepetto 5-bar from q = 0", &a);
    let mob = mobility(&model, &data);
    assert_eq!(
        (mob.dof, mob.redundant_rows, mob.mobility),
        (2, 0, None),
        "{mob:?}"
    );
    assert_eq!(
        null_with_held(&model, &data, &model.actuated()).ncols(),
        0,
        "locked motions"
    );

    // Actuators held at 0: the passive joints are unique.
    let held = [
        Prescribed::Joint(joint(&model, "mot1"), 0.0),
        Prescribed::Joint(joint(&model, "mot2"), 0.0),
    ];
    let a = assemble(
        &model,
        &mut data,
        &DVector::zeros(model.tree.n_q),
        &held,
        &TIGHT,
    );
    assert_assembled("gepetto 5-bar, actuators at 0", &a);
    for (name, want) in [
        ("mot1", 0.0),
        ("mot2", 0.0),
        ("free1", -0.001414977562),
        ("free2", 0.006110816892),
        ("freeortho", 0.0),
    ] {
        let got = a.q[q_index(&model, name)];
        assert!(
            angle_diff(got, want).abs() <= 1e-9,
            "{name}: {got} vs {want} rad"
        );
    }
    // `freeortho` takes no part in any first-order motion.
    forward_kinematics(&model, &mut data, &a.q);
    let null = rank_and_null(&closure_jacobian(&model, &data)).1;
    assert_eq!(null.ncols(), 2);
    assert!(
        null.row(q_index(&model, "freeortho")).norm() <= 1e-9,
        "freeortho moves: {null}"
    );

    // With the tip as the platform: 2 directions, none locked.
    let tip = model
        .tree
        .link_index("closedloop3D_1A")
        .expect("the tip link");
    model.platform = Some(model.link_frame(tip));
    let mob = mobility(&model, &data);
    assert_eq!(
        (mob.mobility, mob.locked_mobility, mob.idle_dof),
        (Some(2), Some(0), Some(0)),
        "{mob:?}"
    );
}

#[test]
fn gepetto_planar_delta() {
    let dir = shared();
    let model = load_quoted(&dir, PLANAR_DELTA_YAML, "gepetto_planar_delta.urdf");
    assert_eq!((model.tree.links.len(), model.tree.joints.len()), (16, 15));
    assert_eq!(
        (
            count_kind(&model, JointKind::Revolute),
            count_kind(&model, JointKind::Fixed)
        ),
        (14, 1)
    );
    let links: Vec<(String, String)> = model
        .closures
        .iter()
        .map(|c| {
            (
                model.tree.links[c.a.link].name.clone(),
                model.tree.links[c.b.link].name.clone(),
            )
        })
        .collect();
    let want = [
        ("sphere_6", "sphere_3"),
        ("sphere_2", "sphere_4"),
        ("sphere_5", "sphere"),
    ];
    assert_eq!(links, want.map(|(a, b)| (a.to_string(), b.to_string())));
    assert!(model.closures.iter().all(|c| c.kind == ClosureKind::Weld));

    // q = 0: gaps (mm) and turns about x (rad), EXPECTED.md's printed precision.
    let at_zero = gaps(&model, &DVector::zeros(model.tree.n_q));
    for ((d, r), (mm, rad)) in at_zero
        .iter()
        .zip([(9.74, 1.9618), (22.12, PI / 2.0), (29.79, PI)])
    {
        assert!((d * 1e3 - mm).abs() <= 0.005, "gap {d} m, expected {mm} mm");
        let turn = r.rows(0, 3).norm();
        assert!(
            (turn - rad).abs() <= 5e-5 && (r[0].abs() - turn).abs() <= 1e-9,
            "turn {r}, expected {rad} rad about x"
        );
    }

    // From q = 0 with the actuators free (the crate's own solve).
    let mut data = Data::new(&model);
    let a = assemble_initial(&model, &mut data);
    assert_assembled("planar delta from q = 0", &a);
    let mob = mobility(&model, &data);
    assert_eq!(
        (mob.rank, mob.redundant_rows, mob.dof, mob.mobility),
        (9, 9, 5, None),
        "{mob:?}"
    );
    check_idle_spins(&model, &data);

    // Actuators held at 0: the non-idle joints are unique, the spins only up to A + B.
    let held = [
        Prescribed::Joint(joint(&model, "mot1_rod1"), 0.0),
        Prescribed::Joint(joint(&model, "mot1_rod2"), 0.0),
    ];
    let a = assemble(
        &model,
        &mut data,
        &DVector::zeros(model.tree.n_q),
        &held,
        &TIGHT,
    );
    assert_assembled("planar delta, actuators at 0", &a);
    let q = |name: &str| a.q[q_index(&model, name)];
    for (name, want) in [
        ("free1_rod1", 0.195349531107),
        ("free2_rod1", 0.174178946882),
        ("free1_rod2", 0.175038892248),
        ("free1_rod3", 0.0),
        ("free2_rod3", -1.308996938996),
        ("free3_rod3", 1.484035831244),
    ] {
        assert!(
            angle_diff(q(name), want).abs() <= 1e-9,
            "{name}: {} vs {want} rad",
            q(name)
        );
    }
    for (k, a_min_norm) in [
        (1, -0.238886987498),
        (2, -0.687293425161),
        (3, -1.472691588558),
    ] {
        let diff = q(&format!("closedloop{k}_A")) - q(&format!("closedloop{k}_B"));
        assert!(
            angle_diff(diff, 2.0 * a_min_norm).abs() <= 1e-9,
            "closedloop{k}: A − B = {diff}"
        );
    }
    forward_kinematics(&model, &mut data, &a.q);
    check_idle_spins(&model, &data);
}

/// dof 5 = 2 driven by the actuators + 3 idle spins: with the actuators held,
/// exactly the motions closedloopN_A = closedloopN_B remain.
fn check_idle_spins(model: &Model, data: &Data) {
    let free = null_with_held(model, data, &[]);
    assert_eq!(free.ncols(), 5);
    let act: Vec<usize> = model
        .actuated()
        .iter()
        .map(|&j| model.tree.joints[j].q_index.expect("moving"))
        .collect();
    let driven = DMatrix::from_fn(act.len(), free.ncols(), |r, c| free[(act[r], c)]);
    assert_eq!(
        driven.rank(1e-9),
        2,
        "the actuators do not drive 2 of the 5 motions"
    );
    let locked = null_with_held(model, data, &model.actuated());
    assert_eq!(locked.ncols(), 3, "motions with the actuators held");
    let mut spins = DMatrix::zeros(model.tree.n_q, 3);
    for k in 0..3 {
        for side in ["A", "B"] {
            spins[(q_index(model, &format!("closedloop{}_{side}", k + 1)), k)] = 0.5f64.sqrt();
        }
    }
    // Same subspace: equal orthogonal projectors.
    let d = (&locked * locked.transpose() - &spins * spins.transpose()).norm();
    assert!(
        d <= 1e-9,
        "locked motions are not the three spins (|ΔP| = {d:e}):\n{locked}"
    );
    let moving: Vec<String> = (0..model.tree.n_q)
        .filter(|&i| locked.row(i).norm() > 1e-6)
        .map(|i| model.tree.joints[model.tree.q_joint[i]].name.clone())
        .collect();
    assert!(
        moving.len() == 6 && moving.iter().all(|n| n.starts_with("closedloop")),
        "{moving:?}"
    );
}

#[test]
fn omnid_delta_ruu() {
    let dir = shared();
    let sidecar =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/third_party/omnid_delta_ruu.yaml");
    let model =
        load(&sidecar, Some(&dir.join("omnid_delta_ruu.urdf"))).unwrap_or_else(|e| panic!("{e}"));
    let tree = &model.tree;
    assert_eq!(
        (tree.links.len(), tree.joints.len(), tree.n_q),
        (20, 19, 15)
    );
    let kinds = [
        JointKind::Revolute,
        JointKind::Continuous,
        JointKind::Prismatic,
        JointKind::Fixed,
    ];
    assert_eq!(kinds.map(|k| count_kind(&model, k)), [3, 9, 3, 4]);
    assert_eq!(
        names(&model, &model.actuated()),
        ["theta_1", "theta_2", "theta_3"]
    );
    assert_eq!(model.joints_with(JointRole::Passive).len(), 12);
    assert!(
        model.closures.len() == 3 && model.closures.iter().all(|c| c.kind == ClosureKind::Point)
    );
    let layout = Layout::new(&model);
    let count = |k: SourceKind| layout.count(k);
    let kinds = [
        SourceKind::Clearance,
        SourceKind::Geometric,
        SourceKind::Flexibility,
        SourceKind::Elasticity,
    ];
    assert_eq!(kinds.map(count), [9, 0, 0, 0]);

    // q = 0: every loop open by 0.686 m (printed to 1 mm).
    for (d, _) in gaps(&model, &DVector::zeros(tree.n_q)) {
        assert!((d - 0.686).abs() <= 0.0005, "gap at q = 0: {d} m");
    }
    let mut data = Data::new(&model);
    let a = assemble_initial(&model, &mut data);
    assert_assembled("omnid from its initial", &a);
    check_omnid_pose(&model, &data, "initial");

    let grid = Grid::new(&model).expect("the grid fits");
    assert_eq!(grid.poses.len(), 27);
    for (pose, a) in grid.poses.iter().zip(assemble_grid(&model, &grid)) {
        let at = format!("{:?} m", pose.coords);
        let a = a.unwrap_or_else(|| panic!("{at} was never tried"));
        assert_assembled(&at, &a);
        forward_kinematics(&model, &mut data, &a.q);
        check_omnid_pose(&model, &data, &at);
    }
}

/// dof 6, mobility 3 (pure translations), locked 0, idle 3 = the phi_i spins.
fn check_omnid_pose(model: &Model, data: &Data, at: &str) {
    let mob = mobility(model, data);
    assert_eq!((mob.dof, mob.redundant_rows), (6, 0), "{at}: {mob:?}");
    assert_eq!(
        (mob.mobility, mob.locked_mobility, mob.idle_dof),
        (Some(3), Some(0), Some(3)),
        "{at}: {mob:?}"
    );
    assert_eq!(
        names(model, &mob.idle_joints),
        ["phi_1", "phi_2", "phi_3"],
        "{at}"
    );
    let null = null_with_held(model, data, &[]);
    let twists = platform_jacobian(model, data, model.platform.as_ref().expect("platform")) * &null;
    assert!(
        twists.rows(0, 3).norm() <= 1e-9 * twists.norm(),
        "{at}: the platform turns"
    );
    assert_eq!(
        twists.rows(3, 3).rank(1e-9 * twists.norm()),
        3,
        "{at}: not 3 translations"
    );
}
