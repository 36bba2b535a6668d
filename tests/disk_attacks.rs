//! Nothing on disk is trusted (docs/batch.md, "Output folders" and "Verified, not
//! trusted"): planted links are refused and never written or read through, a shard or a
//! resumed folder is verified before it is used, a failed or killed run leaves the old set
//! whole, CSV text cells cannot start a formula, devices and FIFOs are not read, and
//! every write to the standard output is checked. Designs: the five-bar of
//! tolerances/five_bar.yaml on two-pose grids.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use common::{run, text};

fn five_bar() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/five_bar.yaml")
}

/// A five-bar design on a two-pose grid; `limit_um` its position requirement.
fn design(dir: &Path, name: &str, play_um: f64, limit_um: f64) -> String {
    let text = format!(
        "extends: {}\n\
         joints:\n  pass1:\n    clearance: {{radial_translation: {play_um} um}}\n\
         workspace:\n  prescribe:\n    x: {{from: -25 mm, to: 0 mm, step: 25 mm}}\n    y: 400 mm\n\
         requirements: {{max_position_error: {limit_um} um}}\n",
        five_bar().display()
    );
    let file = format!("{name}.yaml");
    std::fs::write(dir.join(&file), text).unwrap();
    file
}

/// Two designs: `d1` meets its requirement, `d2` does not (the batch exits 1).
fn two(dir: &Path) -> Vec<String> {
    vec![
        design(dir, "d1", 10.0, 1000.0),
        design(dir, "d2", 20.0, 1.0),
    ]
}

fn batch(dir: &Path, files: &[String], extra: &[&str]) -> Output {
    let mut a = vec!["batch"];
    a.extend(files.iter().map(String::as_str));
    a.extend_from_slice(extra);
    a.extend(["--quiet", "--jobs", "1"]);
    run(dir, &a)
}

fn say(o: &Output) -> String {
    format!("{:?}\n{}", o.status, text(&o.stderr))
}

