//! What a batch writes: one [`DesignRow`] per design (`batch.csv`, `batch.json`), and
//! the whole [`BatchReport`]. Both files are deterministic — the same designs give the
//! same bytes whether run at once, in shards then merged, or resumed — so a hardware
//! repository can commit and diff them. Wall-clock figures go to `timings.csv` only.

use serde::{Deserialize, Serialize};

/// The verdict of one design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DesignStatus {
    /// Every requirement met and every reachable pose certified.
    Ok,
    /// Every reachable pose certified, some requirement not met.
    RequirementsFailed,
    /// Some reachable pose has no proven bound (or none is reachable).
    NotCertified,
    /// The design could not be loaded or analysed; `message` says why.
    InputError,
}

impl DesignStatus {
    /// The status of a design that ran: not certified before requirements failed,
    /// which come before ok.
    pub fn of_run(all_certified: bool, requirements_met: bool) -> DesignStatus {
        if !all_certified {
            DesignStatus::NotCertified
        } else if !requirements_met {
            DesignStatus::RequirementsFailed
        } else {
            DesignStatus::Ok
        }
    }

    /// The text of the `status` column.
    pub fn name(self) -> &'static str {
        match self {
            DesignStatus::Ok => "ok",
            DesignStatus::RequirementsFailed => "requirements_failed",
            DesignStatus::NotCertified => "not_certified",
            DesignStatus::InputError => "input_error",
        }
    }
}

/// Where a maximum of one design occurs: the grid coordinates (SI, named like the
/// results.csv columns) and the source set it was found in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorstPose {
    pub sources: String,
    pub at: Vec<(String, f64)>,
}

/// One requirement of the design's file, judged on one source set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RequirementVerdict {
    pub sources: String,
    pub name: String,
    #[serde(with = "super::number")]
    pub limit: f64,
    #[serde(with = "super::number::option")]
    pub value: Option<f64>,
    pub met: bool,
    /// The quantile of the robots a population's limit applies to (`{limit, quantile}`,
    /// docs/population.md); absent for a limit every robot must meet.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quantile: Option<f64>,
}

/// One tolerance group's share of a worst-case figure (see `contributors.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TopContributor {
    /// The group's name: the `joints:` / `links:` key of the file, or `closure:<a>~<b>`.
    pub group: String,
    /// The figure it contributes most to: `orientation`, `position` or `assembly_margin`.
    pub figure: String,
    /// Its contribution divided by the figure (1 = all of it).
    #[serde(with = "super::number")]
    pub share: f64,
}

/// One design's row. Figures are maxima over the reachable grid poses, taken over every
/// source set the batch ran (None when no pose gives one, or on input error).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignRow {
    pub design: String,
    /// The design file, or the variant table's base file, as given on the command line.
    pub file: String,
    /// The row's line in the variant table, 1-based, the header being line 1 (None for
    /// a design file).
    pub variant_row: Option<usize>,
    pub status: DesignStatus,
    /// The input error (empty otherwise).
    pub message: String,
    pub requirements_met: Option<bool>,
    #[serde(with = "super::number::option")]
    pub assemble_fraction: Option<f64>,
    #[serde(with = "super::number::option")]
    pub max_assembly_margin: Option<f64>,
    #[serde(rename = "max_energy_J")]
    #[serde(with = "super::number::option")]
    pub max_energy_j: Option<f64>,
    #[serde(with = "super::number::option")]
    pub max_orientation_error_ub_rad: Option<f64>,
    #[serde(with = "super::number::option")]
    pub max_position_error_ub_m: Option<f64>,
    /// Certified reachable poses over reachable poses, all source sets together.
    #[serde(with = "super::number::option")]
    pub certified_fraction: Option<f64>,
    pub worst_assembly_margin_at: Option<WorstPose>,
    pub worst_energy_at: Option<WorstPose>,
    pub worst_orientation_at: Option<WorstPose>,
    pub worst_position_at: Option<WorstPose>,
    pub top_contributor: Option<TopContributor>,
    pub requirements: Vec<RequirementVerdict>,
    /// The worst case over the geometric-error box (mode `worst`; absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub worst_case: Option<BatchWorst>,
    /// How the geometric errors were taken: one seeded draw (`single`), the worst case
    /// over the box (`worst`) or a population (`draws`); absent on input error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geometric_errors: Option<crate::model::GeomMode>,
    /// The population's figures (mode `draws`; absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub population: Option<super::population::BatchPopulation>,
    /// Hash of everything the design's results depend on (URDF bytes, the merged
    /// tolerance values, the batch options, the tool's version): `--resume` skips a
    /// design whose folder holds a complete set with the same hash.
    pub input_hash: String,
}

/// A design's worst case over the geometric-error box: maxima over the grid of the
/// certified upper bounds (docs/tolerance-file.md, "The worst case over the
/// geometric-error box").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BatchWorst {
    /// max over the grid of `worst_assembly_margin_ub` (≤ 1: every robot assembles
    /// everywhere).
    #[serde(with = "super::number::option")]
    pub worst_assembly_margin_ub: Option<f64>,
    /// max over the grid of `worst_orientation_error_ub_rad` and `worst_position_error_ub_m`.
    #[serde(with = "super::number::option")]
    pub worst_orientation_error_ub_rad: Option<f64>,
    #[serde(with = "super::number::option")]
    pub worst_position_error_ub_m: Option<f64>,
}

/// `batch.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BatchReport {
    /// The source sets run: `all`, `clearances` or both.
    pub sources: Vec<String>,
    pub designs: usize,
    pub ok: usize,
    pub requirements_failed: usize,
    pub not_certified: usize,
    pub input_error: usize,
    /// Rows in the batch's stable design order (command-line files, then table rows).
    pub rows: Vec<DesignRow>,
    /// Which shard of a batch this is (absent for a whole batch and a merge of shards).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<ShardInfo>,
}

/// A shard's place in its batch: `merge` checks that the folders it joins are the `n`
/// shards of one batch (same `batch_id`, every `k` once).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// 1-based shard number, `--shard K/N`.
    pub k: usize,
    pub n: usize,
    /// Designs of the whole batch.
    pub designs_total: usize,
    /// Hash of the whole batch's design list (names, files, rows) and its options.
    pub batch_id: String,
}

impl BatchReport {
    /// The report of `rows` with the counts of each status.
    pub fn new(sources: Vec<String>, rows: Vec<DesignRow>, shard: Option<ShardInfo>) -> Self {
        let count = |s: DesignStatus| rows.iter().filter(|r| r.status == s).count();
        BatchReport {
            sources,
            designs: rows.len(),
            ok: count(DesignStatus::Ok),
            requirements_failed: count(DesignStatus::RequirementsFailed),
            not_certified: count(DesignStatus::NotCertified),
            input_error: count(DesignStatus::InputError),
            rows,
            shard,
        }
    }

    /// How the batch ended, for the exit code: input errors first, then any design that
    /// is not `ok`.
    pub fn verdict(&self) -> BatchVerdict {
        if self.input_error > 0 {
            BatchVerdict::InputErrors
        } else if self.ok < self.designs {
            BatchVerdict::SomeFailed
        } else {
            BatchVerdict::AllOk
        }
    }
}

/// The outcome of a whole batch (exit codes 0, 1, 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BatchVerdict {
    /// Every design meets its requirements with certified bounds.
    AllOk,
    /// Some design fails a requirement or is not certified.
    SomeFailed,
    /// Some design could not be loaded or analysed.
    InputErrors,
}
