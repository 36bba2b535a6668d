//! `workspace:`, `branch_and_bound:` and `requirements:`. Grid axes keep the
//! file order: the first key is the outermost axis.

use crate::error::Result;
use crate::model::load::Ctx;
use crate::model::sidecar::{CoordKey, GapsSpec, GridSpec, RequirementsSpec, WorkspaceSpec};
use crate::model::units::{Kind, Quantity};
use crate::model::{Gaps, GridAxis, JointRole, PlatformCoord, Requirements, Workspace};

/// More grid values than this on one axis is a mistake (a step in the wrong unit).
const MAX_AXIS_VALUES: f64 = 1e6;

pub(super) fn workspace(
    cx: &Ctx,
    spec: Option<&WorkspaceSpec>,
    roles: &[JointRole],
    warnings: &mut Vec<String>,
) -> Result<Workspace> {
    let Some(spec) = spec else {
        return Ok(Workspace::default());
    };
    let tree = cx.tree;
    let mut axes = Vec::new();
    match (&spec.prescribe, &spec.actuators) {
        (Some(_), Some(_)) => {
            return Err(cx.err(
                &["workspace", "actuators"],
                "workspace: give either `prescribe` (platform coordinates) or `actuators` \
                 (a joint-space grid), not both",
            ))
        }
        (Some(p), None) => {
            for (key, g) in &p.0 {
                let coord = coord(*key);
                let kind = if coord.is_angle() {
                    Kind::Angle
                } else {
                    Kind::Length
                };
                let keys = ["workspace", "prescribe", coord.name()];
                axes.push(GridAxis::Platform(coord, grid(cx, &keys, g, kind)?));
            }
        }
        (None, Some(a)) => {
            for (name, g) in &a.0 {
                let keys = ["workspace", "actuators", name.as_str()];
                let j = joint(cx, &keys, name)?;
                if roles[j] != JointRole::Actuated {
                    return Err(cx.err(
                        &keys,
                        format!("workspace.actuators: joint `{name}` is not actuated; list it in `actuated`"),
                    ));
                }
                axes.push(GridAxis::Actuator(
                    j,
                    grid(cx, &keys, g, joint_kind(cx, j))?,
                ));
            }
            for j in (0..roles.len()).filter(|&j| roles[j] == JointRole::Actuated) {
                let name = &tree.joints[j].name;
                if !a.0.iter().any(|(n, _)| n == name)
                    && !spec.initial.0.iter().any(|(n, _)| n == name)
                {
                    warnings.push(format!(
                        "actuated joint `{name}` is neither in workspace.actuators nor in \
                         workspace.initial: it is held at 0 at every pose"
                    ));
                }
            }
        }
        (None, None) => {}
    }
    // The product of the axes, checked before anything of that size is allocated.
    let block = if spec.actuators.is_some() {
        "actuators"
    } else {
        "prescribe"
    };
    crate::model::grid_size::pose_count(&axes)
        .map_err(|e| cx.err(&["workspace", block], format!("workspace.{block}: {e}")))?;
    let mut initial = Vec::new();
    for (name, q) in &spec.initial.0 {
        let keys = ["workspace", "initial", name.as_str()];
        let j = joint(cx, &keys, name)?;
        let v = value(cx, &keys, q, joint_kind(cx, j))?;
        if let Some((lo, hi)) = tree.joints[j].limits {
            if !(lo..=hi).contains(&v) {
                warnings.push(format!(
                    "workspace.initial: `{name}` = {v} {u} is outside its URDF limits [{lo}, {hi}] {u}",
                    u = tree.joints[j].kind.unit()
                ));
            }
        }
        initial.push((j, v));
    }
    Ok(Workspace { axes, initial })
}

fn coord(k: CoordKey) -> PlatformCoord {
    match k {
        CoordKey::X => PlatformCoord::X,
        CoordKey::Y => PlatformCoord::Y,
        CoordKey::Z => PlatformCoord::Z,
        CoordKey::Roll => PlatformCoord::Roll,
        CoordKey::Pitch => PlatformCoord::Pitch,
        CoordKey::Yaw => PlatformCoord::Yaw,
    }
}

/// A moving joint by name.
fn joint(cx: &Ctx, keys: &[&str], name: &str) -> Result<usize> {
    let tree = cx.tree;
    match tree.joint_index(name) {
        Some(j) if tree.joints[j].kind.is_moving() => Ok(j),
        Some(_) => Err(cx.err(
            keys,
            format!("workspace: joint `{name}` is fixed; it has no value"),
        )),
        None => Err(cx.err(
            keys,
            format!(
                "workspace: no joint named `{name}`{}",
                tree.suggest_joint(name)
            ),
        )),
    }
}

