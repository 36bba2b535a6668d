//! The batch benchmark: the IRSbot-2 variant table — 3 bearing grades × 2
//! flexure stiffnesses × 2 geometric-error grades = 12 designs made from
//! `tolerances/irsbot2.yaml` — both source sets over the full grid, two ways:
//!
//! - the loop: one `paratol analyze DESIGN --sources both --no-plots` process per design;
//! - the batch: the same designs in this process, the nominal grid assembly computed once
//!   for their common geometry and one [`paratol::solve::cache::Cache`] shared by all.
//!
//! The two are run design by design in turn (so that a load change on the machine hits
//! both alike), their results.csv files are compared byte for byte, and the wall time
//! per design, the ratio and the peak memory of each are printed.
//!
//! `cargo bench --bench batch_timing`; `PARATOL_BENCH_DESIGNS=N` runs the first N designs,
//! `PARATOL_BENCH_THREADS=T` the workers of both (default 2), `PARATOL_BENCH_LOOP_BIN=PATH`
//! another `paratol` binary for the loop (e.g. an earlier release: its results are then
//! not compared), `PARATOL_BENCH_LOOP_PLOTS=1` the loop with its default pictures.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use paratol::analysis::cache::new_cache;
use paratol::analysis::{sweep_assembled, PoseSettings, Robot};
use paratol::kin::{assemble_grid, Assembly, Grid};
use paratol::problem::SourceSet;
use paratol::report::results::results_csv;

/// (name, clearance factor, stiffness factor, geometric-error factor).
fn table() -> Vec<(String, f64, f64, f64)> {
    let mut out = Vec::new();
    for (b, fb) in [("p6", 2.0), ("p5", 1.0), ("p4", 0.5)] {
        for (s, fs) in [("flex1", 1.0), ("flex4", 4.0)] {
            for (g, fg) in [("geo_coarse", 1.0), ("geo_fine", 0.1)] {
                out.push((format!("{b}_{s}_{g}"), fb, fs, fg));
            }
        }
    }
    out
}

/// `text` with every `from` replaced (it must occur).
fn swap(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "irsbot2.yaml no longer has `{from}`");
    text.replace(from, to)
}

/// The base tolerance file with its clearances, flexure stiffnesses and geometric-error
/// ranges scaled; the robot named by its absolute path.
fn design(base: &str, root: &Path, f: (f64, f64, f64)) -> String {
    let (fb, fs, fg) = f;
    let urdf = root.join("robots/irsbot2.urdf");
    let mut t = swap(
        base,
        "robot: ../robots/irsbot2.urdf",
        &format!("robot: {}", urdf.display()),
    );
    t = swap(
        &t,
        "radial_rotation: 7.55e-4 rad",
        &format!("radial_rotation: {:e} rad", 7.55e-4 * fb),
    );
    t = swap(
        &t,
        "radial_translation: 29 um, axial_translation: 29 um",
        &format!(
            "radial_translation: {0} um, axial_translation: {0} um",
            29.0 * fb
        ),
    );
    let k = [1e8, 1e8, 1.0, 3.51e8, 3.51e8, 4.39e8].map(|v| v * fs);
    t = swap(
        &t,
        "stiffness: [1e8 N*m/rad, 1e8 N*m/rad, 1 N*m/rad, 3.51e8 N/m, 3.51e8 N/m, 4.39e8 N/m]",
        &format!(
            "stiffness: [{:e} N*m/rad, {:e} N*m/rad, {:e} N*m/rad, {:e} N/m, {:e} N/m, {:e} N/m]",
            k[0], k[1], k[2], k[3], k[4], k[5]
        ),
    );
    t = swap(
        &t,
        "min: [1e-4 rad, 1e-4 rad, 1e-4 rad, 1 um, 1 um, 1 um]",
        &format!(
            "min: [{0:e} rad, {0:e} rad, {0:e} rad, {1} um, {1} um, {1} um]",
            1e-4 * fg,
            fg
        ),
    );
    swap(
        &t,
        "max: [2e-2 rad, 2e-2 rad, 2e-2 rad, 0.2 mm, 0.2 mm, 0.2 mm]",
        &format!(
            "max: [{0:e} rad, {0:e} rad, {0:e} rad, {1} mm, {1} mm, {1} mm]",
            2e-2 * fg,
            0.2 * fg
        ),
    )
}

/// (peak resident memory in MB, CPU seconds user + system) of this process, or of its
/// finished children (the memory of the largest).
#[cfg(target_os = "linux")]
fn usage(children: bool) -> (f64, f64) {
    let who = if children {
        libc::RUSAGE_CHILDREN
    } else {
        libc::RUSAGE_SELF
    };
    // SAFETY: getrusage only writes the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(who, &mut u) } != 0 {
        return (f64::NAN, f64::NAN);
    }
    let secs = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    (
        u.ru_maxrss as f64 / 1024.0,
        secs(u.ru_utime) + secs(u.ru_stime),
    )
}

#[cfg(not(target_os = "linux"))]
fn usage(_children: bool) -> (f64, f64) {
    (f64::NAN, f64::NAN)
}

