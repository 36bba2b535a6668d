//! `worst_robot.yaml`: the worst robot of the geometric-error box (the vertex of the
//! certified lower bound of t*_max at the grid's worst pose) as a tolerance file that
//! `extends:` the design and fixes each bounded joint's `geometric_error` with `value:`
//! (docs/tolerance-file.md, "The worst case over the geometric-error box"). Analysed
//! again (mode single), it reproduces t* = LB at that pose.

use std::fmt::Write as _;
use std::path::Path;

use crate::linear::Layout;
use crate::model::Model;
use crate::sweep::PoseRecord;

/// The file's text; None when the record has no worst case.
pub fn worst_robot_yaml(
    model: &Model,
    layout: &Layout,
    columns: &[String],
    record: &PoseRecord,
    design: &Path,
) -> Option<String> {
    let w = record.analysis.as_ref()?.worst.as_deref()?;
    let at: Vec<String> = columns
        .iter()
        .zip(&record.coords)
        .map(|(c, v)| format!("{c} = {v}"))
        .collect();
    let mut t = String::new();
    let _ = writeln!(
        t,
        "# The worst robot of the geometric-error box of {}: at the pose {}\n\
         # its assembly margin is t* = {} (t*_max there is proven in [{}, {}]).\n\
         # Every bounded geometric error is fixed at the bound this robot takes (SI units).",
        design.display(),
        at.join(", "),
        w.margin.lb,
        w.margin.lb,
        w.margin.ub
    );
    let _ = writeln!(t, "extends: {}", quote(&design.display().to_string()));
    let _ = writeln!(t, "geometric_errors: {{mode: single}}");
    let _ = writeln!(t, "joints:");
    for (i, s) in layout.geometric.iter().enumerate() {
        if model.geometric_bounds[s.at].is_none() {
            continue;
        }
        let v: Vec<String> = (0..6)
            .map(|k| {
                let unit = if k < 3 { "rad" } else { "m" };
                format!("{:e} {unit}", w.robot[6 * i + k])
            })
            .collect();
        let name = &model.tree.joints[s.at].name;
        let _ = writeln!(
            t,
            "  {}:\n    geometric_error: {{min: null, max: null, distribution: null, value: [{}]}}",
            quote(name),
            v.join(", ")
        );
    }
    Some(t)
}

/// A YAML double-quoted scalar (JSON's escapes are YAML's).
fn quote(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| format!("{s:?}"))
}
