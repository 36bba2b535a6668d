//! Nominal assembly of the poses an analysis visits: the initial configuration (the
//! sidecar's `initial`, actuators held), one prescribed pose by continuation from it,
//! and every pose of the workspace grid warm-started from an assembled neighbour, so the
//! map stays in one assembly mode. Sequential and deterministic.

use nalgebra::DVector;

use super::grid::Grid;
use super::{assemble, forward_kinematics, Assembly, AssemblyOptions, Data, Prescribed};
use crate::model::Model;

/// The joint configuration the sidecar's `initial` describes (others zero).
pub fn initial_q(model: &Model) -> DVector<f64> {
    let mut q = DVector::zeros(model.tree.n_q);
    for &(j, v) in &model.workspace.initial {
        if let Some(i) = model.tree.joints[j].q_index {
            q[i] = v;
        }
    }
    crate::model::couplings::apply(model, &mut q);
    q
}

/// Close the loops at the initial configuration, the actuators that `workspace.initial`
/// names held at their values; the closure-frame continuation of `kin::start` takes over
/// when the direct solve fails. When that fails with the actuators held, the loops are
/// closed freely first and the actuators then brought to their values by continuation.
pub fn assemble_initial(model: &Model, data: &mut Data) -> Assembly {
    let all = assemble_held(model, data, &crate::kin::assemble::held_actuators(model));
    let named = crate::kin::assemble::named_actuators(model);
    if all.converged || named.len() == model.actuated().len() {
        return all;
    }
    // Holding the actuators the file does not name at 0 does not close the loops: they
    // are left free (as the file's `initial` allows); `moved_actuators` tells.
    let some = assemble_held(model, data, &named);
    if some.converged {
        return some;
    }
    forward_kinematics(model, data, &all.q);
    all
}

/// Actuators that the initial assembly `q` left away from their nominal value (the
/// `workspace.initial` value, else 0) by more than the closure tolerance (angle, or
/// length for a slide): (joint, value).
pub fn moved_actuators(model: &Model, q: &DVector<f64>) -> Vec<(usize, f64)> {
    let t = &model.closure_tolerance;
    model
        .actuated()
        .into_iter()
        .filter_map(|j| {
            let joint = &model.tree.joints[j];
            let v = q[joint.q_index?];
            let line = if joint.kind.is_rotational() {
                t.angle
            } else {
                t.length
            };
            ((v - crate::kin::assemble::nominal(model, j)).abs() > line).then_some((j, v))
        })
        .collect()
}

/// [`assemble_initial`] with the actuators `held`.
fn assemble_held(model: &Model, data: &mut Data, held: &[Prescribed]) -> Assembly {
    let held = held.to_vec();
    let opts = AssemblyOptions::default();
    let q0 = initial_q(model);
    let direct = crate::kin::start::assemble_from(model, data, &q0, &held, &opts).assembly;
    if direct.converged || held.is_empty() {
        return direct;
    }
    let free = crate::kin::start::assemble_from(model, data, &q0, &[], &opts).assembly;
    if !free.converged {
        forward_kinematics(model, data, &direct.q);
        return direct;
    }
    let prev = current(model, data, &free.q, &held);
    let a = assemble_toward(model, data, &free.q, &prev, &held);
    forward_kinematics(model, data, &a.q);
    if a.converged {
        a
    } else {
        forward_kinematics(model, data, &direct.q);
        direct
    }
}

/// Solve toward `target` from `q0`, splitting the way into more and more
/// intermediate targets when the direct solve fails.
fn assemble_toward(
    model: &Model,
    data: &mut Data,
    q0: &DVector<f64>,
    from: &[Prescribed],
    target: &[Prescribed],
) -> Assembly {
    let opts = AssemblyOptions::default();
    let direct = assemble(model, data, q0, target, &opts);
    if direct.converged || from.len() != target.len() {
        return direct;
    }
    let lerp = |t: f64| -> Vec<Prescribed> {
        from.iter()
            .zip(target)
            .map(|(a, b)| match (*a, *b) {
                (Prescribed::Platform(c, x), Prescribed::Platform(_, y)) => {
                    Prescribed::Platform(c, x + t * (y - x))
                }
                (Prescribed::Joint(j, x), Prescribed::Joint(_, y)) => {
                    Prescribed::Joint(j, x + t * (y - x))
                }
                (_, b) => b,
            })
            .collect()
    };
    let mut last = direct;
    for pieces in [4usize, 16] {
        let mut q = q0.clone();
        let mut ok = true;
        for k in 1..=pieces {
            let step = assemble(model, data, &q, &lerp(k as f64 / pieces as f64), &opts);
            ok = step.converged;
            q = step.q.clone();
            last = step;
            if !ok {
                break;
            }
        }
        if ok {
            return last;
        }
    }
    last
}

