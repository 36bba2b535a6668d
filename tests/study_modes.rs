//! The tolerance study over more than one robot, on the five-bar: with mode `worst` its
//! geometric scale is 1 / max UB of t*_max (every robot of the box assembles at it, proven
//! by the re-run, and just above 1 / max LB a robot does not), never above the single
//! draw's (that robot is in the box); with mode `draws` it is the step of the yield curve
//! at the target (the target share of the robots assemble at it, fewer just above).

use std::path::Path;

use paratol::analysis::worst::MARGIN_GAP;
use paratol::model::{load, GeomMode, Model};
use paratol::population::study::Population;
use paratol::sweep::study::{study, study_with, Basis, Geometric};
use paratol::sweep::study_modes::WorstCase;
use paratol::sweep::{assemble_grid, Grid};

fn five_bar(mode: GeomMode) -> Model {
    let sidecar = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/five_bar.yaml");
    let mut m = load(&sidecar, None).expect("the five-bar loads");
    m.population.mode = mode;
    m.population.draws = Some(30);
    m
}

#[test]
fn the_worst_case_scale_is_proven_and_below_the_single_draws() {
    let target = 5e-5;
    let single = study(&five_bar(GeomMode::Single), target, 2).unwrap();
    let model = five_bar(GeomMode::Worst);
    let r = study_with(&model, target, 2, &WorstCase).unwrap();
    assert_eq!(r.geometric_errors, Basis::WorstCase);
    let f = &r.margin_figure;
    let lb = f.lb.unwrap();
    assert!(f.certified);
    assert!(
        lb <= f.value && f.value <= lb * (1.0 + MARGIN_GAP) + 1e-9,
        "{lb} {}",
        f.value
    );
    // The seeded robot is one robot of the box.
    assert!(
        single.max_margin.value <= lb * (1.0 + 1e-9),
        "{} > {lb}",
        single.max_margin.value
    );
    assert!(r.geometric_scale < single.geometric_scale);
    assert_eq!(r.geometric_scale, 1.0 / f.value);
    // Every robot of the box assembles everywhere at the scale: the re-run's UB ≤ 1 to
    // its gap; above 1 / LB (1 % past it) a robot provably does not.
    let at = &r.margin_figure_at_scale;
    assert!(at.value <= 1.0 + 2.0 * MARGIN_GAP, "{}", at.value);
    assert_eq!(at.assembled, at.of, "every pose assembles for every robot");
    let asm = assemble_grid(&model, &Grid::new(&model).unwrap());
    let past = WorstCase
        .figure(&model.with_tolerance_scales(1.01 / lb, 1.0), &asm, 2)
        .unwrap();
    assert!(past.lb.unwrap() > 1.0, "LB {:?}", past.lb);
    assert!(past.assembled < past.of);
}

#[test]
fn the_population_scale_is_the_yield_curves_step_at_the_target() {
    let model = five_bar(GeomMode::Draws);
    let target = 0.9;
    let pop = Population { target };
    let r = study_with(&model, 5e-5, 2, &pop).unwrap();
    assert_eq!(r.geometric_errors, Basis::Population);
    let s = r.geometric_scale;
    assert!(s.is_finite() && s > 0.0);
    let need = (target * 30.0_f64).ceil() as usize;
    let at = r.margin_figure_at_scale.yield_.unwrap();
    assert_eq!(at.n, 30);
    // The robot at the target's rank sits on the step (s·r = 1 + the assembly tolerance):
    // its re-solved t* may land either side of it by the solver's accuracy.
    assert!(at.count + 1 >= need, "{} of 30 at the scale", at.count);
    // Just above the step, the robot at the target's rank no longer assembles.
    let asm = assemble_grid(&model, &Grid::new(&model).unwrap());
    let past = pop
        .figure(&model.with_tolerance_scales(1.001 * s, 1.0), &asm, 2)
        .unwrap();
    assert!(
        past.assembled < need,
        "{} of 30 past the scale",
        past.assembled
    );
    let y = r.margin_figure.yield_.unwrap();
    assert!(y.lo <= y.value && y.value <= y.hi);
}
