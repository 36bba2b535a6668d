//! The population statistics: robots drawn from the geometric-error bounds, analysed
//! over the grid, with the tables `analyze --draws` writes (as text).

use paratol::analysis::{PoseSettings, Robot};
use paratol::population::curve::yield_curve;
use paratol::population::run::{population, Sizes};
use paratol::population::summary::{grid_stats, pose_stats};
use paratol::problem::SourceSet;
use paratol::report::population::{curve_csv, population_csv, summary};

/// population.csv, summary.json and (for a population whose laws scale together)
/// yield_curve.csv of `robot`, whose model is in mode `draws`.
pub fn run(
    robot: &Robot,
    error_draws: Option<usize>,
    threads: usize,
) -> paratol::Result<(String, String, Option<String>)> {
    let model = &robot.model;
    let spec = &model.population;
    let draws = spec.draws.ok_or_else(|| {
        paratol::Error::Usage(format!(
            "{}: a population needs a number of robots: `geometric_errors: {{mode: draws, \
             draws: N}}` in the tolerance file or population(draws=N)",
            model.sources.sidecar.display()
        ))
    })?;
    let sizes = Sizes {
        draws,
        error_draws: error_draws.or(spec.error_draws).unwrap_or(0).min(draws),
    };
    let pool = paratol::sweep::worker_pool(threads)?;
    let assemblies = crate::robot::assemblies(robot)?;
    let settings = PoseSettings::new(SourceSet::All);
    let result = population(robot, &assemblies, sizes, &settings, &pool, &|| {})?;
    let stats = pose_stats(&result);
    let grid = grid_stats(&result, &model.requirements);
    let frames = paratol::report::results_effectors::frames(model);
    let table = population_csv(&result, &stats, &frames)?;
    let json = serde_json::to_string(&summary(&result, &grid, &stats, &frames))
        .map_err(|e| paratol::Error::Usage(format!("summary.json: {e}")))?;
    let curve = result
        .homogeneous
        .then(|| curve_csv(&yield_curve(&result.worst, &[])));
    Ok((table, json, curve))
}
