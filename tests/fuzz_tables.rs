//! Fuzzing the batch's design inputs: generated variant tables (quotes, commas, CR and
//! CR LF line ends, BOM, odd headers and paths, values, empty and repeated names) on
//! generated `extends:` chains (cycles, missing bases, repeated keys, damaged YAML), each
//! listed by `design_specs` and every design loaded and hashed, under `catch_unwind`.
//! A panic fails the test with the case's index. CI runs a few hundred cases; by hand:
//!
//! ```text
//! PARATOL_FUZZ_TABLE_CASES=100000 cargo test --release --test fuzz_tables -- --nocapture
//! ```

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use paratol::model::design::design_specs;
use paratol::model::rng::SplitMix64;

fn below(r: &mut SplitMix64, n: usize) -> usize {
    (r.next_u64() % n.max(1) as u64) as usize
}

fn pick<'a>(r: &mut SplitMix64, items: &[&'a str]) -> &'a str {
    items[below(r, items.len())]
}

/// A one-joint robot: loads fast, so the cases exercise the table and the chain.
const URDF: &str = "<robot name=\"r\"><link name=\"base\"/><link name=\"arm\"/>\
    <joint name=\"motor\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/>\
    <origin xyz=\"0.5 0 0\"/><axis xyz=\"0 0 1\"/>\
    <limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint></robot>";

const KEYS: &[&str] = &[
    "extends: b1.yaml",
    "extends: b2.yaml",
    "extends: b0.yaml",
    "extends: missing.yaml",
    "extends: ''",
    "extends: [a]",
    "extends: /dev/null",
    "robot: r.urdf",
    "robot: nowhere.urdf",
    "platform: arm",
    "platform: 7",
    "joints: {motor: {clearance: {radial_rotation: 1e-3 rad}}}",
    "joints: {motor: {clearance: [0, 0, 0, 1 um, 1 um, 1 um]}}",
    "joints: {\"mo*\": {clearance: {radial_translation: 5 um}}}",
    "joints: {motor: {clearance: {radial_rotation: 2000 rad}}}",
    "workspace: {prescribe: {motor: {from: -1 rad, to: 1 rad, step: 0.5 rad}}}",
    "requirements: {max_position_error: 1 mm}",
    "links: {arm: {beam: {radius: 1 mm, young: 200 GPa, poisson: 0.3}}}",
    "unknown_key: 1",
    "joints: [",
    "\t- bad",
    "joints: {motor: {clearance: {radial_rotation: -1 rad}}}",
];

/// A tolerance file: a few of [`KEYS`], sometimes repeated.
fn yaml(r: &mut SplitMix64) -> String {
    let mut text = String::new();
    for _ in 0..below(r, 5) {
        text.push_str(pick(r, KEYS));
        text.push('\n');
    }
    text
}

const HEADERS: &[&str] = &[
    "design",
    "base",
    "joints/motor/clearance/radial_rotation",
    "joints/mo*/clearance/radial_translation",
    "joints/motor/clearance/3",
    "workspace/prescribe/motor",
    "robot",
    "requirements/max_position_error",
    "a//b",
    "",
    "\"quoted,header\"",
    "joints/nothing?/clearance",
    "platform",
];

const CELLS: &[&str] = &[
    "v1",
    "v2",
    "=2+5",
    "",
    "b0.yaml",
    "b1.yaml",
    "missing.yaml",
    "/dev/null",
    "../x",
    ".hidden",
    "1e-3 rad",
    "5 um",
    "-0.5",
    "\"[1 um, 2 um]\"",
    "\"a,b\"",
    "\"unclosed",
    "\"x\"y",
    "nan",
    "1e400 m",
    "{a: 1}",
    "r.urdf",
    "arm",
    "batch.csv",
    "\u{feff}",
    " spaced ",
];

const ENDS: &[&str] = &["\n", "\r\n", "\r", "\n\n", ""];

