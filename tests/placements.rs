//! The model's nominal placements (what the loader measures the characteristic length
//! L on, below the kinematics layer) are the nominal forward kinematics, bit for bit:
//! a difference in the last bit would move every zero line that L scales.

use std::path::PathBuf;

use nalgebra::DVector;
use paratol::kin::{forward_kinematics, Data};
use paratol::model::placements::{characteristic_length, nominal_placements};
use paratol::model::{load, Model};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn nominal_placements_are_the_forward_kinematics_bit_for_bit() {
    // The bundled robots, a hexapod (prismatic legs), a quadruped, and the IRSbot-2 with
    // its base moved to another link (the placements re-expressed in that link's frame).
    let files = [
        "tolerances/five_bar.yaml",
        "tolerances/delta3.yaml",
        "tolerances/irsbot2.yaml",
        "tests/fixtures/hexapod_ups.yaml",
        "tests/fixtures/quadruped_linear.yaml",
    ];
    let mut models: Vec<(String, Model)> = files
        .iter()
        .map(|f| {
            let model = load(&root().join(f), None).unwrap_or_else(|e| panic!("{f}: {e}"));
            assert_eq!(
                characteristic_length(&model).to_bits(),
                model.length.to_bits(),
                "{f}"
            );
            (f.to_string(), model)
        })
        .collect();
    let mut moved = models[2].1.clone();
    moved.base = moved.tree.links.len() - 1;
    assert_ne!(moved.base, 0);
    models.push(("irsbot2, base moved".into(), moved));
    for (f, model) in &models {
        let n = model.tree.n_q;
        // Configurations away from zero, where a wrong order of the products would show.
        for k in 0..3 {
            let q = DVector::from_fn(n, |i, _| 0.3 * (k as f64 + 1.0) * ((i as f64) * 1.7).sin());
            let mut data = Data::new(model);
            forward_kinematics(model, &mut data, &q);
            let (t_0_link, t_0_pre) = nominal_placements(model, &q);
            assert_eq!(t_0_link, data.t_0_link, "{f}: links at q {q:?}");
            assert_eq!(t_0_pre, data.t_0_pre, "{f}: joint frames at q {q:?}");
        }
    }
}
