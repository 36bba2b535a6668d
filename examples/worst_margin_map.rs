//! The worst-case assembly map alone: t*_max over the geometric-error box with its
//! certified bracket at every pose of a tolerance file's grid, without the worst-case
//! error bounds `analyze --geometric-errors worst` adds (a branch and bound each), as a
//! CSV on stdout and, for a two-axis grid, a Fig. 5-style panel of the UB.
//!
//! ```sh
//! cargo run --release --example worst_margin_map -- tolerances/designs/irsbot2_coarse.yaml out/worst_map
//! ```
//!
//! Used for docs/irsbot2.md ("The worst case over the geometric-error box").

use std::path::Path;

use paratol::model::{GeomMode, GridAxis};
use paratol::report::plot::{write_panel, Panel};
use paratol::sweep::study_modes::worst_margins;
use paratol::sweep::{assemble_grid, Grid};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (Some(file), Some(stem)) = (args.get(1), args.get(2)) else {
        return Err("usage: worst_margin_map TOLERANCES.yaml OUT_STEM [THREADS]".into());
    };
    let threads = args.get(3).map_or(Ok(2), |t| t.parse())?;
    let mut model = paratol::model::load(Path::new(file), None)?;
    model.population.mode = GeomMode::Worst;
    let grid = Grid::new(&model)?;
    let clock = std::time::Instant::now();
    let asm = assemble_grid(&model, &grid);
    let margins = worst_margins(&model, &asm, threads)?;
    println!("pose,coords,t_star_max_lb,t_star_max_ub,status,socps,faces");
    let mut values = Vec::new();
    let mut uncertified = Vec::new();
    for (k, (at, m)) in margins.iter().enumerate() {
        let coords: Vec<String> = at.iter().map(|v| format!("{v}")).collect();
        match m {
            Some(m) => {
                println!(
                    "{k},{},{},{},{},{},{}",
                    coords.join(";"),
                    m.lb,
                    m.ub,
                    m.status,
                    m.socps,
                    m.faces
                );
                values.push(Some(m.ub));
                uncertified.push(!m.status.is_certified());
            }
            None => {
                println!("{k},{},,,unreachable,0,0", coords.join(";"));
                values.push(None);
                uncertified.push(false);
            }
        }
    }
    eprintln!(
        "{} poses in {:.1} s on {threads} threads",
        margins.len(),
        clock.elapsed().as_secs_f64()
    );
    let axes = &model.workspace.axes;
    if let [GridAxis::Platform(a, xs), GridAxis::Platform(b, ys)] = axes.as_slice() {
        let unit = |angle: bool| {
            if angle {
                180.0 / std::f64::consts::PI
            } else {
                1e3
            }
        };
        let label = |c: &paratol::model::PlatformCoord| {
            format!("{} [{}]", c.name(), if c.is_angle() { "deg" } else { "mm" })
        };
        let panel = Panel {
            title: "Worst-case assembly margin t*_max (UB)".into(),
            colour_label: "t*_max UB [-] (≤ 1: every robot assembles)".into(),
            x_label: label(a),
            y_label: label(b),
            xs: xs.iter().map(|v| v * unit(a.is_angle())).collect(),
            ys: ys.iter().map(|v| v * unit(b.is_angle())).collect(),
            values,
            marked: uncertified,
            marked_label: "bracket wider than its gap".into(),
            log_scale: false,
            contour: Some(1.0),
            infinite_colour: true,
        };
        for p in write_panel(&panel, Path::new(stem))? {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}