/// Every file under `dir` with its bytes (timings.csv left out: wall clock).
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().unwrap() != "timings.csv" {
                out.insert(
                    p.strip_prefix(dir).unwrap().into(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    out
}

fn same_batch_files(a: &Path, b: &Path) {
    for f in ["batch.csv", "batch.json", "report.html", "report.md"] {
        let (x, y) = (std::fs::read(a.join(f)), std::fs::read(b.join(f)));
        assert!(x.unwrap() == y.unwrap(), "{f} differs");
    }
}

fn refused(o: &Output, names: &[&str]) {
    assert_eq!(o.status.code(), Some(2), "{}", say(o));
    let e = text(&o.stderr);
    for n in names {
        assert!(e.contains(n), "the message must name `{n}`: {e}");
    }
}

#[cfg(unix)]
fn link(target: impl AsRef<Path>, at: impl AsRef<Path>) {
    std::os::unix::fs::symlink(target, at).unwrap();
}

#[cfg(unix)]
#[test]
fn planted_links_beside_and_in_the_output_are_refused_and_their_targets_untouched() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let files = two(dir);
    std::fs::write(dir.join("victim.txt"), "precious").unwrap();
    // The lock file beside the folder.
    link("victim.txt", dir.join(".OUT.lock"));
    refused(
        &batch(dir, &files, &["--out", "OUT"]),
        &[".OUT.lock", "symbolic link"],
    );
    std::fs::remove_file(dir.join(".OUT.lock")).unwrap();
    // The staging folder, and the output folder itself.
    std::fs::create_dir(dir.join("elsewhere")).unwrap();
    link("elsewhere", dir.join(".OUT.next"));
    refused(
        &batch(dir, &files, &["--out", "OUT"]),
        &[".OUT.next", "symbolic link"],
    );
    std::fs::remove_file(dir.join(".OUT.next")).unwrap();
    link("elsewhere", dir.join("LINKED"));
    refused(
        &batch(dir, &files, &["--out", "LINKED"]),
        &["LINKED", "symbolic link"],
    );
    let o = batch(dir, &files, &["--out", "OUT"]);
    assert_eq!(o.status.code(), Some(1), "{}", say(&o));
    // A lock file, and a design folder, planted as links inside an existing set.
    link("../victim.txt", dir.join("OUT/.d1.lock"));
    let o = batch(dir, &files, &["--out", "OUT", "--resume"]);
    refused(&o, &["OUT/.d1.lock", "symbolic link"]);
    std::fs::remove_file(dir.join("OUT/.d1.lock")).unwrap();
    for f in ["results.csv", "summary.json"] {
        std::fs::write(dir.join("elsewhere").join(f), "theirs").unwrap();
    }
    std::fs::remove_dir_all(dir.join("OUT/d1")).unwrap();
    link("../elsewhere", dir.join("OUT/d1"));
    for extra in [&[][..], &["--resume"][..]] {
        let mut a = vec!["--out", "OUT"];
        a.extend_from_slice(extra);
        refused(&batch(dir, &files, &a), &["OUT/d1", "symbolic link"]);
    }
    assert_eq!(
        std::fs::read_to_string(dir.join("victim.txt")).unwrap(),
        "precious"
    );
    for f in ["results.csv", "summary.json"] {
        assert_eq!(
            std::fs::read_to_string(dir.join("elsewhere").join(f)).unwrap(),
            "theirs"
        );
    }
    assert_eq!(std::fs::read_dir(dir.join("elsewhere")).unwrap().count(), 2);
}

/// Two shards of the two designs (`s1`, `s2`) and their merge `M`.
fn shards(dir: &Path, plots: bool) -> Vec<String> {
    let files = two(dir);
    for k in 1..=2 {
        let out = format!("s{k}");
        let shard = format!("{k}/2");
        let mut a = vec!["--out", &out, "--shard", &shard];
        if plots {
            a.push("--plots");
        }
        let o = batch(dir, &files, &a);
        assert!(
            o.status.code() == Some(0) || o.status.code() == Some(1),
            "{}",
            say(&o)
        );
    }
    let o = run(dir, &["merge", "s1", "s2", "--out", "M", "--quiet"]);
    assert_eq!(o.status.code(), Some(1), "{}", say(&o));
    files
}

/// `cp -a from to`.
fn copy(from: &Path, to: &Path) {
    let s = Command::new("cp")
        .arg("-a")
        .arg(from)
        .arg(to)
        .status()
        .unwrap();
    assert!(s.success());
}

/// Merge `s1` with an attacked copy of `s2` (changed by `attack`) into the existing `M`:
/// refused naming `names`, and `M` left exactly as it was.
fn attacked_merge(dir: &Path, what: &str, names: &[&str], attack: impl FnOnce(&Path)) {
    let bad = dir.join(format!("bad_{what}"));
    copy(&dir.join("s2"), &bad);
    attack(&bad);
    let before = snapshot(&dir.join("M"));
    let o = run(
        dir,
        &[
            "merge",
            "s1",
            bad.to_str().unwrap(),
            "--out",
            "M",
            "--quiet",
        ],
    );
    refused(&o, names);
    assert!(snapshot(&dir.join("M")) == before, "{what}: M changed");
    assert_eq!(
        std::fs::read_dir(dir)
            .unwrap()
            .filter(|e| {
                let n = e
                    .as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .into_owned();
                n.starts_with(".M.")
            })
            .count(),
        0,
        "{what}: a temporary entry is left beside M"
    );
}

/// The status of the failing design `d2` in its row.
const STATUS: &str = "\"status\": \"requirements_failed\"";

fn edit(path: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{}: no `{from}`", path.display());
    std::fs::write(path, text.replacen(from, to, 1)).unwrap();
}

#[cfg(unix)]
#[test]
fn merge_checks_every_shard_against_its_folders_and_leaves_the_old_merge_whole() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    shards(dir, false);
    std::fs::write(dir.join("secret"), "the secret").unwrap();
    attacked_merge(dir, "traversal", &["../../victim", "design name"], |s| {
        edit(
            &s.join("batch.json"),
            "\"design\": \"d2\"",
            "\"design\": \"../../victim\"",
        );
    });
    assert!(!dir.parent().unwrap().join("victim").exists());
    attacked_merge(dir, "reserved", &["batch.csv"], |s| {
        edit(
            &s.join("batch.json"),
            "\"design\": \"d2\"",
            "\"design\": \"batch.csv\"",
        );
    });
    attacked_merge(
        dir,
        "embedded",
        &["contributors.svg", "symbolic link"],
        |s| {
            std::fs::remove_file(s.join("d2/contributors.svg")).unwrap();
            link(dir.join("secret"), s.join("d2/contributors.svg"));
        },
    );
    attacked_merge(dir, "loop", &["d2/loop", "symbolic link"], |s| {
        link("..", s.join("d2/loop"));
    });
    attacked_merge(dir, "row", &["batch.json", "row.json"], |s| {
        edit(&s.join("batch.json"), STATUS, "\"status\": \"ok\"");
    });
    attacked_merge(dir, "row_and_json", &["row.json", "files.sha256"], |s| {
        edit(&s.join("batch.json"), STATUS, "\"status\": \"ok\"");
        edit(&s.join("d2/row.json"), STATUS, "\"status\": \"ok\"");
    });
    attacked_merge(dir, "deleted", &["results.csv"], |s| {
        std::fs::remove_file(s.join("d2/results.csv")).unwrap();
    });
    attacked_merge(dir, "missing", &["d2", "missing"], |s| {
        std::fs::remove_dir_all(s.join("d2")).unwrap();
    });
    attacked_merge(dir, "planted", &["notes.txt"], |s| {
        std::fs::write(s.join("d2/notes.txt"), "x").unwrap();
    });
    let secret = std::fs::read(dir.join("secret")).unwrap();
    let html = std::fs::read_to_string(dir.join("M/report.html")).unwrap();
    assert!(!html.contains("dGhlIHNlY3JldA"), "the secret is embedded");
    assert_eq!(secret, b"the secret");
}

