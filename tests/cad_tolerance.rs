//! CAD exports: closures that meet only to within
//! `closure_tolerance` load, report the dof and mobility of the ideal mechanism, and carry
//! their mismatch into the analyses as a measured error at the cut.

use std::path::{Path, PathBuf};

use paratol::kin::jacobian::closure_mismatches;
use paratol::kin::{forward_kinematics, mobility, Data, Mobility};
use paratol::model::{load, load_from_str, Model};
use paratol::problem::SourceSet;
use paratol::sweep::{assemble_initial, sweep, PoseSettings};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Mobility at the initial assembly, which must succeed.
fn initial_mobility(model: &Model) -> (Mobility, Data) {
    let mut data = Data::new(model);
    let init = assemble_initial(model, &mut data);
    assert!(
        init.converged,
        "assembles: {} m, {} rad",
        init.residual_m, init.residual_rad
    );
    forward_kinematics(model, &mut data, &init.q);
    (mobility(model, &data), data)
}

#[test]
fn spm_with_axes_off_the_centre_by_tenths_of_a_micron_has_dof_three() {
    let sidecar = root().join("tests/fixtures/spm_3rrr.yaml");
    for (urdf, cad) in [("spm_3rrr.urdf", false), ("spm_3rrr_cad.urdf", true)] {
        let model = load(&sidecar, Some(&root().join("tests/fixtures").join(urdf))).unwrap();
        let (m, data) = initial_mobility(&model);
        assert_eq!(
            (m.dof, m.mobility, m.locked_mobility, m.redundant_rows),
            (3, Some(3), Some(0), 6),
            "{urdf}"
        );
        let mismatch = closure_mismatches(&model, &data);
        assert!(mismatch.iter().all(|c| c.within_tolerance), "{mismatch:?}");
        let largest = mismatch.iter().map(|c| c.residual_m).fold(0.0, f64::max);
        if cad {
            // The axes miss the centre by 0.07–0.34 µm: the loops close to ~0.3 µm, and
            // the three near-free motions are reported (counted free, within tolerance).
            assert!((0.05e-6..1e-6).contains(&largest), "{largest}");
            assert_eq!(m.warnings.len(), 3, "{:?}", m.warnings);
            assert!(m
                .warnings
                .iter()
                .all(|w| w.counted_free && w.relative < w.line));
            assert!(m
                .warnings
                .iter()
                .all(|w| !w.joints.is_empty() && !w.closures.is_empty()));
        } else {
            assert!(largest < 1e-15, "{largest}");
            assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        }
    }
}

/// The five-bar of `tolerances/five_bar.yaml` at (0, 400 mm) with sharp gaps and a tenth of
/// its measured cut-end error (so that it assembles rigidly: t* = 0.114), its cut end moved
/// by `dz` out of the plane (no joint motion can absorb it), and `extra` sidecar text.
fn five_bar(dz: f64, extra: &str) -> paratol::Result<Model> {
    let sidecar = root().join("tolerances/five_bar.yaml");
    let text = std::fs::read_to_string(&sidecar).unwrap();
    let text = text
        .replace("x: {from: -50 mm, to: 50 mm, step: 25 mm}", "x: 0 mm")
        .replace("y: {from: 350 mm, to: 450 mm, step: 25 mm}", "y: 400 mm")
        .replace("orientation_gap: 1e-6 rad", "orientation_gap: 1e-9 rad")
        .replace("position_gap: 1 um", "position_gap: 1 nm")
        .replace(
            "value: [0 rad, 0 rad, 2e-4 rad, 15 um, -5 um, 0 um]",
            "value: [0 rad, 0 rad, 2e-5 rad, 1.5 um, -0.5 um, 0 um]",
        )
        + extra;
    let urdf_path = root().join("robots/five_bar.urdf");
    let urdf = std::fs::read_to_string(&urdf_path).unwrap();
    let moved = format!("<origin xyz=\"0.3 0 {dz:e}\" rpy=\"0 0 -2.4620270031854177\"/>");
    let urdf = urdf.replace(
        "<origin xyz=\"0.3 0 0\" rpy=\"0 0 -2.4620270031854177\"/>",
        &moved,
    );
    assert!(dz == 0.0 || urdf.contains(&moved));
    load_from_str(&text, &sidecar, Some((&urdf, &urdf_path)))
}

fn bounds(model: &Model) -> (f64, f64, f64, f64) {
    let r = sweep(model, &PoseSettings::new(SourceSet::All), 1, &|| {}).unwrap();
    let a = r.records[0].analysis.as_ref().expect("reachable");
    (
        a.orientation.lb,
        a.orientation.ub,
        a.position.lb,
        a.position.ub,
    )
}

