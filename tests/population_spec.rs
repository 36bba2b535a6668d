//! `geometric_errors: {mode, draws, distribution, seed}` and the per-joint
//! `distribution:` as the loader reads them, the command line's overrides, and the
//! geometric box the population analyses work on.

use std::path::Path;

use paratol::linear::Layout;
use paratol::model::{self, Distribution, GeomMode, Model, PopulationOverride};

fn five_bar_with(geometric_errors: &str) -> Result<Model, paratol::error::Error> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/five_bar.yaml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text.replace("geometric_errors: {seed: 7}", geometric_errors);
    model::load_from_str(&text, &path, None)
}

#[test]
fn the_file_names_the_mode_the_count_and_the_distribution() {
    let m =
        five_bar_with("geometric_errors: {seed: 3, mode: draws, draws: 250, distribution: normal}")
            .unwrap();
    assert_eq!(m.population.mode, GeomMode::Draws);
    assert_eq!(m.population.draws, Some(250));
    assert_eq!(m.population.seed, 3);
    let j = m.tree.joint_index("pass2").unwrap();
    let b = m.geometric_bounds[j].expect("pass2 has bounds");
    assert_eq!(b.distribution, Distribution::Normal);
    assert!((b.min[3] + 10e-6).abs() < 1e-18 && (b.max[3] - 10e-6).abs() < 1e-18);
    // The measured error has a value and no bounds.
    let fixed = m.tree.joint_index("distal_2_end_fix").unwrap();
    assert!(m.geometric_bounds[fixed].is_none() && m.geometric_error[fixed].is_some());
    // The default is today's single draw.
    let d = five_bar_with("geometric_errors: {seed: 7}").unwrap();
    assert_eq!(
        (d.population.mode, d.population.draws),
        (GeomMode::Single, None)
    );
    assert_eq!(
        d.geometric_bounds[j].unwrap().distribution,
        Distribution::Uniform
    );
}

#[test]
fn a_joint_entry_overrides_the_files_distribution() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/five_bar.yaml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "      max: [1e-4 rad, 1e-4 rad, 1e-4 rad, 10 um, 10 um, 10 um]",
        "      max: [1e-4 rad, 1e-4 rad, 1e-4 rad, 10 um, 10 um, 10 um]\n      distribution: normal",
    );
    let m = model::load_from_str(&text, &path, None).unwrap();
    let j = m.tree.joint_index("pass2").unwrap();
    assert_eq!(
        m.geometric_bounds[j].unwrap().distribution,
        Distribution::Normal
    );
}

#[test]
fn bad_population_keys_name_the_line_and_what_was_expected() {
    for (text, expected) in [
        ("geometric_errors: {mode: every}", "unknown variant `every`"),
        ("geometric_errors: {draws: 0}", "expected a count from 1"),
        (
            "geometric_errors: {distribution: gauss}",
            "unknown variant `gauss`",
        ),
    ] {
        let e = five_bar_with(text).unwrap_err().to_string();
        assert!(
            e.contains("five_bar.yaml:") && e.contains(expected),
            "{text}: {e}"
        );
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/five_bar.yaml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "      value: [0 rad, 0 rad, 2e-4 rad, 15 um, -5 um, 0 um]",
        "      value: [0 rad, 0 rad, 2e-4 rad, 15 um, -5 um, 0 um]\n      distribution: normal",
    );
    let e = model::load_from_str(&text, &path, None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`distribution` goes with `min` and `max`"),
        "{e}"
    );
}

#[test]
fn a_command_line_seed_redraws_what_the_files_seed_would_draw() {
    let in_file = five_bar_with("geometric_errors: {seed: 11}").unwrap();
    let mut overridden = five_bar_with("geometric_errors: {seed: 7}").unwrap();
    assert_ne!(overridden.geometric_error, in_file.geometric_error);
    overridden.apply_population(&PopulationOverride {
        seed: Some(11),
        ..Default::default()
    });
    assert_eq!(overridden.geometric_error, in_file.geometric_error);
    assert_eq!(overridden.seed, Some(11));
    // The same on the IRSbot-2: every bounded joint drawn in file order.
    let irs = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/irsbot2.yaml");
    let text = std::fs::read_to_string(&irs).unwrap();
    let a = model::load_from_str(&text.replace("seed: 2014", "seed: 5"), &irs, None).unwrap();
    let mut b = model::load_from_str(&text, &irs, None).unwrap();
    b.apply_population(&PopulationOverride {
        seed: Some(5),
        ..Default::default()
    });
    assert_eq!(a.geometric_error, b.geometric_error);
}

#[test]
fn the_box_holds_every_bound_and_the_single_draw_lies_inside_it() {
    let irs = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/irsbot2.yaml");
    let m = model::load(&irs, None).unwrap();
    let layout = Layout::new(&m);
    let (lo, hi) = layout.geometric_box(&m);
    let g = layout.geometric_stack(&m);
    let bounded = m.geometric_bounds.iter().flatten().count();
    assert!(bounded >= 6, "the IRSbot-2 bounds six joint patterns");
    assert_eq!(lo.len(), 6 * bounded);
    let names = layout.geometric_names(&m);
    assert_eq!(names.len(), lo.len());
    assert!(names[0].starts_with("geometric:") && names[0].ends_with(":RX"));
    for i in 0..lo.len() {
        assert!(
            lo[i] < hi[i] && lo[i] <= g[i] && g[i] <= hi[i],
            "component {i}"
        );
    }
    // Scaling the tolerances scales the box.
    let half = m.with_tolerance_scales(0.5, 1.0);
    let (lo2, hi2) = Layout::new(&half).geometric_box(&half);
    assert!((lo2 - lo * 0.5).amax() < 1e-18 && (hi2 - hi * 0.5).amax() < 1e-18);
}
