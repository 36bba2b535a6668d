//! The pictures of a population: Fig. 5-style maps of the assembly fraction, of the 99 %
//! quantile of t* and of the 99 % quantile of the position-error bound, and the yield
//! curve (yield against the scale of the geometric tolerances, with its 95 % band).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::plot::{viridis, write_panel, Panel};
use crate::error::{Error, Result};
use crate::model::{GridAxis, Model};
use crate::population::curve::CurvePoint;
use crate::population::stats::Quantile;
use crate::population::summary::PoseStats;

/// Grid axes in picture units (mm, deg) and their labels; None unless the grid has
/// exactly two axes of more than one value.
fn axes(model: &Model) -> Option<[(Vec<f64>, String); 2]> {
    let axes = &model.workspace.axes;
    if axes.len() != 2 {
        return None;
    }
    let one = |a: &GridAxis| -> (Vec<f64>, String) {
        let (name, values, angle) = match a {
            GridAxis::Platform(c, v) => (c.name().to_string(), v, c.is_angle()),
            GridAxis::Actuator(j, v) => {
                let joint = &model.tree.joints[*j];
                (joint.name.clone(), v, joint.kind.is_rotational())
            }
        };
        if angle {
            (
                values.iter().map(|x| x.to_degrees()).collect(),
                format!("{name} [deg]"),
            )
        } else {
            (
                values.iter().map(|x| x * 1e3).collect(),
                format!("{name} [mm]"),
            )
        }
    };
    let (x, y) = (one(&axes[0]), one(&axes[1]));
    (x.0.len() > 1 && y.0.len() > 1).then_some([x, y])
}

/// The 99 % quantile's value of a per-pose list (None when unknown or absent).
fn q99(q: &[Quantile]) -> Option<f64> {
    q.iter()
        .find(|q| (q.level - 0.99).abs() < 1e-12)
        .map(|q| q.value)
        .filter(|v| !v.is_nan())
}

/// Write the maps into `dir/panels/`; empty (with no error) for grids that are not two
/// dimensional.
pub fn write_maps(model: &Model, stats: &[Option<PoseStats>], dir: &Path) -> Result<Vec<PathBuf>> {
    let Some([(xs, x_label), (ys, y_label)]) = axes(model) else {
        return Ok(Vec::new());
    };
    let panels_dir = dir.join("panels");
    std::fs::create_dir_all(&panels_dir).map_err(|reason| Error::Write {
        path: panels_dir.clone(),
        reason,
    })?;
    let panel = |title: &str, label: &str, values: Vec<Option<f64>>, contour, log| Panel {
        title: title.into(),
        colour_label: label.into(),
        x_label: x_label.clone(),
        y_label: y_label.clone(),
        xs: xs.clone(),
        ys: ys.clone(),
        values,
        marked: Vec::new(),
        marked_label: String::new(),
        log_scale: log,
        contour,
        infinite_colour: true,
    };
    let fraction = stats
        .iter()
        .map(|s| s.as_ref().and_then(|s| s.assembles.map(|f| f.value)))
        .collect();
    let t99 = stats
        .iter()
        .map(|s| s.as_ref().and_then(|s| q99(&s.margin)))
        .collect();
    let mut panels = vec![
        (
            "population_assemble_fraction",
            panel(
                "Fraction of robots that assemble",
                "fraction [-]",
                fraction,
                Some(0.99),
                false,
            ),
        ),
        (
            "population_t_star_q99",
            panel(
                "t* of 99 % of the robots",
                "t* q99 [-] (≤ 1 assembles)",
                t99,
                Some(1.0),
                false,
            ),
        ),
    ];
    if stats.iter().flatten().any(|s| !s.position_ub.is_empty()) {
        let p99 = stats
            .iter()
            .map(|s| {
                s.as_ref()
                    .and_then(|s| q99(&s.position_ub))
                    .map(|v| v * 1e6)
            })
            .collect();
        panels.push((
            "population_position_q99",
            panel(
                "Max position error UB of 99 % of the robots",
                "UB q99 [µm]",
                p99,
                None,
                false,
            ),
        ));
    }
    let mut written = Vec::new();
    for (name, p) in &panels {
        written.extend(write_panel(p, &panels_dir.join(name))?);
    }
    Ok(written)
}

const CURVE_SIZE: (u32, u32) = (800, 600);

/// Write the yield curve to `stem.svg` and `stem.png`.
pub fn write_curve(curve: &[CurvePoint], stem: &Path) -> Result<Vec<PathBuf>> {
    let with = |ext: &str| {
        let mut s = stem.as_os_str().to_owned();
        s.push(ext);
        PathBuf::from(s)
    };
    let (svg, png) = (with(".svg"), with(".png"));
    let fail = |path: &Path| {
        let path = path.to_path_buf();
        move |message: String| Error::Plot { path, message }
    };
    let text =
        super::plot::svg_string(CURVE_SIZE, |root| draw_curve(root, curve)).map_err(fail(&svg))?;
    let bytes =
        super::plot::png_bytes(CURVE_SIZE, |root| draw_curve(root, curve)).map_err(fail(&png))?;
    super::write_atomic(&svg, text.as_bytes())?;
    super::write_atomic(&png, &bytes)?;
    Ok(vec![svg, png])
}

/// The curve as steps over log10 of the scale, the Wilson band around it, s = 1 marked.
fn draw_curve<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    curve: &[CurvePoint],
) -> std::result::Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let pts: Vec<&CurvePoint> = curve.iter().filter(|p| p.scale > 0.0).collect();
    let (lo, hi) = match (pts.first(), pts.last()) {
        (Some(a), Some(b)) => (a.scale.log10() - 0.1, b.scale.log10() + 0.1),
        _ => (-1.0, 1.0),
    };
    let mut chart = ChartBuilder::on(root)
        .caption(
            "Yield against the scale of the geometric tolerances",
            ("sans-serif", 24),
        )
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(lo..hi, 0.0..1.02)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("log10 of the scale s of every geometric bound (0 = the file's)")
        .y_desc("robots that assemble everywhere")
        .draw()
        .map_err(e)?;
    let step = |f: fn(&CurvePoint) -> f64| -> Vec<(f64, f64)> {
        let mut v = Vec::new();
        for w in pts.windows(2) {
            v.push((w[0].scale.log10(), f(w[0])));
            v.push((w[1].scale.log10(), f(w[0])));
        }
        if let Some(last) = pts.last() {
            v.push((last.scale.log10(), f(last)));
            v.push((hi, f(last)));
        }
        v
    };
    let band = viridis(0.8).mix(0.35);
    for f in [|p: &CurvePoint| p.yield_.lo, |p: &CurvePoint| p.yield_.hi] {
        chart
            .draw_series(std::iter::once(PathElement::new(
                step(f),
                band.stroke_width(2),
            )))
            .map_err(e)?;
    }
    chart
        .draw_series(std::iter::once(PathElement::new(
            step(|p| p.yield_.value),
            viridis(0.2).stroke_width(3),
        )))
        .map_err(e)?
        .label("yield (95 % Wilson band)");
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 0.0), (0.0, 1.02)],
            BLACK.stroke_width(1),
        )))
        .map_err(e)?
        .label("s = 1");
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(e)?;
    Ok(())
}
