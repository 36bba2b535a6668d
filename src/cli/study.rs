//! `paratol study`: the tolerance study (largest geometric-error scale that assembles
//! everywhere, clearance scale that meets the accuracy target), printed and written to
//! study.json.

use std::path::PathBuf;

use anyhow::{bail, Context};

use paratol::kin::grid::column_names;
use paratol::model::units::{parse_si, Kind};
use paratol::model::GeomMode;
use paratol::population::study::Population;
use paratol::report::write_atomic;
use paratol::sweep::study::{study_with, Basis, Geometric, SingleDraw, StudyResult, Worst};
use paratol::sweep::study_modes::WorstCase;

use super::Outcome;

pub struct Args {
    pub sidecar: PathBuf,
    pub robot: Option<PathBuf>,
    pub out: Option<PathBuf>,
    pub accuracy: Option<String>,
    pub threads: Option<usize>,
    pub population: paratol::model::PopulationOverride,
}

pub fn run(args: Args) -> Outcome {
    let mut model = super::load_with_platform(&args.sidecar, args.robot.as_deref())?;
    model.apply_population(&args.population);
    let target = match &args.accuracy {
        Some(text) => {
            parse_si(text, Kind::Length).map_err(|e| anyhow::anyhow!("--accuracy `{text}`: {e}"))?
        }
        None => model.requirements.max_position_error.with_context(|| {
            format!(
                "{}: no accuracy target; give --accuracy (e.g. 20um) or \
                 `requirements: max_position_error:` in the tolerance file",
                args.sidecar.display()
            )
        })?,
    };
    if !(target.is_finite() && target > 0.0) {
        bail!("--accuracy must be a length > 0, found {target} m");
    }
    let (stem, out) = super::output_folder(&args.sidecar, args.out.as_deref());
    // Locked before the study, so a folder that cannot be written fails at once.
    let lock = super::output::lock(&out)?;
    let threads = super::worker_threads(args.threads);
    let geometric: Box<dyn Geometric> = match model.population.mode {
        GeomMode::Single => Box::new(SingleDraw),
        GeomMode::Worst => Box::new(WorstCase),
        GeomMode::Draws => Box::new(Population::of(&model)),
    };
    let r = study_with(&model, target, threads, geometric.as_ref())?;
    let names = column_names(&model);
    print(&r, &names, &stem);
    let path = out.join("study.json");
    lock.start_writing();
    write_atomic(&path, (serde_json::to_string_pretty(&r)? + "\n").as_bytes())?;
    drop(lock);
    out!("wrote {}", path.display());
    super::output::committed(&out)?;
    Ok(true)
}

/// `(x, z) = (-400, -590) mm` from grid coordinates (mm for lengths, as given else).
fn place(w: &Worst, names: &[String]) -> String {
    if w.at.is_empty() {
        return "no reachable pose".into();
    }
    let (mut keys, mut values) = (Vec::new(), Vec::new());
    for (n, v) in names.iter().zip(&w.at) {
        match n.strip_suffix("_m") {
            Some(k) => {
                keys.push(k.to_string());
                values.push(format!("{:.0} mm", v * 1e3));
            }
            None => {
                keys.push(n.clone());
                values.push(format!("{v:.4}"));
            }
        }
    }
    format!("({}) = ({})", keys.join(", "), values.join(", "))
}