/// The current values of the prescribed quantities at the pose `data` holds.
fn current(model: &Model, data: &Data, q: &DVector<f64>, like: &[Prescribed]) -> Vec<Prescribed> {
    like.iter()
        .map(|p| match *p {
            Prescribed::Joint(j, _) => {
                Prescribed::Joint(j, model.tree.joints[j].q_index.map_or(0.0, |i| q[i]))
            }
            Prescribed::Platform(c, _) => {
                let t = data.frame(model.platform.as_ref().expect("platform prescribed"));
                let idx = crate::model::PlatformCoord::ALL
                    .iter()
                    .position(|&x| x == c)
                    .expect("known");
                let v = if idx < 3 {
                    t.translation.vector[idx]
                } else {
                    crate::kin::assemble::rpy(&t.rotation)[idx - 3]
                };
                Prescribed::Platform(c, v)
            }
        })
        .collect()
}

/// Assemble every pose of the grid. Sequential and deterministic.
pub fn assemble_grid(model: &Model, grid: &Grid) -> Vec<Option<Assembly>> {
    let mut data = Data::new(model);
    let mut out: Vec<Option<Assembly>> = vec![None; grid.poses.len()];
    if grid.poses.is_empty() {
        return out;
    }
    let init = assemble_initial(model, &mut data);
    let probe = grid.prescribed(&grid.poses[0]);
    let here: Vec<f64> = current(model, &data, &init.q, &probe)
        .iter()
        .map(|p| match p {
            Prescribed::Joint(_, v) | Prescribed::Platform(_, v) => *v,
        })
        .collect();
    let start = grid.nearest(&here);
    for (i, from) in grid.bfs(start) {
        let target = grid.prescribed(&grid.poses[i]);
        let mut starts: Vec<usize> = from.into_iter().collect();
        starts.extend(
            grid.neighbours(&grid.poses[i])
                .into_iter()
                .filter(|&n| Some(n) != from),
        );
        let mut result = None;
        for n in starts
            .into_iter()
            .filter(|&n| out[n].as_ref().is_some_and(|a| a.converged))
            .take(2)
        {
            let q0 = out[n].as_ref().expect("converged neighbour").q.clone();
            forward_kinematics(model, &mut data, &q0);
            let prev = current(model, &data, &q0, &target);
            let a = assemble_toward(model, &mut data, &q0, &prev, &target);
            let ok = a.converged;
            result = Some(a);
            if ok {
                break;
            }
        }
        if !result.as_ref().is_some_and(|a| a.converged) && init.converged {
            forward_kinematics(model, &mut data, &init.q);
            let prev = current(model, &data, &init.q, &target);
            result = Some(assemble_toward(model, &mut data, &init.q, &prev, &target));
        }
        out[i] = result;
    }
    out
}

/// Assemble one pose given by its prescribed values: from the initial
/// configuration, by continuation when the direct solve fails.
pub fn assemble_at(model: &Model, data: &mut Data, target: &[Prescribed]) -> Assembly {
    let init = assemble_initial(model, data);
    if !init.converged {
        return init;
    }
    let mut target = target.to_vec();
    target.extend(super::grid::held_off_grid(model));
    let target = &target[..];
    forward_kinematics(model, data, &init.q);
    let prev = current(model, data, &init.q, target);
    let a = assemble_toward(model, data, &init.q, &prev, target);
    forward_kinematics(model, data, &a.q);
    a
}
