//! Contributions of the tolerance groups (`paratol::contributors`) against what they
//! claim to be: s ∂F/∂s of the certified figure. Each is checked against central
//! differences of *full re-runs* (the whole pose analysis, energy and certified bound
//! included, with one group scaled by 1 ± 1 % and a gap far below the difference), the
//! homogeneity sums (Euler), and a sign test on the top contributor.

use std::path::Path;

use paratol::analysis::Robot;
use paratol::batch::top_contributor::top_contributor;
use paratol::contributors::{contributions, Contributions, Figure, FigureOutcome};
use paratol::kin::{forward_kinematics, Data};
use paratol::linear::Layout;
use paratol::model::{load, scaled, scaled_tolerances, Model};
use paratol::problem::SourceSet;
use paratol::sweep::{analyse_pose, assemble_at, PoseRecord, PoseSettings, SweepResult};

fn tolerances(name: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tolerances")
        .join(name);
    load(&path, None).expect("the tolerance file loads")
}

/// A one-pose "sweep" at the platform coordinates `at` (x, z or x, y), analysed.
fn one_pose(
    model: &Model,
    at: &[(paratol::model::PlatformCoord, f64)],
    sources: SourceSet,
) -> SweepResult {
    let mut data = Data::new(model);
    let target: Vec<_> = at
        .iter()
        .map(|&(c, v)| paratol::kin::Prescribed::Platform(c, v))
        .collect();
    let a = assemble_at(model, &mut data, &target);
    assert!(a.converged, "the pose {at:?} assembles");
    let analysis = analyse(model, &a.q, sources);
    SweepResult {
        columns: at.iter().map(|(c, _)| format!("{}_m", c.name())).collect(),
        records: vec![PoseRecord {
            coords: at.iter().map(|p| p.1).collect(),
            assembly: Some(a),
            reachable: true,
            analysis: Some(analysis),
        }],
        elapsed_s: 0.0,
        socps: 0,
    }
}

fn analyse(
    model: &Model,
    q: &nalgebra::DVector<f64>,
    sources: SourceSet,
) -> paratol::sweep::PoseAnalysis {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q);
    let graph = paratol::graph::build(model);
    let layout = Layout::new(model);
    // The default cap of support SOCPs: the re-runs certify to 1e-7 of the figure.
    let settings = PoseSettings {
        sources,
        solve: Default::default(),
        cache: None,
    };
    analyse_pose(model, &graph, &layout, &data, &settings).expect("pose analysis")
}

/// The figure re-run in full at the pose of `record` with group `g` scaled by `factor`:
/// the midpoint of the certified bounds (gap `1e-7 F`), or t*.
fn rerun(
    model: &Model,
    record: &PoseRecord,
    sources: SourceSet,
    g: usize,
    factor: f64,
    f: Figure,
    value: f64,
) -> f64 {
    rerun_parts(model, record, sources, g, (factor, factor), f, value)
}

/// [`rerun`] with the group's clearances and geometric errors scaled by `factors`.
fn rerun_parts(
    model: &Model,
    record: &PoseRecord,
    sources: SourceSet,
    g: usize,
    factors: (f64, f64),
    f: Figure,
    value: f64,
) -> f64 {
    let mut m = scaled_tolerances(model, g, factors.0, factors.1);
    m.gaps.orientation = 1e-7 * value.max(1e-12);
    m.gaps.position = 1e-7 * value.max(1e-12);
    let a = analyse(&m, &record.assembly.as_ref().expect("assembled").q, sources);
    match f {
        Figure::Orientation => {
            assert!(
                a.orientation.status.is_certified(),
                "orientation {:?}",
                a.orientation.status
            );
            0.5 * (a.orientation.lb + a.orientation.ub)
        }
        Figure::Position => {
            assert!(
                a.position.status.is_certified(),
                "position {:?}",
                a.position.status
            );
            0.5 * (a.position.lb + a.position.ub)
        }
        Figure::AssemblyMargin => a.assembly_margin,
    }
}

