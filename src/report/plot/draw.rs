//! Drawing one panel (title, heat map, colour bar, legend) into a drawing area
//! of any plotters backend, and a grid of panels under a common title.

use super::colour::{self, Scale, INFINITE, UNREACHABLE};
use super::contour::iso_segments;
use super::legend::{colour_bar, fitted, legend_row};
use super::Panel;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A plotters drawing failure, generic over the backend.
pub type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Font family registered with the embedded DejaVu Sans (and named in SVG text).
pub const FAMILY: &str = "sans-serif";

/// Pixel sizes of one panel, scaled from a 800 × 600 reference.
pub struct Sizes {
    pub title: f64,
    pub label: f64,
    pub tick: f64,
    pub pad: i32,
}

impl Sizes {
    fn for_area(w: u32, h: u32) -> Sizes {
        let s = (f64::from(w) / 800.0)
            .min(f64::from(h) / 600.0)
            .clamp(0.5, 3.0);
        Sizes {
            title: 24.0 * s,
            label: 18.0 * s,
            tick: 15.0 * s,
            pad: (10.0 * s).round() as i32,
        }
    }
}

/// Black DejaVu Sans text of `size` pixels (plotters' size: about 1.24 em).
pub fn font(size: f64) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

/// Grid lines halfway between the points, extended by half a spacing at the ends.
pub fn cell_edges(a: &[f64]) -> Vec<f64> {
    match a {
        [] => Vec::new(),
        [x] => vec![x - 0.5, x + 0.5],
        _ => {
            let n = a.len();
            let mut e = vec![a[0] - 0.5 * (a[1] - a[0])];
            e.extend(a.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            e.push(a[n - 1] + 0.5 * (a[n - 1] - a[n - 2]));
            e
        }
    }
}

/// The unit between the last `[` … `]` of an axis label.
fn unit(label: &str) -> Option<&str> {
    let open = label.rfind('[')?;
    let close = label[open..].find(']')? + open;
    Some(label[open + 1..close].trim())
}

/// Tick labels with the decimals the axis span needs, trailing zeros dropped.
fn axis_label(v: f64, span: f64) -> String {
    let s = colour::format_number(v, colour::nice_step(span / 100.0));
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The colour of a cell value: grey for None or NaN, the infinite colour for +∞
/// when asked, else the map (+∞ at the top, −∞ and log-scale non-positives at the bottom).
pub fn cell_colour(value: Option<f64>, scale: &Scale, infinite_colour: bool) -> RGBColor {
    match value {
        None => UNREACHABLE,
        Some(v) if v.is_nan() => UNREACHABLE,
        Some(v) if v == f64::INFINITY && infinite_colour => INFINITE,
        Some(v) => colour::viridis(scale.fraction(v)),
    }
}

/// Where the parts of a panel go, in pixels of the panel area.
struct Layout {
    /// Blank band above the title (slack of an equal-scale chart, shared with the bottom).
    above: i32,
    title_h: i32,
    /// Height of the chart (plot, tick labels, axis labels) and width of its column.
    chart_h: i32,
    chart_w: i32,
    /// Chart margins left/right (equal-scale slack goes here) and label areas.
    margin_x: i32,
    x_label_h: i32,
    y_label_w: i32,
    bar_w: i32,
}

fn layout<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    z: &Sizes,
    ticks: &[(f64, String)],
) -> Result<Layout, DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, h) = area.dim_in_pixel();
    let widest = |labels: &mut dyn Iterator<Item = String>| {
        labels
            .map(|s| {
                area.estimate_text_size(&s, &font(z.tick))
                    .map(|d| d.0 as i32)
            })
            .try_fold(0, |m, d| d.map(|d| m.max(d)))
    };
    let tick_w = widest(&mut ticks.iter().map(|t| t.1.clone()))?;
    let ye = cell_edges(&panel.ys);
    let (y0, y1) = (ye[0], ye[ye.len() - 1]);
    let span = y1 - y0;
    let samples = [y0, y1, y0 + 0.37 * (y1 - y0), -y0.abs().max(y1.abs())];
    let y_tick_w = widest(&mut samples.iter().map(|v| axis_label(*v, span)))?;

    let title_h = (z.title * 1.6).round() as i32;
    let legend_h = (z.label * 2.0).round() as i32;
    let bar_w = (z.label * 1.2).round() as i32;
    let side_w = 2 * z.pad + bar_w + z.pad / 2 + tick_w + z.pad + (z.label * 1.6) as i32;
    let chart_w = w as i32 - side_w;
    let x_label_h = (z.tick * 1.2 + z.label * 1.5) as i32 + z.pad;
    let y_label_w = y_tick_w + (z.label * 1.5) as i32 + z.pad;
    let body_h = h as i32 - title_h - legend_h;

    // Equal scales on both axes when they share a unit: the slack goes to the
    // side margins, or above the title and below the legend.
    let (mut margin_x, mut slack_y) = (z.pad, 0);
    let equal = unit(&panel.x_label).is_some() && unit(&panel.x_label) == unit(&panel.y_label);
    let (pw, ph) = (
        chart_w - y_label_w - 2 * z.pad,
        body_h - x_label_h - 2 * z.pad,
    );
    let xe = cell_edges(&panel.xs);
    let ratio = span / (xe[xe.len() - 1] - xe[0]);
    if equal && pw > 0 && ph > 0 && (0.2..=5.0).contains(&ratio) {
        if f64::from(ph) > f64::from(pw) * ratio {
            slack_y = (f64::from(ph) - f64::from(pw) * ratio) as i32;
        } else {
            margin_x += ((f64::from(pw) - f64::from(ph) / ratio) / 2.0) as i32;
        }
    }
    Ok(Layout {
        above: slack_y / 2,
        title_h,
        chart_h: body_h - slack_y,
        chart_w,
        margin_x,
        x_label_h,
        y_label_w,
        bar_w,
    })
}

