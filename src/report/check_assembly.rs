//! Why an initial assembly failed, as `check` explains it: each closure that does not
//! meet, its residual, and what to do about it.

use crate::kin::jacobian::closure_mismatches;
use crate::kin::{Assembly, Data};
use crate::model::Model;

/// Why the initial assembly failed: each closure above the tolerance, its residual, and
/// what to do about it.
pub fn not_closed(model: &Model, data: &Data, init: &Assembly) -> String {
    let t = &model.closure_tolerance;
    let open: Vec<String> = closure_mismatches(model, data)
        .iter()
        .filter(|m| !m.within_tolerance)
        .map(|m| {
            let kind = model
                .closures
                .iter()
                .find(|c| c.name == m.closure)
                .map_or("", |c| c.kind.name());
            format!(
                "closure `{}` ({kind}): residual {:.3e} m, {:.3e} rad",
                m.closure, m.residual_m, m.residual_rad
            )
        })
        .collect();
    let small = init.residual_m <= 1e-3 * model.length && init.residual_rad <= 1e-3;
    let what = if small {
        format!(
            "the loops are as closed as this geometry allows: if the frames come from CAD, \
             set `closure_tolerance: {{length: {:.1e} m, angle: {:.1e} rad}}` or more \
             (now {:.1e} m, {:.1e} rad); otherwise correct the closure frames or offsets",
            (init.residual_m * 2.0).max(t.length),
            (init.residual_rad * 2.0).max(t.angle),
            t.length,
            t.angle
        )
    } else {
        "check the closure frames and offsets, or give `workspace: initial:` joint values \
         near an assembled pose"
            .to_string()
    };
    format!(
        "the closures do not meet at the initial configuration, neither directly nor by \
         continuation from it ({} iterations): {}; {what}",
        init.iterations,
        if open.is_empty() {
            "the actuators cannot reach their `workspace.initial` values".to_string()
        } else {
            open.join(", ")
        }
    )
}
