//! The size of the workspace grid, checked before anything of that size is allocated
//! (the loader refuses a grid above [`MAX_POSES`] with the file and line).

use super::GridAxis;

impl GridAxis {
    /// The axis' values (SI), in grid order.
    pub fn values(&self) -> &[f64] {
        match self {
            GridAxis::Platform(_, v) | GridAxis::Actuator(_, v) => v,
        }
    }
}

/// The largest grid a run accepts. Every pose's results stay in memory until the files
/// are written: 24 kB per pose on the IRSbot-2 (peak RSS of `analyze` over 33 and 297 poses:
/// 12.5 and 18.9 MB; a record keeps the worst-case configuration with its variables'
/// names), so 10⁶ poses need ~24 GB, about what a workstation has, and at 0.2 s per pose
/// and core (debug build, same runs) they take days. Larger grids are a step in the
/// wrong unit far more often than an intended run.
pub const MAX_POSES: usize = 1_000_000;

/// Why a grid is refused: its size overflows `usize`, or is above [`MAX_POSES`].
#[derive(Debug, Clone, PartialEq)]
pub struct TooLarge {
    /// Values along each axis.
    pub dims: Vec<usize>,
    /// Their product, `None` when it overflows `usize`.
    pub poses: Option<usize>,
}

impl std::fmt::Display for TooLarge {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let dims: Vec<String> = self.dims.iter().map(|d| d.to_string()).collect();
        // The exact count may overflow; its f64 value is exact enough to read.
        let approx: f64 = self.dims.iter().map(|&d| d as f64).product();
        let count = match self.poses {
            Some(n) => n.to_string(),
            None => format!("{approx:.3e}"),
        };
        write!(
            f,
            "the grid has {} = {count} poses, more than the limit of {MAX_POSES} \
             (each pose's results are kept in memory); use a coarser step or fewer axes",
            dims.join(" × ")
        )
    }
}

/// Values along each axis.
pub(crate) fn dims(axes: &[GridAxis]) -> Vec<usize> {
    axes.iter().map(|a| a.values().len()).collect()
}

/// The number of poses of a grid over `axes` (1 without axes), checked: the product in
/// `usize` without wrapping, and at most [`MAX_POSES`].
pub fn pose_count(axes: &[GridAxis]) -> std::result::Result<usize, TooLarge> {
    let dims = dims(axes);
    let poses = dims.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d));
    match poses {
        Some(n) if n <= MAX_POSES => Ok(n),
        _ => Err(TooLarge { dims, poses }),
    }
}
