//! Revolute and prismatic cuts. The planar five-bar of robots/five_bar.urdf with
//! its distal pin written three ways: (A) the explicit URDF joint `pin`, the loop
//! cut by a weld after it; (B) `pin` frozen (`joint_type: FIXED`) and the loop
//! cut by a `revolute` closure at the pin, axis z; (C) the same cut as two
//! `point` closures 10 mm apart on the pin axis. The three are the same
//! mechanism: dof, mobility, t*, energy and the certified bounds agree, and the
//! wrench through the cut carries no moment about the pin. A wrong axis (or an
//! axis read in the wrong frame) locks the pin, which the dof catches.

use std::path::{Path, PathBuf};

use paratol::kin::{mobility, Data};
use paratol::linear::fd::fd_closure_rows;
use paratol::linear::{linear_model, Layout};
use paratol::model::{load, Model};
use paratol::problem::SourceSet;
use paratol::sweep::{assemble_initial, sweep, PoseSettings};

const COMMON: &str = "platform: distal_2_end
actuated: [mot1, mot2]
joints:
  pass1: {clearance: {radial_rotation: 1e-3 rad, axial_rotation: 10 rad, radial_translation: 20 um, axial_translation: 20 um}}
  pass2:
    clearance: {radial_rotation: 1e-3 rad, axial_rotation: 10 rad, radial_translation: 20 um, axial_translation: 20 um}
    geometric_error: {value: [2e-3 rad, -1e-3 rad, 3e-4 rad, 40 um, -30 um, 10 um]}
  distal_2_end_fix: {geometric_error: {value: [0 rad, 0 rad, 2e-4 rad, 15 um, -5 um, 0 um]}}
links:
  distal_1: {beam: {radius: 5 mm, young: 70 GPa, poisson: 0.33}}
workspace: {prescribe: {x: 12 mm, y: 385 mm}, initial: {mot1: 0.05 rad, mot2: -0.03 rad}}
";

const EXPLICIT: &str = "closures: [{a: tip, b: distal_2_end, type: weld}]\n";
const REVOLUTE: &str = "joint_name: [pin]\njoint_type: [FIXED]\n\
    closures: [{a: tip, b: distal_2_end, type: revolute}]\n";
const TWO_POINTS: &str = "joint_name: [pin]\njoint_type: [FIXED]\n\
    closures:\n  - {a: tip, b: distal_2_end, type: point, name: up, offset_a: {xyz: [0, 0, 5 mm]}, offset_b: {xyz: [0, 0, 5 mm]}}\n  \
    - {a: tip, b: distal_2_end, type: point, name: down, offset_a: {xyz: [0, 0, -5 mm]}, offset_b: {xyz: [0, 0, -5 mm]}}\n";

fn urdf() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/five_bar.urdf")
}

fn variant(closures: &str) -> Model {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("cut.yaml");
    std::fs::write(&path, format!("{COMMON}{closures}")).unwrap();
    load(&path, Some(&urdf())).unwrap_or_else(|e| panic!("{e}"))
}

/// The same with no `initial:` actuator values: a cut that locks the pin leaves one
/// motion, which two actuators held at arbitrary values could not both reach.
fn variant_at_zero(closures: &str) -> Model {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("cut.yaml");
    let common = COMMON.replace(", initial: {mot1: 0.05 rad, mot2: -0.03 rad}", "");
    assert_ne!(common, COMMON);
    std::fs::write(&path, format!("{common}{closures}")).unwrap();
    load(&path, Some(&urdf())).unwrap_or_else(|e| panic!("{e}"))
}

/// (dof, mobility, locked) at the assembled initial pose.
fn counts(model: &Model) -> (usize, Option<usize>, Option<usize>) {
    let mut data = Data::new(model);
    assert!(assemble_initial(model, &mut data).converged);
    let m = mobility(model, &data);
    (m.dof, m.mobility, m.locked_mobility)
}

