//! The cluster recipes of docs/batch.md run as written: `docs/batch/slurm_array.sh` as
//! three separate processes with `SLURM_ARRAY_TASK_ID` set (what a job array does, no
//! scheduler needed), then `docs/batch/merge.sh`; and `docs/batch/parallel.sh` with GNU
//! parallel when installed and with its `xargs -P` fallback. Each merged folder must hold
//! the unsharded run's batch.csv, batch.json, report.html and report.md byte for byte, and
//! exit with its verdict.
//!
//! Five five-bar designs on a 3 × 3 grid: two meet the requirement, two miss it, one has
//! an input error (exit 2), one name holds a space (the scripts' quoting).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SHARDS: usize = 3;
/// Batch order (command-line order): shard k of 3 holds designs k, k + 3.
const DESIGNS: [&str; 5] = ["nominal", "wide gap", "strict", "broken", "stiff"];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The five-bar of the repository on a 3 × 3 grid, and the five designs extending it.
fn designs(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(root().join("tolerances/five_bar.yaml")).unwrap();
    let urdf = root().join("robots/five_bar.urdf");
    let base = text
        .replace(
            "robot: ../robots/five_bar.urdf",
            &format!("robot: {}", urdf.display()),
        )
        .replace("from: -50 mm, to: 50 mm", "from: -25 mm, to: 25 mm")
        .replace("from: 350 mm, to: 450 mm", "from: 375 mm, to: 425 mm")
        .replace("max_position_error: 0.2 mm", "max_position_error: 0.25 mm");
    assert_ne!(base, text);
    std::fs::write(dir.join("base.yaml"), base).unwrap();
    let clearance = |c: &str| format!("joints:\n  pass1:\n    clearance: {{{c}}}\n");
    let wide = "radial_rotation: 3e-3 rad, axial_rotation: 10 rad, \
                radial_translation: 60 um, axial_translation: 60 um";
    let bodies = [
        String::new(),
        clearance(wide),
        "requirements: {max_position_error: 10 um}\n".into(),
        clearance("radial_rotation: 3e-3 mm"),
        "links:\n  distal_1:\n    beam: {radius: 8 mm, young: 200 GPa, poisson: 0.3}\n".into(),
    ];
    std::fs::create_dir_all(dir.join("designs")).unwrap();
    // The variant table the docs' submission lines name: three rows on the base.
    let doe = "design,base,joints/pass1/clearance/radial_translation\n\
               doe_a,../base.yaml,10 um\ndoe_b,../base.yaml,40 um\ndoe_c,../base.yaml,80 um\n";
    std::fs::write(dir.join("designs/doe.csv"), doe).unwrap();
    DESIGNS
        .iter()
        .zip(bodies)
        .map(|(name, body)| {
            let file = format!("designs/{name}.yaml");
            std::fs::write(dir.join(&file), format!("extends: ../base.yaml\n{body}")).unwrap();
            file
        })
        .collect()
}

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_paratol"))
}

/// `bash docs/batch/<script> args…` in `dir`, the built paratol given by `PARATOL`.
fn script(dir: &Path, name: &str, args: &[String], env: &[(&str, String)]) -> Command {
    let mut c = Command::new("bash");
    c.arg(root().join("docs/batch").join(name))
        .args(args)
        .current_dir(dir)
        .env("PARATOL", bin())
        .env_remove("SLURM_CPUS_PER_TASK");
    for (k, v) in env {
        c.env(k, v);
    }
    c
}

fn say(what: &str, o: &Output) -> String {
    format!(
        "{what}: {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status,
        common::text(&o.stdout),
        common::text(&o.stderr)
    )
}

/// The files a merge must reproduce byte for byte.
const SAME: [&str; 4] = ["batch.csv", "batch.json", "report.html", "report.md"];

fn assert_same(full: &Path, merged: &Path, how: &str) {
    for f in SAME {
        let (a, b) = (std::fs::read(full.join(f)), std::fs::read(merged.join(f)));
        let (a, b) = (a.unwrap(), b.unwrap_or_else(|e| panic!("{how}: {f}: {e}")));
        assert!(a == b, "{how}: {f} differs from the unsharded run's");
    }
}

/// The design names of a folder's batch.json, in its order.
fn rows(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("batch.json")).unwrap();
    let report: paratol::batch::BatchReport = serde_json::from_str(&text).unwrap();
    report.rows.into_iter().map(|r| r.design).collect()
}

