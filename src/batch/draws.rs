//! Shards of a population (`analyze --draws N --shard K/N`, docs/population.md,
//! "Shards"): the robots i with i mod N = K − 1 ([`Shard::holds`]), computed robot by
//! robot ([`crate::population::exact::slice`]) into `draws_shard.json`, and the files
//! that merge them ([`super::draws_merge`]).
//!
//! A shard folder holds `draws_shard.json` ([`DrawsShard`]), with `--sources both` in
//! shard 1 the clearance-only study `clearances/` (it does not depend on the draw), and
//! `files.sha256`, the digests `merge` checks ([`super::verify::check_digests`]). Every
//! number is stored as the bits of its `f64` (`f64::to_bits`), so the merge reads back
//! exactly what the shard solved (∞ and NaN included).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::shard::Shard;
use crate::error::{Error, Result};
use crate::model::digest::hash_parts;
use crate::model::text_input::{read_bytes, Input};
use crate::population::exact::SliceAt;
use crate::population::run::{EffectorFull, Full, Sizes};
use crate::report::study_files::Studies;
use crate::sweep::PoseStatus;

// The name is the output layer's, which must know it to replace an output folder whole.
pub use crate::report::file_names::SHARD_FILE;
/// What [`DrawsShard::format`] says.
pub const FORMAT: &str = "paratol draws shard v1";

/// Everything that changes a population's outputs, hashed into the run id shards share
/// (and `merge` recomputes from the files it loads).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct DrawsRun {
    /// The tolerance file and `--robot`, as given on the command line.
    pub sidecar: String,
    pub robot: Option<String>,
    pub draws: usize,
    pub error_draws: usize,
    pub seed: u64,
    /// `all` or `all`, `clearances` (`--sources both`).
    pub sources: Vec<String>,
    pub plots: bool,
    /// Shards the robots are split into.
    pub shards: usize,
}

impl DrawsRun {
    /// The run's sizes.
    pub fn sizes(&self) -> Sizes {
        Sizes {
            draws: self.draws,
            error_draws: self.error_draws,
        }
    }

    /// The source sets of the run, or an error naming the shard.
    pub fn studies(&self, dir: &Path) -> Result<Studies> {
        match &self.sources[..] {
            [a] if a == "all" => Ok(Studies::All),
            [a, c] if a == "all" && c == "clearances" => Ok(Studies::Both),
            _ => Err(Error::Usage(format!(
                "{}: its {SHARD_FILE} names the source sets {:?}; expected [\"all\"] or \
                 [\"all\", \"clearances\"]",
                dir.display(),
                self.sources
            ))),
        }
    }

    /// The run id: the tool's version, these options and the canonical bytes of every
    /// input (the merged tolerance document and its URDF, the `--robot` URDF).
    pub fn id(&self) -> Result<String> {
        let spec = crate::model::design::DesignSpec::file(self.sidecar.clone().into());
        let input = spec.input_text()?;
        let robot = match &self.robot {
            Some(r) => read_bytes(Path::new(r), Input::Urdf)?,
            None => Vec::new(),
        };
        let options = format!(
            "paratol {} draws shard\ndraws {} error_draws {} seed {}\nsources {}\nplots {}\nshards {}",
            env!("CARGO_PKG_VERSION"),
            self.draws,
            self.error_draws.min(self.draws),
            self.seed,
            self.sources.join(","),
            self.plots,
            self.shards
        );
        Ok(hash_parts(&[options.as_bytes(), &input, &robot])[..32].to_string())
    }
}

/// A robot analysed in full at one pose, as stored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FullRecord {
    pub margin: u64,
    pub energy: u64,
    pub orientation_ub: u64,
    pub position_ub: u64,
    pub stress: u64,
    /// results.csv's status text.
    pub status: String,
    /// Each end effector's bounds when `platform:` names several (absent for one).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub effectors: Vec<EffectorRecord>,
}

/// One end effector's bounds of a robot analysed in full ([`EffectorFull`], as bits).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EffectorRecord {
    pub orientation_ub: u64,
    pub position_ub: u64,
    pub certified: bool,
}

