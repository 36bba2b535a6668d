//! The colour bar and the legend row of a panel.

use super::colour::{self, INFINITE, UNREACHABLE};
use super::draw::{font, DrawResult, Sizes};
use super::Panel;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A font size at most `size` at which `text` is at most `room` pixels long.
pub fn fitted<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    size: f64,
    room: i32,
) -> Result<f64, DrawingAreaErrorKind<DB::ErrorType>> {
    let w = area.estimate_text_size(text, &font(size))?.0 as f64;
    Ok(if w > f64::from(room) && w > 0.0 {
        size * f64::from(room.max(1)) / w
    } else {
        size
    })
}

/// The vertical colour bar at (left, top, width, bottom) pixels of `side`, with
/// ticks and labels at its right and the rotated unit label beyond them.
pub fn colour_bar<DB: DrawingBackend>(
    side: &DrawingArea<DB, Shift>,
    z: &Sizes,
    ticks: &[(f64, String)],
    panel: &Panel,
    (left, top, width, bottom): (i32, i32, i32, i32),
) -> DrawResult<DB> {
    let steps = (bottom - top).max(1);
    for k in 0..steps {
        let c = colour::viridis(1.0 - (f64::from(k) + 0.5) / f64::from(steps));
        side.draw(&Rectangle::new(
            [(left, top + k), (left + width, top + k + 1)],
            c.filled(),
        ))?;
    }
    side.draw(&Rectangle::new(
        [(left, top), (left + width, bottom)],
        BLACK.stroke_width(1),
    ))?;
    let tick_style = font(z.tick).pos(Pos::new(HPos::Left, VPos::Center));
    let mut label_right = left + width;
    for (f, label) in ticks {
        let y = bottom - (f * f64::from(bottom - top)).round() as i32;
        let x = left + width;
        side.draw(&PathElement::new(vec![(x, y), (x + z.pad / 2, y)], BLACK))?;
        side.draw_text(label, &tick_style, (x + z.pad, y))?;
        let w = side.estimate_text_size(label, &font(z.tick))?.0 as i32;
        label_right = label_right.max(x + z.pad + w);
    }
    let size = fitted(side, &panel.colour_label, z.label, bottom - top)?;
    let unit_style = font(size)
        .transform(FontTransform::Rotate270)
        .pos(Pos::new(HPos::Center, VPos::Center));
    let x = label_right + (z.label * 0.8) as i32;
    side.draw_text(&panel.colour_label, &unit_style, (x, (top + bottom) / 2))
}

/// Legend entries under the chart: unreachable, ∞, marked, iso-line.
pub fn legend_row<DB: DrawingBackend>(
    legend: &DrawingArea<DB, Shift>,
    z: &Sizes,
    panel: &Panel,
    width: i32,
) -> DrawResult<DB> {
    let mut entries = vec![("unreachable".to_string(), Key::Swatch(UNREACHABLE))];
    if panel.infinite_colour {
        entries.push(("value = ∞".to_string(), Key::Swatch(INFINITE)));
    }
    if panel.marked.iter().any(|m| *m) {
        let label = if panel.marked_label.is_empty() {
            "marked pose"
        } else {
            &panel.marked_label
        };
        entries.push((label.to_string(), Key::Cross));
    }
    if let Some(level) = panel.contour {
        entries.push((format!("iso-line at {level}"), Key::Line));
    }
    let measure = |size: f64| {
        let key = size.round() as i32;
        let widths = entries
            .iter()
            .map(|(s, _)| {
                legend
                    .estimate_text_size(s, &font(size))
                    .map(|d| d.0 as i32)
            })
            .collect::<Result<Vec<i32>, _>>()?;
        let gap = 2 * z.pad;
        let total = widths
            .iter()
            .map(|w| key + z.pad / 2 + w + gap)
            .sum::<i32>()
            - gap;
        Ok::<_, DrawingAreaErrorKind<DB::ErrorType>>((key, gap, widths, total))
    };
    let (mut size, room) = (z.tick, width - 2 * z.pad);
    let (mut key, mut gap, mut widths, mut total) = measure(size)?;
    if total > room {
        size *= f64::from(room) / f64::from(total);
        (key, gap, widths, total) = measure(size)?;
    }
    let text_style = font(size).pos(Pos::new(HPos::Left, VPos::Center));
    let mut x = ((width - total) / 2).max(z.pad);
    let y = z.label.round() as i32;
    for ((label, k), w) in entries.iter().zip(widths) {
        let (a, b) = ((x, y - key / 2), (x + key, y + key / 2));
        match k {
            Key::Swatch(c) => {
                legend.draw(&Rectangle::new([a, b], c.filled()))?;
                legend.draw(&Rectangle::new([a, b], BLACK.stroke_width(1)))?;
            }
            Key::Cross => legend.draw(&Cross::new(
                (x + key / 2, y),
                key / 3,
                BLACK.stroke_width(2),
            ))?,
            Key::Line => legend.draw(&PathElement::new(
                vec![(x, y), (x + key, y)],
                BLACK.stroke_width(2),
            ))?,
        }
        legend.draw_text(label, &text_style, (x + key + z.pad / 2, y))?;
        x += key + z.pad / 2 + w + gap;
    }
    Ok(())
}

enum Key {
    Swatch(RGBColor),
    Cross,
    Line,
}
