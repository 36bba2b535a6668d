//! The worst case at one pose: t*_max with the worst robot, and the largest orientation
//! and position errors over every robot of the box that assembles with rigid links.

use std::time::Instant;

use nalgebra::DVector;

use super::margin::{worst_margin, WorstMargin};
use crate::linear::{Layout, LinearModel};
use crate::model::Model;
use crate::pose::effectors::max_over;
use crate::pose::parts::{bound_of, certified_bound, no_bound, part_gap, ErrorBound, PoseSettings};
use crate::problem::max_error::max_errors_box;
use crate::problem::worst::{assembly_gauge, GeometricBox};
use crate::problem::{ErrorPart, MaxErrorProblem};
use crate::solve::BoundStatus;
use crate::Result;

/// Every worst-case figure of one pose.
#[derive(Debug, Clone)]
pub struct WorstPose {
    pub margin: WorstMargin,
    /// The worst robot (the vertex of the lower bound): the whole geometric stack in
    /// `Layout::geometric` order, SI, URDF joint frames.
    pub robot: DVector<f64>,
    /// Over every robot of the box that assembles rigidly (clearances at scale 1, no
    /// elastic term); `worst` holds the robot's geometric errors with the clearances.
    pub orientation: ErrorBound,
    pub position: ErrorBound,
    /// Solves made for this pose's worst case.
    pub socps: usize,
    pub seconds: f64,
}

/// The worst case of the pose whose linear model is `lin`.
pub fn analyse_worst(
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    settings: &PoseSettings,
) -> Result<WorstPose> {
    let clock = Instant::now();
    let gbox = GeometricBox::of(model, layout);
    let data = assembly_gauge(model, layout, lin, &gbox);
    let cap = settings.solve.max_socps.min(super::margin::WORST_MAX_FACES);
    let margin = worst_margin(&data, &settings.solve, cap)?;
    let robot = gbox.vertex(&margin.signs);
    let parts = [ErrorPart::Orientation, ErrorPart::Position];
    // Each end effector's worst case, and their maximum (docs/tolerance-file.md,
    // "Several end effectors").
    let (mut per_o, mut per_p) = (Vec::new(), Vec::new());
    for lk in crate::pose::effectors::effector_models(lin) {
        let [me_o, me_p] = max_errors_box(model, layout, &lk, &gbox, parts);
        per_o.push(worst_error(
            model, layout, &me_o, parts[0], &gbox, settings,
        )?);
        per_p.push(worst_error(
            model, layout, &me_p, parts[1], &gbox, settings,
        )?);
    }
    let orientation = max_over(&per_o.iter().collect::<Vec<_>>(), part_gap(model, parts[0]));
    let position = max_over(&per_p.iter().collect::<Vec<_>>(), part_gap(model, parts[1]));
    Ok(WorstPose {
        socps: margin.socps + orientation.socps + position.socps,
        margin,
        robot,
        orientation,
        position,
        seconds: clock.elapsed().as_secs_f64(),
    })
}

/// The certified bound over the max-error set of the box, to the file's gap, with the
/// worst state's geometric entries moved from the centre offsets to the robot's values.
fn worst_error(
    model: &Model,
    layout: &Layout,
    me: &MaxErrorProblem,
    part: ErrorPart,
    gbox: &GeometricBox,
    settings: &PoseSettings,
) -> Result<ErrorBound> {
    if !me.consistent {
        return Ok(no_bound(BoundStatus::Infeasible, me));
    }
    let gap = part_gap(model, part);
    let bound = certified_bound(me, gap, &settings.solve, &[])?;
    let mut out = bound_of(bound, me);
    if out.worst.len() == me.all.layout_col.len() {
        for (v, &col) in out.worst.iter_mut().zip(&me.all.layout_col) {
            if col >= layout.n {
                *v += gbox.centre[col - layout.n];
            }
        }
    }
    Ok(out)
}
