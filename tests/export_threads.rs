//! The command line end to end: `export` prints problems that, re-read and re-solved,
//! give the figures `analyze --at … --out DIR` writes into results.csv; and a sweep's
//! results.csv does not depend on the number of threads.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use paratol::problem::SourceSet;
use paratol::problem::{ConicProblem, NormProblem};
use paratol::solve::{max_norm, solve, SolveSettings};
use paratol::sweep::pose::ENERGY_TOLERANCE;
use paratol::sweep::PoseSettings;

/// Figures re-solved from an exported problem must match results.csv to this, relative
/// (or to the certified gap for the error bounds).
const RELATIVE: f64 = 1e-8;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the binary; panics with its stderr unless it exits with 0 or 1.
fn paratol(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_paratol"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the binary runs");
    let code = out.status.code().unwrap_or(-1);
    assert!(
        code == 0 || code == 1,
        "paratol {args:?} exited with {code}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// The single row of DIR/results.csv, by column name.
fn results_row(dir: &Path) -> HashMap<String, String> {
    let mut reader = csv::Reader::from_path(dir.join("results.csv")).expect("results.csv");
    let header: Vec<String> = reader
        .headers()
        .expect("header")
        .iter()
        .map(String::from)
        .collect();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.expect("a row")).collect();
    assert_eq!(rows.len(), 1, "one pose, one row");
    header
        .into_iter()
        .zip(rows[0].iter().map(String::from))
        .collect()
}

fn number(row: &HashMap<String, String>, key: &str) -> f64 {
    let text = &row[key];
    match text.as_str() {
        "inf" => f64::INFINITY,
        "-inf" => f64::NEG_INFINITY,
        _ => text
            .parse()
            .unwrap_or_else(|_| panic!("{key} = `{text}` is not a number")),
    }
}

fn close(what: &str, resolved: f64, reported: f64, tol: f64) {
    let ok = resolved == reported || (resolved - reported).abs() <= tol;
    assert!(
        ok,
        "{what}: re-solved {resolved:e}, results.csv {reported:e} (tolerance {tol:e})"
    );
}

/// `export` all four problems at `at`, re-solve them and compare with `analyze --at`.
fn export_matches_analyze(sidecar: &str, at: &str) {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().to_str().expect("UTF-8 temp path");
    paratol(&[
        "analyze",
        sidecar,
        "--at",
        at,
        "--out",
        out,
        "--no-plots",
        "--quiet",
    ]);
    let row = results_row(dir.path());
    let model = paratol::model::load(&root().join(sidecar), None).expect("the sidecar loads");
    let settings = SolveSettings::default();
    // analyze's bounds run with the sweep's SOCP cap.
    let sweep_settings = PoseSettings::new(SourceSet::All).solve;
    let export = |problem: &str| -> serde_json::Value {
        let text = paratol(&["export", sidecar, "--at", at, "--problem", problem]);
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{sidecar} {problem}: not JSON: {e}"))
    };

    let assembly: ConicProblem =
        serde_json::from_value(export("assembly")).expect("assembly problem");
    let sol = solve(&assembly, &settings).expect("assembly solves");
    let t = if sol.status.is_solved() {
        sol.x[sol.x.len() - 1].max(0.0)
    } else {
        f64::INFINITY
    };
    let margin = number(&row, "assembly_margin");
    // With nothing to close (b = 0) analyze reports t* = 0 without a solve; the
    // re-solve meets it to the solver's tolerance.
    let t = if assembly.b.iter().all(|&v| v == 0.0) {
        assert!(
            t <= 1e-9,
            "{sidecar}: b = 0 but the re-solve gives t* = {t}"
        );
        0.0
    } else {
        t
    };
    close(
        &format!("{sidecar} assembly margin"),
        t,
        margin,
        RELATIVE * margin.abs().max(1e-12),
    );

    let energy: ConicProblem = serde_json::from_value(export("energy")).expect("energy problem");
    // analyze solves the energy problem to ENERGY_TOLERANCE (the wrenches need it): so here.
    let tight = ENERGY_TOLERANCE;
    let sol = solve(
        &energy,
        &SolveSettings {
            tol_gap_abs: tight,
            tol_gap_rel: tight,
            tol_feas: tight,
            ..settings.clone()
        },
    )
    .expect("energy solves");
    let loose = solve(&energy, &settings).expect("energy solves");
    let reported = number(&row, "energy_J");
    let e = if sol.status.is_solved() {
        sol.primal_objective.max(0.0)
    } else {
        f64::INFINITY
    };
    eprintln!(
        "{sidecar} energy: re-solved {e:e} ({}), results.csv {reported:e}; with the default tolerances {:e} ({})",
        sol.status, loose.primal_objective, loose.status
    );
    let floor = if row["assembles"] == "true" {
        1e-12
    } else {
        0.0
    };
    close(
        &format!("{sidecar} energy"),
        e,
        reported,
        RELATIVE * reported.abs() + floor,
    );

    for (problem, key, gap) in [
        ("orientation", "orientation_error", model.gaps.orientation),
        ("position", "position_error", model.gaps.position),
    ] {
        let json = export(problem);
        let symmetric = json["symmetric"].as_bool().expect("`symmetric` flag");
        let p: NormProblem = serde_json::from_value(json).expect("norm problem");
        let b = max_norm(&p, gap, symmetric, &sweep_settings).expect("bound");
        let (lb, ub) = (
            number(
                &row,
                &format!(
                    "{key}_lb_{}",
                    if key.starts_with('o') { "rad" } else { "m" }
                ),
            ),
            number(
                &row,
                &format!(
                    "{key}_ub_{}",
                    if key.starts_with('o') { "rad" } else { "m" }
                ),
            ),
        );
        eprintln!("{sidecar} {problem}: re-solved [{:e}, {:e}], results.csv [{lb:e}, {ub:e}], gap {gap:e}", b.lb, b.ub);
        // Both are intervals of one maximum: they overlap, and where analyze certified
        // its bound both meet the gap and the upper bounds agree to it. (A bound that hit
        // the SOCP cap is `not_converged`: re-solved with the same cap, it must agree to
        // the width of the reported interval.)
        let status = &row[&format!("{problem}_status")];
        assert!(
            b.lb.max(lb) <= b.ub.min(ub) * (1.0 + RELATIVE),
            "{sidecar} {problem}: the intervals are disjoint"
        );
        let width = if status == "certified" {
            assert!(
                b.ub - b.lb <= gap * (1.0 + 1e-9) && ub - lb <= gap * (1.0 + 1e-9),
                "{sidecar} {problem}: gap not met"
            );
            gap
        } else {
            eprintln!("{sidecar} {problem}: analyze reported {status}");
            gap.max(ub - lb)
        };
        close(&format!("{sidecar} {problem} UB"), b.ub, ub, width);
        close(&format!("{sidecar} {problem} LB"), b.lb, lb, width);
    }
}

