//! The population benchmark: the IRSbot-2 grid (561 poses) with the paper's tolerances,
//! `PARATOL_BENCH_DRAWS` robots (default 1000) for the assembly fraction, the yield and the
//! t* and E* quantiles, and `PARATOL_BENCH_ERROR_DRAWS` of them (default 0) analysed in full
//! for the error quantiles; `PARATOL_BENCH_THREADS` workers (default 2). With
//! `PARATOL_BENCH_COMPARE_THREADS=1` the run is repeated on one thread and the results
//! compared (they must be identical).
//!
//! `cargo bench --bench population_timing` (run by hand: minutes on two cores).

use std::time::Instant;

use paratol::analysis::{PoseSettings, Robot};
use paratol::kin::{assemble_grid, Grid};
use paratol::model::GeomMode;
use paratol::population::run::{population, PopulationResult, Sizes};
use paratol::population::summary::{grid_stats, pose_stats};
use paratol::problem::SourceSet;
use paratol::sweep::worker_pool;

fn env(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn run(robot: &Robot, sizes: Sizes, threads: usize) -> (PopulationResult, f64) {
    let clock = Instant::now();
    let assemblies = assemble_grid(&robot.model, &Grid::new(&robot.model).unwrap());
    let pool = worker_pool(threads).unwrap();
    let settings = PoseSettings::new(SourceSet::All);
    let result = population(robot, &assemblies, sizes, &settings, &pool, &|| {}).unwrap();
    (result, clock.elapsed().as_secs_f64())
}

fn main() {
    let mut model = paratol::model::load("tolerances/irsbot2.yaml".as_ref(), None).unwrap();
    model.population.mode = GeomMode::Draws;
    let robot = Robot::new(model);
    let sizes = Sizes {
        draws: env("PARATOL_BENCH_DRAWS", 1000),
        error_draws: env("PARATOL_BENCH_ERROR_DRAWS", 0),
    };
    let threads = env("PARATOL_BENCH_THREADS", 2);
    let (result, wall) = run(&robot, sizes, threads);
    let stats = pose_stats(&result);
    let grid = grid_stats(&result, &robot.model.requirements);
    let solves: (usize, usize) = result.poses.iter().flatten().fold((0, 0), |a, p| {
        (a.0 + p.margin_solves, a.1 + p.energy_solves)
    });
    println!(
        "IRSbot-2, {} poses, {} robots ({} in full), {threads} threads: {wall:.1} s wall \
         (population {:.1} s); {} margin and {} energy solves of {} (pose, robot) pairs",
        result.poses.len(),
        sizes.draws,
        sizes.error_draws,
        result.elapsed_s,
        solves.0,
        solves.1,
        result.poses.iter().flatten().count() * sizes.draws
    );
    if let Some(y) = grid.yield_ {
        println!(
            "yield (assemble everywhere): {:.4} ({} of {}), 95% [{:.4}, {:.4}]; mean pose fraction {:?}",
            y.value, y.count, y.n, y.lo, y.hi, grid.assemble_fraction
        );
    }
    let fractions: Vec<f64> = stats
        .iter()
        .flatten()
        .filter_map(|s| s.assembles.map(|f| f.value))
        .collect();
    let best = fractions.iter().copied().fold(0.0, f64::max);
    let worst = fractions.iter().copied().fold(1.0, f64::min);
    println!("per-pose assembly fraction: {worst:.4} to {best:.4}");
    for (name, q) in [
        ("worst t*", &grid.worst_margin),
        ("worst E* [J]", &grid.worst_energy),
        ("worst orientation UB [rad]", &grid.worst_orientation_ub),
        ("worst position UB [m]", &grid.worst_position_ub),
    ] {
        for q in q {
            println!(
                "{name} q{:.0}: {:.6e} (95% [{:.6e}, {:.6e}])",
                100.0 * q.level,
                q.value,
                q.lo,
                q.hi
            );
        }
    }
    if env("PARATOL_BENCH_COMPARE_THREADS", 0) == 1 {
        let (one, wall1) = run(&robot, sizes, 1);
        let same = one.worst == result.worst
            && one
                .poses
                .iter()
                .zip(&result.poses)
                .all(|(a, b)| match (a, b) {
                    (Some(a), Some(b)) => {
                        a.margin == b.margin
                            && a.margin_quantiles == b.margin_quantiles
                            && a.energy_quantiles == b.energy_quantiles
                            && a.full == b.full
                    }
                    (None, None) => true,
                    _ => false,
                });
        println!("1 thread: {wall1:.1} s; identical to {threads} threads: {same}");
        assert!(same, "the thread count changed the results");
    }
}