#[test]
fn shards_run_with_other_options_are_not_merged() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let files = two(dir);
    let o = batch(dir, &files, &["--out", "p1", "--shard", "1/2", "--plots"]);
    assert_eq!(o.status.code(), Some(0), "{}", say(&o));
    let o = batch(dir, &files, &["--out", "p2", "--shard", "2/2"]);
    assert_eq!(o.status.code(), Some(1), "{}", say(&o));
    let o = run(dir, &["merge", "p1", "p2", "--out", "M"]);
    refused(&o, &["not shards of one batch"]);
    assert!(!dir.join("M").exists());
}

/// One attack on a copied batch folder.
#[cfg(unix)]
type Attack<'a> = &'a dyn Fn(&Path);

#[cfg(unix)]
#[test]
fn resume_recomputes_every_edited_truncated_or_linked_design() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let files = two(dir);
    let fresh = batch(dir, &files, &["--out", "fresh"]);
    assert_eq!(fresh.status.code(), Some(1), "{}", say(&fresh));
    std::fs::write(dir.join("secret"), "the secret").unwrap();
    let attacks: [(&str, Attack); 5] = [
        ("row", &|d| {
            edit(&d.join("d2/row.json"), STATUS, "\"status\": \"ok\"")
        }),
        ("results", &|d| {
            let p = d.join("d2/results.csv");
            let bytes = std::fs::read(&p).unwrap();
            std::fs::write(&p, &bytes[..200.min(bytes.len() - 1)]).unwrap();
        }),
        ("summary", &|d| {
            let p = d.join("d2/summary.json");
            let bytes = std::fs::read(&p).unwrap();
            std::fs::write(&p, &bytes[..10]).unwrap();
        }),
        ("linked", &|d| {
            std::fs::remove_file(d.join("d2/contributors.svg")).unwrap();
            link(dir.join("secret"), d.join("d2/contributors.svg"));
        }),
        ("hash", &|d| {
            std::fs::write(d.join("d2/input_hash"), "0\n").unwrap()
        }),
    ];
    for (what, attack) in attacks {
        let out = dir.join(format!("r_{what}"));
        copy(&dir.join("fresh"), &out);
        attack(&out);
        let o = batch(dir, &files, &["--out", out.to_str().unwrap(), "--resume"]);
        assert_eq!(o.status.code(), Some(1), "{what}: {}", say(&o));
        same_batch_files(&dir.join("fresh"), &out);
        let timings = std::fs::read_to_string(out.join("timings.csv")).unwrap();
        assert!(
            timings.contains("d1,0.000,0,false"),
            "{what}: d1 is kept\n{timings}"
        );
        assert!(
            timings.contains("\nd2,") && !timings.contains("d2,0.000,0,false"),
            "{what}: d2 recomputed\n{timings}"
        );
        let secret = std::fs::read(out.join("d2/contributors.svg")).unwrap();
        assert!(
            secret != b"the secret",
            "{what}: the link is replaced by the chart"
        );
    }
}

