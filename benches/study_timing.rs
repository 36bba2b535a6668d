//! The README's study (`analyze tolerances/irsbot2.yaml --sources both`) timed through
//! the library, with the solves it takes: per source set the wall and CPU time of the
//! sweep, the SOCPs by kind, and the support SOCPs per certified bound (the figure the
//! branch and bound's settings and starting directions drive).
//!
//! `cargo bench --bench study_timing` (threads: `PARATOL_BENCH_THREADS`, default 2). It
//! times one run; for a comparison against another build, time the two binaries' whole
//! `analyze` runs alternately (e.g. `/usr/bin/time -v`, median of five) and read the
//! SOCP figures here.

use std::path::Path;
use std::time::Instant;

use paratol::analysis::{sweep, PoseSettings, Robot};
use paratol::problem::SourceSet;

/// CPU seconds of this process so far (user + system), from /proc where it exists.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn main() {
    let threads: usize = std::env::var("PARATOL_BENCH_THREADS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2)
        .max(1);
    let sidecar = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/irsbot2.yaml");
    let robot = match Robot::load(&sidecar, None) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{}: {e}", sidecar.display());
            std::process::exit(2);
        }
    };
    println!("IRSbot-2 study, {threads} threads");
    println!(
        "{:<11} {:>6} {:>7} {:>7} {:>7} {:>8} {:>8} {:>9} {:>10}",
        "sources",
        "poses",
        "wall_s",
        "cpu_s",
        "SOCPs",
        "support",
        "other",
        "certified",
        "support/bd"
    );
    for (name, sources) in [
        ("all", SourceSet::All),
        ("clearances", SourceSet::Clearances),
    ] {
        let settings = PoseSettings::new(sources);
        let cpu0 = cpu_seconds();
        let clock = Instant::now();
        let result = match sweep(&robot, &settings, threads, &|| {}) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("sweep failed: {e}");
                std::process::exit(1);
            }
        };
        let wall = clock.elapsed().as_secs_f64();
        let cpu = cpu_seconds().zip(cpu0).map_or(f64::NAN, |(b, a)| b - a);
        let (mut support, mut other, mut certified, mut poses) = (0, 0, 0, 0);
        for a in result.records.iter().filter_map(|r| r.analysis.as_ref()) {
            poses += 1;
            let bounds = a.orientation.socps + a.position.socps;
            support += bounds;
            other += a.socps - bounds;
            certified += usize::from(a.orientation.status.is_certified())
                + usize::from(a.position.status.is_certified());
        }
        println!(
            "{name:<11} {poses:>6} {wall:>7.2} {cpu:>7.2} {:>7} {support:>8} {other:>8} {certified:>9} {:>10.2}",
            support + other,
            support as f64 / certified.max(1) as f64
        );
    }
}