/// Every computed contribution against (F(1.01) − F(0.99)) / 0.02 of full re-runs, within
/// 1 % (of the contribution, or of 1e-3 F for a contribution near zero).
fn check_against_reruns(
    model: &Model,
    sweep: &SweepResult,
    c: &Contributions,
    sources: SourceSet,
) -> Vec<String> {
    let mut failures = Vec::new();
    for fig in &c.figures {
        if fig.outcome != FigureOutcome::Computed {
            eprintln!("{} {}: {:?}", c.sources, fig.figure.name(), fig.outcome);
            continue;
        }
        let value = fig.value.expect("a computed figure has a value");
        let record = &sweep.records[fig.pose.expect("a computed figure has a pose")];
        for (g, gc) in c.groups.iter().enumerate() {
            if !gc.has_tolerances {
                continue;
            }
            let got = gc.of(fig.figure).expect("computed").value;
            let lo = rerun(model, record, sources, g, 0.99, fig.figure, value);
            let hi = rerun(model, record, sources, g, 1.01, fig.figure, value);
            let fd = (hi - lo) / 0.02;
            let ok = (got - fd).abs() <= 0.01 * fd.abs().max(1e-3 * value);
            eprintln!(
                "{} {} {}: contribution {got:.6e}, re-runs {fd:.6e} (F = {value:.6e}){}",
                c.sources,
                fig.figure.name(),
                gc.group,
                if ok { "" } else { "  <-- off" }
            );
            if !ok {
                failures.push(format!(
                    "{} {} {}: {got:e} vs {fd:e}",
                    c.sources,
                    fig.figure.name(),
                    gc.group
                ));
            }
            let g_model = &model.groups[g];
            if !g_model.clearance.is_empty() && !g_model.geometric_error.is_empty() {
                // The clearance part of a group with both kinds.
                let part = gc.of(fig.figure).expect("computed").from_clearances;
                let lo = rerun_parts(model, record, sources, g, (0.99, 1.0), fig.figure, value);
                let hi = rerun_parts(model, record, sources, g, (1.01, 1.0), fig.figure, value);
                let fd = (hi - lo) / 0.02;
                eprintln!("    of which clearances {part:.6e}, re-runs {fd:.6e}");
                if (part - fd).abs() > 0.01 * fd.abs().max(1e-3 * value) {
                    failures.push(format!(
                        "{} {} {} clearances: {part:e} vs {fd:e}",
                        c.sources,
                        fig.figure.name(),
                        gc.group
                    ));
                }
            }
        }
    }
    failures
}

