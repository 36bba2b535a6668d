//! Per-pose timing of the IRSbot-2 analyses, and the overhead of the tool over
//! solving the same conic problems directly with Clarabel.
//!
//! `cargo bench --bench pose_timing` (N poses spread over the grid, default 25, or
//! `PARATOL_BENCH_POSES=N`). For each pose: the nominal assembly solve, the linear model,
//! the assembly, energy, orientation and position problems (`PoseAnalysis::timings`);
//! support SOCPs per certified bound; SOCPs per second. Then the same problems, built as
//! values and handed to `clarabel::solver::DefaultSolver` unscaled with the crate's
//! default tolerances: one direct solve per problem (setup included) times the number of
//! SOCPs the tool solved for it. The ratio of the two is the tool's overhead (scaling,
//! the certified bounds' dual checks, bookkeeping).

use std::path::Path;
use std::time::Instant;

use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver};

use paratol::kin::Data;
use paratol::linear::{linear_model, Layout};
use paratol::model::Model;
use paratol::problem::{self, ConicProblem, ErrorPart, SourceSet};
use paratol::solve::clarabel_backend::{to_clarabel_cones, to_clarabel_csc};
use paratol::sweep::{analyse_pose, assemble_at, Grid, PoseSettings};

/// One direct Clarabel solve of `p` with objective vector `q` (setup included): seconds.
fn direct(p: &ConicProblem, q: &[f64]) -> (f64, String) {
    let cones = to_clarabel_cones(&p.cones);
    let defaults = paratol::solve::SolveSettings::default();
    let settings = DefaultSettings {
        tol_gap_abs: defaults.tol_gap_abs,
        tol_gap_rel: defaults.tol_gap_rel,
        tol_feas: defaults.tol_feas,
        verbose: false,
        ..DefaultSettings::default()
    };
    let clock = Instant::now();
    let status = match DefaultSolver::new(
        &to_clarabel_csc(&p.p),
        q,
        &to_clarabel_csc(&p.a),
        &p.b,
        &cones,
        settings,
    ) {
        Ok(mut solver) => {
            solver.solve();
            format!("{:?}", solver.solution.status)
        }
        Err(e) => format!("setup failed: {e}"),
    };
    (clock.elapsed().as_secs_f64(), status)
}

#[derive(Default)]
struct Totals {
    stages: [f64; 6],
    socps: [usize; 4],
    bounds: usize,
    tool: f64,
    direct: f64,
    poses: usize,
}

const STAGES: [&str; 6] = [
    "assembly solve (assemble_at)",
    "linear model",
    "assembly problem",
    "energy",
    "orientation bound",
    "position bound",
];

fn main() {
    let poses: usize = std::env::var("PARATOL_BENCH_POSES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(25)
        .max(1);
    let sidecar = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/irsbot2.yaml");
    let model: Model = match paratol::model::load(&sidecar, None) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{}: {e}", sidecar.display());
            std::process::exit(2);
        }
    };
    for sources in [SourceSet::All, SourceSet::Clearances] {
        bench(&model, sources, poses);
    }
}

