//! The line of the second closure that takes an existing name: its entry is
//! found by following the entries before it through the text, in file order
//! (`closures:` first, then the Extended-URDF `closed_loop:` pairs).

use super::load::Ctx;
use super::sidecar::SidecarFile;
use crate::error::Error;

/// "two closures are named …" at the `i`-th closure (0-based, in load order).
pub(super) fn error(cx: &Ctx, file: &SidecarFile, i: usize, name: &str) -> Error {
    let n = file.closures.len();
    let mut keys: Vec<&str> = Vec::new();
    if i < n {
        keys.push("closures");
        for c in &file.closures[..i] {
            keys.extend([c.a.as_str(), c.b.as_str()]);
        }
        keys.push(file.closures[i].a.as_str());
    } else {
        keys.push("closed_loop");
        for (a, b) in &file.closed_loop[..i - n] {
            keys.extend([a.as_str(), b.as_str()]);
        }
        keys.push(file.closed_loop[i - n].0.as_str());
    }
    cx.err(
        &keys,
        format!("two closures are named `{name}`; give them different `name`s"),
    )
}
