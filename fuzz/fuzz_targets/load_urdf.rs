//! Arbitrary bytes as a URDF, through the tree checks and an empty tolerance
//! file's check path: any panic is a bug.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(model) = paratol::model::load_from_str(
        "",
        Path::new("fuzz.yaml"),
        Some((text, Path::new("fuzz.urdf"))),
    ) {
        let _ = paratol::graph::build(&model);
        let mut data = paratol::kin::Data::new(&model);
        let _ = paratol::sweep::assemble_initial(&model, &mut data);
    }
});
