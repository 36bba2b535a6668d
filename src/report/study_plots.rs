//! The pictures of a study: the paper's Fig. 5 panels over a two-axis grid (`analyze`
//! and each design folder of `batch` draw them with this).

use std::path::{Path, PathBuf};

use super::plot::{write_figure, write_panel, Panel};
use crate::model::{GridAxis, Model};
use crate::problem::SourceSet;
use crate::sweep::{PoseAnalysis, SweepResult};

/// What [`write_study`] drew: the files, or why none.
#[derive(Debug, Clone, Default)]
pub struct Pictures {
    pub written: Vec<PathBuf>,
    /// Set when nothing was drawn, saying why.
    pub note: Option<&'static str>,
}

fn axis_values(model: &Model, a: &GridAxis) -> (Vec<f64>, String, f64) {
    match a {
        GridAxis::Platform(c, v) if c.is_angle() => (
            v.iter().map(|x| x.to_degrees()).collect(),
            format!("{} [deg]", c.name()),
            1.0,
        ),
        GridAxis::Platform(c, v) => (
            v.iter().map(|x| x * 1e3).collect(),
            format!("{} [mm]", c.name()),
            1.0,
        ),
        GridAxis::Actuator(j, v) => {
            let joint = &model.tree.joints[*j];
            if joint.kind.is_rotational() {
                (
                    v.iter().map(|x| x.to_degrees()).collect(),
                    format!("{} [deg]", joint.name),
                    1.0,
                )
            } else {
                (
                    v.iter().map(|x| x * 1e3).collect(),
                    format!("{} [mm]", joint.name),
                    1.0,
                )
            }
        }
    }
}

struct Field<'a> {
    title: String,
    label: &'a str,
    factor: f64,
    log: bool,
    contour: Option<f64>,
    get: fn(&PoseAnalysis) -> f64,
    /// An error-bound field (orientation, or position when `position`).
    error_part: bool,
    position: bool,
}

/// Write the panels of the studies (one figure + one file per panel). Only for
/// grids with exactly two axes of more than one value; otherwise nothing, with a note.
/// `between` runs after each panel (a front end stops there on a signal).
pub fn write_study<E: From<crate::Error>>(
    model: &Model,
    studies: &[(SourceSet, SweepResult)],
    out: &Path,
    stem: &str,
    between: &mut dyn FnMut() -> Result<(), E>,
) -> Result<Pictures, E> {
    let axes: Vec<&GridAxis> = model.workspace.axes.iter().collect();
    let long: Vec<usize> = (0..axes.len())
        .filter(|&k| match axes[k] {
            GridAxis::Platform(_, v) | GridAxis::Actuator(_, v) => v.len() > 1,
        })
        .collect();
    if long.len() != 2 || axes.len() != 2 {
        return Ok(Pictures {
            written: Vec::new(),
            note: Some("pictures need a grid over exactly two coordinates; none drawn"),
        });
    }
    let (xs, x_label, _) = axis_values(model, axes[0]);
    let (ys, y_label, _) = axis_values(model, axes[1]);
    let mut panels = Vec::new();
    for (set, result) in studies {
        let tag = if *set == SourceSet::All {
            "all sources"
        } else {
            "clearances only"
        };
        let mut fields = Vec::new();
        if *set == SourceSet::All {
            fields.push(Field {
                title: "Assembly margin t*".into(),
                label: "t* [-] (≤ 1 assembles)",
                factor: 1.0,
                log: false,
                contour: Some(1.0),
                get: |a| a.assembly_margin,
                error_part: false,
                position: false,
            });
            fields.push(Field {
                title: "Minimum assembly energy".into(),
                label: "E* [J]",
                factor: 1.0,
                log: true,
                contour: None,
                get: |a| a.energy,
                error_part: false,
                position: false,
            });
        }
        fields.push(Field {
            title: format!("Max orientation error UB ({tag})"),
            label: "UB [µrad]",
            factor: 1e6,
            log: false,
            contour: None,
            get: |a| a.orientation.ub,
            error_part: true,
            position: false,
        });
        fields.push(Field {
            title: format!("Max position error UB ({tag})"),
            label: "UB [µm]",
            factor: 1e6,
            log: false,
            contour: None,
            get: |a| a.position.ub,
            error_part: true,
            position: true,
        });
        for f in fields {
            let values = result
                .records
                .iter()
                .map(|r| r.analysis.as_ref().map(|a| (f.get)(a) * f.factor))
                .collect();
            // Error maps mark the poses whose bound did not reach the gap; the assembly and
            // energy maps mark the poses that do not assemble with rigid links.
            let (marked, marked_label) = if f.error_part {
                let uncertified = |a: &PoseAnalysis| {
                    ![&a.orientation, &a.position][usize::from(f.position)]
                        .status
                        .is_certified()
                };
                (
                    result
                        .records
                        .iter()
                        .map(|r| r.analysis.as_ref().is_some_and(uncertified))
                        .collect(),
                    "bound not certified",
                )
            } else {
                (
                    result
                        .records
                        .iter()
                        .map(|r| r.analysis.as_ref().is_some_and(|a| !a.assembles))
                        .collect(),
                    "does not assemble",
                )
            };
            panels.push(Panel {
                title: f.title,
                colour_label: f.label.to_string(),
                x_label: x_label.clone(),
                y_label: y_label.clone(),
                xs: xs.clone(),
                ys: ys.clone(),
                values,
                marked,
                marked_label: marked_label.to_string(),
                log_scale: f.log,
                contour: f.contour,
                infinite_colour: true,
            });
        }
    }
    let panels_dir = out.join("panels");
    std::fs::create_dir_all(&panels_dir).map_err(|reason| crate::Error::Write {
        path: panels_dir.clone(),
        reason,
    })?;
    let mut written = Vec::new();
    let names = [
        "assembly_margin",
        "energy",
        "orientation_all",
        "position_all",
        "orientation_clearances",
        "position_clearances",
    ];
    let only_clearances = studies.len() == 1 && studies[0].0 == SourceSet::Clearances;
    for (k, p) in panels.iter().enumerate() {
        let name = if only_clearances {
            names[k + 4]
        } else {
            names[k]
        };
        written.extend(write_panel(p, &panels_dir.join(name))?);
        between()?;
    }
    written.extend(write_figure(
        &panels,
        2,
        &format!("{stem}: tolerance study"),
        &out.join(format!("{stem}_fig5")),
    )?);
    for (_, result) in studies {
        let axes = [(&xs[..], x_label.as_str()), (&ys[..], y_label.as_str())];
        written.extend(super::worst_plots::write_worst(result, axes, out, stem)?);
    }
    Ok(Pictures {
        written,
        note: None,
    })
}
