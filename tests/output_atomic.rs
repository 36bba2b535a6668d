#![cfg(target_os = "linux")]
//! Output sets written whole or not at all: `analyze --out DIR`
//! interrupted by SIGINT / SIGTERM at random moments over a folder holding another
//! design's results leaves DIR holding one complete set, old or new, and no temporary
//! file beside it; two runs into one folder do not mix (the second is refused, naming the
//! first's pid); a lock left by a dead run is taken over; a write failure says
//! "cannot write <path>: <reason>".
//!
//! The runs are the built binary as separate processes on the five-bar with a coarse grid,
//! in a temporary folder. `PARATOL_INTERRUPT_TRIALS=20` runs more trials by hand;
//! `PARATOL_INTERRUPT_SEED=N` draws other moments; `PARATOL_BIN=…/paratol` runs them
//! against another build (the one before this fix fails them).

use std::collections::BTreeMap;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use paratol::report::atomic::OutputSet;

const BIN: &str = env!("CARGO_BIN_EXE_paratol");

/// A folder with the five-bar URDF and two designs of it: `old.yaml` (2 × 2 poses) and
/// `new.yaml` (3 × 3 poses, another geometric-error seed), each with pictures.
fn case_data() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::copy(
        root.join("robots/five_bar.urdf"),
        dir.path().join("five_bar.urdf"),
    )
    .expect("copy the URDF");
    let text = std::fs::read_to_string(root.join("tolerances/five_bar.yaml"))
        .expect("the five-bar tolerance file");
    let text = text.replace("../robots/five_bar.urdf", "five_bar.urdf");
    let grid = |x: &str, y: &str| {
        text.replace(
            "x: {from: -50 mm, to: 50 mm, step: 25 mm}",
            &format!("x: {{from: -50 mm, to: 50 mm, step: {x}}}"),
        )
        .replace(
            "y: {from: 350 mm, to: 450 mm, step: 25 mm}",
            &format!("y: {{from: 350 mm, to: 450 mm, step: {y}}}"),
        )
    };
    let old = grid("100 mm", "100 mm");
    let new = grid("50 mm", "50 mm").replace("{seed: 7}", "{seed: 8}");
    assert_ne!(old, text, "the workspace lines were found");
    std::fs::write(dir.path().join("old.yaml"), old).expect("write old.yaml");
    std::fs::write(dir.path().join("new.yaml"), new).expect("write new.yaml");
    dir
}

/// The binary under test; `PARATOL_BIN` runs the same trials against another build.
fn bin() -> String {
    std::env::var("PARATOL_BIN").unwrap_or_else(|_| BIN.to_string())
}

fn analyze(dir: &Path, design: &str, out: &Path) -> Command {
    let mut c = Command::new(bin());
    c.current_dir(dir)
        .args(["analyze", design, "--quiet", "--threads", "1", "--out"])
        .arg(out)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    c
}

/// Every file under `dir` (relative path → bytes), `elapsed_s` blanked in summaries.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("read the output folder") {
            let p = e.expect("an entry").path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let mut bytes = std::fs::read(&p).expect("read an output file");
            if p.file_name().is_some_and(|n| n == "summary.json") {
                let text = String::from_utf8(bytes).expect("UTF-8 summary");
                bytes = text
                    .lines()
                    .filter(|l| !l.contains("\"elapsed_s\""))
                    .collect::<Vec<_>>()
                    .join("\n")
                    .into_bytes();
            }
            out.insert(p.strip_prefix(dir).expect("inside").to_path_buf(), bytes);
        }
    }
    out
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("create the copy");
    for e in std::fs::read_dir(from).expect("read the reference") {
        let e = e.expect("an entry");
        let dest = to.join(e.file_name());
        if e.path().is_dir() {
            copy_tree(&e.path(), &dest);
        } else {
            std::fs::copy(e.path(), dest).expect("copy a file");
        }
    }
}

