//! A batch costs time linear in its designs, fresh or resumed (docs/batch.md, "Large
//! tables"): 4 000 designs take at most 5 times as long as 1 000 (a per-design rescan of
//! the output folder, or any other quadratic step, makes it 16 times). Timed, so run by
//! hand on a quiet machine, in release:
//!
//! ```text
//! cargo test --release --test batch_scaling -- --ignored --nocapture
//! ```
//!
//! The designs are table rows whose one cell the loader refuses, so each costs its load,
//! its folder (row, input hash, digests), its verification when resumed and its lines in
//! the reports, but no analysis: what is timed is the batch's own handling of designs.
//! `benches/disk_scale.sh` times analysed designs.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// A table of `n` rows over the five-bar, each row's clearance not a length.
fn table(dir: &Path, n: usize) -> std::path::PathBuf {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/five_bar.yaml");
    let mut text = String::from("design,base,joints/pass1/clearance/radial_translation\n");
    for i in 0..n {
        text.push_str(&format!("d{i},{},{} parsec\n", base.display(), i % 7));
    }
    let path = dir.join(format!("t{n}.csv"));
    std::fs::write(&path, text).unwrap();
    path
}

/// One `paratol batch` of the table into `out`: its wall time, after checking that it
/// wrote a row per design.
fn batch(table: &Path, out: &Path, n: usize, resume: bool) -> Duration {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_paratol"));
    cmd.arg("batch")
        .arg("--variants")
        .arg(table)
        .arg("--out")
        .arg(out);
    cmd.args(["--quiet", "--threads", "2"]);
    if resume {
        cmd.arg("--resume");
    }
    let t = Instant::now();
    let o = cmd.output().unwrap();
    let took = t.elapsed();
    // Every row is an input error: exit 2, with batch.csv written.
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let rows = std::fs::read_to_string(out.join("batch.csv")).unwrap();
    assert_eq!(rows.lines().count(), n + 1);
    assert_eq!(rows.matches(",input_error,").count(), n);
    if resume {
        let timings = std::fs::read_to_string(out.join("timings.csv")).unwrap();
        assert_eq!(
            timings.matches(",false\n").count(),
            n,
            "every design resumed"
        );
    }
    took
}

#[test]
#[ignore]
fn four_times_the_designs_cost_at_most_five_times_as_long() {
    let dir = tempfile::tempdir().unwrap();
    let mut took = Vec::new();
    for n in [1_000, 4_000] {
        let t = table(dir.path(), n);
        let out = dir.path().join(format!("o{n}"));
        let fresh = batch(&t, &out, n, false);
        let resumed = batch(&t, &out, n, true);
        println!(
            "{n:>5} designs: fresh {:>7.2} s, resumed {:>7.2} s",
            fresh.as_secs_f64(),
            resumed.as_secs_f64()
        );
        took.push((fresh, resumed));
    }
    let (small, large) = (took[0], took[1]);
    let ratio = |a: Duration, b: Duration| b.as_secs_f64() / a.as_secs_f64();
    let (fresh, resumed) = (ratio(small.0, large.0), ratio(small.1, large.1));
    println!("4 000 / 1 000: fresh {fresh:.2}, resumed {resumed:.2}");
    assert!(
        fresh <= 5.0,
        "fresh runs: 4 000 designs took {fresh:.2} times as long"
    );
    assert!(
        resumed <= 5.0,
        "resumed runs: 4 000 designs took {resumed:.2} times as long"
    );
}
