//! The worst-case maps (mode `worst`): t*_max over the geometric-error box in the style
//! of the paper's Fig. 5, with the worst-case orientation and position errors.

use std::path::{Path, PathBuf};

use super::plot::{write_figure, write_panel, Panel};
use crate::analysis::worst::{EveryRobot, WorstPose};
use crate::sweep::SweepResult;

struct Field {
    title: &'static str,
    label: &'static str,
    name: &'static str,
    factor: f64,
    contour: Option<f64>,
    get: fn(&WorstPose) -> f64,
}

const FIELDS: [Field; 3] = [
    Field {
        title: "Worst-case assembly margin t*_max (UB)",
        label: "t*_max [-] (≤ 1: every robot assembles)",
        name: "worst_assembly_margin",
        factor: 1.0,
        contour: Some(1.0),
        get: |w| w.margin.ub,
    },
    Field {
        title: "Worst-case max orientation error UB",
        label: "UB [µrad]",
        name: "worst_orientation",
        factor: 1e6,
        contour: None,
        get: |w| w.orientation.ub,
    },
    Field {
        title: "Worst-case max position error UB",
        label: "UB [µm]",
        name: "worst_position",
        factor: 1e6,
        contour: None,
        get: |w| w.position.ub,
    },
];

/// The pose's worst case, if it has one.
fn worst(r: &crate::sweep::PoseRecord) -> Option<&WorstPose> {
    r.analysis.as_ref().and_then(|a| a.worst.as_deref())
}

/// Writes the three worst-case panels into `panels/` and the figure
/// `{stem}_worst_margin`; nothing when the sweep has no worst case. The poses where some
/// robot must be forced or the bounds do not decide are marked.
pub fn write_worst(
    result: &SweepResult,
    axes: [(&[f64], &str); 2],
    out: &Path,
    stem: &str,
) -> crate::Result<Vec<PathBuf>> {
    if !super::results_worst::present(result) {
        return Ok(Vec::new());
    }
    let marked: Vec<bool> = result
        .records
        .iter()
        .map(|r| worst(r).is_some_and(|w| w.margin.every_robot() != EveryRobot::Yes))
        .collect();
    let mut panels = Vec::new();
    let mut written = Vec::new();
    for f in &FIELDS {
        let values = result
            .records
            .iter()
            .map(|r| worst(r).map(|w| (f.get)(w) * f.factor))
            .collect();
        let panel = Panel {
            title: f.title.to_string(),
            colour_label: f.label.to_string(),
            x_label: axes[0].1.to_string(),
            y_label: axes[1].1.to_string(),
            xs: axes[0].0.to_vec(),
            ys: axes[1].0.to_vec(),
            values,
            marked: marked.clone(),
            marked_label: "some robot must be forced (or undecided)".into(),
            log_scale: false,
            contour: f.contour,
            infinite_colour: true,
        };
        written.extend(write_panel(&panel, &out.join("panels").join(f.name))?);
        panels.push(panel);
    }
    written.extend(write_figure(
        &panels,
        3,
        &format!("{stem}: worst case over the geometric-error box"),
        &out.join(format!("{stem}_worst_margin")),
    )?);
    Ok(written)
}
