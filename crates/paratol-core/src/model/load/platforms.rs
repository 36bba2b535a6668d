//! `platform:` — one end effector, or several: a list of frame names and glob patterns
//! (`*`, `?`, as in `joints:`), each pattern standing for every link whose name matches,
//! in URDF order (docs/tolerance-file.md, "Several end effectors").

use crate::error::Result;
use crate::model::load::closures::frame;
use crate::model::load::keys::{glob_match, is_pattern};
use crate::model::load::Ctx;
use crate::model::Frame;

/// The end effectors `names` select, in file order (a pattern's matches in URDF order).
/// A pattern that matches no link, or a frame named twice, is an error at its line.
pub(super) fn platforms(cx: &Ctx, names: &[String]) -> Result<Vec<Frame>> {
    let mut out: Vec<Frame> = Vec::new();
    for written in names {
        let keys = ["platform", written.as_str()];
        let found: Vec<String> = if is_pattern(written) {
            let hits: Vec<String> = cx
                .tree
                .links
                .iter()
                .filter(|l| glob_match(written, &l.name))
                .map(|l| l.name.clone())
                .collect();
            if hits.is_empty() {
                return Err(cx.err(
                    &keys,
                    format!(
                        "platform: pattern `{written}` matches no link of robot `{}`",
                        cx.tree.name
                    ),
                ));
            }
            hits
        } else {
            vec![written.clone()]
        };
        for name in found {
            if out.iter().any(|f| f.name == name) {
                return Err(cx.err(
                    &keys,
                    format!("platform: frame `{name}` is named twice (by `{written}` and before)"),
                ));
            }
            out.push(frame(cx, &name, &keys, None)?);
        }
    }
    Ok(out)
}