/// A variant table: a header and up to four rows of generated cells.
fn table(r: &mut SplitMix64) -> String {
    let mut text = String::new();
    if below(r, 10) == 0 {
        text.push('\u{feff}');
    }
    let columns = 1 + below(r, 4);
    let mut header: Vec<&str> = (0..columns).map(|_| pick(r, HEADERS)).collect();
    if below(r, 4) != 0 {
        header[0] = "design";
    }
    text.push_str(&header.join(","));
    let end = pick(r, ENDS);
    text.push_str(end);
    for k in 0..below(r, 5) {
        let width = if below(r, 8) == 0 {
            below(r, 6)
        } else {
            columns
        };
        let mut cells: Vec<String> = (0..width).map(|_| pick(r, CELLS).to_string()).collect();
        if let Some(first) = cells.first_mut().filter(|_| below(r, 3) != 0) {
            *first = format!("d{k}");
        }
        text.push_str(&cells.join(","));
        text.push_str(if below(r, 6) == 0 { pick(r, ENDS) } else { end });
    }
    text
}

/// One case's files in `dir`: the URDF, three bases (b0 … b2, chained at random), a
/// design file and a table; returns the design files and the table.
fn write_case(r: &mut SplitMix64, dir: &Path) -> (Vec<PathBuf>, PathBuf) {
    std::fs::write(dir.join("r.urdf"), URDF).unwrap();
    for b in 0..3 {
        let mut text = yaml(r);
        if below(r, 2) == 0 {
            text = format!("robot: r.urdf\nplatform: arm\n{text}");
        }
        std::fs::write(dir.join(format!("b{b}.yaml")), text).unwrap();
    }
    std::fs::write(
        dir.join("design.yaml"),
        format!("extends: b0.yaml\n{}", yaml(r)),
    )
    .unwrap();
    std::fs::write(dir.join("t.csv"), table(r)).unwrap();
    let files = match below(r, 3) {
        0 => vec![],
        1 => vec![dir.join("design.yaml")],
        _ => vec![dir.join("design.yaml"), dir.join("b1.yaml")],
    };
    (files, dir.join("t.csv"))
}

/// Run case `index`: list the designs, load and hash each. Err: the panic's message.
fn run_case(seed: u64, index: u64, dir: &Path) -> Result<usize, String> {
    let mut r = SplitMix64::new(seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let (files, t) = write_case(&mut r, dir);
    let table = (below(&mut r, 5) != 0).then_some(t.as_path());
    catch_unwind(AssertUnwindSafe(|| {
        let Ok(specs) = design_specs(&files, table) else {
            return 0;
        };
        for s in &specs {
            let _ = s.load();
            let _ = s.input_hash();
        }
        specs.len()
    }))
    .map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default()
    })
}

#[test]
fn fuzzed_tables_and_chains_never_panic() {
    let env = |k: &str, d: u64| {
        std::env::var(k)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(d)
    };
    let cases = env("PARATOL_FUZZ_TABLE_CASES", 300);
    let seed = env("PARATOL_FUZZ_SEED", 0x7AB1E);
    let tmp = tempfile::tempdir().unwrap();
    let (mut panics, mut listed, mut designs) = (Vec::new(), 0u64, 0usize);
    let clock = std::time::Instant::now();
    // Panics are caught and counted: keep the default hook from printing each one.
    std::panic::set_hook(Box::new(|_| {}));
    for i in 0..cases {
        let dir = tmp.path().join(format!("c{}", i % 64));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        match run_case(seed, i, &dir) {
            Ok(n) => {
                listed += u64::from(n > 0);
                designs += n;
            }
            Err(m) => panics.push((i, m)),
        }
    }
    let _ = std::panic::take_hook();
    println!(
        "{cases} cases (seed {seed:#x}) in {:.2?}: {listed} tables listed, {designs} designs loaded, {} panics",
        clock.elapsed(),
        panics.len()
    );
    assert!(
        panics.is_empty(),
        "panics (case, message): {:?}",
        &panics[..panics.len().min(5)]
    );
    // The generator reaches both sides: tables that list designs, and tables refused.
    assert!(
        listed > cases / 10 && listed < cases,
        "{listed} of {cases} listed"
    );
}
