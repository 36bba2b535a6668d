//! `paratol batch` on designs of every geometric-error mode (a population, the worst case
//! over the box, a single draw) from one variant table of the five-bar: each row carries
//! what the separate `analyze` run's summary.json says, field for field; shards merged
//! equal the whole batch; `--resume` recomputes a population design whose row.json was
//! edited (digests rewritten to match); the `yield:` verdict flips where its limit crosses
//! the lower end of the Wilson interval.

mod common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use common::{run, text};
use serde_json::Value;

fn five_bar() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/five_bar.yaml")
}

/// The base design: the five-bar on two poses, a loose position limit.
const BASE: &str = "workspace:\n  prescribe:\n    x: {from: -25 mm, to: 0 mm, step: 25 mm}\n    \
                    y: 400 mm\nrequirements: {max_position_error: 1 mm}\n";

fn write_base(dir: &Path) {
    let text = format!("extends: {}\n{BASE}", five_bar().display());
    std::fs::write(dir.join("base.yaml"), text).unwrap();
}

/// The base design with twice the pins' translational play: every robot of 16 drawn
/// assembles (each robot's t* about 0.7), so the yield's Wilson interval is [0.81, 1].
fn write_roomy_base(dir: &Path) {
    let play = "clearance: {radial_translation: 40 um, axial_translation: 40 um}";
    let text = format!(
        "extends: {}\njoints:\n  pass1:\n    {play}\n  pass2:\n    {play}\n{BASE}",
        five_bar().display()
    );
    std::fs::write(dir.join("base.yaml"), text).unwrap();
}

const HEAD: &str =
    "design,geometric_errors/mode,geometric_errors/draws,geometric_errors/error_draws,\
                    requirements/yield,requirements/assemble\n";

fn json(p: &Path) -> Value {
    let t = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&t).unwrap()
}

fn ok(out: &std::process::Output) -> String {
    let (o, e) = (text(&out.stdout), text(&out.stderr));
    assert!(out.status.code().is_some(), "{o}\n{e}");
    format!("{o}\n{e}")
}

/// batch.csv as maps column → cell, by design.
fn csv_rows(p: &Path) -> HashMap<String, HashMap<String, String>> {
    let bytes = std::fs::read(p).unwrap();
    let mut r = csv::Reader::from_reader(&bytes[..]);
    let head: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            let m: HashMap<String, String> = head
                .iter()
                .cloned()
                .zip(rec.unwrap().iter().map(String::from))
                .collect();
            (m["design"].clone(), m)
        })
        .collect()
}

fn row<'a>(batch: &'a Value, design: &str) -> &'a Value {
    batch["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["design"] == design)
        .unwrap_or_else(|| panic!("no row {design}"))
}

/// A summary.json without its wall time (a batch's design folder has none).
fn untimed(mut v: Value) -> Value {
    if let Some(m) = v.as_object_mut() {
        m.remove("elapsed_s");
    }
    v
}