#[test]
fn five_bar_contributions_match_reruns() {
    use paratol::model::PlatformCoord::{X, Y};
    let model = tolerances("five_bar.yaml");
    let mut failures = Vec::new();
    for sources in [SourceSet::All, SourceSet::Clearances] {
        let sweep = one_pose(&model, &[(X, 0.05), (Y, 0.45)], sources);
        let c = contributions(
            &Robot::new(model.clone()),
            &sweep,
            &PoseSettings::new(sources),
        )
        .expect("contributions");
        failures.extend(check_against_reruns(&model, &sweep, &c, sources));
        failures.extend(euler(&c));
    }
    // Inside the assembly zone (bearing clearances 3× looser, t* = 1.45 / 3 since t* is
    // of degree −1 in the clearances): no elastic state is held and the geometric errors
    // enter through the closures' right-hand side and the platform offset only.
    let t0 = {
        let s = one_pose(&model, &[(X, 0.05), (Y, 0.45)], SourceSet::All);
        s.records[0]
            .analysis
            .as_ref()
            .expect("analysed")
            .assembly_margin
    };
    let mut loose = model.clone();
    for g in ["pass1", "pass2"] {
        let k = model
            .groups
            .iter()
            .position(|x| x.name == g)
            .expect("group");
        loose = scaled_tolerances(&loose, k, 3.0, 1.0);
    }
    let sweep = one_pose(&loose, &[(X, 0.05), (Y, 0.45)], SourceSet::All);
    let a = sweep.records[0].analysis.as_ref().expect("analysed");
    assert!(a.assembles, "t* = {}", a.assembly_margin);
    assert!(
        (3.0 * a.assembly_margin - t0).abs() < 1e-7 * t0,
        "{} vs {t0} / 3",
        a.assembly_margin
    );
    let settings = PoseSettings::new(SourceSet::All);
    let c = contributions(&Robot::new(loose.clone()), &sweep, &settings).expect("contributions");
    failures.extend(check_against_reruns(&loose, &sweep, &c, SourceSet::All));
    failures.extend(euler(&c));
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn irsbot2_contributions_match_reruns() {
    use paratol::model::PlatformCoord::{X, Z};
    let model = tolerances("irsbot2.yaml");
    let mut failures = Vec::new();
    let mut sets = Vec::new();
    for sources in [SourceSet::All, SourceSet::Clearances] {
        let sweep = one_pose(&model, &[(X, 0.375), (Z, -0.515)], sources);
        let c = contributions(
            &Robot::new(model.clone()),
            &sweep,
            &PoseSettings::new(sources),
        )
        .expect("contributions");
        failures.extend(check_against_reruns(&model, &sweep, &c, sources));
        failures.extend(euler(&c));
        sets.push((c, sweep));
    }
    assert!(failures.is_empty(), "{failures:#?}");
    // Every figure of this pose is computed (outside the assembly zone: the energy state
    // moves with the tolerances), and the clearance-only one has t* = 0.
    let (all, sweep) = &sets[0];
    for f in Figure::ALL {
        assert_eq!(all.figure(f).outcome, FigureOutcome::Computed, "{f:?}");
    }
    assert_eq!(
        sets[1].0.figure(Figure::AssemblyMargin).outcome,
        FigureOutcome::Zero
    );
    // Sign: the top contributor of the most violated requirement (the position error,
    // 2.1 mm against 20 µm), tightened by 10 %, lowers the certified bound by about 10 %
    // of its contribution (first order; the bound is not linear in the scale).
    let sets: Vec<Contributions> = sets.iter().map(|(c, _)| c.clone()).collect();
    let top = top_contributor(&sets, &model.requirements).expect("a top contributor");
    assert_eq!(top.figure, "position");
    let g = model
        .groups
        .iter()
        .position(|g| g.name == top.group)
        .expect("its group");
    let record = &sweep.records[0];
    let f = all.figure(Figure::Position).value.expect("value");
    let tightened = rerun(&model, record, SourceSet::All, g, 0.9, Figure::Position, f);
    let predicted = 0.1 * top.share * f;
    eprintln!(
        "tightening {} by 10 %: {f:e} -> {tightened:e} m (predicted drop {predicted:e})",
        top.group
    );
    assert!(tightened < f - 0.5 * predicted && tightened > f - 1.5 * predicted);
}

/// The homogeneity sums: the error contributions sum to h(û) (degree 1 in every
/// tolerance, each in a group), the t* contributions to 0 (degree 0).
fn euler(c: &Contributions) -> Vec<String> {
    let mut failures = Vec::new();
    for fig in c
        .figures
        .iter()
        .filter(|f| f.outcome == FigureOutcome::Computed)
    {
        let (sum, value) = (fig.sum.expect("sum"), fig.value.expect("value"));
        let expected = match fig.figure {
            Figure::AssemblyMargin => 0.0,
            _ => fig.support.expect("support"),
        };
        eprintln!(
            "{} {}: Σ = {sum:e}, expected {expected:e} (F = {value:e})",
            c.sources,
            fig.figure.name()
        );
        if (sum - expected).abs() > 1e-4 * value {
            failures.push(format!(
                "{} {}: Σ = {sum:e} ≠ {expected:e}",
                c.sources,
                fig.figure.name()
            ));
        }
    }
    failures
}

/// The whole path on a sweep: the worst poses of the five-bar's grid, the groups of its
/// file in order (a link entry without tolerances, contributing 0), `contributors.csv` and
/// the chart written, the clearance-only set summing to its certified bound.
#[test]
fn five_bar_sweep_writes_the_table_and_the_chart() {
    let model = tolerances("five_bar.yaml");
    let robot = Robot::new(model.clone());
    let names: Vec<&str> = model.groups.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(
        names,
        ["pass1", "pass2", "pin", "distal_2_end_fix", "distal_1"]
    );
    let mut sets = Vec::new();
    for sources in [SourceSet::All, SourceSet::Clearances] {
        let settings = PoseSettings::new(sources);
        let sweep = paratol::analysis::sweep(&robot, &settings, 2, &|| {}).expect("sweep");
        let c = contributions(&robot, &sweep, &settings).expect("contributions");
        // The worst pose is the sweep's maximum.
        let best = sweep
            .records
            .iter()
            .filter_map(|r| r.analysis.as_ref().map(|a| a.position.ub))
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(c.figure(Figure::Position).value, Some(best));
        for g in c.groups.iter().filter(|g| !g.has_tolerances) {
            assert_eq!(
                g.of(Figure::Position).map(|c| c.value),
                Some(0.0),
                "{}",
                g.group
            );
        }
        assert!(euler(&c).is_empty());
        sets.push(c);
    }
    let clearances = &sets[1];
    for f in [Figure::Orientation, Figure::Position] {
        let fig = clearances.figure(f);
        let gap = if f == Figure::Orientation {
            model.gaps.orientation
        } else {
            model.gaps.position
        };
        let (sum, value) = (fig.sum.expect("sum"), fig.value.expect("value"));
        assert!(
            (sum - value).abs() <= gap + 1e-6 * value,
            "{f:?}: Σ = {sum:e}, F = {value:e}"
        );
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("contributors_five_bar");
    std::fs::create_dir_all(&dir).expect("folder");
    paratol::contributors::write_csv(&dir.join("contributors.csv"), &sets).expect("csv");
    paratol::contributors::chart::write_chart(&dir.join("contributors"), &sets).expect("chart");
    let csv = std::fs::read_to_string(dir.join("contributors.csv")).expect("csv");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(paratol::contributors::CSV_HEADER.join(",").as_str())
    );
    assert_eq!(lines.count(), 2 * model.groups.len());
    // The file reads back into the library's rows, empty cells as None.
    let back = paratol::contributors::read_csv(&dir.join("contributors.csv")).expect("reads");
    assert_eq!(back, paratol::contributors::rows(&sets));
    let svg = std::fs::read_to_string(dir.join("contributors.svg")).expect("svg");
    assert!(svg.contains("pass1") && svg.contains("sources: clearances"));
}

/// Groups as the file writes them: a pattern loses, per property, the joints an exact key
/// names; an entry of stiffness only has no tolerance; a closure clearance is a group of
/// its own (on its cut joint); `scaled` changes exactly the group's values.
#[test]
fn groups_follow_the_file_and_scaled_changes_only_the_group() {
    use paratol::model::{Clearance, GroupKind};
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances");
    let base = std::fs::read_to_string(dir.join("irsbot2.yaml")).expect("irsbot2.yaml");
    let text = base
        .replace(
            "  - {a: leg2_platform, b: platform, type: weld}",
            "  - {a: leg2_platform, b: platform, type: weld, clearance: {radial_rotation: 1e-4 rad, \
             axial_rotation: 1e-4 rad, radial_translation: 5 um, axial_translation: 5 um}}",
        )
        .replace(
            "links:",
            "  leg1_inner_e1:\n    clearance: {radial_rotation: 1e-3 rad, axial_rotation: 10 rad, \
             radial_translation: 40 um, axial_translation: 40 um}\n\nlinks:",
        );
    let model =
        paratol::model::load_from_str(&text, &dir.join("variant.yaml"), None).expect("loads");
    let names: Vec<&str> = model.groups.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "leg?_inner_e?",
            "leg?_inner_p?",
            "leg?_outer_*",
            "leg?_elbow_offset_?",
            "leg?_platform_offset_?",
            "leg1_inner_e1",
            "leg?_distal_?",
            "closure:leg2_platform~platform",
        ]
    );
    let group = |n: &str| {
        model
            .groups
            .iter()
            .position(|g| g.name == n)
            .expect("group")
    };
    let joint = |j: usize| model.tree.joints[j].name.as_str();
    let pattern = &model.groups[group("leg?_inner_e?")];
    let cl: Vec<&str> = pattern.clearance.iter().map(|&j| joint(j)).collect();
    assert_eq!(cl, ["leg1_inner_e2", "leg2_inner_e1", "leg2_inner_e2"]);
    let p = &model.groups[group("leg?_inner_p?")];
    assert_eq!((p.clearance.len(), p.geometric_error.len()), (4, 4));
    let outer = &model.groups[group("leg?_outer_*")];
    assert!(!outer.has_tolerances() && outer.members.len() == 8);
    let links = &model.groups[group("leg?_distal_?")];
    assert_eq!(
        (links.kind, links.has_tolerances()),
        (GroupKind::Link, false)
    );
    let closure = &model.groups[group("closure:leg2_platform~platform")];
    assert_eq!(closure.kind, GroupKind::Closure);
    assert_eq!(joint(closure.clearance[0]), "leg2_platform~platform~cut");

    let exact = group("leg1_inner_e1");
    let j = model.groups[exact].clearance[0];
    let twice = scaled(&model, exact, 2.0);
    let radial = |c: Option<Clearance>| match c {
        Some(Clearance::Axisymmetric {
            radial_translation, ..
        }) => radial_translation,
        _ => f64::NAN,
    };
    assert_eq!(radial(twice.clearance[j]), 2.0 * radial(model.clearance[j]));
    assert!(
        (radial(model.clearance[j]) - 40e-6).abs() < 1e-18,
        "the exact key's value"
    );
    for k in (0..model.tree.joints.len()).filter(|&k| k != j) {
        assert_eq!(twice.clearance[k], model.clearance[k], "{}", joint(k));
        assert_eq!(
            twice.geometric_error[k],
            model.geometric_error[k],
            "{}",
            joint(k)
        );
    }
    let doubled = scaled(&model, group("leg?_elbow_offset_?"), 2.0);
    let g = model.groups[group("leg?_elbow_offset_?")].geometric_error[0];
    assert_eq!(
        doubled.geometric_error[g],
        model.geometric_error[g].map(|l| 2.0 * l)
    );
}