#[test]
fn a_revolute_cut_is_the_pin_it_replaces() {
    let models = [variant(EXPLICIT), variant(REVOLUTE), variant(TWO_POINTS)];
    for m in &models {
        assert_eq!(counts(m), (2, Some(2), Some(0)));
    }
    let run = |set: SourceSet| -> Vec<_> {
        let settings = PoseSettings::new(set);
        models
            .iter()
            .map(|m| {
                sweep(m, &settings, 1, &|| {}).unwrap().records[0]
                    .analysis
                    .clone()
            })
            .map(|a| a.expect("reachable"))
            .collect()
    };
    let rel = |p: f64, q: f64| (p - q).abs() / p.abs().max(q.abs()).max(1e-300);
    // All sources: the geometric errors are larger than the clearances, so the robot
    // is forced (t* > 1) and the energy is positive.
    let a = run(SourceSet::All);
    assert!(
        a[0].assembly_margin > 1.0 && a[0].energy > 0.0,
        "{}",
        a[0].assembly_margin
    );
    for (k, x) in a.iter().enumerate().skip(1) {
        assert!(
            rel(x.assembly_margin, a[0].assembly_margin) < 1e-6,
            "{k}: t*"
        );
        assert!(
            rel(x.energy, a[0].energy) < 1e-5,
            "{k}: energy {} vs {}",
            x.energy,
            a[0].energy
        );
    }
    // Clearances only: the certified bounds of the three overlap within the gaps.
    let c = run(SourceSet::Clearances);
    let gap = models[0].gaps;
    for (k, x) in c.iter().enumerate() {
        for (p, q, g) in [
            (&x.orientation, &c[0].orientation, gap.orientation),
            (&x.position, &c[0].position, gap.position),
        ] {
            assert!(p.ub - p.lb <= g * (1.0 + 1e-9), "{k}: {p:?}");
            assert!(
                p.lb <= q.ub + 1e-12 && q.lb <= p.ub + 1e-12,
                "{k}: {p:?} vs {q:?}"
            );
        }
    }
    assert!(c[0].position.lb > 20e-6, "{:?}", c[0].position);
    // The wrench through the revolute cut: no moment about the pin (z), and the
    // same force as through the explicit pin's weld.
    let w_weld = a[0].closure_wrenches[0];
    let w_rev = a[1].closure_wrenches[0];
    assert!(w_rev[2].abs() <= 1e-9 * w_rev.norm(), "{w_rev:?}");
    assert!(w_weld[2].abs() <= 1e-6 * w_weld.norm(), "{w_weld:?}");
    assert!(
        (w_rev - w_weld).norm() <= 1e-4 * w_weld.norm(),
        "{w_rev:?} vs {w_weld:?}"
    );
}

#[test]
fn the_axis_is_read_in_frame_a() {
    // Across the pin, the frames may only share z: an x axis locks the pin.
    let x = variant_at_zero(&REVOLUTE.replace("type: revolute", "type: revolute, axis: [1, 0, 0]"));
    assert_eq!(counts(&x).0, 1);
    // Frame a turned a quarter turn about x: its y is the pin axis.
    let turned = "joint_name: [pin]\njoint_type: [FIXED]\n\
        closures: [{a: tip, b: distal_2_end, type: revolute, axis: AXIS, \
        offset_a: {rpy: [90 deg, 0, 0]}, offset_b: {rpy: [90 deg, 0, 0]}}]\n";
    assert_eq!(
        counts(&variant_at_zero(&turned.replace("AXIS", "[0, 1, 0]"))).0,
        2
    );
    assert_eq!(
        counts(&variant_at_zero(&turned.replace("AXIS", "[0, 0, 1]"))).0,
        1
    );
}