#[test]
fn rows_of_every_mode_are_their_analyze_summaries_and_shards_merge_to_the_whole() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write_base(dir);
    std::fs::write(
        dir.join("doe.csv"),
        format!("{HEAD}pop,draws,12,2,50 %,\nbox,worst,,,,every_robot\none,single,,,,\n"),
    )
    .unwrap();
    let whole = run(
        dir,
        &[
            "batch",
            "base.yaml",
            "--variants",
            "doe.csv",
            "--out",
            "whole",
            "--quiet",
        ],
    );
    let said = ok(&whole);
    let batch = json(&dir.join("whole/batch.json"));
    assert_eq!(batch["designs"], 4, "{said}");

    // The same designs as files, each analysed alone.
    let separate = [
        ("pop", "geometric_errors: {mode: draws, draws: 12, error_draws: 2}\nrequirements: {max_position_error: 1 mm, yield: 50 %}\n"),
        ("box", "geometric_errors: {mode: worst}\nrequirements: {max_position_error: 1 mm, assemble: every_robot}\n"),
        ("one", "geometric_errors: {mode: single}\n"),
    ];
    for (name, extra) in separate {
        std::fs::write(
            dir.join(format!("{name}.yaml")),
            format!("extends: base.yaml\n{extra}"),
        )
        .unwrap();
        let out = run(
            dir,
            &[
                "analyze",
                &format!("{name}.yaml"),
                "--out",
                &format!("alone_{name}"),
                "--quiet",
            ],
        );
        ok(&out);
    }

    // The population: its folder as `analyze --draws` writes it, its row its summary's.
    let pop = row(&batch, "pop");
    let alone = json(&dir.join("alone_pop/summary.json"));
    assert_eq!(
        untimed(json(&dir.join("whole/pop/summary.json"))),
        untimed(alone.clone())
    );
    assert_eq!(
        std::fs::read(dir.join("whole/pop/population.csv")).unwrap(),
        std::fs::read(dir.join("alone_pop/population.csv")).unwrap()
    );
    assert_eq!(pop["geometric_errors"], "draws");
    let p = &pop["population"];
    for key in [
        "seed",
        "draws",
        "error_draws",
        "yield",
        "assemble_fraction",
        "worst_t_star",
        "worst_orientation_error_ub_rad",
        "worst_position_error_ub_m",
        "scale_for_99_percent_yield",
    ] {
        assert_eq!(p[key], alone[key], "population field {key}");
    }
    assert_eq!(p["draws"], 12);
    let verdicts: Vec<&Value> = pop["requirements"].as_array().unwrap().iter().collect();
    let theirs = alone["requirements"].as_array().unwrap();
    assert_eq!(verdicts.len(), theirs.len());
    for (a, b) in verdicts.iter().zip(theirs) {
        for key in ["name", "limit", "value", "met"] {
            assert_eq!(a[key], b[key], "requirement {} field {key}", b["name"]);
        }
    }
    let met = theirs.iter().all(|r| r["met"] == true);
    assert_eq!(pop["requirements_met"], met);
    let csv = csv_rows(&dir.join("whole/batch.csv"));
    let y = &alone["yield"];
    let cell = |d: &str, c: &str| csv[d][c].parse::<f64>().unwrap();
    assert_eq!(cell("pop", "yield"), y["value"].as_f64().unwrap());
    assert_eq!(cell("pop", "yield_lo"), y["lo"].as_f64().unwrap());
    assert_eq!(cell("pop", "yield_hi"), y["hi"].as_f64().unwrap());
    assert_eq!(csv["pop"]["geometric_errors"], "draws");

    // The worst case: its row's bounds are the summary's.
    let boxed = row(&batch, "box");
    let alone = json(&dir.join("alone_box/summary.json"));
    let w = &alone["worst_case"];
    assert_eq!(boxed["geometric_errors"], "worst");
    assert_eq!(
        boxed["worst_case"]["worst_assembly_margin_ub"],
        w["max_assembly_margin_ub"]
    );
    assert_eq!(
        boxed["worst_case"]["worst_position_error_ub_m"],
        w["max_position_error_ub_m"]
    );
    assert_eq!(
        boxed["worst_case"]["worst_orientation_error_ub_rad"],
        w["max_orientation_error_ub_rad"]
    );
    let every = boxed["requirements"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["name"] == "assemble_every_robot")
        .expect("the every-robot verdict");
    let theirs = alone["requirements"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["name"] == "assemble_every_robot")
        .unwrap();
    assert_eq!(every["met"], theirs["met"]);
    assert_eq!(every["value"], theirs["value"]);
    assert_eq!(csv["box"]["geometric_errors"], "worst");

    // The single draw says so, and its maxima are the summary's.
    let one = row(&batch, "one");
    let alone = json(&dir.join("alone_one/summary.json"));
    assert_eq!(one["geometric_errors"], "single");
    assert_eq!(alone["geometric_errors"], "single_draw");
    assert_eq!(
        one["max_position_error_ub_m"],
        alone["max_position_error_ub_m"]
    );
    assert!(one["max_assembly_margin"].is_number());
    assert!(one.get("population").is_none());
    assert_eq!(csv["one"]["geometric_errors"], "single");
    assert_eq!(csv["one"]["yield"], "");

    // The reports name which robots each row is of.
    let html = std::fs::read_to_string(dir.join("whole/report.html")).unwrap();
    assert!(html.contains("12 robots: yield"), "report.html");
    assert!(html.contains("every robot: t*max"), "report.html");
    assert!(html.contains("single draw"), "report.html");
    let md = std::fs::read_to_string(dir.join("whole/report.md")).unwrap();
    assert!(
        md.contains("yield (robots assembling everywhere)"),
        "report.md"
    );

    // Three shards merged: the same batch, byte for byte.
    let mut shards = Vec::new();
    for k in 1..=3 {
        let name = format!("shard{k}");
        let out = run(
            dir,
            &[
                "batch",
                "base.yaml",
                "--variants",
                "doe.csv",
                "--shard",
                &format!("{k}/3"),
                "--out",
                &name,
                "--quiet",
            ],
        );
        ok(&out);
        shards.push(name);
    }
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(String::as_str));
    args.extend(["--out", "merged", "--quiet"]);
    let said = ok(&run(dir, &args));
    for f in ["batch.csv", "batch.json"] {
        assert_eq!(
            std::fs::read(dir.join("merged").join(f)).unwrap(),
            std::fs::read(dir.join("whole").join(f)).unwrap(),
            "{f}: {said}"
        );
    }
}

/// The SHA-256 list of a design folder rewritten for its current files (what someone
/// editing a result would do to pass the digest check).
fn rewrite_digests(folder: &Path) {
    let list = std::fs::read_to_string(folder.join("files.sha256")).unwrap();
    let mut out = String::new();
    for line in list.lines() {
        let (_, rel) = line.split_once("  ").unwrap();
        let bytes = std::fs::read(folder.join(rel)).unwrap();
        let d = paratol::model::digest::sha256_hex(&bytes);
        out.push_str(&format!("{d}  {rel}\n"));
    }
    std::fs::write(folder.join("files.sha256"), out).unwrap();
}