#[test]
fn exported_irsbot2_problems_resolve_to_the_reported_figures() {
    export_matches_analyze("tolerances/irsbot2.yaml", "x=-100mm,z=-500mm");
}

#[test]
fn exported_fixture_problems_resolve_to_the_reported_figures() {
    // The rotation-clearance lever: closed forms 1 mrad and 200 µm, no closure.
    export_matches_analyze(
        "tests/fixtures/serial_lever.yaml",
        "shoulder=20deg,elbow=60deg",
    );
    // The five-bar: every error source once, so the energy and the held elastic state count.
    export_matches_analyze("tolerances/five_bar.yaml", "x=0mm,y=400mm");
}

#[test]
fn results_do_not_depend_on_the_number_of_threads() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text =
        std::fs::read_to_string(root().join("tolerances/five_bar.yaml")).expect("five_bar.yaml");
    let robot = root().join("robots/five_bar.urdf");
    let text = text
        .replace(
            "robot: ../robots/five_bar.urdf",
            &format!("robot: {}", robot.display()),
        )
        .replace(
            "x: {from: -50 mm, to: 50 mm, step: 25 mm}",
            "x: {from: -50 mm, to: 50 mm, step: 50 mm}",
        );
    assert!(
        text.contains("step: 50 mm"),
        "the workspace line of five_bar.yaml changed"
    );
    let sidecar = dir.path().join("five_bar_small.yaml");
    std::fs::write(&sidecar, text).expect("write the sidecar copy");
    let sidecar = sidecar.to_str().expect("UTF-8 path");
    let mut csvs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("threads{threads}"));
        paratol(&[
            "analyze",
            sidecar,
            "--out",
            out.to_str().expect("UTF-8"),
            "--threads",
            threads,
            "--no-plots",
            "--quiet",
        ]);
        csvs.push(std::fs::read(out.join("results.csv")).expect("results.csv written"));
    }
    let rows = csvs[0].iter().filter(|&&c| c == b'\n').count();
    assert_eq!(rows, 1 + 3 * 5, "header and 15 poses");
    assert!(
        csvs[0] == csvs[1],
        "results.csv differs between --threads 1 and --threads 2"
    );
}
