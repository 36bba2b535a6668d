//! Heat-map pictures of a field over the workspace grid (the paper's Fig. 5
//! panels), written as SVG and PNG.
//!
//! Each grid point is a cell (a rectangle centred on the point, edges halfway
//! to the neighbours) coloured with viridis; `None` cells are grey
//! ("unreachable"), +∞ cells may get a colour of their own, marked cells carry
//! a cross, and one iso-line may be drawn by marching squares. PNG text uses
//! DejaVu Sans embedded in the library (see `fonts/LICENSE-DejaVu.txt`), so no
//! system font is looked up; SVG text names the `sans-serif` family.

mod colour;
mod contour;
mod draw;
mod legend;
pub(crate) mod text;

use crate::error::{Error, Result};
use ab_glyph::FontRef;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;
use text::Typeset;

pub use colour::{viridis, INFINITE, UNREACHABLE};

/// Pixel size of a single panel picture (width, height).
pub const PANEL_SIZE: (u32, u32) = (800, 600);
/// Pixel size of one panel inside a combined figure (width, height).
pub const FIGURE_CELL_SIZE: (u32, u32) = (720, 540);
/// Height in pixels of the title band of a combined figure.
const FIGURE_TITLE_H: u32 = 56;

static DEJAVU_SANS: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");

/// One field over a rectangular grid, ready to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Panel title, e.g. "Assembly margin t*".
    pub title: String,
    /// Colour-bar label with units, e.g. "max position error UB \[µm\]".
    pub colour_label: String,
    /// Axis labels with units, e.g. "x \[mm\]", "z \[mm\]". When both name the same
    /// unit in brackets, cells are drawn with equal scales on both axes.
    pub x_label: String,
    pub y_label: String,
    /// Grid axes in the units of the labels, finite and strictly increasing.
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    /// `xs.len() * ys.len()` values, index `ix * ys.len() + iy`; `None` (or NaN)
    /// is unreachable and drawn grey.
    pub values: Vec<Option<f64>>,
    /// Same indexing as `values` (or empty for none); marked cells get a cross,
    /// e.g. poses that do not assemble.
    pub marked: Vec<bool>,
    /// What a mark means, for the legend (e.g. "does not assemble"); empty for
    /// "marked pose".
    pub marked_label: String,
    /// Colour scale in log10 of the value; non-positive values get the lowest colour.
    pub log_scale: bool,
    /// Draw the iso-line at this value (e.g. t* = 1).
    pub contour: Option<f64>,
    /// +∞ values get [`INFINITE`] (and a legend entry) instead of the top colour.
    pub infinite_colour: bool,
}

/// The panel's data inconsistencies, as a message (None when drawable).
fn check(panel: &Panel) -> Option<String> {
    let title = &panel.title;
    for (name, axis) in [("xs", &panel.xs), ("ys", &panel.ys)] {
        if axis.is_empty() {
            return Some(format!("panel `{title}`: {name} is empty"));
        }
        if let Some(i) = axis.iter().position(|v| !v.is_finite()) {
            return Some(format!(
                "panel `{title}`: {name}[{i}] = {} is not finite",
                axis[i]
            ));
        }
        if let Some(i) = axis.windows(2).position(|w| w[1] <= w[0]) {
            let (a, b) = (axis[i], axis[i + 1]);
            return Some(format!(
                "panel `{title}`: {name} must increase strictly, found {a} then {b} at index {i}"
            ));
        }
    }
    let n = panel.xs.len() * panel.ys.len();
    if panel.values.len() != n {
        return Some(format!(
            "panel `{title}`: expected xs.len() × ys.len() = {} × {} = {n} values, found {}",
            panel.xs.len(),
            panel.ys.len(),
            panel.values.len()
        ));
    }
    if !panel.marked.is_empty() && panel.marked.len() != n {
        return Some(format!(
            "panel `{title}`: expected {n} marked flags (or none), found {}",
            panel.marked.len()
        ));
    }
    None
}

/// The SVG text of a picture of `size` pixels that `draw` makes, its text measured with
/// the embedded font as in every picture of the tool (for charts other than the heat
/// maps, e.g. `contributors.svg`). `draw` gets the white root area.
pub(crate) fn svg_string<F>(size: (u32, u32), draw: F) -> std::result::Result<String, String>
where
    F: for<'a> FnOnce(
        &DrawingArea<Typeset<SVGBackend<'a>>, Shift>,
    ) -> std::result::Result<(), String>,
{
    let font = register_font()?;
    let mut text = String::new();
    {
        let svg = Typeset::new(SVGBackend::with_string(&mut text, size), font, false);
        let root = svg.into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(text)
}

/// The PNG bytes of the picture [`svg_string`] would make, drawn in memory with the
/// embedded font rasterised.
pub(crate) fn png_bytes<F>(size: (u32, u32), draw: F) -> std::result::Result<Vec<u8>, String>
where
    F: for<'a> FnOnce(
        &DrawingArea<Typeset<BitMapBackend<'a>>, Shift>,
    ) -> std::result::Result<(), String>,
{
    let font = register_font()?;
    let mut rgb = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    {
        let png = Typeset::new(BitMapBackend::with_buffer(&mut rgb, size), font, true);
        let root = png.into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    let image = image::RgbImage::from_raw(size.0, size.1, rgb)
        .ok_or_else(|| "the picture buffer has the wrong size".to_string())?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut bytes, image::ImageFormat::Png)
        .map_err(|e| format!("cannot encode the picture: {e}"))?;
    Ok(bytes.into_inner())
}

