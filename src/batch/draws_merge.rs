//! `paratol merge` of population shards: the shards of one `analyze --draws N --shard
//! K/N` run joined into the population the unsharded run computes (docs/population.md,
//! "Shards").
//!
//! Nothing of a shard is trusted: each folder must hold exactly the files of its
//! `files.sha256` with those digests ([`super::verify::check_digests`]); the shards must
//! share one run id and be the N shards of it, each once; the tolerance file they name
//! is loaded again and must give that run id (so shards of other inputs or options are
//! never joined); and every pose must hold as many robots as the shard owns.

use std::path::{Path, PathBuf};

use super::draws::{DrawsRun, DrawsShard, PoseRecord, FORMAT, SHARD_FILE};
use super::shard::Shard;
use super::verify::{check_digests, MAX_RESULT_BYTES};
use crate::analysis::Robot;
use crate::error::{Error, Result};
use crate::kin::Grid;
use crate::model::{GeomMode, PopulationOverride};
use crate::population::exact::{rebuild, Joined};
use crate::population::robots::Robots;
use crate::population::run::{Full, PopulationResult};
use crate::report::atomic::fs::read_result;

fn usage(message: String) -> Error {
    Error::Usage(message)
}

/// Whether `dir` is a population shard (it holds a `draws_shard.json`).
pub fn is_draws_shard(dir: &Path) -> bool {
    dir.join(SHARD_FILE).is_file()
}

/// The merged population, with what writing it needs.
#[derive(Debug)]
pub struct MergedDraws {
    pub robot: Robot,
    pub result: PopulationResult,
    pub run: DrawsRun,
    /// With `--sources both`: shard 1's folder (its `clearances/` is the clearance-only
    /// study) and whether that study met its requirements.
    pub clearances: Option<(PathBuf, bool)>,
}

/// One shard folder, verified and read.
fn read_shard(dir: &Path) -> Result<DrawsShard> {
    check_digests(dir)
        .map_err(|m| usage(format!("{}: {m}; the shard is not merged", dir.display())))?;
    let path = dir.join(SHARD_FILE);
    let bytes = read_result(&path, MAX_RESULT_BYTES)?;
    let shard: DrawsShard = serde_json::from_slice(&bytes).map_err(|e| Error::Sidecar {
        path: path.clone(),
        at: Some(crate::error::Location {
            line: e.line(),
            column: e.column(),
        }),
        message: format!("not a paratol population shard: {e}"),
    })?;
    if shard.format != FORMAT {
        return Err(usage(format!(
            "{}: format `{}`, expected `{FORMAT}` (written by another paratol version?)",
            path.display(),
            shard.format
        )));
    }
    Ok(shard)
}

/// The shards of `dirs`, checked to be the `n` shards of one run, in shard order.
fn shards(dirs: &[PathBuf]) -> Result<Vec<(PathBuf, DrawsShard)>> {
    let mut out: Vec<(PathBuf, DrawsShard)> = Vec::new();
    for dir in dirs {
        let s = read_shard(dir)?;
        if let Some((first, f)) = out.first() {
            if f.run_id != s.run_id || f.run != s.run {
                return Err(usage(format!(
                    "{} and {} are not shards of one population (runs {} and {}): the \
                     tolerance file, --draws, --error-draws, --seed, --sources, --no-plots \
                     and N of --shard K/N must be the same",
                    first.display(),
                    dir.display(),
                    f.run_id,
                    s.run_id
                )));
            }
        }
        if s.k == 0 || s.k > s.run.shards {
            return Err(usage(format!(
                "{}: shard {} of {}; expected 1 ≤ K ≤ N",
                dir.display(),
                s.k,
                s.run.shards
            )));
        }
        if let Some((other, _)) = out.iter().find(|(_, o)| o.k == s.k) {
            return Err(usage(format!(
                "{} and {} are both shard {}/{}",
                other.display(),
                dir.display(),
                s.k,
                s.run.shards
            )));
        }
        out.push((dir.clone(), s));
    }
    let Some((_, first)) = out.first() else {
        return Err(usage("merge needs at least one shard folder".into()));
    };
    let n = first.run.shards;
    let missing: Vec<String> = (1..=n)
        .filter(|k| !out.iter().any(|(_, s)| s.k == *k))
        .take(10)
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(usage(format!(
            "the population has {n} shards; missing: {}",
            missing.join(", ")
        )));
    }
    out.sort_by_key(|(_, s)| s.k);
    Ok(out)
}

/// The model the shards name, loaded again; its run id must be theirs.
fn load_robot(run: &DrawsRun, run_id: &str) -> Result<Robot> {
    let mut model =
        crate::model::load(Path::new(&run.sidecar), run.robot.as_deref().map(Path::new))?;
    model.apply_population(&PopulationOverride {
        mode: Some(GeomMode::Draws),
        draws: Some(run.draws),
        seed: Some(run.seed),
    });
    let now = run.id()?;
    if now != run_id {
        return Err(usage(format!(
            "{}: its inputs are not those the shards were computed from (run {run_id}, now \
             {now}): a file changed, or merge runs from another folder than the shards",
            run.sidecar
        )));
    }
    Ok(Robot::new(model))
}

