//! Heat-map pictures: a synthetic field with a hole, an infinite cell, marks,
//! a log colour scale and an iso-line, rendered to SVG and PNG and read back.
//!
//! Set `PARATOL_KEEP_PLOTS=/some/dir` to keep the pictures for a look.

use paratol::report::plot::{viridis, write_figure, write_panel, Panel, INFINITE, UNREACHABLE};
use std::path::{Path, PathBuf};

const NX: usize = 33;
const NY: usize = 17;
/// The iso-line t = 1 of the field below is the circle of this radius about (0, −500).
const RADIUS: f64 = 150.0;
/// A cell with value 0 (lowest colour on a log scale), and the +∞ cell.
const ZERO_CELL: (usize, usize) = (28, 8);
const INF_CELL: (usize, usize) = (1, 15);

fn in_hole(ix: usize, iy: usize) -> bool {
    (24..=26).contains(&ix) && (2..=4).contains(&iy)
}

/// x ∈ [−400, 400] mm, z ∈ [−700, −300] mm; value 10^(r/150 − 1), log scale.
fn case_data() -> Panel {
    let xs: Vec<f64> = (0..NX).map(|i| -400.0 + 25.0 * i as f64).collect();
    let ys: Vec<f64> = (0..NY).map(|i| -700.0 + 25.0 * i as f64).collect();
    let mut values = Vec::new();
    let mut marked = Vec::new();
    for (ix, x) in xs.iter().enumerate() {
        for (iy, z) in ys.iter().enumerate() {
            let r = x.hypot(z + 500.0);
            values.push(match (ix, iy) {
                _ if in_hole(ix, iy) => None,
                INF_CELL => Some(f64::INFINITY),
                ZERO_CELL => Some(0.0),
                _ => Some(10f64.powf(r / RADIUS - 1.0)),
            });
            marked.push(r > 420.0);
        }
    }
    Panel {
        title: "Assembly energy (synthetic)".into(),
        colour_label: "energy [µJ]".into(),
        x_label: "x [mm]".into(),
        y_label: "z [mm]".into(),
        xs,
        ys,
        values,
        marked,
        marked_label: "does not assemble".into(),
        log_scale: true,
        contour: Some(1.0),
        infinite_colour: true,
    }
}

fn out_dir() -> (Option<tempfile::TempDir>, PathBuf) {
    match std::env::var_os("PARATOL_KEEP_PLOTS") {
        Some(d) => {
            std::fs::create_dir_all(&d).expect("create PARATOL_KEEP_PLOTS");
            (None, PathBuf::from(d))
        }
        None => {
            let t = tempfile::tempdir().expect("temp dir");
            let p = t.path().to_path_buf();
            (Some(t), p)
        }
    }
}

/// `<rect …/>` elements of an SVG: (x, y, width, height, fill).
fn svg_rects(svg: &str) -> Vec<(f64, f64, f64, f64, String)> {
    let attr = |el: &str, name: &str| -> Option<String> {
        let start = el.find(&format!(" {name}=\""))? + name.len() + 3;
        Some(el[start..start + el[start..].find('"')?].to_string())
    };
    svg.split("<rect")
        .skip(1)
        .filter_map(|el| {
            let el = &el[..el.find("/>")?];
            let num = |n: &str| attr(el, n)?.parse::<f64>().ok();
            Some((
                num("x")?,
                num("y")?,
                num("width")?,
                num("height")?,
                attr(el, "fill")?,
            ))
        })
        .collect()
}

