//! The geometric figure of the tolerance study over a population (mode `draws`): robot
//! k needs s·r_k ≤ 1 to assemble everywhere (r_k its worst t* over the grid, see
//! [`super::curve`]), so the largest scale at which the `yield:` target (99 % without
//! one) of the drawn robots does is the yield curve's step at that target's rank
//! ([`scale_for_yield`]; the figure is its inverse). A statistic of the drawn
//! robots: the yield at each scale is reported with its 95 % interval.

use super::curve::{scale_for_yield, yield_at};
use super::run::{population, Sizes};
use crate::analysis::{PoseSettings, Robot};
use crate::kin::Assembly;
use crate::model::Model;
use crate::problem::SourceSet;
use crate::sweep::study::{Basis, Geometric, MarginFigure};
use crate::sweep::study_modes::YieldJson;
use crate::Result;

/// The population's figure, for a yield target in (0, 1].
pub struct Population {
    pub target: f64,
}

impl Population {
    /// The target of `model`: its `yield:` requirement, else 99 %.
    pub fn of(model: &Model) -> Population {
        Population {
            target: model.requirements.yield_fraction.unwrap_or(0.99),
        }
    }
}

/// The worst t* over the grid of each drawn robot (NaN: unknown), or why the study has
/// no yield curve to read.
fn robot_margins(
    model: &Model,
    assemblies: &[Option<Assembly>],
    threads: usize,
) -> Result<Vec<f64>> {
    let file = model.sources.sidecar.display();
    let draws = model.population.draws.ok_or_else(|| {
        crate::Error::Usage(format!(
            "{file}: geometric_errors mode `draws` needs a number of robots: \
             `geometric_errors: {{mode: draws, draws: N}}` or --draws N"
        ))
    })?;
    let robot = Robot::new(model.clone());
    let pool = crate::sweep::worker_pool(threads)?;
    let sizes = Sizes {
        draws,
        error_draws: 0,
    };
    let settings = PoseSettings::new(SourceSet::All);
    let result = population(&robot, assemblies, sizes, &settings, &pool, &|| {})?;
    if !result.homogeneous {
        return Err(crate::Error::Usage(format!(
            "{file}: a closure mismatch enters the assembly problem, so t* does not scale with \
             the geometric tolerances and a population has no yield curve to study; use \
             geometric_errors mode `single` or `worst`"
        )));
    }
    Ok(result.worst)
}

impl Geometric for Population {
    fn basis(&self) -> Basis {
        Basis::Population
    }
    fn figure(
        &self,
        model: &Model,
        assemblies: &[Option<Assembly>],
        threads: usize,
    ) -> Result<MarginFigure> {
        let worst = robot_margins(model, assemblies, threads)?;
        let n = worst.len();
        // 1 / the curve's scale for the target (∞: no scale reaches it; 0: any does).
        let value = match scale_for_yield(&worst, self.target) {
            Some(s) if s.is_infinite() => 0.0,
            Some(s) => 1.0 / s,
            None => f64::INFINITY,
        };
        let y = yield_at(&worst, 1.0);
        Ok(MarginFigure {
            value,
            lb: None,
            at: Vec::new(),
            assembled: y.map_or(0, |y| y.count),
            of: n,
            certified: false,
            yield_: y.map(|f| YieldJson {
                count: f.count,
                n: f.n,
                value: f.value,
                lo: f.lo,
                hi: f.hi,
            }),
            target: Some(self.target),
        })
    }
}
