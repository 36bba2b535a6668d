//! `contributors.svg` (and `.png`): one horizontal bar chart per source set, a row per tolerance group
//! and a bar per figure (orientation error, position error, assembly margin), the bar's
//! length the group's share of that worst-case figure in percent. Groups without
//! tolerances (stiffness only) are left out and counted in the panel title.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::contributors::{Contributions, Figure, FigureOutcome, GroupContribution};
use crate::error::{Error, Result};
use crate::report::plot::viridis;

const WIDTH: u32 = 960;
/// Height of one panel's title and legend band, and of one group's row (px).
const HEADER: u32 = 86;
const ROW: u32 = 54;
const AXIS: u32 = 56;
const FAMILY: &str = "sans-serif";

/// Writes the chart of `sets` to `stem.svg` and `stem.png` (e.g. `DIR/contributors`),
/// each atomically; returns both paths.
pub fn write_chart(stem: &Path, sets: &[Contributions]) -> Result<Vec<PathBuf>> {
    let rows = |s: &Contributions| s.groups.iter().filter(|g| g.has_tolerances).count().max(1);
    let heights: Vec<u32> = sets
        .iter()
        .map(|s| HEADER + AXIS + ROW * rows(s) as u32)
        .collect();
    let size = (WIDTH, heights.iter().sum::<u32>().max(HEADER));
    let (svg, png) = (with_suffix(stem, "svg"), with_suffix(stem, "png"));
    let fail = |path: &Path| {
        let path = path.to_path_buf();
        move |message: String| Error::Plot { path, message }
    };
    let text = crate::report::plot::svg_string(size, |root| draw(root, sets, &heights))
        .map_err(fail(&svg))?;
    let bytes = crate::report::plot::png_bytes(size, |root| draw(root, sets, &heights))
        .map_err(fail(&png))?;
    crate::report::write_atomic(&svg, text.as_bytes())?;
    crate::report::write_atomic(&png, &bytes)?;
    Ok(vec![svg, png])
}

fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut s = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// The panels stacked, one per source set.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    sets: &[Contributions],
    heights: &[u32],
) -> std::result::Result<(), String> {
    let mut rest = root.clone();
    for (set, h) in sets.iter().zip(heights) {
        let (top, below) = rest.split_vertically(*h);
        panel(&top, set).map_err(|e| e.to_string())?;
        rest = below;
    }
    if sets.is_empty() {
        rest.draw(&Text::new("no contributions", (20, 20), font(18)))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn font(size: u32) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

fn colour(f: Figure) -> RGBColor {
    match f {
        Figure::Orientation => viridis(0.15),
        Figure::Position => viridis(0.55),
        Figure::AssemblyMargin => viridis(0.85),
    }
}

/// The legend text of a figure: its label and value, or why it has no bars.
fn legend(set: &Contributions, f: Figure) -> String {
    let fig = set.figure(f);
    let what = match f {
        Figure::Orientation => "orientation error",
        Figure::Position => "position error",
        Figure::AssemblyMargin => "assembly margin t*",
    };
    let value = match (f, fig.value) {
        (_, None) => String::new(),
        (Figure::Orientation, Some(v)) => format!(" {:.4} mrad", v * 1e3),
        (Figure::Position, Some(v)) if v.abs() >= 1e-3 => format!(" {:.4} mm", v * 1e3),
        (Figure::Position, Some(v)) => format!(" {:.4} µm", v * 1e6),
        (Figure::AssemblyMargin, Some(v)) => format!(" {v:.4}"),
    };
    let why = match &fig.outcome {
        FigureOutcome::Computed => "",
        FigureOutcome::Zero => " (zero)",
        FigureOutcome::NoPose => " (no pose)",
        FigureOutcome::NotCertified(_) => " (not certified)",
        FigureOutcome::Infinite => " (infinite)",
        FigureOutcome::Failed(_) => " (failed)",
    };
    format!("{what}{value}{why}")
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    set: &Contributions,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let groups: Vec<&GroupContribution> = set.groups.iter().filter(|g| g.has_tolerances).collect();
    let left_out = set.groups.len() - groups.len();
    let (head, body) = area.split_vertically(HEADER);
    let mut title = format!(
        "Share of each tolerance group in the worst case, sources: {}",
        set.sources
    );
    if left_out > 0 {
        title.push_str(&format!(" ({left_out} stiffness-only group(s) left out)"));
    }
    head.draw(&Text::new(title, (16, 12), (FAMILY, 20).into_font()))?;
    let mut x = 16;
    for f in Figure::ALL {
        head.draw(&Rectangle::new([(x, 48), (x + 18, 66)], colour(f).filled()))?;
        let label = legend(set, f);
        head.draw(&Text::new(
            label.clone(),
            (x + 24, 50),
            (FAMILY, 16).into_font(),
        ))?;
        x += 40 + head.estimate_text_size(&label, &font(16))?.0 as i32;
    }
    let shares: Vec<f64> = groups
        .iter()
        .flat_map(|g| Figure::ALL.map(|f| g.of(f).map_or(0.0, |c| 100.0 * c.share)))
        .filter(|v| v.is_finite())
        .collect();
    let lo = shares.iter().copied().fold(0.0f64, f64::min);
    let hi = shares.iter().copied().fold(0.0f64, f64::max).max(1.0);
    let pad = 0.12 * (hi - lo);
    let n = groups.len().max(1) as f64;
    let name_room = groups
        .iter()
        .map(|g| body.estimate_text_size(&g.group, &font(16)).map(|s| s.0))
        .collect::<std::result::Result<Vec<u32>, _>>()?
        .into_iter()
        .max()
        .unwrap_or(40)
        + 24;
    let mut chart = ChartBuilder::on(&body)
        .margin_right(24)
        .x_label_area_size(AXIS)
        .y_label_area_size(name_room.min(WIDTH / 2))
        .build_cartesian_2d((lo - pad)..(hi + pad), 0.0..n)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .disable_y_axis()
        .light_line_style(WHITE)
        .x_desc("share of the worst-case figure [%]")
        .label_style((FAMILY, 15).into_font())
        .axis_desc_style((FAMILY, 16).into_font())
        .draw()?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(0.0, 0.0), (0.0, n)],
        BLACK.stroke_width(1),
    )))?;
    // Chart coordinates to pixels of `body` (backend_coord is in the picture's pixels).
    let base = body.get_base_pixel();
    let at = |p: &(f64, f64)| {
        let (x, y) = chart.backend_coord(p);
        (x - base.0, y - base.1)
    };
    for (i, g) in groups.iter().enumerate() {
        // First group on top.
        let row = n - 1.0 - i as f64;
        for (k, f) in Figure::ALL.into_iter().enumerate() {
            // A figure that is zero or not computed has no bars (its legend says why).
            let computed = set.figure(f).outcome == FigureOutcome::Computed;
            let Some(c) = g.of(f).filter(|c| computed && c.share.is_finite()) else {
                continue;
            };
            // Top to bottom in the legend's order.
            let y0 = row + 0.12 + 0.26 * (2 - k) as f64;
            let v = 100.0 * c.share;
            chart.plotting_area().draw(&Rectangle::new(
                [(0.0, y0), (v, y0 + 0.22)],
                colour(f).filled(),
            ))?;
            let (anchor, dx) = if v >= 0.0 {
                (HPos::Left, 4)
            } else {
                (HPos::Right, -4)
            };
            let (px, py) = at(&(v, y0 + 0.11));
            body.draw(&Text::new(
                format!("{v:.1} %"),
                (px + dx, py),
                font(12).pos(Pos::new(anchor, VPos::Center)),
            ))?;
        }
        let (px, py) = at(&(lo - pad, row + 0.5));
        body.draw(&Text::new(
            g.group.clone(),
            (px - 10, py),
            font(16).pos(Pos::new(HPos::Right, VPos::Center)),
        ))?;
    }
    Ok(())
}