#[cfg(unix)]
#[test]
fn a_batch_killed_over_an_old_set_leaves_it_whole_and_resume_gives_the_fresh_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let old: Vec<String> = (0..3)
        .map(|k| design(dir, &format!("d{k}"), 5.0, 1000.0))
        .collect();
    let o = batch(dir, &old, &["--out", "OUT"]);
    assert_eq!(o.status.code(), Some(0), "{}", say(&o));
    let before = snapshot(&dir.join("OUT"));
    let new: Vec<String> = (0..3)
        .map(|k| design(dir, &format!("d{k}"), 30.0, 1000.0))
        .collect();
    let mut a = vec!["batch".to_string()];
    a.extend(new.iter().cloned());
    a.extend(["--out", "OUT", "--jobs", "1", "--quiet"].map(String::from));
    let mut child = Command::new(env!("CARGO_BIN_EXE_paratol"))
        .args(&a)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let clock = std::time::Instant::now();
    while !dir.join(".OUT.next/d0/row.json").is_file() {
        assert!(
            clock.elapsed().as_secs() < 120,
            "no design finished in 120 s"
        );
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let o = batch(dir, &new, &["--out", "FRESH"]);
    assert_eq!(o.status.code(), Some(0), "{}", say(&o));
    // The old set whole (the kill came before the commit), never a mix.
    assert!(snapshot(&dir.join("OUT")) == before, "the old set changed");
    let o = batch(dir, &new, &["--out", "OUT", "--resume"]);
    assert_eq!(o.status.code(), Some(0), "{}", say(&o));
    same_batch_files(&dir.join("OUT"), &dir.join("FRESH"));
}

#[test]
fn csv_text_cells_cannot_start_a_formula_and_numbers_stay_numbers() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let base = design(dir, "base", 10.0, 1000.0);
    let table = "design,joints/pass1/clearance/radial_translation\n\
                 =2+5,10 um\n@SUM(1+1),10 um\n\"+cmd|' -c calc'!A0\",10 um\n-x,10 um\n";
    std::fs::write(dir.join("t.csv"), table).unwrap();
    let o = batch(dir, &[base], &["--variants", "t.csv", "--out", "OUT"]);
    assert_eq!(o.status.code(), Some(0), "{}", say(&o));
    let csv = std::fs::read_to_string(dir.join("OUT/batch.csv")).unwrap();
    let mut r = csv::Reader::from_reader(csv.as_bytes());
    let names: Vec<String> = r.records().map(|x| x.unwrap()[0].to_string()).collect();
    assert_eq!(
        names,
        ["base", "'=2+5", "'@SUM(1+1)", "'+cmd|' -c calc'!A0", "'-x"]
    );
    for line in csv.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        // assemble_fraction: a number, never escaped.
        assert!(cells.contains(&"1"), "{line}");
    }
    // The folders keep the names as written.
    assert!(dir.join("OUT/=2+5/row.json").is_file());
}

/// Run `args` in `dir`, killed after 60 s: an input that blocks must not hang the test.
fn bounded(dir: &Path, args: &[&str]) -> Output {
    let child = Command::new(env!("CARGO_BIN_EXE_paratol"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id();
    let watchdog = std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_secs(60));
        let _ = Command::new("kill")
            .args(["-KILL", &pid.to_string()])
            .status();
    });
    let out = child.wait_with_output().unwrap();
    drop(watchdog);
    out
}

