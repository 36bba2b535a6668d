//! The worst case over the geometric-error box (docs/tolerance-file.md, "The worst case
//! over the geometric-error box"): every bounded geometric-error component is a bounded
//! variable instead of a draw.
//!
//! - [`margin`]: t*_max, certified [LB, UB], and the worst robot (a vertex of the box);
//!   method in [`faces`], lower bounds in [`vertex`], one certified solve in [`gauge`];
//! - [`pose`]: with the largest orientation and position errors over every robot of the
//!   box that assembles with rigid links (the max-error set with the bounded geometric
//!   components as variables, the certified branch and bound of [`crate::solve::bnb`]).

pub mod faces;
pub mod gauge;
pub mod margin;
pub mod pose;
pub mod vertex;

pub use faces::StopReason;
pub use margin::{worst_margin, EveryRobot, WorstMargin, WorstStatus, MARGIN_GAP, WORST_MAX_FACES};
pub use pose::{analyse_worst, WorstPose};

#[cfg(test)]
mod tests;

use crate::model::{GeomMode, Model};
use crate::problem::SourceSet;

/// The requests the worst case cannot answer, as a clear usage error: mode `worst` with
/// clearances only (the geometric errors are off there), and `assemble: every_robot`
/// without mode `worst`.
pub fn check_request(model: &Model, sets: &[SourceSet]) -> crate::Result<()> {
    let file = model.sources.sidecar.display();
    let worst = model.population.mode == GeomMode::Worst;
    if worst && !sets.contains(&SourceSet::All) {
        return Err(crate::Error::Usage(format!(
            "{file}: geometric errors in mode `worst` with `--sources clearances`: the \
             clearance-only study has no geometric errors, so there is no worst case over \
             them; use `--sources all` or `--sources both`"
        )));
    }
    if model.requirements.every_robot && !worst {
        return Err(crate::Error::Usage(format!(
            "{file}: requirement `assemble: every_robot` needs the worst case over the \
             geometric-error box: add `geometric_errors: {{mode: worst}}` or run with \
             `--geometric-errors worst`"
        )));
    }
    Ok(())
}