/// Two-point `<polyline>`s of an SVG: ((x0, y0), (x1, y1)).
fn svg_segments(svg: &str) -> Vec<((f64, f64), (f64, f64))> {
    svg.split("<polyline")
        .skip(1)
        .filter_map(|el| {
            let start = el.find("points=\"")? + 8;
            let pts = &el[start..start + el[start..].find('"')?];
            let p: Vec<(f64, f64)> = pts
                .split_whitespace()
                .filter_map(|xy| {
                    let (x, y) = xy.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect();
            (p.len() == 2).then(|| (p[0], p[1]))
        })
        .collect()
}

fn hex(c: plotters::style::RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

fn luminance(p: [u8; 3]) -> f64 {
    0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
}

#[test]
fn panel_pictures_show_the_field() {
    let panel = case_data();
    let (_keep, dir) = out_dir();
    let stem = dir.join("energy.v1");
    let paths = write_panel(&panel, &stem).expect("write panel");
    assert_eq!(
        paths,
        [dir.join("energy.v1.svg"), dir.join("energy.v1.png")]
    );
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .expect("list")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(".energy.v1"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");

    let svg = std::fs::read_to_string(&paths[0]).expect("read svg");
    assert!(svg.contains("Assembly energy (synthetic)"));
    assert!(svg.contains("energy [µJ]"));
    assert!(svg.contains("x [mm]") && svg.contains("z [mm]"));
    assert!(svg.contains("unreachable"));

    // The cells are the first NX·NY rectangles after the background, drawn
    // ix-major; their centres are an affine image of the grid points.
    let rects = svg_rects(&svg);
    assert!(rects.len() > NX * NY);
    let cells = &rects[1..=NX * NY];
    let centre = |ix: usize, iy: usize| {
        let (x, y, w, h, _) = &cells[ix * NY + iy];
        (x + w / 2.0, y + h / 2.0)
    };
    let (ox, oy) = centre(0, 0);
    let (sx, sy) = (
        (centre(NX - 1, 0).0 - ox) / 800.0,
        (centre(0, NY - 1).1 - oy) / 400.0,
    );
    assert!(sx > 0.5 && sy < -0.5, "scales {sx} {sy} px/mm");
    assert!(
        (sx + sy).abs() < 0.05 * sx,
        "x and z share a unit: equal scales, {sx} vs {sy}"
    );
    for ix in 0..NX {
        for iy in 0..NY {
            let (cx, cy) = centre(ix, iy);
            let (ex, ey) = (ox + sx * 25.0 * ix as f64, oy + sy * 25.0 * iy as f64);
            assert!(
                (cx - ex).abs() <= 1.0 && (cy - ey).abs() <= 1.0,
                "cell {ix},{iy} off centre"
            );
        }
    }
    let fill = |ix: usize, iy: usize| cells[ix * NY + iy].4.to_uppercase();
    assert_eq!(fill(25, 3), hex(UNREACHABLE));
    assert_eq!(fill(INF_CELL.0, INF_CELL.1), hex(INFINITE));
    assert_eq!(fill(ZERO_CELL.0, ZERO_CELL.1), hex(viridis(0.0)));
    assert_eq!(
        fill(16, 8),
        hex(viridis(0.0)),
        "the smallest positive value"
    );
    assert_eq!(
        fill(0, 0),
        hex(viridis(1.0)),
        "the largest finite value (a corner)"
    );

    // The PNG shows the same picture.
    let png = image::open(&paths[1]).expect("decode png").to_rgb8();
    assert_eq!(png.dimensions(), (800, 600));
    let pixel = |ix: usize, iy: usize| {
        let (x, y) = centre(ix, iy);
        png.get_pixel(x as u32, y as u32).0
    };
    let rgb = |c: plotters::style::RGBColor| [c.0, c.1, c.2];
    assert_eq!(pixel(25, 3), rgb(UNREACHABLE), "a None cell is grey");
    assert_eq!(pixel(INF_CELL.0, INF_CELL.1), rgb(INFINITE));
    // Low, middle and high values on the row z = −500 (r = 0, 200, 400 mm).
    let (low, mid, high) = (pixel(16, 8), pixel(24, 8), pixel(0, 8));
    assert_eq!(low, rgb(viridis(0.0)));
    for (ix, p) in [(24, mid), (0, high)] {
        assert_eq!(
            hex(plotters::style::RGBColor(p[0], p[1], p[2])),
            fill(ix, 8)
        );
    }
    assert!(luminance(low) < luminance(mid) && luminance(mid) < luminance(high));
    // Marked cells (r > 420 mm: the corners) carry a cross at their centre.
    let (mx, my) = centre(NX - 1, NY - 1);
    let ink = (-1..=1)
        .flat_map(|dx| (-1..=1).map(move |dy| (dx, dy)))
        .map(|(dx, dy)| {
            png.get_pixel((mx as i32 + dx) as u32, (my as i32 + dy) as u32)
                .0
        })
        .any(|p| p != rgb(viridis(1.0)));
    assert!(ink, "no cross at the marked corner cell");

    // The iso-line: two-point polylines strictly inside the cell area, mapped
    // back to mm, lie on the circle r = 150 (chord error < a cell), except the
    // little loop around the zero cell.
    let (x_lo, x_hi) = (
        cells[0].0 + 1.0,
        cells[NX * NY - 1].0 + cells[NX * NY - 1].2 - 1.0,
    );
    let (y_lo, y_hi) = (cells[NY - 1].1 + 1.0, cells[0].1 + cells[0].3 - 1.0);
    let inside = |p: &(f64, f64)| p.0 > x_lo && p.0 < x_hi && p.1 > y_lo && p.1 < y_hi;
    let to_mm = |p: &(f64, f64)| (-400.0 + (p.0 - ox) / sx, -700.0 + (p.1 - oy) / sy);
    let segs: Vec<_> = svg_segments(&svg)
        .into_iter()
        .filter(|(p, q)| inside(p) && inside(q))
        .collect();
    let (zx, zz) = (
        -400.0 + 25.0 * ZERO_CELL.0 as f64,
        -700.0 + 25.0 * ZERO_CELL.1 as f64,
    );
    let mut on_circle = 0;
    for (p, q) in &segs {
        for (x, z) in [to_mm(p), to_mm(q)] {
            if (x - zx).hypot(z - zz) < 40.0 {
                continue;
            }
            let r = x.hypot(z + 500.0);
            assert!(
                (r - RADIUS).abs() < 6.0,
                "iso-line point ({x:.1}, {z:.1}) at r = {r:.1}"
            );
            on_circle += 1;
        }
    }
    assert!(on_circle > 40, "iso-line too short: {on_circle} points");
}

/// Variants of the case for a Fig. 5-like grid, including degenerate fields.
fn variant(k: usize) -> Panel {
    let mut p = case_data();
    p.title = format!("Panel {k}");
    match k {
        0 => {}
        1 => {
            p.log_scale = false;
            p.infinite_colour = false;
            p.contour = None;
            p.colour_label = "max position error UB [µm]".into();
        }
        2 => {
            // An assembly margin: linear, +∞ on the left half, iso-line t* = 1.
            p.title = "Assembly margin t*".into();
            p.colour_label = "t* [-]".into();
            p.log_scale = false;
            for (i, v) in p.values.iter_mut().enumerate() {
                let x = -400.0 + 25.0 * (i / NY) as f64;
                *v = v.map(|e| {
                    if x < -200.0 {
                        f64::INFINITY
                    } else {
                        2.0 / e.max(0.05)
                    }
                });
            }
        }
        3 => {
            // Different units on the axes: no equal scales, fills the panel.
            p.y_label = "φ [deg]".into();
            p.ys = (0..NY).map(|i| -40.0 + 5.0 * i as f64).collect();
        }
        4 => {
            p.title = "Nothing reachable".into();
            p.values = vec![None; NX * NY];
        }
        _ => {
            p.title = "A single pose".into();
            p.xs = vec![0.0];
            p.ys = vec![-500.0];
            p.values = vec![Some(3.0)];
            p.marked = vec![true];
        }
    }
    p
}

#[test]
fn figure_grid_has_the_panel_layout() {
    let panels: Vec<Panel> = (0..6).map(variant).collect();
    let (_keep, dir) = out_dir();
    let paths = write_figure(&panels, 3, "Synthetic Fig. 5", &dir.join("figure")).expect("figure");
    let png = image::open(&paths[1]).expect("decode png").to_rgb8();
    assert_eq!(png.dimensions(), (3 * 720, 2 * 540 + 56));
    let svg = std::fs::read_to_string(&paths[0]).expect("read svg");
    assert!(svg.contains("Synthetic Fig. 5"));
    for p in &panels {
        assert!(svg.contains(&p.title), "{}", p.title);
    }
    assert!(svg.contains("max position error UB [µm]") && svg.contains("φ [deg]"));
    // More columns than panels: one row.
    let paths = write_figure(&panels[..2], 3, "Two", &dir.join("two")).expect("two");
    let png = image::open(&paths[1]).expect("decode png").to_rgb8();
    assert_eq!(png.dimensions(), (2 * 720, 540 + 56));
}

fn expect_error(panel: &Panel, dir: &Path, words: &[&str]) {
    let stem = dir.join("bad");
    let err = write_panel(panel, &stem)
        .expect_err("bad panel accepted")
        .to_string();
    for w in words {
        assert!(err.contains(w), "`{err}` does not say `{w}`");
    }
    assert!(!dir.join("bad.svg").exists() && !dir.join("bad.png").exists());
}

#[test]
fn inconsistent_panels_are_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut p = case_data();
    p.values.pop();
    expect_error(
        &p,
        dir.path(),
        &["Assembly energy (synthetic)", "561", "560"],
    );
    let mut p = case_data();
    p.ys.swap(3, 4);
    expect_error(&p, dir.path(), &["ys", "increase"]);
    let mut p = case_data();
    p.marked.truncate(10);
    expect_error(&p, dir.path(), &["marked", "10"]);
    let mut p = case_data();
    p.xs[2] = f64::NAN;
    expect_error(&p, dir.path(), &["xs[2]", "finite"]);
    let err = write_figure(&[], 3, "none", &dir.path().join("f")).expect_err("empty figure");
    assert!(err.to_string().contains("0 panels"));
    let missing = dir.path().join("no/such/dir/p");
    let err = write_panel(&case_data(), &missing).expect_err("missing folder");
    assert!(err.to_string().contains("no/such/dir"), "{err}");
}