/// The shard's robots at one reachable pose ([`SliceAt`], numbers as bits).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseRecord {
    pub margin: Vec<u64>,
    pub energy: Vec<u64>,
    pub full: Vec<FullRecord>,
    pub mismatch_free: bool,
    pub margin_solves: usize,
    pub energy_solves: usize,
}

/// `draws_shard.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DrawsShard {
    pub format: String,
    pub run_id: String,
    pub run: DrawsRun,
    /// This shard, 1 ≤ k ≤ run.shards.
    pub k: usize,
    /// Wall time of the shard's population, s (a timing: not compared).
    pub elapsed_s: f64,
    /// With `--sources both`, in shard 1: whether the clearance-only study met its
    /// requirements.
    pub clearances_met: Option<bool>,
    /// Per grid pose (None: not reachable).
    pub poses: Vec<Option<PoseRecord>>,
}

const STATUSES: [PoseStatus; 6] = [
    PoseStatus::Unreachable,
    PoseStatus::Certified,
    PoseStatus::CertifiedForEnergyState,
    PoseStatus::Singular,
    PoseStatus::Infeasible,
    PoseStatus::NotConverged,
];

impl FullRecord {
    pub fn of(f: &Full) -> FullRecord {
        FullRecord {
            margin: f.margin.to_bits(),
            energy: f.energy.to_bits(),
            orientation_ub: f.orientation_ub.to_bits(),
            position_ub: f.position_ub.to_bits(),
            stress: f.stress.to_bits(),
            status: f.status.as_str().to_string(),
            effectors: f
                .effectors
                .iter()
                .map(|e| EffectorRecord {
                    orientation_ub: e.orientation_ub.to_bits(),
                    position_ub: e.position_ub.to_bits(),
                    certified: e.certified,
                })
                .collect(),
        }
    }

    /// The figures back (None: a status paratol does not write).
    pub fn full(&self) -> Option<Full> {
        let status = *STATUSES.iter().find(|s| s.as_str() == self.status)?;
        Some(Full {
            margin: f64::from_bits(self.margin),
            energy: f64::from_bits(self.energy),
            orientation_ub: f64::from_bits(self.orientation_ub),
            position_ub: f64::from_bits(self.position_ub),
            stress: f64::from_bits(self.stress),
            status,
            effectors: self
                .effectors
                .iter()
                .map(|e| EffectorFull {
                    orientation_ub: f64::from_bits(e.orientation_ub),
                    position_ub: f64::from_bits(e.position_ub),
                    certified: e.certified,
                })
                .collect(),
        })
    }
}

impl PoseRecord {
    pub fn of(s: &SliceAt) -> PoseRecord {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect();
        PoseRecord {
            margin: bits(&s.margin),
            energy: bits(&s.energy),
            full: s.full.iter().map(FullRecord::of).collect(),
            mismatch_free: s.mismatch_free,
            margin_solves: s.margin_solves,
            energy_solves: s.energy_solves,
        }
    }
}

/// The robot indices of shard `shard` of a population of `draws` (ascending).
pub fn robots_of(shard: Shard, draws: usize) -> Vec<usize> {
    (0..draws).filter(|&i| shard.holds(i)).collect()
}

/// `draws_shard.json` as text.
pub fn shard_json(shard: &DrawsShard) -> Result<Vec<u8>> {
    serde_json::to_vec(shard).map_err(|e| Error::Usage(format!("cannot format {SHARD_FILE}: {e}")))
}

/// Write the shard's file into `dir`, then its digests (last, so a folder whose
/// digests are there is complete).
pub fn write_shard(dir: &Path, shard: &DrawsShard) -> Result<()> {
    crate::report::write_atomic(&dir.join(SHARD_FILE), &shard_json(shard)?)?;
    let digests =
        super::verify::digests(dir).map_err(|m| Error::Usage(format!("{}: {m}", dir.display())))?;
    crate::report::write_atomic(&dir.join(super::files::DIGESTS_FILE), digests.as_bytes())
}
