//! Uniform scales of a model's tolerances, for tolerance studies: every geometric error
//! screw times one factor, every clearance bound times another.

use super::{Clearance, Model};

impl Model {
    /// This model with every geometric error multiplied by `geometric` and every
    /// clearance bound by `clearance` (both ≥ 0). Geometric errors drawn from bounds keep
    /// their draw: scaling the bounds [min, max] by s scales the seeded sample by s.
    pub fn with_tolerance_scales(&self, geometric: f64, clearance: f64) -> Model {
        let mut m = self.clone();
        for e in m.geometric_error.iter_mut().flatten() {
            *e *= geometric;
        }
        for c in m.clearance.iter_mut().flatten() {
            *c = match *c {
                Clearance::Axisymmetric {
                    radial_rotation,
                    axial_rotation,
                    radial_translation,
                    axial_translation,
                } => Clearance::Axisymmetric {
                    radial_rotation: radial_rotation * clearance,
                    axial_rotation: axial_rotation * clearance,
                    radial_translation: radial_translation * clearance,
                    axial_translation: axial_translation * clearance,
                },
                Clearance::Box(b) => Clearance::Box(b.map(|v| v * clearance)),
            };
        }
        m
    }
}