/// Draw `panel` filling `area`.
pub fn panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> DrawResult<DB> {
    let (w, h) = area.dim_in_pixel();
    let z = Sizes::for_area(w, h);
    let scale = Scale::from_values(&panel.values, panel.log_scale);
    let ticks = scale.ticks();
    let l = layout(area, panel, &z, &ticks)?;

    let (_, rest) = area.split_vertically(l.above);
    let (top, rest) = rest.split_vertically(l.title_h);
    let size = fitted(area, &panel.title, z.title, w as i32 - 2 * z.pad)?;
    let title_style = font(size).pos(Pos::new(HPos::Center, VPos::Center));
    top.draw_text(
        &panel.title,
        &title_style,
        (w as i32 / 2, l.title_h / 2 + z.pad / 2),
    )?;
    let (body, legend) = rest.split_vertically(l.chart_h);
    let (chart_area, side) = body.split_horizontally(l.chart_w);

    let (xe, ye) = (cell_edges(&panel.xs), cell_edges(&panel.ys));
    let (x0, x1) = (xe[0], xe[xe.len() - 1]);
    let (y0, y1) = (ye[0], ye[ye.len() - 1]);
    let mut chart = ChartBuilder::on(&chart_area)
        .margin_left(l.margin_x)
        .margin_right(l.margin_x)
        .margin_top(z.pad)
        .margin_bottom(z.pad)
        .x_label_area_size(l.x_label_h)
        .y_label_area_size(l.y_label_w)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let (sx, sy) = (x1 - x0, y1 - y0);
    let fx = |v: &f64| axis_label(*v, sx);
    let fy = |v: &f64| axis_label(*v, sy);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(font(z.tick))
        .axis_desc_style(font(z.label))
        .draw()?;

    let ny = panel.ys.len();
    let cells = (0..panel.xs.len()).flat_map(|ix| (0..ny).map(move |iy| (ix, iy)));
    chart.draw_series(cells.clone().map(|(ix, iy)| {
        let c = cell_colour(panel.values[ix * ny + iy], &scale, panel.infinite_colour);
        Rectangle::new([(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])], c.filled())
    }))?;
    if let Some(level) = panel.contour {
        let segs = iso_segments(&panel.xs, &panel.ys, &panel.values, level, panel.log_scale);
        let style = BLACK.stroke_width((z.tick / 7.0).round().max(1.0) as u32);
        chart.draw_series(
            segs.into_iter()
                .map(|(p, q)| PathElement::new(vec![p, q], style)),
        )?;
    }
    let (px, py) = chart.plotting_area().get_pixel_range();
    let cell_px = (px.len() / panel.xs.len().max(1)).min(py.len() / ny.max(1)) as i32;
    let mark = (cell_px / 4).min((z.tick * 0.4) as i32).max(2);
    let marked = cells.filter(|(ix, iy)| panel.marked.get(ix * ny + iy) == Some(&true));
    chart.draw_series(marked.map(|(ix, iy)| {
        let c = cell_colour(panel.values[ix * ny + iy], &scale, panel.infinite_colour);
        let ink = if colour::luminance(c) > 0.45 {
            BLACK
        } else {
            WHITE
        };
        Cross::new((panel.xs[ix], panel.ys[iy]), mark, ink.stroke_width(2))
    }))?;
    let frame = [(x0, y0), (x1, y1)];
    chart.draw_series(std::iter::once(Rectangle::new(
        frame,
        BLACK.stroke_width(1),
    )))?;

    let base = side.get_base_pixel();
    let (top_y, bot_y) = (py.start - base.1, py.end - base.1);
    colour_bar(&side, &z, &ticks, panel, (z.pad * 2, top_y, l.bar_w, bot_y))?;
    legend_row(&legend, &z, panel, chart_area.dim_in_pixel().0 as i32)
}

/// Panels in a grid of `columns` under a common `title`.
pub fn figure<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panels: &[Panel],
    columns: usize,
    title: &str,
    title_h: i32,
) -> DrawResult<DB> {
    let (w, _) = area.dim_in_pixel();
    let (top, grid) = area.split_vertically(title_h);
    let style = font(f64::from(title_h) * 0.55).pos(Pos::new(HPos::Center, VPos::Center));
    top.draw_text(title, &style, (w as i32 / 2, title_h / 2))?;
    let rows = panels.len().div_ceil(columns);
    for (cell, p) in grid.split_evenly((rows, columns)).iter().zip(panels) {
        panel(cell, p)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_centred_on_uneven_grids() {
        assert_eq!(cell_edges(&[0.0, 1.0, 3.0]), [-0.5, 0.5, 2.0, 4.0]);
        assert_eq!(cell_edges(&[2.0]), [1.5, 2.5]);
    }

    #[test]
    fn units_come_from_the_last_brackets() {
        assert_eq!(unit("x [mm]"), Some("mm"));
        assert_eq!(unit("error [a] [ µm ]"), Some("µm"));
        assert_eq!(unit("angle"), None);
        assert_eq!(axis_label(-150.0, 800.0), "-150");
        assert_eq!(axis_label(0.25, 1.0), "0.25");
    }
}