fn print(r: &StudyResult, names: &[String], stem: &str) {
    out!(
        "tolerance study of {stem}: {} reachable poses, {:.1} s",
        r.reachable,
        r.elapsed_s
    );
    geometric(r, names);
    out!(
        "clearances alone: max position error ≤ {:.2} µm at {}; max orientation error ≤ {:.4} mrad",
        r.max_position_error.value * 1e6,
        place(&r.max_position_error, names),
        r.max_orientation_error.value * 1e3
    );
    out!(
        "  clearance scale that meets {:.2} µm everywhere: {:.5}",
        r.target_position_error_m * 1e6,
        r.clearance_scale
    );
    out!(
        "  check: with the clearances × {:.5} (and the gaps), max position error {:.3} … {:.3} µm (certified), orientation ≤ {:.4} mrad",
        r.clearance_scale,
        r.max_position_error_lb_at_scale * 1e6,
        r.max_position_error_at_scale * 1e6,
        r.max_orientation_error_at_scale * 1e3
    );
    // t* scales as (geometric scale) / (clearance scale): with the clearances × k, the
    // geometric errors need × geometric_scale·k to assemble (the combined run's scale).
    out!(
        "both requirements: clearances × {:.5} and geometric errors × {:.5} (t* grows as 1/{:.5} \
         when the clearances shrink; 1 % inside that limit): max t*{} = {:.7}, {} of {} {} assemble",
        r.clearance_scale,
        r.combined_geometric_scale,
        r.clearance_scale,
        match r.geometric_errors {
            Basis::SingleDraw => "",
            Basis::WorstCase => "_max UB",
            Basis::Population => " of the target's robot",
        },
        r.combined_max_margin,
        r.combined_assembled,
        r.combined_of,
        match r.geometric_errors {
            Basis::SingleDraw => "poses",
            Basis::WorstCase => "poses (every robot)",
            Basis::Population => "robots (everywhere)",
        }
    );
    out!(
        "  all sources, the seeded draw: max position error ≤ {:.3} µm, orientation ≤ {:.4} mrad ({} of {} poses certified)",
        r.combined_max_position_error * 1e6,
        r.combined_max_orientation_error * 1e3,
        r.combined_certified,
        r.reachable
    );
}

/// The geometric half of the study, naming which robots it is about.
fn geometric(r: &StudyResult, names: &[String]) {
    let f = &r.margin_figure;
    match r.geometric_errors {
        Basis::SingleDraw => out!(
            "geometric errors (a single draw: one robot): max assembly margin t* = {:.4} at {}",
            r.max_margin.value,
            place(&r.max_margin, names)
        ),
        Basis::WorstCase => out!(
            "geometric errors (the worst case over the geometric-error box, every robot): \
             max t*_max in [{:.4}, {:.4}] at {}{}",
            f.lb.unwrap_or(f64::NAN),
            r.max_margin.value,
            place(&r.max_margin, names),
            if f.certified {
                ""
            } else {
                " (NOT CERTIFIED at some pose: the bracket stands, its gap is wider)"
            }
        ),
        Basis::Population => {
            let y = f.yield_.as_ref();
            out!(
                "geometric errors (a population of {} drawn robots): yield at scale 1 {}; the \
             robot at the {:.1} % rank needs max t* = {:.4}",
                f.of,
                y.map_or("none".into(), |y| format!(
                    "{:.1} % (95 % interval {:.1} % to {:.1} %)",
                    100.0 * y.value,
                    100.0 * y.lo,
                    100.0 * y.hi
                )),
                100.0 * r.margin_figure.target.unwrap_or(f64::NAN),
                r.max_margin.value
            );
        }
    }
    let what = match r.geometric_errors {
        Basis::SingleDraw => "that assembles everywhere".to_string(),
        Basis::WorstCase => "at which every robot of the box assembles everywhere (proven)".into(),
        Basis::Population => format!(
            "at which {:.1} % of the drawn robots assemble everywhere (a statistic)",
            100.0 * r.margin_figure.target.unwrap_or(f64::NAN)
        ),
    };
    if r.geometric_scale.is_infinite() {
        out!("  no geometric error reaches the loops: the robot assembles at any scale of them");
    } else if r.geometric_scale == 0.0 {
        out!(
            "  no clearance scale closes the loops: any geometric error prevents a rigid assembly"
        );
    } else {
        out!(
            "  largest uniform scale of the geometric errors {what}: {:.5}",
            r.geometric_scale
        );
        if let Some(lb) = f.lb.filter(|l| *l > 0.0) {
            out!(
                "  above {:.5} some robot of the box provably does not assemble (1 / max LB)",
                1.0 / lb
            );
        }
        let g = &r.margin_figure_at_scale;
        match (r.geometric_errors, &g.yield_) {
            (Basis::Population, Some(y)) => out!(
                "  check: with the geometric errors × {:.5}, {} of {} robots assemble \
             everywhere ({:.1} %, 95 % interval {:.1} % to {:.1} %)",
                r.geometric_scale,
                y.count,
                y.n,
                100.0 * y.value,
                100.0 * y.lo,
                100.0 * y.hi
            ),
            _ => out!(
                "  check: with the geometric errors × {:.5}, max t*{} = {:.7}",
                r.geometric_scale,
                if r.geometric_errors == Basis::WorstCase {
                    "_max UB"
                } else {
                    ""
                },
                r.max_margin_at_scale
            ),
        }
    }
}
