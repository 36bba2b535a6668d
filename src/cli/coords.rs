//! `--at x=-100mm,z=-500mm`: a pose given by the grid's coordinates, with units.

use anyhow::{bail, Context};

use paratol::kin::Prescribed;
use paratol::model::units::{parse_si, Kind};
use paratol::model::{GridAxis, Model, PlatformCoord};

/// Parse `--at` against the model's workspace axes (every axis must be given once).
pub fn parse_at(model: &Model, text: &str) -> anyhow::Result<(Vec<f64>, Vec<Prescribed>)> {
    let axes = &model.workspace.axes;
    if axes.is_empty() {
        bail!("--at {text}: the tolerance file prescribes no workspace coordinates; add `workspace: prescribe:` or `actuators:`");
    }
    let name_of = |a: &GridAxis| match a {
        GridAxis::Platform(c, _) => c.name().to_string(),
        GridAxis::Actuator(j, _) => model.tree.joints[*j].name.clone(),
    };
    let names: Vec<String> = axes.iter().map(name_of).collect();
    let mut values: Vec<Option<f64>> = vec![None; axes.len()];
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (key, value) = part
            .split_once('=')
            .with_context(|| format!("--at: `{part}` is not NAME=VALUE (e.g. x=-100mm)"))?;
        let key = key.trim();
        let Some(k) = names.iter().position(|n| n == key) else {
            let hint = paratol::error::suggestion(key, names.iter().map(String::as_str));
            bail!(
                "--at: `{key}` is not a workspace coordinate (expected one of {}){hint}",
                names.join(", ")
            );
        };
        let kind = match &axes[k] {
            GridAxis::Platform(c, _) if c.is_angle() => Kind::Angle,
            GridAxis::Platform(..) => Kind::Length,
            GridAxis::Actuator(j, _) if model.tree.joints[*j].kind.is_rotational() => Kind::Angle,
            GridAxis::Actuator(..) => Kind::Length,
        };
        let v = parse_si(value.trim(), kind).map_err(|e| anyhow::anyhow!("--at {key}: {e}"))?;
        // Lengths against the robot's size, as in the tolerance file (angles are bounded by parse_si).
        if kind == Kind::Length && v.abs() > model.length_limit() {
            bail!(
                "--at {key}: {v:e} m is beyond any sensible length for this robot (at most {:.3e} m)",
                model.length_limit()
            );
        }
        if values[k].replace(v).is_some() {
            bail!("--at: `{key}` is given twice");
        }
    }
    let missing: Vec<&str> = names
        .iter()
        .zip(&values)
        .filter(|(_, v)| v.is_none())
        .map(|(n, _)| n.as_str())
        .collect();
    if !missing.is_empty() {
        bail!(
            "--at {text}: missing {} (the workspace prescribes {})",
            missing.join(", "),
            names.join(", ")
        );
    }
    let coords: Vec<f64> = values.into_iter().map(|v| v.unwrap_or_default()).collect();
    let prescribed = axes
        .iter()
        .zip(&coords)
        .map(|(a, &v)| match a {
            GridAxis::Platform(c, _) => Prescribed::Platform(*c, v),
            GridAxis::Actuator(j, _) => Prescribed::Joint(*j, v),
        })
        .collect();
    let _ = PlatformCoord::X;
    Ok((coords, prescribed))
}