/// A multi-axis (Extended-URDF SPHERICAL) joint: its group holds the clearance on the
/// chain's last axis and the mounting error on the first, where the loader puts them, so
/// `scaled` reaches both.
#[test]
fn a_multi_axis_joint_group_scales_where_the_loader_put_its_values() {
    let urdf = r#"<robot name="r">
  <link name="base"/><link name="arm"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.5"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="0" velocity="0"/></joint>
  <joint name="tip_fix" type="fixed"><parent link="arm"/><child link="tip"/>
    <origin xyz="0.5 0 0"/></joint>
</robot>"#;
    let sidecar = "joint_name: [j1]\njoint_type: [SPHERICAL]\n\
         joints: {j1: {clearance: {radial_translation: 10 um, axial_translation: 5 um},\n\
           geometric_error: {value: [0, 0, 0, 1 um, 0, 0]}}}\n";
    let model = paratol::model::load_from_str(
        sidecar,
        Path::new("t.yaml"),
        Some((urdf, Path::new("t.urdf"))),
    )
    .expect("loads");
    let (last, first) = (
        model.tree.joint_index("j1").expect("j1"),
        model.tree.joint_index("j1_X").expect("j1_X"),
    );
    let g = &model.groups[0];
    assert_eq!(
        (g.clearance.as_slice(), g.geometric_error.as_slice()),
        ([last].as_slice(), [first].as_slice())
    );
    let m = scaled(&model, 0, 3.0);
    assert_eq!(
        m.geometric_error[first],
        model.geometric_error[first].map(|l| 3.0 * l)
    );
    assert_ne!(m.clearance[last], model.clearance[last]);
}