/// The closure rows of revolute and prismatic cuts against central differences of
/// the nonlinear closure residual, at a pose where the cut frames are turned
/// against each other about the pin (revolute) and apart along the axis (prismatic).
#[test]
fn cut_rows_match_finite_differences() {
    for closures in [
        "joint_name: [pin]\njoint_type: [FIXED]\nclosures: [{a: tip, b: distal_2_end, type: revolute}]\n",
        // The slider: frame b 3 cm along the shared axis (x of tip), orientation shared.
        "joint_name: [pin]\njoint_type: [FIXED]\nclosures: [{a: tip, b: distal_2_end, type: prismatic, \
         axis: [0, 1, 0], offset_b: {xyz: [0, -30 mm, 0]}}]\n",
    ] {
        let model = variant(closures);
        let mut data = Data::new(&model);
        let init = assemble_initial(&model, &mut data);
        assert!(init.converged, "{closures}");
        let layout = Layout::new(&model);
        let lin = linear_model(&model, &data, &layout);
        for (s, &col) in layout.vars.iter().zip(&layout.offsets) {
            let fd = fd_closure_rows(&model, &init.q, s, 1e-7);
            let rows = lin.closure.columns(col, s.width());
            let err = (&fd - rows).amax();
            assert!(err < 1e-6, "{closures}: {}: {err:e}\n{fd}\n{rows}", s.label(&model));
        }
    }
}

/// Play of the pin, once on the explicit URDF joint and once on the revolute cut
/// (and on the cut written with frame `a` turned, its axis then y): the same
/// clearance gives the same t*, energy and certified bounds. Radial and axial
/// play differ, so reading them in a wrong frame would change the bounds.
#[test]
fn a_clearance_on_the_cut_is_the_clearance_of_the_pin() {
    let play = "{radial_rotation: 0.5 mrad, axial_rotation: 10 rad, radial_translation: 15 um, axial_translation: 2 um}";
    // `joints:` is in COMMON: the pin's entry goes into it.
    let with_pin = |closures: &str, pin: &str| {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("cut.yaml");
        let text = COMMON.replace("joints:\n", &format!("joints:\n{pin}"));
        std::fs::write(&path, format!("{text}{closures}")).unwrap();
        load(&path, Some(&urdf())).unwrap_or_else(|e| panic!("{e}"))
    };
    let models = [
        with_pin(EXPLICIT, &format!("  pin: {{clearance: {play}}}\n")),
        with_pin(
            &REVOLUTE.replace(
                "type: revolute",
                &format!("type: revolute, clearance: {play}"),
            ),
            "",
        ),
        with_pin(
            &format!(
                "joint_name: [pin]\njoint_type: [FIXED]\nclosures: [{{a: tip, b: distal_2_end, \
                 type: revolute, axis: [0, 1, 0], offset_a: {{rpy: [90 deg, 0, 0]}}, \
                 offset_b: {{rpy: [90 deg, 0, 0]}}, clearance: {play}}}]\n"
            ),
            "",
        ),
    ];
    let rel = |p: f64, q: f64| (p - q).abs() / p.abs().max(q.abs()).max(1e-300);
    let gap = models[0].gaps;
    for set in [SourceSet::All, SourceSet::Clearances] {
        let settings = PoseSettings::new(set);
        let a: Vec<_> = models
            .iter()
            .map(|m| {
                sweep(m, &settings, 1, &|| {}).unwrap().records[0]
                    .analysis
                    .clone()
            })
            .map(|a| a.expect("reachable"))
            .collect();
        for (k, x) in a.iter().enumerate() {
            assert!(
                rel(x.assembly_margin, a[0].assembly_margin) < 1e-6,
                "{k}: t*"
            );
            assert!(rel(x.energy, a[0].energy) < 1e-5, "{k}: energy");
            if set == SourceSet::Clearances {
                for (p, q, g) in [
                    (&x.orientation, &a[0].orientation, gap.orientation),
                    (&x.position, &a[0].position, gap.position),
                ] {
                    assert!(p.ub - p.lb <= g * (1.0 + 1e-9), "{k}: {p:?}");
                    assert!(
                        p.lb <= q.ub + 1e-12 && q.lb <= p.ub + 1e-12,
                        "{k}: {p:?} vs {q:?}"
                    );
                }
            }
        }
        if set == SourceSet::All {
            // The pin's play lowers t* below that of the same robot without it.
            let without = sweep(&variant(REVOLUTE), &settings, 1, &|| {})
                .unwrap()
                .records[0]
                .analysis
                .clone()
                .expect("reachable");
            assert!(a[1].assembly_margin < without.assembly_margin * (1.0 - 1e-3));
        }
    }
}
