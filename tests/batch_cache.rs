//! The cache that designs of a batch share: results with and without it are the same
//! results.csv bytes, and what two designs share is solved once (a stiffness-only variant
//! of the IRSbot-2 re-solves its energies and held-state bounds, never its assembly
//! margins or its clearance-only study).

use std::path::Path;
use std::sync::Arc;

use paratol::analysis::cache::new_cache;
use paratol::analysis::{sweep_assembled, PoseSettings, Robot};
use paratol::kin::{assemble_grid, Assembly, Grid};
use paratol::problem::SourceSet;
use paratol::report::results::results_csv;
use paratol::solve::cache::Cache;

/// The IRSbot-2 and its grid's nominal assemblies, all but every `stride`-th pose left
/// out (None: not analysed), so the test stays small.
fn irsbot2(stride: usize) -> (Robot, Vec<Option<Assembly>>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let robot = Robot::load(&root.join("tolerances/irsbot2.yaml"), None).expect("loads");
    let grid = Grid::new(&robot.model).expect("grid");
    let mut assemblies = assemble_grid(&robot.model, &grid);
    for (i, a) in assemblies.iter_mut().enumerate() {
        if i % stride != 0 {
            *a = None;
        }
    }
    (robot, assemblies)
}

/// The results.csv of both source sets.
fn tables(robot: &Robot, assemblies: &[Option<Assembly>], cache: Option<Arc<Cache>>) -> String {
    let mut out = String::new();
    for sources in [SourceSet::All, SourceSet::Clearances] {
        let settings = PoseSettings {
            cache: cache.clone(),
            ..PoseSettings::new(sources)
        };
        let result = sweep_assembled(robot, assemblies, &settings, 2, &|| ()).expect("sweep");
        out += &results_csv(&robot.model, &result).expect("csv");
    }
    out
}

#[test]
fn a_shared_cache_changes_no_bit_and_solves_a_shared_problem_once() {
    let (base, assemblies) = irsbot2(70);
    let poses = assemblies.iter().flatten().filter(|a| a.converged).count() as u64;
    assert!(poses >= 6, "{poses} analysed poses");
    // Stiffer flexures: the energies and the held-state bounds change, nothing else.
    let mut model = base.model.clone();
    for k in model.joint_stiffness.iter_mut().flatten() {
        *k *= 4.0;
    }
    let stiffer = Robot::new(model);

    let cache = new_cache();
    let base_cached = tables(&base, &assemblies, Some(cache.clone()));
    let first = cache.stats();
    assert_eq!(first.hits, 0, "{first:?}");
    let stiffer_cached = tables(&stiffer, &assemblies, Some(cache.clone()));
    let second = cache.stats();

    assert_eq!(base_cached, tables(&base, &assemblies, None));
    assert_eq!(stiffer_cached, tables(&stiffer, &assemblies, None));
    assert_ne!(
        base_cached, stiffer_cached,
        "the stiffness reaches the results"
    );
    // Hits of the second design: its assembly margins (the stiffness is not in the
    // assembly problem) and both bounds of the clearance-only study; its energies and
    // the bounds that hold its elastic state are new problems.
    let misses = second.misses - first.misses;
    assert_eq!(second.hits, 3 * poses, "{second:?}");
    assert_eq!(misses, 3 * poses, "{second:?}");
}
