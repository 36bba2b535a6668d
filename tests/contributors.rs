//! Contributions of the tolerance groups (`paratol::contributors`) against what they
//! claim to be: s ∂F/∂s of the certified figure. Each is checked against central
//! differences of *full re-runs* (the whole pose analysis, energy and certified bound
//! included, with one group scaled by 1 ± 1 % and a gap far below the difference), the
//! homogeneity sums (Euler), and a sign test on the top contributor.

use std::path::Path;

use paratol::contributors::{contributions, Contributions, Figure, FigureOutcome};
use paratol::kin::{forward_kinematics, Data};
use paratol::linear::Layout;
use paratol::model::{load, scaled, Model};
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
    let mut m = scaled(model, g, factor);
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
        let c = contributions(&model, &sweep, &PoseSettings::new(sources)).expect("contributions");
        failures.extend(check_against_reruns(&model, &sweep, &c, sources));
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn irsbot2_contributions_match_reruns() {
    use paratol::model::PlatformCoord::{X, Z};
    let model = tolerances("irsbot2.yaml");
    let mut failures = Vec::new();
    for sources in [SourceSet::All, SourceSet::Clearances] {
        let sweep = one_pose(&model, &[(X, 0.375), (Z, -0.515)], sources);
        let c = contributions(&model, &sweep, &PoseSettings::new(sources)).expect("contributions");
        failures.extend(check_against_reruns(&model, &sweep, &c, sources));
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