#[cfg(unix)]
#[test]
fn devices_and_fifos_are_refused_as_every_input() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let base = design(dir, "base", 10.0, 1000.0);
    let fifo = dir.join("fifo.yaml");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    std::fs::write(dir.join("ext.yaml"), "extends: /dev/zero\n").unwrap();
    std::fs::write(dir.join("t.csv"), "design,base\nz,/dev/zero\nf,fifo.yaml\n").unwrap();
    let cases: [&[&str]; 4] = [
        &["check", "/dev/zero"],
        &["check", "fifo.yaml"],
        &["check", "ext.yaml"],
        &["batch", &base, "--variants", "/dev/zero", "--out", "o1"],
    ];
    for args in cases {
        let o = bounded(dir, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", say(&o));
        assert!(
            text(&o.stderr).contains("not a regular file"),
            "{args:?}: {}",
            say(&o)
        );
    }
    // As a row's base: that design's input error (exit 2), naming the file.
    let o = bounded(
        dir,
        &["batch", "--variants", "t.csv", "--out", "o2", "--quiet"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", say(&o));
    let csv = std::fs::read_to_string(dir.join("o2/batch.csv")).unwrap();
    assert_eq!(csv.matches("not a regular file").count(), 2, "{csv}");
}

#[cfg(target_os = "linux")]
#[test]
fn stdout_write_errors_exit_2_with_a_message() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = design(dir, "d", 10.0, 1000.0);
    let full = || {
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap()
    };
    for args in [
        vec!["check", &file, "--json"],
        vec![
            "export",
            &file,
            "--at",
            "x=0,y=0.4",
            "--problem",
            "position",
        ],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_paratol"))
            .args(&args)
            .current_dir(dir)
            .stdout(full())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", say(&o));
        assert!(
            text(&o.stderr).contains("cannot write to the standard output"),
            "{}",
            say(&o)
        );
    }
}

#[cfg(unix)]
#[test]
fn a_closed_pipe_keeps_the_commands_own_exit_code() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let file = design(dir, "d", 10.0, 1.0);
    let mut codes = Vec::new();
    for _ in 0..3 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_paratol"))
            .args(["analyze", &file, "--at", "x=0,y=0.4"])
            .current_dir(dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // The reader goes away at once, before the command prints.
        drop(child.stdout.take());
        codes.push(child.wait().unwrap().code());
    }
    let alone = run(dir, &["analyze", &file, "--at", "x=0,y=0.4"]);
    assert_eq!(
        codes,
        vec![alone.status.code(); 3],
        "{}",
        text(&alone.stderr)
    );
}

#[test]
fn stray_temporary_files_and_odd_tables_are_handled() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let base = design(dir, "base", 10.0, 1000.0);
    std::fs::write(dir.join(".OUT.tmp-12345"), "stray").unwrap();
    let o = batch(dir, std::slice::from_ref(&base), &["--out", "OUT"]);
    assert_eq!(o.status.code(), Some(0), "{}", say(&o));
    assert!(
        !dir.join(".OUT.tmp-12345").exists(),
        "the stray file is removed"
    );
    // A table of CR line ends is read; one with a header only is refused.
    let cr = "design,joints/pass1/clearance/radial_translation\rcr1,10 um\rcr2,20 um\r";
    std::fs::write(dir.join("cr.csv"), cr).unwrap();
    let o = batch(
        dir,
        std::slice::from_ref(&base),
        &["--variants", "cr.csv", "--out", "CR"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", say(&o));
    let csv = std::fs::read_to_string(dir.join("CR/batch.csv")).unwrap();
    assert!(csv.contains("\ncr1,") && csv.contains("\ncr2,"), "{csv}");
    std::fs::write(dir.join("h.csv"), "design,base\n").unwrap();
    let o = batch(dir, &[base], &["--variants", "h.csv", "--out", "H"]);
    assert_eq!(o.status.code(), Some(2), "{}", say(&o));
    assert!(
        text(&o.stderr).contains("h.csv") && text(&o.stderr).contains("no rows"),
        "{}",
        say(&o)
    );
}

#[cfg(unix)]
#[test]
fn a_file_size_limit_is_a_reported_write_error_that_leaves_no_lock() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let files = two(dir);
    // 8 KiB: the design tables fit, report.html (pictures embedded) does not.
    let line = format!(
        "ulimit -f 8; exec '{}' batch {} --out OUT --quiet --jobs 1",
        env!("CARGO_BIN_EXE_paratol"),
        files.join(" ")
    );
    let o = Command::new("bash")
        .args(["-c", &line])
        .current_dir(dir)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", say(&o));
    assert!(text(&o.stderr).contains("File too large"), "{}", say(&o));
    assert!(!dir.join("OUT").exists(), "no set is published");
    let left: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".OUT.") && n != ".OUT.next")
        .collect();
    assert!(left.is_empty(), "left beside OUT: {left:?}");
}
