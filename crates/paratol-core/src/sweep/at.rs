//! One pose given by the workspace grid's coordinates (`x=-100mm,z=-500mm`, as
//! `analyze --at` takes it), and its analysis as a one-row sweep result (the row
//! results.csv would hold for that pose).

use crate::error::{Error, Result};
use crate::kin::Prescribed;
use crate::model::units::{parse_si, Kind};
use crate::model::{GridAxis, Model};

/// The workspace axes' names, in grid order (platform coordinates or actuated joints).
pub fn axis_names(model: &Model) -> Vec<String> {
    let name_of = |a: &GridAxis| match a {
        GridAxis::Platform(c, _) => c.name().to_string(),
        GridAxis::Actuator(j, _) => model.tree.joints[*j].name.clone(),
    };
    model.workspace.axes.iter().map(name_of).collect()
}

/// Whether workspace axis `k` is an angle (rad) or a length (m).
pub fn axis_kind(model: &Model, k: usize) -> Kind {
    match &model.workspace.axes[k] {
        GridAxis::Platform(c, _) if c.is_angle() => Kind::Angle,
        GridAxis::Platform(..) => Kind::Length,
        GridAxis::Actuator(j, _) if model.tree.joints[*j].kind.is_rotational() => Kind::Angle,
        GridAxis::Actuator(..) => Kind::Length,
    }
}

/// Parse `x=-100mm,z=-500mm` against the model's workspace axes (every axis given once,
/// each value with its unit): the coordinates in grid order (SI) and the prescription.
pub fn parse_at(model: &Model, text: &str) -> Result<(Vec<f64>, Vec<Prescribed>)> {
    let names = axis_names(model);
    if names.is_empty() {
        return Err(usage(format!("--at {text}: the tolerance file prescribes no workspace coordinates; add `workspace: prescribe:` or `actuators:`")));
    }
    let mut values: Vec<Option<f64>> = vec![None; names.len()];
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (key, value) = part
            .split_once('=')
            .ok_or_else(|| usage(format!("--at: `{part}` is not NAME=VALUE (e.g. x=-100mm)")))?;
        let key = key.trim();
        let Some(k) = names.iter().position(|n| n == key) else {
            let hint = crate::error::suggestion(key, names.iter().map(String::as_str));
            return Err(usage(format!(
                "--at: `{key}` is not a workspace coordinate (expected one of {}){hint}",
                names.join(", ")
            )));
        };
        let v = parse_si(value.trim(), axis_kind(model, k))
            .map_err(|e| usage(format!("--at {key}: {e}")))?;
        check_value(model, k, key, v)?;
        if values[k].is_some() {
            return Err(usage(format!("--at: `{key}` is given twice")));
        }
        values[k] = Some(v);
    }
    let missing: Vec<&str> = names
        .iter()
        .zip(&values)
        .filter(|(_, v)| v.is_none())
        .map(|(n, _)| n.as_str())
        .collect();
    if !missing.is_empty() {
        return Err(usage(format!(
            "--at {text}: missing {} (the workspace prescribes {})",
            missing.join(", "),
            names.join(", ")
        )));
    }
    let coords: Vec<f64> = values.into_iter().map(|v| v.unwrap_or_default()).collect();
    Ok((coords.clone(), prescribed(model, &coords)?))
}

/// The prescription of grid coordinates `coords` (SI, grid order), each value checked
/// as [`parse_at`] checks it.
pub fn prescribed(model: &Model, coords: &[f64]) -> Result<Vec<Prescribed>> {
    let names = axis_names(model);
    if coords.len() != names.len() {
        return Err(usage(format!(
            "{} coordinates given, the workspace prescribes {} ({})",
            coords.len(),
            names.len(),
            names.join(", ")
        )));
    }
    let axes = &model.workspace.axes;
    let mut out = Vec::with_capacity(axes.len());
    for (k, (a, &v)) in axes.iter().zip(coords).enumerate() {
        check_value(model, k, &names[k], v)?;
        out.push(match a {
            GridAxis::Platform(c, _) => Prescribed::Platform(*c, v),
            GridAxis::Actuator(j, _) => Prescribed::Joint(*j, v),
        });
    }
    Ok(out)
}

/// A finite value; a length within the robot's size, as the tolerance file's lengths are
/// (angles are bounded by [`parse_si`]).
fn check_value(model: &Model, k: usize, key: &str, v: f64) -> Result<()> {
    if !v.is_finite() {
        return Err(usage(format!("--at {key}: {v} is not a finite number")));
    }
    if axis_kind(model, k) == Kind::Length && v.abs() > model.length_limit() {
        return Err(usage(format!(
            "--at {key}: {v:e} m is beyond any sensible length for this robot (at most {:.3e} m)",
            model.length_limit()
        )));
    }
    Ok(())
}

fn usage(message: String) -> Error {
    Error::Usage(message)
}
