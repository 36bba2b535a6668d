//! The rows of several end effectors (docs/tolerance-file.md, "Several end effectors"):
//! each frame's displacement over the same variables as the first platform's, so one
//! pose's linear model serves every frame's max-error problem.

use nalgebra::{DMatrix, Vector3, Vector6};

use super::{frame_rows, Layout, LinearModel};
use crate::kin::Data;
use crate::model::Model;

/// One end effector's rows, the same quantities as `LinearModel::platform*`.
#[derive(Debug, Clone)]
pub struct EffectorRows {
    /// 6 × n, the frame's displacement per variable, base axes at its origin.
    pub platform: DMatrix<f64>,
    /// The geometric errors' contribution, `platform_geometric_matrix · g`.
    pub platform_geometric: Vector6<f64>,
    /// 6 × 6·n_g: the displacement over the geometric components.
    pub platform_geometric_matrix: DMatrix<f64>,
    /// The frame's origin (base frame).
    pub platform_point: Vector3<f64>,
}

/// The rows of `model.extra_platforms` at the pose in `data`.
pub(super) fn extra_rows(model: &Model, data: &Data, layout: &Layout) -> Vec<EffectorRows> {
    model
        .extra_platforms
        .iter()
        .map(|p| {
            let point = data.frame(p).translation.vector;
            let (platform, matrix, constant) =
                frame_rows(model, data, layout, p.link, &point, &|_| false);
            EffectorRows {
                platform,
                platform_geometric: constant,
                platform_geometric_matrix: matrix,
                platform_point: point,
            }
        })
        .collect()
}

impl LinearModel {
    /// How many end effectors the rows describe: 1 + the extra ones.
    pub fn effectors(&self) -> usize {
        1 + self.extra_platforms.len()
    }

    /// The same pose with end effector `k` (0: the first) as the platform and no
    /// extra ones: the linear model a single-frame file naming that frame builds.
    pub fn at_effector(&self, k: usize) -> LinearModel {
        let mut out = self.clone();
        out.extra_platforms.clear();
        if k > 0 {
            let e = &self.extra_platforms[k - 1];
            out.platform = e.platform.clone();
            out.platform_geometric = e.platform_geometric;
            out.platform_geometric_matrix = e.platform_geometric_matrix.clone();
            out.platform_point = e.platform_point;
        }
        out
    }
}