/// The unsharded run, with the options every sharded run gets too.
fn unsharded(dir: &Path, files: &[String]) -> PathBuf {
    let mut args: Vec<&str> = vec!["batch"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--plots", "--quiet", "--jobs", "1", "--out", "full"]);
    let o = common::run(dir, &args);
    assert_eq!(o.status.code(), Some(2), "{}", say("unsharded", &o));
    let csv = std::fs::read_to_string(dir.join("full/batch.csv")).unwrap();
    for status in ["ok", "requirements_failed", "input_error"] {
        assert!(csv.contains(&format!(",{status},")), "{csv}");
    }
    let html = std::fs::read_to_string(dir.join("full/report.html")).unwrap();
    assert!(html.contains("data:image/svg+xml;base64,"), "maps embedded");
    dir.join("full")
}

#[test]
fn slurm_array_tasks_as_processes_then_merge_give_the_unsharded_batch() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let mut files = designs(dir);
    let full = unsharded(dir, &files);
    files.push("--plots".into());

    // The array's tasks, all at once as separate processes.
    let tasks: Vec<_> = (1..=SHARDS)
        .map(|k| {
            let env = [
                ("SLURM_ARRAY_TASK_ID", k.to_string()),
                ("SLURM_ARRAY_TASK_COUNT", SHARDS.to_string()),
            ];
            let child = script(dir, "slurm_array.sh", &files, &env)
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap();
            (k, child)
        })
        .collect();
    for (k, child) in tasks {
        let o = child.wait_with_output().unwrap();
        // A shard whose designs fail or have input errors is a finished task.
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            say(&format!("task {k}"), &o)
        );
        let mine: Vec<&str> = DESIGNS
            .iter()
            .copied()
            .skip(k - 1)
            .step_by(SHARDS)
            .collect();
        assert_eq!(rows(&dir.join(format!("shards/{k}"))), mine, "shard {k}");
    }
    let merge = |out: &str| {
        let env = [("PARATOL_SHARDS", SHARDS.to_string())];
        script(dir, "merge.sh", &[out.to_string()], &env)
            .output()
            .unwrap()
    };
    let o = merge("merged");
    assert_eq!(o.status.code(), Some(2), "{}", say("merge", &o));
    assert_same(&full, &dir.join("merged"), "SLURM shards merged");

    // A task outside the array is refused before any work; a failed shard holds the merge.
    let env = [
        ("SLURM_ARRAY_TASK_ID", "4".to_string()),
        ("SLURM_ARRAY_TASK_COUNT", "3".to_string()),
    ];
    let o = script(dir, "slurm_array.sh", &files, &env)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", say("task 4/3", &o));
    assert!(common::text(&o.stderr).contains("not one of the shards 1..3"));
    let env = [
        ("SLURM_ARRAY_TASK_ID", "2".to_string()),
        ("SLURM_ARRAY_TASK_COUNT", "3".to_string()),
    ];
    let bad = [files.clone(), vec!["--no-such-option".into()]].concat();
    let o = script(dir, "slurm_array.sh", &bad, &env).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", say("bad task", &o));
    assert!(
        !dir.join("shards/2/batch.json").exists(),
        "no stale shard left"
    );
    let o = merge("merged_again");
    assert!(
        !o.status.success(),
        "{}",
        say("merge of a failed shard", &o)
    );
    assert!(
        common::text(&o.stderr).contains("shards/2"),
        "{}",
        say("merge", &o)
    );
    assert!(!dir.join("merged_again/batch.csv").exists());
}

fn parallel_script(dir: &Path, files: &[String], runner: &str, full: &Path) {
    let env = [
        ("PARATOL_SHARDS", SHARDS.to_string()),
        ("PARATOL_JOBS", "1".to_string()),
        ("PARATOL_SHARDS_DIR", format!("{runner}_shards")),
        ("PARATOL_OUT", format!("{runner}_merged")),
        ("PARATOL_RUNNER", runner.to_string()),
    ];
    let o = script(dir, "parallel.sh", files, &env).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", say(runner, &o));
    assert_same(full, &dir.join(format!("{runner}_merged")), runner);
    for k in 1..=SHARDS {
        let shard = dir.join(format!("{runner}_shards/{k}"));
        assert_eq!(
            rows(&shard).len(),
            if k < 3 { 2 } else { 1 },
            "{runner} shard {k}"
        );
    }
}

#[test]
fn parallel_script_shards_then_merge_give_the_unsharded_batch() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let mut files = designs(dir);
    let full = unsharded(dir, &files);
    files.push("--plots".into());
    parallel_script(dir, &files, "xargs", &full);
    let gnu = Command::new("parallel").arg("--version").output();
    if gnu.is_ok_and(|o| o.status.success()) {
        parallel_script(dir, &files, "parallel", &full);
    } else {
        // Written past the harness's capture, so a plain `cargo test` shows the skip.
        let note = "GNU parallel not installed: docs/batch/parallel.sh ran with its xargs -P \
                    runner only\n";
        let _ = std::io::Write::write_all(&mut std::io::stderr(), note.as_bytes());
    }
}

#[test]
fn docs_quote_the_scripts_this_test_runs() {
    let doc = std::fs::read_to_string(root().join("docs/batch.md")).unwrap();
    for name in ["slurm_array.sh", "merge.sh", "parallel.sh"] {
        let text = std::fs::read_to_string(root().join("docs/batch").join(name)).unwrap();
        let quoted = format!("`docs/batch/{name}`:\n\n```bash\n{text}```\n");
        assert!(
            doc.contains(&quoted),
            "docs/batch.md must quote docs/batch/{name} whole"
        );
    }
}

