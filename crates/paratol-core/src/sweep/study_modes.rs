//! The geometric figure of the tolerance study over every robot of the geometric-error
//! box (mode `worst`; the population's is `population::study`).
//!
//! t*_max, the largest t* over the box, is a gauge of the box's right-hand sides too, so
//! t*_max(s) = s·t*_max(1) and t*_max(s, k) = (s/k)·t*_max(1, 1). With LB and UB its
//! certified bounds at the worst pose, every robot of the box assembles everywhere at
//! geometric scales up to 1 / max UB (a proof), and above 1 / max LB some robot of the box
//! does not (the vertex of the LB is that robot).

use serde::Serialize;

use super::study::{Basis, Geometric, MarginFigure};
use super::PoseSettings;
use crate::kin::Assembly;
use crate::linear::Layout;
use crate::model::Model;
use crate::pose::worst::{worst_margin, EveryRobot, WorstMargin, WORST_MAX_FACES};
use crate::problem::worst::{assembly_gauge, GeometricBox};
use crate::problem::SourceSet;
use crate::Result;

/// A fraction of the drawn robots with its 95 % Wilson interval.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct YieldJson {
    pub count: usize,
    pub n: usize,
    pub value: f64,
    pub lo: f64,
    pub hi: f64,
}

/// t*_max with certified bounds at every pose of the grid (None where unreachable).
pub fn worst_margins(
    model: &Model,
    assemblies: &[Option<Assembly>],
    threads: usize,
) -> Result<Vec<(Vec<f64>, Option<WorstMargin>)>> {
    let layout = Layout::new(model);
    let settings = PoseSettings::new(SourceSet::All);
    let gbox = GeometricBox::of(model, &layout);
    let cap = settings.solve.max_socps.min(WORST_MAX_FACES);
    super::study::at_assembled_poses(model, assemblies, threads, |layout, lin| {
        worst_margin(
            &assembly_gauge(model, layout, lin, &gbox),
            &settings.solve,
            cap,
        )
    })
}

/// The worst case's figure: max UB of t*_max over the grid, its max LB beside it.
pub struct WorstCase;

impl Geometric for WorstCase {
    fn basis(&self) -> Basis {
        Basis::WorstCase
    }
    fn figure(
        &self,
        model: &Model,
        assemblies: &[Option<Assembly>],
        threads: usize,
    ) -> Result<MarginFigure> {
        let mut out = MarginFigure {
            value: f64::NEG_INFINITY,
            lb: Some(f64::NEG_INFINITY),
            at: Vec::new(),
            assembled: 0,
            of: 0,
            certified: true,
            yield_: None,
            target: None,
        };
        for (at, m) in worst_margins(model, assemblies, threads)? {
            let Some(m) = m else { continue };
            // An unknown bound (NaN) counts as +∞: it is not a pass.
            let ub = if m.ub.is_nan() { f64::INFINITY } else { m.ub };
            out.lb = out.lb.map(|l| l.max(m.lb));
            if ub > out.value {
                out.value = ub;
                out.at = at;
            }
            out.of += 1;
            out.certified &= m.status.is_certified();
            out.assembled += usize::from(m.every_robot() == EveryRobot::Yes);
        }
        Ok(out)
    }
}