/// Seconds the poses of a sweep spent in the margin, energy, orientation and position
/// stages, summed over the workers (a cache hit costs ~0).
fn stage_seconds(result: &paratol::sweep::SweepResult) -> [f64; 4] {
    let mut s = [0.0; 4];
    for a in result.records.iter().filter_map(|r| r.analysis.as_ref()) {
        let t = a.timings;
        for (acc, v) in s
            .iter_mut()
            .zip([t.assembly, t.energy, t.orientation, t.position])
        {
            *acc += v;
        }
    }
    s
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn env_usize(key: &str, default: usize) -> usize {
    std::env::var(key)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let base = std::fs::read_to_string(root.join("tolerances/irsbot2.yaml")).expect("base file");
    let designs: Vec<_> = table()
        .into_iter()
        .take(env_usize("PARATOL_BENCH_DESIGNS", 12).max(1))
        .collect();
    let threads = env_usize("PARATOL_BENCH_THREADS", 2).max(1);
    let dir = tempfile::tempdir().expect("temp dir");
    let loop_bin = std::env::var_os("PARATOL_BENCH_LOOP_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_paratol")));
    let compare = std::env::var_os("PARATOL_BENCH_LOOP_BIN").is_none();
    let plots = std::env::var("PARATOL_BENCH_LOOP_PLOTS").is_ok_and(|v| v == "1");
    let cache = new_cache();
    let mut geometry: Option<Vec<Option<Assembly>>> = None;
    let (mut loop_s, mut batch_s) = (Vec::new(), Vec::new());
    let (mut loop_cpu, mut batch_cpu) = (0.0, 0.0);
    println!(
        "IRSbot-2 variant table: {} designs, both source sets, {threads} threads; loop: {} {}",
        designs.len(),
        loop_bin.display(),
        if plots { "with pictures" } else { "--no-plots" }
    );
    for (name, fb, fs, fg) in &designs {
        let file = dir.path().join(format!("{name}.yaml"));
        std::fs::write(&file, design(&base, &root, (*fb, *fs, *fg))).expect("design written");

        // The loop: one process per design.
        let out_loop = dir.path().join("loop").join(name);
        let clock = Instant::now();
        let cpu = usage(true).1;
        let mut command = Command::new(&loop_bin);
        command.arg("analyze").arg(&file);
        if !plots {
            command.arg("--no-plots");
        }
        let run = command
            .args(["--sources", "both", "--quiet", "--threads"])
            .arg(threads.to_string())
            .arg("--out")
            .arg(&out_loop)
            .output()
            .expect("paratol runs");
        loop_s.push(clock.elapsed().as_secs_f64());
        loop_cpu += usage(true).1 - cpu;
        assert!(
            matches!(run.status.code(), Some(0 | 1)),
            "{name}: {}",
            String::from_utf8_lossy(&run.stderr)
        );

        // The batch: the same design in this process, sharing geometry and cache.
        let clock = Instant::now();
        let cpu = usage(false).1;
        let robot = Robot::load(&file, None).expect("design loads");
        let assemblies = geometry.get_or_insert_with(|| {
            assemble_grid(&robot.model, &Grid::new(&robot.model).expect("grid"))
        });
        let mut same = true;
        let mut stages = Vec::new();
        for (sources, sub) in [(SourceSet::All, ""), (SourceSet::Clearances, "clearances")] {
            let settings = PoseSettings {
                cache: Some(cache.clone()),
                ..PoseSettings::new(sources)
            };
            let result =
                sweep_assembled(&robot, assemblies, &settings, threads, &|| ()).expect("sweep");
            let csv = results_csv(&robot.model, &result).expect("csv");
            stages.push(stage_seconds(&result));
            let cli = std::fs::read_to_string(out_loop.join(sub).join("results.csv"));
            same &= !compare || cli.is_ok_and(|c| c == csv);
        }
        batch_s.push(clock.elapsed().as_secs_f64());
        batch_cpu += usage(false).1 - cpu;
        let shown = |s: [f64; 4]| format!("{:.1}/{:.1}/{:.1}/{:.1}", s[0], s[1], s[2], s[3]);
        println!(
            "  {name:<24} loop {:6.2} s, batch {:6.2} s (margin/energy/orientation/position \
             thread-s: all {}, clearances {}), results.csv {}",
            loop_s.last().expect("timed"),
            batch_s.last().expect("timed"),
            shown(stages[0]),
            shown(stages[1]),
            match (compare, same) {
                (false, _) => "not compared",
                (true, true) => "identical",
                (true, false) => "DIFFERENT",
            }
        );
        assert!(
            same,
            "{name}: the batch's results.csv differ from analyze's"
        );
    }
    let n = designs.len() as f64;
    let (lt, bt) = (loop_s.iter().sum::<f64>(), batch_s.iter().sum::<f64>());
    let stats = cache.stats();
    println!(
        "per design: loop {:.2} s (median {:.2}), batch {:.2} s (median {:.2}): batch {:.2}x faster",
        lt / n,
        median(&mut loop_s.clone()),
        bt / n,
        median(&mut batch_s.clone()),
        lt / bt
    );
    println!(
        "CPU per design (user + system): loop {:.2} s, batch {:.2} s: {:.2}x",
        loop_cpu / n,
        batch_cpu / n,
        loop_cpu / batch_cpu
    );
    println!(
        "peak memory: batch process {:.0} MB, largest analyze process {:.0} MB",
        usage(false).0,
        usage(true).0
    );
    println!(
        "cache: {} hits, {} misses, {} entries, {:.1} MB, {} evicted",
        stats.hits,
        stats.misses,
        stats.entries,
        stats.bytes as f64 / 1e6,
        stats.evicted
    );
}