/// timings.csv: design → computed.
fn computed(dir: &Path) -> HashMap<String, bool> {
    let bytes = std::fs::read(dir.join("timings.csv")).unwrap();
    csv::Reader::from_reader(&bytes[..])
        .records()
        .map(|r| {
            let r = r.unwrap();
            (r[0].to_string(), &r[3] == "true")
        })
        .collect()
}

#[test]
fn resume_recomputes_an_edited_population_row_and_the_yield_verdict_flips_at_the_wilson_end() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write_roomy_base(dir);
    let table = |rows: &str| std::fs::write(dir.join("doe.csv"), format!("{HEAD}{rows}")).unwrap();
    table("pop,draws,16,16,50 %,\none,single,,,,\n");
    let args = [
        "batch",
        "base.yaml",
        "--variants",
        "doe.csv",
        "--out",
        "b",
        "--quiet",
    ];
    ok(&run(dir, &args));
    let first = std::fs::read(dir.join("b/batch.json")).unwrap();
    let summary = json(&dir.join("b/pop/summary.json"));
    let lo = summary["yield"]["lo"].as_f64().unwrap();
    assert!(
        lo > 0.05 && lo < 1.0,
        "a Wilson lower end inside (0, 1): {lo}"
    );

    // Untouched, the population design verifies and is kept.
    let mut resume = args.to_vec();
    resume.push("--resume");
    ok(&run(dir, &resume));
    assert!(
        !computed(&dir.join("b"))["pop"],
        "a verified folder is kept"
    );
    assert_eq!(std::fs::read(dir.join("b/batch.json")).unwrap(), first);

    // A population figure edited, the digests made to match: recomputed on resume.
    let path = dir.join("b/pop/row.json");
    let mut r = json(&path);
    r["population"]["yield"]["lo"] = Value::from(0.999);
    std::fs::write(&path, serde_json::to_string_pretty(&r).unwrap()).unwrap();
    rewrite_digests(&dir.join("b/pop"));
    ok(&run(dir, &resume));
    let c = computed(&dir.join("b"));
    assert!(c["pop"], "the edited design is computed again");
    assert!(!c["one"], "the untouched design is kept");
    assert_eq!(std::fs::read(dir.join("b/batch.json")).unwrap(), first);

    // A verdict edited likewise is caught too.
    let mut r = json(&path);
    let reqs = r["requirements"].as_array_mut().unwrap();
    let y = reqs.iter_mut().find(|v| v["name"] == "yield").unwrap();
    y["met"] = Value::from(y["met"] != true);
    std::fs::write(&path, serde_json::to_string_pretty(&r).unwrap()).unwrap();
    rewrite_digests(&dir.join("b/pop"));
    ok(&run(dir, &resume));
    assert!(computed(&dir.join("b"))["pop"]);
    assert_eq!(std::fs::read(dir.join("b/batch.json")).unwrap(), first);

    // The yield limit just below and just above the lower end of the interval.
    let below = format!("{} %", 100.0 * (lo - 1e-3));
    let above = format!("{} %", 100.0 * (lo + 1e-3));
    table(&format!(
        "below,draws,16,16,{below},\nabove,draws,16,16,{above},\n"
    ));
    let out = run(
        dir,
        &[
            "batch",
            "base.yaml",
            "--variants",
            "doe.csv",
            "--out",
            "y",
            "--quiet",
        ],
    );
    let said = ok(&out);
    let batch = json(&dir.join("y/batch.json"));
    let verdict = |d: &str| {
        row(&batch, d)["requirements"]
            .as_array()
            .unwrap()
            .iter()
            .find(|v| v["name"] == "yield")
            .unwrap()
            .clone()
    };
    let (b, a) = (verdict("below"), verdict("above"));
    assert_eq!(b["value"].as_f64(), Some(lo), "{said}");
    assert_eq!(b["met"], true, "{said}");
    assert_eq!(a["met"], false, "{said}");
    assert_eq!(row(&batch, "above")["status"], "requirements_failed");
    assert_eq!(out.status.code(), Some(1), "{said}");
    let csv = csv_rows(&dir.join("y/batch.csv"));
    assert!(csv["above"]["failed_requirements"].contains("yield@all"));

    // A population with the clearance-only study alone makes no sense: the design's own
    // input error, naming its file.
    let out = run(
        dir,
        &[
            "batch",
            "base.yaml",
            "--variants",
            "doe.csv",
            "--out",
            "c",
            "--sources",
            "clearances",
            "--quiet",
        ],
    );
    let said = ok(&out);
    assert_eq!(out.status.code(), Some(2), "{said}");
    let batch = json(&dir.join("c/batch.json"));
    let below = row(&batch, "below");
    assert_eq!(below["status"], "input_error");
    let m = below["message"].as_str().unwrap();
    assert!(m.contains("base.yaml") && m.contains("draws"), "{m}");
}
