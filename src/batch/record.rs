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
    pub limit: f64,
    pub value: Option<f64>,
    pub met: bool,
}

/// One tolerance group's share of a worst-case figure (see `contributors.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TopContributor {
    /// The group's name: the `joints:` / `links:` key of the file, or `closure:<a>~<b>`.
    pub group: String,
    /// The figure it contributes most to: `orientation`, `position` or `assembly_margin`.
    pub figure: String,
    /// Its contribution divided by the figure (1 = all of it).
    pub share: f64,
}

/// One design's row. Figures are maxima over the reachable grid poses, taken over every
/// source set the batch ran (None when no pose gives one, or on input error).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignRow {
    pub design: String,
    /// The design file, or the variant table's base file, as given on the command line.
    pub file: String,
    /// 1-based data row of the variant table (None for a design file).
    pub variant_row: Option<usize>,
    pub status: DesignStatus,
    /// The input error (empty otherwise).
    pub message: String,
    pub requirements_met: Option<bool>,
    pub assemble_fraction: Option<f64>,
    pub max_assembly_margin: Option<f64>,
    #[serde(rename = "max_energy_J")]
    pub max_energy_j: Option<f64>,
    pub max_orientation_error_ub_rad: Option<f64>,
    pub max_position_error_ub_m: Option<f64>,
    /// Certified reachable poses over reachable poses, all source sets together.
    pub certified_fraction: Option<f64>,
    pub worst_assembly_margin_at: Option<WorstPose>,
    pub worst_energy_at: Option<WorstPose>,
    pub worst_orientation_at: Option<WorstPose>,
    pub worst_position_at: Option<WorstPose>,
    pub top_contributor: Option<TopContributor>,
    pub requirements: Vec<RequirementVerdict>,
    /// Hash of everything the design's results depend on (URDF bytes, the merged
    /// tolerance values, the batch options, the tool's version): `--resume` skips a
    /// design whose folder holds a complete set with the same hash.
    pub input_hash: String,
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
}