/// Names in `dir` other than the case's own files (temporary folders, locks, strays).
fn leftovers(dir: &Path, out: &str) -> Vec<String> {
    let own = ["five_bar.urdf", "old.yaml", "new.yaml", out];
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("read the case folder")
        .map(|e| {
            e.expect("an entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|n| !own.contains(&n.as_str()))
        .collect();
    names.sort();
    names
}

/// A reference set of `design`, written uninterrupted, and the time it took.
fn reference(dir: &Path, design: &str, name: &str) -> (BTreeMap<PathBuf, Vec<u8>>, Duration) {
    let clock = Instant::now();
    let out = analyze(dir, design, &dir.join(name))
        .output()
        .expect("run paratol");
    let took = clock.elapsed();
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "{design}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    (snapshot(&dir.join(name)), took)
}

/// xorshift64*: seeded, so a failing trial can be replayed.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Send `sig` (`-INT`, `-TERM`) to the child (a zombie if it has already finished).
fn signal(child: &Child, sig: &str) {
    let number = if sig == "-INT" {
        libc::SIGINT
    } else {
        libc::SIGTERM
    };
    let pid = i32::try_from(child.id()).expect("a pid");
    // SAFETY: kill(2) on our own child, not yet reaped (so its pid is not reused).
    unsafe { libc::kill(pid, number) };
}

#[test]
fn interrupted_runs_leave_one_complete_set_and_no_temporary_file() {
    let case = case_data();
    let dir = case.path();
    let (old, _) = reference(dir, "old.yaml", "ref_old");
    let (new, took) = reference(dir, "new.yaml", "ref_new");
    assert!(old.keys().any(|p| p.ends_with("old_fig5.png")), "{old:?}");
    assert!(
        new.keys().any(|p| p.ends_with("new_fig5.png")),
        "{:?}",
        new.keys()
    );
    assert!(new.contains_key(Path::new("panels/position_all.svg")));
    assert_ne!(old[Path::new("results.csv")], new[Path::new("results.csv")]);
    let trials: usize = std::env::var("PARATOL_INTERRUPT_TRIALS")
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or(4);
    let seed = std::env::var("PARATOL_INTERRUPT_SEED")
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or(0x9e37_79b9_7f4a_7c15_u64);
    let mut rng = Rng(seed.max(1));
    let (mut saw_old, mut saw_new) = (0, 0);
    for trial in 0..trials {
        let out = dir.join("out");
        let _ = std::fs::remove_dir_all(&out);
        copy_tree(&dir.join("ref_old"), &out);
        // Moments over the whole run, half of them in its last half (the writing phase).
        let at = took.mul_f64(if trial % 2 == 0 { 1.1 } else { 0.5 } * rng.next())
            + if trial % 2 == 0 {
                Duration::ZERO
            } else {
                took.mul_f64(0.5)
            };
        let sig = if rng.next() < 0.5 { "-INT" } else { "-TERM" };
        let child = analyze(dir, "new.yaml", &out).spawn().expect("spawn");
        std::thread::sleep(at);
        signal(&child, sig);
        let done = child.wait_with_output().expect("wait for paratol");
        let status = done.status;
        let err = String::from_utf8_lossy(&done.stderr);
        // The phase the signal met, from the message (for the report).
        let phase = ["computing", "starting", "writing", "drawing", "committing"]
            .into_iter()
            .find(|p| err.contains(&format!("while {p}")))
            .unwrap_or(if stopped_by(&status) {
                "start-up"
            } else {
                "finished"
            });
        let what = format!("trial {trial}: {sig} after {at:?}, {status:?}");
        let (number, code) = if sig == "-INT" { (2, 130) } else { (15, 143) };
        // Finished first (0, 1), or stopped: 130 / 143, or the default action of the
        // signal if it came before the handler was installed.
        let finished = matches!(status.code(), Some(0 | 1));
        let stopped = status.code() == Some(code) || status.signal() == Some(number);
        assert!(finished || stopped, "{what}: exit status");
        let found = snapshot(&out);
        let set =
            ["neither", "old", "new"][usize::from(found == old) + 2 * usize::from(found == new)];
        eprintln!("{what} ({phase}): {set} set");
        if found == old {
            saw_old += 1;
            assert!(stopped, "{what}: the old set after a finished run");
        } else if found == new {
            saw_new += 1;
        } else {
            let names: Vec<_> = found.keys().collect();
            panic!("{what}: DIR holds neither complete set: {names:?}");
        }
        assert_eq!(leftovers(dir, "out"), ["ref_new", "ref_old"], "{what}");
    }
    eprintln!("{trials} interrupts: {saw_old} left the old set, {saw_new} the new one");
}

/// Ended by a signal's default action (before the handler was installed).
fn stopped_by(status: &std::process::ExitStatus) -> bool {
    status.signal().is_some()
}

fn run(c: &mut Command) -> Output {
    c.output().expect("run paratol")
}

#[test]
fn a_second_run_into_a_locked_folder_is_refused_with_the_holders_pid() {
    let case = case_data();
    let dir = case.path();
    let out = dir.join("out");
    // Both source sets: a longer run, still writing when the second one starts.
    let mut first = analyze(dir, "new.yaml", &out)
        .args(["--sources", "both"])
        .spawn()
        .expect("spawn");
    let lock = dir.join(".out.lock");
    let clock = Instant::now();
    while !std::fs::read_to_string(&lock).is_ok_and(|t| t.ends_with('\n')) {
        assert!(clock.elapsed() < Duration::from_secs(30), "no lock file");
        std::thread::sleep(Duration::from_millis(5));
    }
    let second = run(&mut analyze(dir, "old.yaml", &out));
    let first_done = first.wait().expect("wait");
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{err}");
    let expected = format!(
        "error: cannot write {}: another paratol run (pid {}) is writing it",
        out.display(),
        first.id()
    );
    assert!(err.starts_with(&expected), "{err}");
    assert!(matches!(first_done.code(), Some(0 | 1)));
    // The first run's set, whole, and the lock gone.
    assert!(out.join("new_fig5.png").is_file());
    assert!(out.join("clearances/results.csv").is_file());
    assert!(!out.join("old_fig5.png").exists());
    assert_eq!(leftovers(dir, "out"), Vec::<String>::new());
}

#[test]
fn a_lock_left_by_a_dead_run_is_taken_over() {
    let case = case_data();
    let dir = case.path();
    let mut dead = Command::new(bin())
        .arg("--version")
        .stdout(Stdio::null())
        .spawn()
        .expect("spawn");
    dead.wait().expect("wait");
    std::fs::write(dir.join(".out.lock"), format!("{}\n", dead.id())).expect("write a lock");
    let r = run(analyze(dir, "old.yaml", &dir.join("out")).arg("--no-plots"));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(matches!(r.status.code(), Some(0 | 1)), "{err}");
    assert!(
        err.contains(&format!("took over the lock left by pid {}", dead.id())),
        "{err}"
    );
    assert!(dir.join("out/results.csv").is_file());
    assert_eq!(leftovers(dir, "out"), Vec::<String>::new());
}

#[test]
fn write_failures_say_cannot_write_and_touch_nothing() {
    let case = case_data();
    let dir = case.path();
    std::fs::write(dir.join("plain"), "a file").expect("write a file");
    // --out under a file.
    let r = run(&mut analyze(dir, "old.yaml", &dir.join("plain/out")));
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    let expected = format!(
        "error: cannot write {}: `{}` is a file, not a folder",
        dir.join("plain/out").display(),
        dir.join("plain").display()
    );
    assert!(err.starts_with(&expected), "{err}");
    // --out is a file.
    let r = run(&mut analyze(dir, "old.yaml", &dir.join("plain")));
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(err.contains("is a file, not a folder"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.join("plain")).unwrap(),
        "a file"
    );
    // A folder holding someone else's file is not replaced.
    std::fs::create_dir(dir.join("mine")).expect("create a folder");
    std::fs::write(dir.join("mine/notes.txt"), "keep").expect("write a note");
    let r = run(&mut analyze(dir, "old.yaml", &dir.join("mine")));
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains("holds `notes.txt`, which paratol did not write"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_dir(dir.join("mine")).unwrap().count(),
        1,
        "nothing written"
    );
    let stray = leftovers(dir, "mine");
    assert_eq!(stray, ["plain"], "no temporary folder or lock left");
}

#[test]
fn a_read_only_parent_says_cannot_write_with_the_reason() {
    use std::os::unix::fs::PermissionsExt;
    let case = case_data();
    let dir = case.path();
    let ro = dir.join("ro");
    std::fs::create_dir(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    if std::fs::write(ro.join("probe"), "").is_ok() {
        // Root ignores permission bits: nothing to test here.
        eprintln!("skipped: this user can write into a read-only folder");
        return;
    }
    let r = run(&mut analyze(dir, "old.yaml", &ro.join("out")));
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(err.starts_with("error: cannot write "), "{err}");
    assert!(
        err.contains("ro/out") && err.contains("ermission denied"),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(&ro).unwrap().count(), 0);
}

#[test]
fn a_set_replaces_the_old_one_whole_and_keeps_the_study() {
    let case = case_data();
    let dir = case.path();
    let out = dir.join("out");
    let r = run(&mut analyze(dir, "old.yaml", &out));
    assert!(matches!(r.status.code(), Some(0 | 1)));
    std::fs::write(out.join("study.json"), "{}\n").expect("a study");
    std::fs::write(out.join(".results.csv.tmp-123"), "stray").expect("a stray");
    // Without pictures: none of the old design's may stay beside the new tables.
    let r = run(analyze(dir, "new.yaml", &out).arg("--no-plots"));
    assert!(matches!(r.status.code(), Some(0 | 1)));
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["results.csv", "study.json", "summary.json"]);
    let rows = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 9, "the new design's 3 × 3 poses");
}

#[test]
fn a_crash_between_the_two_renames_is_recovered_by_the_next_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // What the fallback replacement leaves after `DIR` → `.DIR.old-<pid>`, killed before
    // the new folder was renamed in: no DIR, the old set aside, the new one unfinished.
    let old = dir.path().join(".out.old-4194301");
    std::fs::create_dir(&old).unwrap();
    std::fs::write(old.join("results.csv"), "old").unwrap();
    std::fs::create_dir(dir.path().join(".out.tmp-4194301")).unwrap();
    let set = OutputSet::begin(&out).expect("begin");
    assert_eq!(
        std::fs::read_to_string(out.join("results.csv")).unwrap(),
        "old"
    );
    std::fs::write(set.root().join("results.csv"), "new").unwrap();
    assert_eq!(set.final_path(&set.root().join("x")), out.join("x"));
    drop(set);
    // Dropped uncommitted: the old set stays, nothing else.
    assert_eq!(
        std::fs::read_to_string(out.join("results.csv")).unwrap(),
        "old"
    );
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(names.len(), 1, "{names:?}");
    let set = OutputSet::begin(&out).expect("begin");
    std::fs::write(set.root().join("results.csv"), "new").unwrap();
    set.commit().expect("commit");
    assert_eq!(
        std::fs::read_to_string(out.join("results.csv")).unwrap(),
        "new"
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn study_and_analyze_are_refused_while_another_process_holds_the_folder() {
    let case = case_data();
    let dir = case.path();
    let out = dir.join("out");
    let canonical = std::fs::canonicalize(dir).unwrap().join("out");
    let held = paratol::report::atomic::DirLock::acquire(&canonical).expect("lock");
    for args in [&["study", "old.yaml"][..], &["analyze", "old.yaml"]] {
        let r = run(Command::new(bin())
            .current_dir(dir)
            .args(args)
            .arg("--out")
            .arg(&out));
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        let pid = format!(
            "another paratol run (pid {}) is writing it",
            std::process::id()
        );
        assert!(err.contains(&pid), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: nothing written");
    }
    drop(held);
    assert_eq!(leftovers(dir, "out"), Vec::<String>::new());
}
