//! Measurement behind the zero line of `kin::numeric_zero`: the singular values of the
//! weighted closure Jacobian D_r J D_c at the initial assembly, relative to the largest, and
//! the model's relative zero line. `cargo run --example spectra -- SIDECAR[,URDF] …`
//! (the numbers quoted in `kin/numeric_zero.rs` come from this).

use paratol::kin::jacobian::closure_jacobian;
use paratol::kin::numeric_zero::{svd_full, weighted, Zero};
use paratol::kin::{forward_kinematics, Data};
use paratol::model::load;
use paratol::sweep::assemble_initial;
use std::path::Path;

fn main() {
    for arg in std::env::args().skip(1) {
        let (s, r) = match arg.split_once(',') {
            Some((s, r)) => (s.to_string(), Some(r.to_string())),
            None => (arg.clone(), None),
        };
        let model = match load(Path::new(&s), r.as_deref().map(Path::new)) {
            Ok(m) => m,
            Err(e) => {
                println!("{s}: {e}");
                continue;
            }
        };
        let mut data = Data::new(&model);
        let init = assemble_initial(&model, &mut data);
        forward_kinematics(&model, &mut data, &init.q);
        let z = Zero::of(&model);
        let jc = weighted(
            &closure_jacobian(&model, &data),
            &z.closure_rows(&model),
            &z.joint_columns(&model),
        );
        let (sv, _, _) = svd_full(&jc);
        let smax = sv.first().copied().unwrap_or(0.0);
        println!(
            "{arg} conv={} L={:.4} line={:.1e}",
            init.converged, model.length, z.relative
        );
        println!(
            "  {}",
            sv.iter()
                .map(|v| format!("{:.1e}", v / smax))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
}
