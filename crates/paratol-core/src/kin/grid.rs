//! The workspace grid: the Cartesian product of the sidecar's axes (first axis
//! outermost), its column names, and the order in which poses are assembled so
//! that each starts from an assembled neighbour.

use std::collections::VecDeque;

use crate::error::{Error, Result};
use crate::kin::Prescribed;
use crate::model::{GridAxis, Model};

// The grid's size is checked by the loader, before any kinematics: its home is the model.
use crate::model::grid_size::dims;
pub use crate::model::grid_size::{pose_count, TooLarge, MAX_POSES};

/// results.csv coordinate columns of a grid over the model's workspace axes, without
/// building the grid: `x_m`, `yaw_rad`, `<joint>_rad`, `<joint>_m`.
pub fn column_names(model: &Model) -> Vec<String> {
    names(model, &model.workspace.axes)
}

fn names(model: &Model, axes: &[GridAxis]) -> Vec<String> {
    axes.iter()
        .map(|a| match a {
            GridAxis::Platform(c, _) => {
                format!("{}_{}", c.name(), if c.is_angle() { "rad" } else { "m" })
            }
            GridAxis::Actuator(j, _) => {
                let joint = &model.tree.joints[*j];
                let unit = if joint.kind.is_rotational() {
                    "rad"
                } else {
                    "m"
                };
                format!("{}_{unit}", joint.name)
            }
        })
        .collect()
}

/// One pose of the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct GridPose {
    /// Position in grid order (row of results.csv).
    pub index: usize,
    /// Index along each axis.
    pub cell: Vec<usize>,
    /// The prescribed value along each axis (SI).
    pub coords: Vec<f64>,
}

/// The grid of a model's workspace; a workspace without axes is one pose.
#[derive(Debug, Clone)]
pub struct Grid {
    pub axes: Vec<GridAxis>,
    pub poses: Vec<GridPose>,
    /// Actuators held at every pose: those of an actuator grid that are not on it.
    pub held: Vec<Prescribed>,
}

/// On a joint-space grid, the actuated joints that are not on it are held at their
/// `workspace.initial` value, else 0 (they would otherwise move with the passive joints).
pub fn held_off_grid(model: &Model) -> Vec<Prescribed> {
    let axes = &model.workspace.axes;
    if !axes.iter().any(|a| matches!(a, GridAxis::Actuator(..))) {
        return Vec::new();
    }
    model
        .actuated()
        .into_iter()
        .filter(|&j| {
            !axes
                .iter()
                .any(|a| matches!(a, GridAxis::Actuator(k, _) if *k == j))
        })
        .map(|j| {
            let v = model
                .workspace
                .initial
                .iter()
                .find(|(k, _)| *k == j)
                .map_or(0.0, |&(_, v)| v);
            Prescribed::Joint(j, v)
        })
        .collect()
}

fn values(axis: &GridAxis) -> &[f64] {
    axis.values()
}

impl Grid {
    /// The grid of the model's workspace. A model from [`crate::model::load()`] always
    /// fits (the loader refuses larger grids with the file and line); a model built by
    /// hand with too large a grid gets an error here, before anything is allocated.
    pub fn new(model: &Model) -> Result<Grid> {
        let axes = model.workspace.axes.clone();
        let total = pose_count(&axes).map_err(|e| Error::Usage(format!("workspace: {e}")))?;
        let dims = dims(&axes);
        let mut poses = Vec::with_capacity(total);
        for index in 0..total {
            let mut rest = index;
            let mut cell = vec![0; dims.len()];
            for k in (0..dims.len()).rev() {
                cell[k] = rest % dims[k];
                rest /= dims[k];
            }
            let coords = cell.iter().zip(&axes).map(|(&i, a)| values(a)[i]).collect();
            poses.push(GridPose {
                index,
                cell,
                coords,
            });
        }
        Ok(Grid {
            axes,
            poses,
            held: held_off_grid(model),
        })
    }

    /// results.csv coordinate columns: `x_m`, `yaw_rad`, `<joint>_rad`, `<joint>_m`.
    pub fn column_names(&self, model: &Model) -> Vec<String> {
        names(model, &self.axes)
    }

    /// The prescribed values of one pose, for the assembly solve: the grid coordinates,
    /// then the [`Grid::held`] actuators.
    pub fn prescribed(&self, pose: &GridPose) -> Vec<Prescribed> {
        self.axes
            .iter()
            .zip(&pose.coords)
            .map(|(a, &v)| match a {
                GridAxis::Platform(c, _) => Prescribed::Platform(*c, v),
                GridAxis::Actuator(j, _) => Prescribed::Joint(*j, v),
            })
            .chain(self.held.iter().copied())
            .collect()
    }

    /// Grid neighbours (one step along one axis), in a fixed order.
    pub fn neighbours(&self, pose: &GridPose) -> Vec<usize> {
        let dims = dims(&self.axes);
        let mut out = Vec::new();
        for k in 0..dims.len() {
            for delta in [-1i64, 1] {
                let v = pose.cell[k] as i64 + delta;
                if v < 0 || v >= dims[k] as i64 {
                    continue;
                }
                let mut cell = pose.cell.clone();
                cell[k] = v as usize;
                out.push(cell.iter().zip(&dims).fold(0, |acc, (&c, &d)| acc * d + c));
            }
        }
        out
    }

    /// The pose nearest to `coords`, distances measured in grid steps.
    pub fn nearest(&self, coords: &[f64]) -> usize {
        let steps: Vec<f64> = self
            .axes
            .iter()
            .map(|a| {
                let v = values(a);
                if v.len() > 1 {
                    (v[1] - v[0]).abs()
                } else {
                    1.0
                }
            })
            .collect();
        let dist = |p: &GridPose| -> f64 {
            p.coords
                .iter()
                .zip(coords)
                .zip(&steps)
                .map(|((a, b), s)| ((a - b) / s).powi(2))
                .sum()
        };
        (0..self.poses.len())
            .min_by(|&a, &b| dist(&self.poses[a]).total_cmp(&dist(&self.poses[b])))
            .unwrap_or(0)
    }

    /// Breadth-first order from `start`: each pose with the neighbour it is first
    /// reached from (None for the start). Deterministic.
    pub fn bfs(&self, start: usize) -> Vec<(usize, Option<usize>)> {
        let mut seen = vec![false; self.poses.len()];
        let mut order = Vec::with_capacity(self.poses.len());
        let mut queue = VecDeque::from([(start, None)]);
        if self.poses.is_empty() {
            return order;
        }
        seen[start] = true;
        while let Some((i, from)) = queue.pop_front() {
            order.push((i, from));
            for n in self.neighbours(&self.poses[i]) {
                if !seen[n] {
                    seen[n] = true;
                    queue.push_back((n, Some(i)));
                }
            }
        }
        order
    }
}
