//! What the integration tests share: the binary run in a folder, its output as text, and
//! the third-party robots of `../shared/third_party_urdf`. Each test crate uses a part.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The built `paratol` run with `args` in `dir`.
pub fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_paratol"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// `../shared/third_party_urdf/<sub>` (`sub` may be empty), or None with a message naming
/// what is `skipped` when this checkout has none. Under CI (`CI` set) its absence fails.
pub fn shared(sub: &str, skipped: &str) -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/third_party_urdf")
        .join(sub);
    if dir.is_dir() {
        return Some(dir);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "{} is absent and CI is set: {skipped} must run",
        dir.display()
    );
    // Written to the process's stderr directly, past the test harness's capture, so that
    // a normal `cargo test` run shows the skip.
    let message = format!("{} not found: skipping {skipped}\n", dir.display());
    let _ = std::io::Write::write_all(&mut std::io::stderr(), message.as_bytes());
    None
}