/// One shard's pose, checked to hold its robots.
fn pose_of<'a>(
    dir: &Path,
    s: &'a DrawsShard,
    p: usize,
    sizes: crate::population::run::Sizes,
) -> Result<Option<&'a PoseRecord>> {
    let shard = Shard {
        k: s.k,
        n: s.run.shards,
    };
    let rec = s.poses[p].as_ref();
    if let Some(r) = rec {
        let robots = shard.size(sizes.draws);
        let full = shard.size(sizes.error_draws.min(sizes.draws));
        if r.margin.len() != robots || r.energy.len() != robots || r.full.len() != full {
            return Err(usage(format!(
                "{}: pose {p} of {SHARD_FILE} holds {} robots ({} in full); shard {}/{} of {} \
                 robots holds {robots} ({full} in full)",
                dir.display(),
                r.margin.len(),
                r.full.len(),
                s.k,
                s.run.shards,
                sizes.draws
            )));
        }
    }
    Ok(rec)
}

/// Every robot at pose `p`, interleaved from the shards (robot i from shard i mod N + 1).
fn join_pose(shards: &[(PathBuf, DrawsShard)], p: usize) -> Result<(Option<Joined>, bool)> {
    let run = &shards[0].1.run;
    let sizes = run.sizes();
    let mut recs = Vec::with_capacity(shards.len());
    for (dir, s) in shards {
        recs.push(pose_of(dir, s, p, sizes)?);
    }
    if recs.iter().any(|r| r.is_some() != recs[0].is_some()) {
        return Err(usage(format!(
            "{} and the other shards disagree on whether pose {p} is reachable",
            shards[0].0.display()
        )));
    }
    let Some(first) = recs[0] else {
        return Ok((None, true));
    };
    let n = run.shards;
    let f = f64::from_bits;
    let pick =
        |i: usize, of: fn(&PoseRecord) -> &Vec<u64>| f(of(recs[i % n].expect("reachable"))[i / n]);
    let mut full: Vec<Full> = Vec::new();
    for i in 0..sizes.error_draws.min(sizes.draws) {
        let r = &recs[i % n].expect("reachable").full[i / n];
        full.push(r.full().ok_or_else(|| {
            usage(format!(
                "{}: pose {p}: unknown status `{}` in {SHARD_FILE}",
                shards[i % n].0.display(),
                r.status
            ))
        })?);
    }
    let all = recs.iter().flatten();
    let joined = Joined {
        margin: (0..sizes.draws).map(|i| pick(i, |r| &r.margin)).collect(),
        energy: (0..sizes.draws).map(|i| pick(i, |r| &r.energy)).collect(),
        full,
        margin_solves: all.clone().map(|r| r.margin_solves).sum(),
        energy_solves: all.clone().map(|r| r.energy_solves).sum(),
    };
    Ok((
        Some(joined),
        all.clone().all(|r| r.mismatch_free) && first.mismatch_free,
    ))
}

/// Merge the population shards `dirs`.
pub fn merge_draws(dirs: &[PathBuf]) -> Result<MergedDraws> {
    let shards = shards(dirs)?;
    let (dir1, s1) = &shards[0];
    let run = s1.run.clone();
    let studies = run.studies(dir1)?;
    let robot = load_robot(&run, &s1.run_id)?;
    let grid = Grid::new(&robot.model)?;
    if let Some((dir, s)) = shards
        .iter()
        .find(|(_, s)| s.poses.len() != grid.poses.len())
    {
        return Err(usage(format!(
            "{}: {SHARD_FILE} holds {} poses, the grid of {} has {}",
            dir.display(),
            s.poses.len(),
            run.sidecar,
            grid.poses.len()
        )));
    }
    let mut poses = Vec::with_capacity(grid.poses.len());
    let mut homogeneous = true;
    for p in 0..grid.poses.len() {
        let (joined, free) = join_pose(&shards, p)?;
        homogeneous &= free;
        poses.push(joined);
    }
    let sizes = run.sizes();
    let robots = Robots::of(&robot.model, &robot.layout, sizes.draws);
    let elapsed = shards.iter().map(|(_, s)| s.elapsed_s).fold(0.0, f64::max);
    let columns = grid.column_names(&robot.model);
    let result = rebuild(robots, sizes, &grid, columns, poses, homogeneous, elapsed);
    let clearances = match (studies, s1.clearances_met) {
        (crate::report::study_files::Studies::Both, Some(met)) => Some((dir1.clone(), met)),
        (crate::report::study_files::Studies::Both, None) => {
            return Err(usage(format!(
                "{}: shard 1 of a `--sources both` run holds no clearance-only study",
                dir1.display()
            )))
        }
        _ => None,
    };
    Ok(MergedDraws {
        robot,
        result,
        run,
        clearances,
    })
}