/// The timings of one source set over `poses` grid poses.
fn bench(model: &Model, sources: SourceSet, poses: usize) {
    let model = model.clone();
    let grid = Grid::new(&model).expect("the grid fits");
    let graph = paratol::graph::build(&model);
    let layout = Layout::new(&model);
    let settings = PoseSettings {
        sources,
        solve: Default::default(),
        cache: None,
    };
    let mut data = Data::new(&model);
    let mut t = Totals::default();
    let mut statuses = std::collections::BTreeMap::<String, usize>::new();
    println!(
        "IRSbot-2, {poses} poses of the {}-pose grid, sources {}, {} model columns",
        grid.poses.len(),
        sources.name(),
        layout.n
    );
    for k in 0..poses {
        let pose = &grid.poses[k * grid.poses.len() / poses];
        let clock = Instant::now();
        let a = assemble_at(&model, &mut data, &grid.prescribed(pose));
        let t_asm = clock.elapsed().as_secs_f64();
        if !a.converged {
            println!("  pose {:?}: unreachable, skipped", pose.coords);
            continue;
        }
        let Ok(r) = analyse_pose(&model, &graph, &layout, &data, &settings) else {
            println!("  pose {:?}: analysis failed, skipped", pose.coords);
            continue;
        };
        let tm = r.timings;
        let stages = [
            t_asm,
            tm.model,
            tm.assembly,
            tm.energy,
            tm.orientation,
            tm.position,
        ];
        t.stages.iter_mut().zip(stages).for_each(|(s, v)| *s += v);
        t.tool += tm.assembly + tm.energy + tm.orientation + tm.position;
        t.poses += 1;

        // The same problems as values, solved directly.
        let lin = linear_model(&model, &data, &layout);
        let asm = problem::assembly(&model, &layout, &lin, settings.sources).problem;
        let (d, s) = direct(&asm, &asm.q);
        *statuses.entry(format!("assembly: {s}")).or_default() += 1;
        t.direct += d;
        t.socps[0] += 1;
        if !r.assembles {
            let en = problem::energy(&model, &layout, &lin, settings.sources).problem;
            let (d, s) = direct(&en, &en.q);
            *statuses.entry(format!("energy: {s}")).or_default() += 1;
            t.direct += d;
            t.socps[1] += 1;
        }
        for (i, (part, bound)) in [
            (ErrorPart::Orientation, &r.orientation),
            (ErrorPart::Position, &r.position),
        ]
        .into_iter()
        .enumerate()
        {
            let me = problem::max_error(
                &model,
                &layout,
                &lin,
                settings.sources,
                part,
                r.held.as_ref(),
            )
            .problem;
            // The support SOCP along the reported worst direction.
            let n = bound
                .vector
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                .sqrt()
                .max(f64::MIN_POSITIVE);
            let u: Vec<f64> = bound.vector.iter().map(|v| v / n).collect();
            let q: Vec<f64> = (0..me.feasible.n())
                .map(|j| -(0..3).map(|r| u[r] * me.norm_rows[r][j]).sum::<f64>())
                .collect();
            // A bound that needed no SOCP (a one-point set) has nothing to compare.
            if bound.socps > 0 && me.feasible.n() > 0 {
                let (d, s) = direct(&me.feasible, &q);
                *statuses.entry(format!("support: {s}")).or_default() += 1;
                t.direct += d * bound.socps as f64;
            }
            t.socps[2 + i] += bound.socps;
            t.bounds += 1;
        }
        println!(
            "  pose x = {:7.1} mm, z = {:7.1} mm: assemble {:7.2} ms, model {:6.2} ms, assembly {:6.2} ms, energy {:6.2} ms, \
             orientation {:7.2} ms ({:4} SOCPs), position {:7.2} ms ({:4} SOCPs)",
            pose.coords[0] * 1e3,
            pose.coords[1] * 1e3,
            t_asm * 1e3,
            tm.model * 1e3,
            tm.assembly * 1e3,
            tm.energy * 1e3,
            tm.orientation * 1e3,
            r.orientation.socps,
            tm.position * 1e3,
            r.position.socps
        );
    }
    if t.poses == 0 {
        println!("no pose analysed");
        return;
    }
    let per = |v: f64| v / t.poses as f64 * 1e3;
    println!("mean per pose over {} poses:", t.poses);
    for (name, v) in STAGES.iter().zip(t.stages) {
        println!("  {name:<30} {:9.3} ms", per(v));
    }
    println!("  {:<30} {:9.3} ms", "total", per(t.stages.iter().sum()));
    let socps: usize = t.socps.iter().sum();
    println!(
        "SOCPs per bound (certified or not): orientation {:.1}, position {:.1}; per pose {:.1}",
        t.socps[2] as f64 / t.poses as f64,
        t.socps[3] as f64 / t.poses as f64,
        socps as f64 / t.poses as f64
    );
    println!(
        "solves per second (conic problems of the analyses): {:.0}",
        socps as f64 / t.tool
    );
    println!(
        "direct Clarabel, same problems and SOCP counts: {:.3} ms per pose vs the tool's {:.3} ms: overhead ×{:.2}",
        per(t.direct),
        per(t.tool),
        t.tool / t.direct
    );
    println!("direct solve statuses: {statuses:?}");
}
