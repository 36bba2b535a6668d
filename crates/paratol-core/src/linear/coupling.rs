//! The linear-model row of a `<mimic>` coupling (docs/tolerance-file.md): to first order
//! (δq_f − multiplier · δq_l) / scale = 0, where a joint's δq is what turns (slides) its
//! child about (along) its axis against its frame before the motion: its passive motion,
//! and the axial component (RZ, or TZ for a slide, of the aligned frame, whose z is the
//! axis) of its clearance and elasticity. That is the linearisation of
//! [`crate::kin::coupling::residual`], which reads the same turn from the placements.

use nalgebra::DMatrix;

use super::sources::SourceKind;
use super::Layout;
use crate::kin::Data;
use crate::model::{Coupling, Model};

/// (1 × n row over the layout's variables, right-hand side): the measured residual left
/// by the assembly when it is above rounding (a mismatch within `closure_tolerance`).
pub fn rows(model: &Model, data: &Data, layout: &Layout, c: &Coupling) -> (DMatrix<f64>, f64) {
    let mut row = DMatrix::zeros(1, layout.n);
    let axial = if c.slide { 5 } else { 2 };
    for (joint, weight) in [(c.follower, 1.0), (c.leader, -c.multiplier)] {
        for (s, &col) in layout.vars.iter().zip(&layout.offsets) {
            if s.at != joint {
                continue;
            }
            let k = match s.kind {
                SourceKind::Passive => col,
                SourceKind::Clearance | SourceKind::Elasticity => col + axial,
                _ => continue,
            };
            row[(0, k)] += weight / c.scale;
        }
    }
    let r = crate::kin::coupling::residual(model, data, c);
    let rounding = crate::kin::numeric_zero::ROUNDING;
    (row, if r.abs() > rounding { r } else { 0.0 })
}
