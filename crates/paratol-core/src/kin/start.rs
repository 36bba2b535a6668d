//! Starting the assembly away from an assembled pose: robots whose loops are
//! centimetres open at the start configuration (CAD exports posed at q = 0, or
//! an `initial:` that only roughly selects the working mode).
//!
//! The direct damped least-squares solve goes first. When it fails, a
//! continuation on the closure frames takes over: every closure's frame `b` is
//! moved onto frame `a` at the start configuration (so the displaced model is
//! assembled there), then the displacement is shrunk to zero along the SE(3)
//! geodesic (translation and rotation vector scaled by s, s: 1 → 0), each solve
//! starting from the previous one. Steps that fail are halved; the last solve is
//! on the unmodified model. Every closure keeps its kind. When that fails too
//! (a start at a singular configuration stalls both), a few reproducibly drawn
//! nearby starts are tried the same way.

use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion};

use super::assemble::{assemble, Assembly, AssemblyOptions, Prescribed};
use super::jacobian::closure_residual;
use super::{forward_kinematics, Data};
use crate::model::rng::SplitMix64;
use crate::model::Model;

/// Smallest continuation step (a fraction of the way) before giving up.
const MIN_STEP: f64 = 1.0 / 32.0;
/// Largest continuation step.
const MAX_STEP: f64 = 0.25;
/// Iterations of one intermediate continuation solve.
const STEP_ITERATIONS: usize = 40;
/// Nudged starts tried when the given start fails, and their seed.
const NUDGED_STARTS: usize = 3;
const START_SEED: u64 = 0x5EED;

/// How an assembly was reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StartMethod {
    /// The direct solve from the start configuration converged.
    Direct,
    /// The closure-frame continuation converged (after `steps` solves).
    Continuation { steps: usize },
    /// A start nudged from the given one converged (`start` = 1, 2, …): it may
    /// be another assembly mode; give `initial:` values to choose one.
    Nudged { start: usize },
    /// Nothing converged; the assembly returned is the direct solve's.
    Failed,
}

/// The assembly and how it was reached.
#[derive(Debug, Clone)]
pub struct Started {
    pub assembly: Assembly,
    pub method: StartMethod,
}

/// Assemble from `q0`, falling back to the closure-frame continuation when the
/// direct solve fails. `data` holds the returned pose on return.
pub fn assemble_from(
    model: &Model,
    data: &mut Data,
    q0: &DVector<f64>,
    prescribed: &[Prescribed],
    options: &AssemblyOptions,
) -> Started {
    let direct = assemble(model, data, q0, prescribed, options);
    if direct.converged || model.closures.is_empty() {
        return Started {
            assembly: direct,
            method: StartMethod::Direct,
        };
    }
    if let Some((assembly, steps)) = continuation(model, data, q0, prescribed, options) {
        return Started {
            assembly,
            method: StartMethod::Continuation { steps },
        };
    }
    // A start at a singular configuration (legs stretched straight, say) stalls both:
    // a few nearby starts, drawn reproducibly, each with its own continuation.
    let mut rng = SplitMix64::new(START_SEED);
    let amplitude = nudge_sizes(model, data, q0);
    for k in 0..NUDGED_STARTS {
        let q = DVector::from_fn(q0.len(), |i, _| {
            q0[i] + amplitude[i] * rng.uniform(-1.0, 1.0)
        });
        let first = assemble(model, data, &q, prescribed, options);
        if first.converged {
            return Started {
                assembly: first,
                method: StartMethod::Nudged { start: k + 1 },
            };
        }
        if let Some((assembly, _)) = continuation(model, data, &q, prescribed, options) {
            return Started {
                assembly,
                method: StartMethod::Nudged { start: k + 1 },
            };
        }
    }
    forward_kinematics(model, data, &direct.q);
    Started {
        assembly: direct,
        method: StartMethod::Failed,
    }
}

