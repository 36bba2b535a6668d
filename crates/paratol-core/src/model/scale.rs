//! Uniform scales of a model's tolerances, for tolerance studies: every geometric error
//! screw times one factor, every clearance bound times another.

use super::Model;

impl Model {
    /// This model with every geometric error multiplied by `geometric` and every
    /// clearance bound by `clearance` (both ≥ 0). Geometric errors drawn from bounds keep
    /// their draw: scaling the bounds [min, max] by s scales the seeded sample by s.
    pub fn with_tolerance_scales(&self, geometric: f64, clearance: f64) -> Model {
        let mut m = self.clone();
        for e in m.geometric_error.iter_mut().flatten() {
            *e *= geometric;
        }
        for b in m.geometric_bounds.iter_mut().flatten() {
            *b = b.scaled(geometric);
        }
        for c in m.clearance.iter_mut().flatten() {
            *c = c.scaled(clearance);
        }
        m
    }
}
