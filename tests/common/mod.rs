//! What the integration tests share: the binary run in a folder, its output as text, and
//! the third-party robots of `tests/data/third_party`. Each test crate uses a part.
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

/// `tests/data/third_party/<sub>` (`sub` may be empty): the third-party robots the tests
/// use, vendored with their licences and sources (tests/data/third_party/SOURCES.md), so
/// that every test runs on a clean clone.
pub fn third_party(sub: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/third_party")
        .join(sub);
    assert!(dir.is_dir(), "{} is part of the repository", dir.display());
    dir
}
