//! `paratol batch` and `paratol merge` as separate processes: shards merged equal the
//! unsharded run byte for byte, a killed run resumed recomputes only what is missing,
//! a broken design is its own row with exit 2, and the exit codes 0 / 1.
//! Designs are the five-bar of tolerances/five_bar.yaml on small grids (`extends:`).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use common::{run, text};

fn five_bar() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/five_bar.yaml")
}

/// A five-bar design: the pins' radial play `play_um`, a grid of `xs` poses along x at
/// y = 400 mm, position requirement `limit_um`.
fn design(dir: &Path, name: &str, play_um: f64, xs: usize, limit_um: f64) -> String {
    let to = -25.0 + 25.0 * (xs as f64 - 1.0);
    let text = format!(
        "extends: {}\n\
         joints:\n  pass1:\n    clearance: {{radial_translation: {play_um} um}}\n\
         workspace:\n  prescribe:\n    x: {{from: -25 mm, to: {to} mm, step: 25 mm}}\n    y: 400 mm\n\
         requirements: {{max_position_error: {limit_um} um}}\n",
        five_bar().display()
    );
    let file = format!("{name}.yaml");
    std::fs::write(dir.join(&file), text).unwrap();
    file
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The batch.csv rows as maps column → cell.
fn rows(csv_text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_reader(csv_text.as_bytes());
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            header
                .iter()
                .cloned()
                .zip(rec.iter().map(String::from))
                .collect()
        })
        .collect()
}

/// Four good designs (two geometries: 2- and 3-pose grids) and a broken one between them.
fn batch_of_five(dir: &Path) -> Vec<String> {
    let mut files = vec![
        design(dir, "play10", 10.0, 2, 1000.0),
        design(dir, "play20", 20.0, 2, 1000.0),
    ];
    std::fs::write(
        dir.join("broken.yaml"),
        format!("extends: {}\nplatform: nowhere\n", five_bar().display()),
    )
    .unwrap();
    files.push("broken.yaml".into());
    files.push(design(dir, "play40", 40.0, 3, 1000.0));
    files.push(design(dir, "play5", 5.0, 3, 1000.0));
    files
}

fn args<'a>(files: &'a [String], extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["batch"];
    a.extend(files.iter().map(String::as_str));
    a.extend_from_slice(extra);
    a
}

#[test]
fn three_shards_merged_equal_the_whole_batch_and_a_broken_design_is_its_own_row() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let files = batch_of_five(dir);
    let whole = run(dir, &args(&files, &["--out", "whole", "--sources", "both"]));
    assert_eq!(whole.status.code(), Some(2), "{}", text(&whole.stderr));
    let stdout = text(&whole.stdout);
    // Two geometries (the 2- and 3-pose grids): two grid assemblies, two shared.
    assert!(
        stdout.contains("grid assemblies: 2 computed, 2 shared"),
        "{stdout}"
    );
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let out = format!("s{k}");
        let a = args(
            &files,
            &["--out", &out, "--sources", "both", "--shard", &shard],
        );
        let o = run(dir, &a);
        assert!(
            matches!(o.status.code(), Some(0..=2)),
            "{}",
            text(&o.stderr)
        );
    }
    let merged = run(dir, &["merge", "s1", "s2", "s3", "--out", "merged"]);
    assert_eq!(merged.status.code(), Some(2), "{}", text(&merged.stderr));
    for f in ["batch.csv", "batch.json"] {
        assert_eq!(
            read(&dir.join("whole").join(f)),
            read(&dir.join("merged").join(f)),
            "{f}"
        );
    }
    // Each design's summaries too: no timing in them (it is in timings.csv).
    for design in ["play10", "play20", "play40", "play5"] {
        for f in ["summary.json", "clearances/summary.json"] {
            let (w, m) = (
                dir.join("whole").join(design),
                dir.join("merged").join(design),
            );
            let whole_text = read(&w.join(f));
            assert!(!whole_text.contains("elapsed_s"), "{design}/{f}");
            assert_eq!(whole_text, read(&m.join(f)), "{design}/{f}");
        }
    }
    // The shards hold every 3rd design: shard 2 has designs 1 and 4 (0-based).
    let s2 = rows(&read(&dir.join("s2/batch.csv")));
    let names: Vec<&str> = s2.iter().map(|r| r["design"].as_str()).collect();
    assert_eq!(names, ["play20", "play5"]);

    let all = rows(&read(&dir.join("whole/batch.csv")));
    let names: Vec<&str> = all.iter().map(|r| r["design"].as_str()).collect();
    assert_eq!(names, ["play10", "play20", "broken", "play40", "play5"]);
    let broken = &all[2];
    assert_eq!(broken["status"], "input_error");
    assert!(broken["message"].contains("broken.yaml"), "{:?}", broken);
    assert!(broken["message"].contains("nowhere"), "{:?}", broken);
    assert_eq!(broken["max_position_error_ub_m"], "");
    for r in all.iter().filter(|r| r["design"] != "broken") {
        assert_eq!(r["status"], "ok", "{r:?}");
        assert_eq!(r["certified_fraction"], "1", "{r:?}");
        // The row's maximum is the larger of the two studies' summaries, and where.
        let folder = dir.join("whole").join(&r["design"]);
        let ub: f64 = r["max_position_error_ub_m"].parse().unwrap();
        let from = |p: PathBuf| -> f64 {
            let s: serde_json::Value = serde_json::from_str(&read(&p)).unwrap();
            s["max_position_error_ub_m"].as_f64().unwrap()
        };
        let both = [
            from(folder.join("summary.json")),
            from(folder.join("clearances/summary.json")),
        ];
        assert_eq!(ub, both[0].max(both[1]), "{r:?}");
        assert!(r["worst_position_at"].starts_with("x_m="), "{r:?}");
        // The top contributor is one of the file's tolerance groups, its table beside.
        let top = &r["top_contributor"];
        assert!(
            top.starts_with("group=pass") || top.starts_with("group=distal"),
            "{r:?}"
        );
        assert!(folder.join("contributors.csv").is_file());
        assert!(folder.join("contributors.svg").is_file());
        assert!(read(&folder.join("input_hash")).trim() == r["input_hash"]);
    }
    // More play, larger bound (same grid).
    let ub = |i: usize| all[i]["max_position_error_ub_m"].parse::<f64>().unwrap();
    assert!(ub(0) < ub(1), "{} vs {}", ub(0), ub(1));
    assert!(ub(4) < ub(3), "{} vs {}", ub(4), ub(3));
    // An incomplete set of shards, and a shard of another batch, are refused.
    let partial = run(dir, &["merge", "s1", "s2", "--out", "partial"]);
    assert_eq!(partial.status.code(), Some(2));
    let e = text(&partial.stderr);
    assert!(e.contains("missing: 3/3"), "{e}");
    let fewer = &files[..4];
    let a = args(
        fewer,
        &["--out", "t3", "--sources", "both", "--shard", "3/3"],
    );
    run(dir, &a);
    let mixed = run(dir, &["merge", "s1", "s2", "t3", "--out", "mixed"]);
    assert_eq!(mixed.status.code(), Some(2));
    let e = text(&mixed.stderr);
    assert!(e.contains("are not shards of one batch"), "{e}");
    assert!(!dir.join("mixed/batch.csv").exists());
}