/// Write `panel` to `stem.svg` and `stem.png` (800 × 600 px); returns both paths.
pub fn write_panel(panel: &Panel, stem: &Path) -> Result<Vec<PathBuf>> {
    if let Some(message) = check(panel) {
        return Err(plot_error(stem, message));
    }
    write_both(stem, PANEL_SIZE, &Content::Panel(panel))
}

/// Write `panels` in a grid of `columns` under `title` to `stem.svg` and
/// `stem.png` (720 × 540 px per panel plus a title band); returns both paths.
pub fn write_figure(
    panels: &[Panel],
    columns: usize,
    title: &str,
    stem: &Path,
) -> Result<Vec<PathBuf>> {
    if panels.is_empty() || columns == 0 {
        let message = format!(
            "a figure needs panels and columns, got {} panels in {columns} columns",
            panels.len()
        );
        return Err(plot_error(stem, message));
    }
    if let Some(message) = panels.iter().find_map(check) {
        return Err(plot_error(stem, message));
    }
    let columns = columns.min(panels.len());
    let rows = panels.len().div_ceil(columns) as u32;
    let size = (
        FIGURE_CELL_SIZE.0 * columns as u32,
        FIGURE_CELL_SIZE.1 * rows + FIGURE_TITLE_H,
    );
    let content = Content::Figure {
        panels,
        columns,
        title,
    };
    write_both(stem, size, &content)
}

/// What one picture shows.
enum Content<'a> {
    Panel(&'a Panel),
    Figure {
        panels: &'a [Panel],
        columns: usize,
        title: &'a str,
    },
}

impl Content<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> draw::DrawResult<DB> {
        root.fill(&WHITE)?;
        match self {
            Content::Panel(p) => draw::panel(root, p)?,
            Content::Figure {
                panels,
                columns,
                title,
            } => draw::figure(root, panels, *columns, title, FIGURE_TITLE_H as i32)?,
        }
        root.present()
    }
}

/// Render with both backends, each into a temporary file renamed into place.
fn write_both(stem: &Path, size: (u32, u32), content: &Content) -> Result<Vec<PathBuf>> {
    let (svg_path, png_path) = (with_suffix(stem, ".svg"), with_suffix(stem, ".png"));

    let font = register_font().map_err(|m| plot_error(stem, m))?;

    let mut text = String::new();
    {
        let svg = Typeset::new(
            SVGBackend::with_string(&mut text, size),
            font.clone(),
            false,
        );
        content
            .draw(&svg.into_drawing_area())
            .map_err(|e| plot_error(&svg_path, e.to_string()))?;
    }
    write_file(&svg_path, "svg", text.as_bytes())?;

    // Drawn in memory and encoded here, so a failure to write (a full disk) is reported
    // as such, not as a backend error.
    let mut rgb = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    {
        let png = Typeset::new(BitMapBackend::with_buffer(&mut rgb, size), font, true);
        content
            .draw(&png.into_drawing_area())
            .map_err(|e| plot_error(&png_path, e.to_string()))?;
    }
    let image = image::RgbImage::from_raw(size.0, size.1, rgb)
        .ok_or_else(|| plot_error(&png_path, "the picture buffer has the wrong size".into()))?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut bytes, image::ImageFormat::Png)
        .map_err(|e| plot_error(&png_path, format!("cannot encode the picture: {e}")))?;
    write_file(&png_path, "png", bytes.get_ref())?;
    Ok(vec![svg_path, png_path])
}

/// `bytes` into a temporary file beside `path`, renamed into place.
fn write_file(path: &Path, ext: &str, bytes: &[u8]) -> Result<()> {
    let tmp = temporary(path, ext);
    std::fs::write(&tmp, bytes).map_err(|reason| {
        let _ = std::fs::remove_file(&tmp);
        Error::Write {
            path: path.to_path_buf(),
            reason,
        }
    })?;
    rename(&tmp, path)
}

/// The embedded font, registered once per process with plotters (whose text
/// styles look their family up) and returned for [`Typeset`].
fn register_font() -> std::result::Result<FontRef<'static>, String> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let registered = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(draw::FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok()
    });
    match FontRef::try_from_slice(DEJAVU_SANS) {
        Ok(font) if registered => Ok(font),
        _ => Err("the embedded DejaVu Sans font does not load".to_string()),
    }
}

/// `stem` with `suffix` appended (not replacing an extension: `a.b` → `a.b.svg`).
fn with_suffix(stem: &Path, suffix: &str) -> PathBuf {
    let mut s: OsString = stem.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// A hidden file beside `path` ending in `.ext`.
fn temporary(path: &Path, ext: &str) -> PathBuf {
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let k = COUNT.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}-{k}.tmp.{ext}", std::process::id()))
}

fn rename(from: &Path, to: &Path) -> Result<()> {
    std::fs::rename(from, to).map_err(|reason| {
        let _ = std::fs::remove_file(from);
        Error::Write {
            path: to.to_path_buf(),
            reason,
        }
    })
}

fn plot_error(path: &Path, message: String) -> Error {
    Error::Plot {
        path: path.to_path_buf(),
        message,
    }
}