/// A stand-in for SLURM's `sbatch`, enough for the docs' submission lines: it runs the
/// job at once in the submitting folder, each array task with `SLURM_ARRAY_TASK_ID` and
/// `SLURM_ARRAY_TASK_COUNT` set, applies `--export=ALL,VAR=VALUE`, holds a job whose
/// `--dependency=afterok:ID` did not succeed (never runs it), and answers `--parsable`
/// with `ID;cluster` as SLURM does on a multi-cluster site.
const FAKE_SBATCH: &str = r#"#!/usr/bin/env bash
set -u
state=$FAKE_SBATCH_STATE
array= dep= parsable=0
while (($#)); do
    case $1 in
    --parsable) parsable=1 ;;
    --array=*) array=${1#--array=} ;;
    --export=*)
        IFS=, read -ra kv <<<"${1#--export=}"
        for e in "${kv[@]}"; do [[ $e == ALL ]] || export "$e"; done ;;
    --dependency=afterok:*) dep=${1#--dependency=afterok:} ;;
    --*) echo "fake sbatch: $1 is not supported" >&2; exit 1 ;;
    *) break ;;
    esac
    shift
done
script=$1; shift
id=$(($(cat "$state/next" 2>/dev/null || echo 100) + 1))
echo $id >"$state/next"
result=ok
if [[ -n $dep && $(cat "$state/$dep") != ok ]]; then
    result=held
elif [[ -n $array ]]; then
    lo=${array%-*} hi=${array#*-}
    for ((t = lo; t <= hi; t++)); do
        SLURM_ARRAY_TASK_ID=$t SLURM_ARRAY_TASK_COUNT=$((hi - lo + 1)) \
            bash "$script" "$@" >>"$state/log" 2>&1 || result=failed
    done
else
    rc=0
    bash "$script" "$@" >>"$state/log" 2>&1 || rc=$?
    echo $rc >"$state/$id.rc"
fi
echo $result >"$state/$id"
if ((parsable)); then echo "$id;cluster"; else echo "Submitted batch job $id"; fi
"#;

/// The `sh` blocks of docs/batch.md that submit with sbatch, in order.
fn submission_blocks() -> Vec<String> {
    let doc = std::fs::read_to_string(root().join("docs/batch.md")).unwrap();
    doc.split("```sh\n")
        .skip(1)
        .filter_map(|b| b.split_once("```").map(|(code, _)| code.to_string()))
        .filter(|code| code.contains("sbatch --parsable"))
        .collect()
}

#[test]
fn the_docs_submission_lines_run_the_batch() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    designs(dir);
    std::os::unix::fs::symlink(root().join("docs"), dir.join("docs")).unwrap();
    let (bin_dir, state) = (dir.join("bin"), dir.join("sbatch_state"));
    std::fs::create_dir_all(&bin_dir).unwrap();
    std::fs::create_dir_all(&state).unwrap();
    std::fs::write(bin_dir.join("sbatch"), FAKE_SBATCH).unwrap();
    std::fs::write(
        bin_dir.join("paratol"),
        format!("#!/bin/sh\nexec '{}' \"$@\"\n", bin().display()),
    )
    .unwrap();
    for f in ["sbatch", "paratol"] {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(bin_dir.join(f), std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let sh = |code: &str| {
        Command::new("bash")
            .args(["-euo", "pipefail", "-c", code])
            .current_dir(dir)
            .env("PATH", &path)
            .env("FAKE_SBATCH_STATE", &state)
            .env_remove("PARATOL")
            .env_remove("SLURM_CPUS_PER_TASK")
            .output()
            .unwrap()
    };
    // The unsharded run of the same arguments, the glob expanded by the same shell.
    let o =
        sh("paratol batch designs/*.yaml --variants designs/doe.csv --plots --quiet --out full");
    assert_eq!(o.status.code(), Some(2), "{}", say("unsharded", &o));
    let log = || std::fs::read_to_string(state.join("log")).unwrap_or_default();
    let blocks = submission_blocks();
    assert_eq!(
        blocks.len(),
        2,
        "the submission and the resubmission of one shard"
    );
    for (k, block) in blocks.iter().enumerate() {
        let o = sh(block);
        assert!(
            o.status.success(),
            "{}\n{}",
            say(&format!("block {k}"), &o),
            log()
        );
        // Each block submits the array (or one task), then the merge: the merge's exit code
        // is the batch's verdict.
        let merge_id = std::fs::read_to_string(state.join("next")).unwrap();
        let rc = std::fs::read_to_string(state.join(format!("{}.rc", merge_id.trim())));
        assert_eq!(rc.unwrap().trim(), "2", "block {k}: merge exit\n{}", log());
        assert_same(
            &dir.join("full"),
            &dir.join("out/doe"),
            &format!("docs block {k}"),
        );
        // Before the resubmission: shard 3 lost, as after a task killed at its time limit.
        std::fs::remove_dir_all(dir.join("shards/3")).unwrap();
        std::fs::remove_dir_all(dir.join("out/doe")).unwrap();
    }
    assert_eq!(rows(&dir.join("full")).len(), 8);
}
