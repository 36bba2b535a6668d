//! The elastic state a max-error problem holds outside the assembly zone: the energy
//! solution's δe*, δb* (the paper's "elastic deformations at the energy solution"), and
//! the proven bound on how far that computed state lies from the exact minimiser.
//!
//! Nothing else is held: every clearance ranges over its whole set (the paper's set
//! literally). An earlier version also held the clearances whose contacts carried load,
//! on the strength of complementary slackness; that is exact only at an exact
//! primal–dual pair, and with the solver's ε-optimal pair it made upper bounds invalid.

/// The elastic state of a pose that does not assemble rigidly, held while the clearances
/// range.
#[derive(Debug, Clone, PartialEq)]
pub struct Held {
    /// E*, J.
    pub energy: f64,
    /// The energy solution over the energy problem's variables (SI); the max-error
    /// problems read its elastic components (δe, δb).
    pub x: Vec<f64>,
    /// A proven bound, in J, on ½(δe* − δe_exact)ᵀK(δe* − δe_exact): the energy distance
    /// of the held state from the exact minimiser (K the stiffnesses; ∞ when no bound
    /// could be proven). See `solve::energy_state`.
    pub state_error: f64,
}