/// Size of the nudge of each joint variable: 0.1 rad for a rotation; for a
/// translation a tenth of its URDF range, else 2 % of the robot's size (the
/// largest distance of a link origin from the base at the start).
fn nudge_sizes(model: &Model, data: &mut Data, q0: &DVector<f64>) -> Vec<f64> {
    forward_kinematics(model, data, q0);
    let size = data
        .t_0_link
        .iter()
        .map(|t| t.translation.vector.norm())
        .fold(0.0f64, f64::max);
    model
        .tree
        .q_joint
        .iter()
        .map(|&j| {
            let joint = &model.tree.joints[j];
            match (joint.kind.is_rotational(), joint.limits) {
                (true, _) => 0.1,
                (false, Some((lo, hi))) => 0.1 * (hi - lo),
                (false, None) => 0.02 * size,
            }
        })
        .collect()
}

/// Each closure's gap at `q0`: the pose of frame `a` in frame `b`.
fn gaps(model: &Model, data: &mut Data, q0: &DVector<f64>) -> Vec<Isometry3<f64>> {
    forward_kinematics(model, data, q0);
    model
        .closures
        .iter()
        .map(|c| data.frame(&c.b).inverse() * data.frame(&c.a))
        .collect()
}

/// The model with each frame `b` displaced by the fraction `s` of its gap.
fn displaced(model: &Model, gaps: &[Isometry3<f64>], s: f64) -> Model {
    let mut m = model.clone();
    for (c, g) in m.closures.iter_mut().zip(gaps) {
        let part = Isometry3::from_parts(
            Translation3::from(g.translation.vector * s),
            UnitQuaternion::from_scaled_axis(g.rotation.scaled_axis() * s),
        );
        c.b.offset *= part;
    }
    m
}

/// The continuation; `Some((assembly, solves))` when it reaches the real model.
fn continuation(
    model: &Model,
    data: &mut Data,
    q0: &DVector<f64>,
    prescribed: &[Prescribed],
    options: &AssemblyOptions,
) -> Option<(Assembly, usize)> {
    let gaps = gaps(model, data, q0);
    // A small step converges in a few iterations if it converges at all: the
    // intermediate solves get fewer, the last one the caller's.
    let inner = AssemblyOptions {
        max_iterations: options.max_iterations.min(STEP_ITERATIONS),
        ..*options
    };
    let (mut s, mut step, mut q) = (1.0f64, MAX_STEP, q0.clone());
    let mut solves = 0;
    while s > 0.0 {
        let next = (s - step).max(0.0);
        let a = if next == 0.0 {
            assemble(model, data, &q, prescribed, options)
        } else {
            assemble(&displaced(model, &gaps, next), data, &q, prescribed, &inner)
        };
        solves += 1;
        if a.converged {
            q = a.q.clone();
            s = next;
            step = (step * 1.5).min(MAX_STEP);
            if s == 0.0 {
                return Some((a, solves));
            }
        } else {
            step *= 0.5;
            if step < MIN_STEP {
                return None;
            }
        }
    }
    None
}

/// One open closure: its name and its translation (m) and rotation (rad) residual.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenClosure {
    pub name: String,
    pub residual_m: f64,
    pub residual_rad: f64,
}

/// The closures whose residual at the pose in `data` exceeds `tolerance` (m and
/// rad), largest first: what a failed assembly message names.
pub fn open_closures(model: &Model, data: &Data, tolerance: f64) -> Vec<OpenClosure> {
    let r = closure_residual(model, data);
    let mut out: Vec<OpenClosure> = model
        .closures
        .iter()
        .zip(super::jacobian::closure_mismatch(model, &r))
        .filter(|(_, (lin, ang))| *lin > tolerance || *ang > tolerance)
        .map(|(c, (lin, ang))| OpenClosure {
            name: c.name.clone(),
            residual_m: lin,
            residual_rad: ang,
        })
        .collect();
    out.sort_by(|x, y| y.residual_m.total_cmp(&x.residual_m));
    out
}
