//! Arbitrary bytes as a tolerance file for a fixed two-leg robot, through load
//! and the check path: any panic is a bug (errors are the expected outcome).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

const URDF: &str = include_str!("../../tests/fixtures/forced_with_play.urdf");

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let loaded = paratol::model::load_from_str(
        text,
        Path::new("fuzz.yaml"),
        Some((URDF, Path::new("fuzz.urdf"))),
    );
    if let Ok(model) = loaded {
        let _ = paratol::graph::build(&model);
        let mut data = paratol::kin::Data::new(&model);
        let init = paratol::sweep::assemble_initial(&model, &mut data);
        if init.converged {
            let _ = paratol::kin::mobility(&model, &data);
        }
    }
});