/// Angle for revolute and continuous joints, length for prismatic ones.
fn joint_kind(cx: &Ctx, j: usize) -> Kind {
    if cx.tree.joints[j].kind.is_rotational() {
        Kind::Angle
    } else {
        Kind::Length
    }
}

fn value(cx: &Ctx, keys: &[&str], q: &Quantity, kind: Kind) -> Result<f64> {
    q.si(kind).map_err(|m| {
        let mut at: Vec<&str> = keys.to_vec();
        at.push(&q.text);
        cx.err(&at, format!("{}: {m}", keys.join(".")))
    })
}

/// The values of one axis: a single value, or from, from + step, … up to `to`
/// (included when within 1e-9 step).
fn grid(cx: &Ctx, keys: &[&str], g: &GridSpec, kind: Kind) -> Result<Vec<f64>> {
    let (from, to, step) = match g {
        GridSpec::Value(q) => return Ok(vec![value(cx, keys, q, kind)?]),
        GridSpec::Range { from, to, step } => (
            value(cx, keys, from, kind)?,
            value(cx, keys, to, kind)?,
            value(cx, keys, step, kind)?,
        ),
    };
    let what = keys.join(".");
    if step <= 0.0 {
        return Err(cx.err(keys, format!("{what}: step must be > 0, found {step}")));
    }
    if from > to {
        return Err(cx.err(
            keys,
            format!("{what}: `from` ({from}) is above `to` ({to})"),
        ));
    }
    let count = ((to - from) / step + 1e-9).floor() + 1.0;
    if count > MAX_AXIS_VALUES {
        return Err(cx.err(
            keys,
            format!("{what}: {count} grid values on one axis; is the step in the right unit?"),
        ));
    }
    let mut values: Vec<f64> = (0..count as usize)
        .map(|k| on_grid(from, step, k))
        .collect();
    if let Some(last) = values.last_mut() {
        if (*last - to).abs() <= 1e-9 * step {
            *last = on_grid(to, step, 0);
        }
    }
    Ok(values)
}

/// `from + k·step`, rounded to the decimals that `from` and `step` are written with
/// (as SI values), so that −0.4 + 16 · 0.04 is 0.24 and not 0.24000000000000002.
/// "Written with d decimals" tolerates the noise of the unit conversion
/// (−62.036 mm is −0.062036000000000004 m): 1e-9 step. Values that need more than
/// 15 decimals are left as computed.
fn on_grid(from: f64, step: f64, k: usize) -> f64 {
    let v = from + k as f64 * step;
    let tol = 1e-9 * step;
    let decimals = |x: f64| {
        (0..=15).find(|&d| {
            let s = 10f64.powi(d);
            ((x * s).round() / s - x).abs() <= tol
        })
    };
    let (Some(a), Some(b)) = (decimals(from), decimals(step)) else {
        return v;
    };
    let scale = 10f64.powi(a.max(b));
    let r = (v * scale).round() / scale;
    if (r - v).abs() <= tol {
        r
    } else {
        v
    }
}

pub(super) fn gaps(spec: Option<&GapsSpec>) -> Gaps {
    let d = Gaps::default();
    let s = spec.copied().unwrap_or_default();
    Gaps {
        orientation: s.orientation_gap.unwrap_or(d.orientation),
        position: s.position_gap.unwrap_or(d.position),
    }
}

use crate::model::sidecar::specs::AssembleSpec;

pub(super) fn requirements(spec: Option<&RequirementsSpec>) -> Requirements {
    let s = spec.cloned().unwrap_or_default();
    let limit = |l: Option<crate::model::sidecar::limits::LimitSpec>| l.map(|l| l.limit);
    let level = |l: Option<crate::model::sidecar::limits::LimitSpec>| l.and_then(|l| l.quantile);
    Requirements {
        assemble_fraction: match s.assemble {
            Some(AssembleSpec::Fraction(f)) => Some(f),
            _ => None,
        },
        every_robot: s.assemble == Some(AssembleSpec::EveryRobot),
        max_position_error: limit(s.max_position_error),
        max_orientation_error: limit(s.max_orientation_error),
        max_energy: limit(s.max_energy),
        quantiles: crate::model::LimitQuantiles {
            position: level(s.max_position_error),
            orientation: level(s.max_orientation_error),
            energy: level(s.max_energy),
        },
        yield_fraction: s.yield_fraction,
    }
}
