//! The README's study (`analyze tolerances/irsbot2.yaml --sources both`) timed through
//! the library, with the solves it takes: per source set the wall and CPU time of the
//! sweep, the SOCPs by kind, and the support SOCPs per certified bound (the figure the
//! branch and bound's settings and starting directions drive).
//!
//! `cargo bench --bench study_timing` (threads: `PARATOL_BENCH_THREADS`, default 2;
//! runs per configuration: `PARATOL_BENCH_REPEAT`, default 1). It times the support
//! problems solved by Clarabel against the dedicated solver in one invocation; for a
//! comparison against another build, time the two binaries' whole `analyze` runs
//! alternately (e.g. `/usr/bin/time -v`, median of five) and read the SOCP figures here.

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
    // Each source set with the support problems solved by Clarabel, then by the
    // dedicated solver (src/solve/dual.rs), alternately `PARATOL_BENCH_REPEAT` times
    // (default 1): the ratio is taken within this one invocation.
    let repeat: usize = std::env::var("PARATOL_BENCH_REPEAT")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1)
        .max(1);
    println!("IRSbot-2 study, {threads} threads, median of {repeat}");
    println!(
        "{:<11} {:<9} {:>6} {:>7} {:>7} {:>7} {:>8} {:>8} {:>9} {:>10} {:>9} {:>9}",
        "sources",
        "support",
        "poses",
        "wall_s",
        "cpu_s",
        "SOCPs",
        "support",
        "other",
        "certified",
        "support/bd",
        "newton/bd",
        "fallbacks"
    );
    for (name, sources) in [
        ("all", SourceSet::All),
        ("clearances", SourceSet::Clearances),
    ] {
        let mut medians = Vec::new();
        for dedicated in [false, true] {
            let mut settings = PoseSettings::new(sources);
            settings.solve.dedicated_support = dedicated;
            let mut runs = Vec::new();
            for _ in 0..repeat {
                runs.push(run(&robot, &settings, threads));
            }
            runs.sort_by(|a, b| a.cpu.total_cmp(&b.cpu));
            let r = &runs[runs.len() / 2];
            let solver = if dedicated { "dedicated" } else { "clarabel" };
            println!(
                "{name:<11} {solver:<9} {:>6} {:>7.2} {:>7.2} {:>7} {:>8} {:>8} {:>9} {:>10.2} {:>9.1} {:>9}",
                r.poses,
                r.wall,
                r.cpu,
                r.support + r.other,
                r.support,
                r.other,
                r.certified,
                r.support as f64 / r.certified.max(1) as f64,
                r.newton as f64 / r.certified.max(1) as f64,
                r.fallbacks,
            );
            medians.push((r.wall, r.cpu));
        }
        println!(
            "{name:<11} dedicated/clarabel: wall {:.3}, cpu {:.3}",
            medians[1].0 / medians[0].0,
            medians[1].1 / medians[0].1
        );
    }
}

/// The figures of one sweep.
struct Run {
    wall: f64,
    cpu: f64,
    poses: usize,
    support: usize,
    other: usize,
    certified: usize,
    newton: usize,
    fallbacks: usize,
}

fn run(robot: &Robot, settings: &PoseSettings, threads: usize) -> Run {
    let cpu0 = cpu_seconds();
    let clock = Instant::now();
    let result = match sweep(robot, settings, threads, &|| {}) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("sweep failed: {e}");
            std::process::exit(1);
        }
    };
    let wall = clock.elapsed().as_secs_f64();
    let cpu = cpu_seconds().zip(cpu0).map_or(f64::NAN, |(b, a)| b - a);
    let mut r = Run {
        wall,
        cpu,
        poses: 0,
        support: 0,
        other: 0,
        certified: 0,
        newton: 0,
        fallbacks: 0,
    };
    for a in result.records.iter().filter_map(|r| r.analysis.as_ref()) {
        r.poses += 1;
        let bounds = a.orientation.socps + a.position.socps;
        r.support += bounds;
        r.other += a.socps - bounds;
        r.certified += usize::from(a.orientation.status.is_certified())
            + usize::from(a.position.status.is_certified());
        r.newton += a.orientation.newton_steps + a.position.newton_steps;
        r.fallbacks += a.orientation.fallbacks + a.position.fallbacks;
    }
    r
}