/// The inode of a design's row.json: a folder rewritten by a later run has a new one.
#[cfg(unix)]
fn inode(p: &Path) -> u64 {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(p).unwrap().ino()
}

#[cfg(unix)]
#[test]
fn resume_after_a_kill_finishes_only_the_missing_designs() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let files: Vec<String> = (0..6)
        .map(|k| design(dir, &format!("d{k}"), 5.0 + 5.0 * k as f64, 3, 1000.0))
        .collect();
    let a = args(&files, &["--out", "run", "--jobs", "1", "--quiet"]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_paratol"))
        .args(&a)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Finished designs are staged in `.run.next` until the whole set replaces `run`.
    let done = |k: usize| dir.join(format!(".run.next/d{k}/row.json")).is_file();
    let clock = std::time::Instant::now();
    while !done(0) {
        assert!(
            clock.elapsed().as_secs() < 120,
            "no design finished in 120 s"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let finished: Vec<usize> = (0..6).filter(|&k| done(k)).collect();
    assert!(
        finished.len() < 6,
        "the run ended before it was killed; nothing to resume"
    );
    assert!(
        !dir.join("run").exists(),
        "no set is published before the run's end"
    );
    let before: Vec<u64> = finished
        .iter()
        .map(|k| inode(&dir.join(format!(".run.next/d{k}/row.json"))))
        .collect();
    let resumed = run(
        dir,
        &args(&files, &["--out", "run", "--resume", "--jobs", "1"]),
    );
    assert_eq!(resumed.status.code(), Some(0), "{}", text(&resumed.stderr));
    let after: Vec<u64> = finished
        .iter()
        .map(|k| inode(&dir.join(format!("run/d{k}/row.json"))))
        .collect();
    assert_eq!(
        before, after,
        "designs {finished:?} were done and must not be rewritten"
    );
    let timings = rows(&read(&dir.join("run/timings.csv")));
    for t in &timings {
        let k: usize = t["design"][1..].parse().unwrap();
        assert_eq!(t["computed"], (!finished.contains(&k)).to_string(), "{t:?}");
    }
    let fresh = run(
        dir,
        &args(&files, &["--out", "fresh", "--jobs", "2", "--quiet"]),
    );
    assert_eq!(fresh.status.code(), Some(0));
    assert_eq!(
        read(&dir.join("run/batch.csv")),
        read(&dir.join("fresh/batch.csv"))
    );
    assert_eq!(
        read(&dir.join("run/batch.json")),
        read(&dir.join("fresh/batch.json"))
    );
    // A changed input is recomputed: its hash no longer matches its folder.
    let changed = design(dir, "d0", 6.0, 3, 1000.0);
    assert_eq!(changed, files[0]);
    let again = run(dir, &args(&files, &["--out", "run", "--resume", "--quiet"]));
    assert_eq!(again.status.code(), Some(0));
    let timings = rows(&read(&dir.join("run/timings.csv")));
    let computed: Vec<&str> = timings
        .iter()
        .filter(|t| t["computed"] == "true")
        .map(|t| t["design"].as_str())
        .collect();
    assert_eq!(computed, ["d0"]);
}

#[cfg(unix)]
#[test]
fn sigterm_stops_between_poses_and_leaves_only_finished_designs() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let files: Vec<String> = (0..6)
        .map(|k| design(dir, &format!("d{k}"), 5.0 + 5.0 * k as f64, 3, 1000.0))
        .collect();
    let a = args(&files, &["--out", "run", "--jobs", "1", "--quiet"]);
    let child = Command::new(env!("CARGO_BIN_EXE_paratol"))
        .args(&a)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let clock = std::time::Instant::now();
    while !dir.join(".run.next/d0/row.json").is_file() {
        assert!(
            clock.elapsed().as_secs() < 120,
            "no design finished in 120 s"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let pid = child.id().to_string();
    let sent = Command::new("kill").args(["-TERM", &pid]).status().unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(143), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("--resume"),
        "{}",
        text(&out.stderr)
    );
    // No set published; only finished design folders staged for --resume: no temporary
    // folder, no lock, no batch.csv.
    assert!(!dir.join("run").exists());
    let names: Vec<String> = std::fs::read_dir(dir.join(".run.next"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.len() < 6, "{names:?}");
    for n in &names {
        assert!(n.starts_with('d'), "{names:?}");
        assert!(
            dir.join(".run.next").join(n).join("row.json").is_file(),
            "{n}"
        );
    }
    assert!(!dir.join(".run.lock").exists());
}

#[test]
fn progress_lines_on_a_non_terminal_stderr_unless_quiet() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = design(dir, "one", 10.0, 2, 100.0);
    let batch = |extra: &[&str]| {
        let mut a = vec!["batch", file.as_str(), "--out", "out"];
        a.extend_from_slice(extra);
        // A line at every pose instead of every 5 s, so a short run shows them.
        let o = Command::new(env!("CARGO_BIN_EXE_paratol"))
            .args(&a)
            .current_dir(dir)
            .env("PARATOL_PROGRESS_EVERY", "0")
            .output()
            .unwrap();
        // The five-bar misses the 100 um requirement (exit 1): the lines are what counts.
        assert!(
            matches!(o.status.code(), Some(0 | 1)),
            "{}",
            text(&o.stderr)
        );
        text(&o.stderr)
    };
    let lines = batch(&[]);
    let counts: Vec<&str> = lines.lines().filter(|l| l.starts_with("batch: ")).collect();
    assert!(counts.len() >= 2, "{lines}");
    assert!(counts[0].starts_with("batch: 1/"), "{lines}");
    assert!(counts.iter().all(|l| l.contains(" poses in ")), "{lines}");
    let quiet = batch(&["--quiet"]);
    assert!(!quiet.contains("poses in"), "{quiet}");
}

#[test]
fn exit_codes_follow_the_requirements_and_usage_errors_stop_before_any_work() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let loose = design(dir, "loose", 10.0, 2, 1000.0);
    let tight = design(dir, "tight", 10.0, 2, 1.0);
    let ok = run(dir, &["batch", &loose, "--out", "a", "--quiet"]);
    assert_eq!(ok.status.code(), Some(0), "{}", text(&ok.stderr));
    let failing = run(dir, &["batch", &loose, &tight, "--out", "b"]);
    assert_eq!(failing.status.code(), Some(1), "{}", text(&failing.stderr));
    let table = text(&failing.stdout);
    // Ranked best first, the failing requirement marked.
    let (first, second) = (
        table.find(" loose ").unwrap(),
        table.find(" tight ").unwrap(),
    );
    assert!(first < second, "{table}");
    assert!(table.contains("✗ max_position_error@all"), "{table}");
    let row = &rows(&read(&dir.join("b/batch.csv")))[1];
    assert_eq!(row["status"], "requirements_failed");
    assert_eq!(row["failed_requirements"], "max_position_error@all");
    for bad in ["0/2", "3/2", "x"] {
        let o = run(dir, &["batch", &loose, "--out", "c", "--shard", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        assert!(text(&o.stderr).contains("--shard"), "{}", text(&o.stderr));
    }
    let twice = run(dir, &["batch", &loose, &loose, "--out", "c"]);
    assert_eq!(twice.status.code(), Some(2));
    assert!(text(&twice.stderr).contains("two designs are named `loose`"));
    assert!(
        !dir.join("c").exists(),
        "nothing is written on a usage error"
    );
}