#[test]
fn closure_frames_moved_apart_by_a_third_of_a_micron_change_bounds_only_to_first_order() {
    let dz = 0.3e-6;
    let exact = five_bar(0.0, "").unwrap();
    let cad = five_bar(dz, "").unwrap();
    let (m_exact, _) = initial_mobility(&exact);
    let (m_cad, data) = initial_mobility(&cad);
    for m in [&m_exact, &m_cad] {
        assert_eq!(
            (m.dof, m.mobility, m.locked_mobility),
            (2, Some(2), Some(0))
        );
    }
    assert_eq!(m_exact.redundant_rows, m_cad.redundant_rows);
    let left = &closure_mismatches(&cad, &data)[0];
    assert!((left.residual_m - dz).abs() < 1e-12, "{left:?}");
    let (ol0, ou0, pl0, pu0) = bounds(&exact);
    let (ol1, ou1, pl1, pu1) = bounds(&cad);
    // The mismatch is at the tip's own cut: to first order it moves the tip by at most dz,
    // and turns it by at most dz over the shortest lever of the loop (the 0.25 m cranks).
    let (gp, go) = (exact.gaps.position, exact.gaps.orientation);
    assert!(
        (pu1 - pu0).abs() <= dz + 2.0 * gp,
        "position UB {pu0} → {pu1}"
    );
    assert!(
        (pl1 - pl0).abs() <= dz + 2.0 * gp,
        "position LB {pl0} → {pl1}"
    );
    assert!(
        (ou1 - ou0).abs() <= dz / 0.25 + 2.0 * go,
        "orientation UB {ou0} → {ou1}"
    );
    assert!(
        (ol1 - ol0).abs() <= dz / 0.25 + 2.0 * go,
        "orientation LB {ol0} → {ol1}"
    );
    // … and it is not ignored: the set moved.
    assert!(pu1 != pu0 || ou1 != ou0);
}

#[test]
fn a_mismatch_above_the_tolerance_fails_and_a_looser_tolerance_loads_it() {
    // 1 nm rounding of hand-written offsets (residual 2.8e-10 m) loads.
    let rounded = five_bar(2.8e-10, "").unwrap();
    initial_mobility(&rounded);
    // 5 µm is above the default (1 µm for this 0.47 m robot): not assembled, and the
    // closure is named with its residual.
    let far = five_bar(5e-6, "").unwrap();
    assert!((far.closure_tolerance.length - 1e-6).abs() < 1e-15);
    let mut data = Data::new(&far);
    let init = assemble_initial(&far, &mut data);
    assert!(!init.converged);
    let m = &closure_mismatches(&far, &data)[0];
    assert!(
        !m.within_tolerance && (m.residual_m - 5e-6).abs() < 1e-12,
        "{m:?}"
    );
    // With `closure_tolerance: {length: 10 um}` it loads.
    let loose = five_bar(5e-6, "closure_tolerance: {length: 10 um}\n").unwrap();
    assert!((loose.closure_tolerance.length - 10e-6).abs() < 1e-18);
    initial_mobility(&loose);
    // A wrong unit is a clear error naming the key.
    let err = five_bar(0.0, "closure_tolerance: {length: 1 urad}\n").unwrap_err();
    assert!(
        err.to_string().contains("length") || err.to_string().contains("rad"),
        "{err}"
    );
}

#[test]
fn the_characteristic_length_is_the_extent_of_the_frames() {
    let model = load(Path::new(&root().join("tolerances/five_bar.yaml")), None).unwrap();
    // Base pins 0.2 m apart, tip 0.4 m above: the diameter is from a base pin to an elbow
    // or the tip, between 0.4 and 0.5 m.
    assert!((0.4..0.5).contains(&model.length), "{}", model.length);
}

/// `xyz="a b c"` (URDF) and `xyz: [a, b, c]` (sidecar) values times `k`.
fn scaled(text: &str, k: f64) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find("xyz") {
        let (head, tail) = rest.split_at(i + 3);
        out.push_str(head);
        let open = tail.find(['"', '[']).expect("a value follows xyz");
        let close_char = if tail.as_bytes()[open] == b'"' {
            '"'
        } else {
            ']'
        };
        let close = open + 1 + tail[open + 1..].find(close_char).expect("closed");
        out.push_str(&tail[..=open]);
        let sep = if close_char == '"' { " " } else { ", " };
        let values: Vec<String> = tail[open + 1..close]
            .split([' ', ','])
            .filter(|s| !s.trim().is_empty())
            .map(|v| format!("{:e}", v.trim().parse::<f64>().expect("a number") * k))
            .collect();
        out.push_str(&values.join(sep));
        rest = &tail[close..];
    }
    out.push_str(rest);
    out
}

/// The same robot in millimetres or at 100× the size makes the same rank decisions: rows
/// and columns are made commensurate by the characteristic length, not by the unit.
#[test]
fn rank_decisions_do_not_depend_on_the_size_of_the_robot() {
    let cases = [
        (
            "tests/fixtures/spm_3rrr.yaml",
            "tests/fixtures/spm_3rrr.urdf",
            (3, 3, 6),
        ),
        (
            "tests/fixtures/hexapod_ups.yaml",
            "tests/fixtures/hexapod_ups.urdf",
            (6, 6, 0),
        ),
    ];
    for (sidecar, urdf, (dof, mob, redundant)) in cases {
        let yaml = std::fs::read_to_string(root().join(sidecar)).unwrap();
        let robot = std::fs::read_to_string(root().join(urdf)).unwrap();
        let mut lengths = Vec::new();
        for k in [1e-2, 1.0, 1e2] {
            let model = load_from_str(
                &scaled(&yaml, k),
                &root().join(sidecar),
                Some((&scaled(&robot, k), &root().join(urdf))),
            )
            .unwrap();
            let (m, _) = initial_mobility(&model);
            assert_eq!(
                (m.dof, m.mobility, m.locked_mobility, m.redundant_rows),
                (dof, Some(mob), Some(0), redundant),
                "{urdf} × {k}"
            );
            assert!(m.warnings.is_empty(), "{urdf} × {k}: {:?}", m.warnings);
            lengths.push(model.length / k);
        }
        assert!(lengths
            .iter()
            .all(|l| (l - lengths[0]).abs() < 1e-9 * lengths[0]));
    }
}
