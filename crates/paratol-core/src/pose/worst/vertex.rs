//! The lower bound of t*_max: robots at vertices of the box, and the vertex ascent.
//!
//! A point ŷ of the polar set P picks the vertex sᵢ = sign(eᵢᵀŷ), whose t* is at least
//! ŷᵀ(centre + e s) = φ(ŷ) (weak duality, [`super::gauge`]). From a vertex, the ascent
//! solves t*(s), takes the solve's ŷ and moves to its vertex, until the vertex repeats:
//! each step's t* is at least the previous one (φ(ŷ) ≥ ŷᵀ(centre + e s) = t*(s) at the
//! optimum ŷ of s). The incumbent's bound is the proven lower bound of t* at its vertex.

use nalgebra::DVector;

use super::gauge::{evaluate, GaugeValue};
use crate::problem::worst::GaugeData;
use crate::solve::SolveSettings;
use crate::Result;

/// Steps of one vertex ascent at most (it usually stops after two or three).
const ASCENT_STEPS: usize = 20;

/// φ(y) = yᵀcentre + Σᵢ |eᵢᵀy| and the vertex that attains it (sᵢ = ±1).
pub fn phi(data: &GaugeData, y: &DVector<f64>) -> (f64, Vec<f64>) {
    let ey = data.e.transpose() * y;
    let signs: Vec<f64> = ey
        .iter()
        .map(|&v| if v < 0.0 { -1.0 } else { 1.0 })
        .collect();
    (y.dot(&data.centre) + ey.abs().sum(), signs)
}

/// The right-hand side of the robot at vertex `s`.
pub fn rhs_at(data: &GaugeData, s: &[f64]) -> DVector<f64> {
    &data.centre + &data.e * DVector::from_column_slice(s)
}

/// The best robot found so far.
#[derive(Debug, Clone)]
pub struct Incumbent {
    /// A proven lower bound of t* at `signs` (and so of t*_max).
    pub lb: f64,
    /// A proven upper bound of t* at `signs`.
    pub ub_at: f64,
    /// The vertex (±1 per bounded component; empty before the first).
    pub signs: Vec<f64>,
    /// Gauge solves made.
    pub socps: usize,
    /// Vertices evaluated.
    pub vertices: usize,
}

impl Incumbent {
    pub fn new() -> Incumbent {
        Incumbent {
            lb: 0.0,
            ub_at: f64::INFINITY,
            signs: Vec::new(),
            socps: 0,
            vertices: 0,
        }
    }

    /// Evaluates t* at vertex `s` and keeps it if its lower bound is better; returns
    /// the certified value (with the solve's point of P, empty when none).
    pub fn evaluate_vertex(
        &mut self,
        data: &GaugeData,
        s: &[f64],
        settings: &SolveSettings,
    ) -> Result<GaugeValue> {
        let value = evaluate(data, &rhs_at(data, s), None, settings)?;
        self.socps += 1;
        self.vertices += 1;
        if value.lb > self.lb || self.signs.is_empty() {
            self.lb = value.lb.max(self.lb);
            self.ub_at = value.ub;
            self.signs = s.to_vec();
        }
        Ok(value)
    }

    /// The vertex ascent from `s` (module doc).
    pub fn ascend(
        &mut self,
        data: &GaugeData,
        s: Vec<f64>,
        settings: &SolveSettings,
    ) -> Result<()> {
        let mut s = s;
        let mut seen: Vec<Vec<f64>> = Vec::new();
        for _ in 0..ASCENT_STEPS {
            let y = self.evaluate_vertex(data, &s, settings)?.y;
            seen.push(s.clone());
            if y.is_empty() {
                break;
            }
            let (_, next) = phi(data, &y);
            if seen.contains(&next) {
                break;
            }
            s = next;
        }
        Ok(())
    }

    /// A robot `s` met with a point ŷ of P: ŷᵀ(centre + e s) is a lower bound of its t*,
    /// and when that beats the incumbent the ascent climbs from `s`.
    pub fn offer_vertex(
        &mut self,
        data: &GaugeData,
        s: Vec<f64>,
        y: &DVector<f64>,
        settings: &SolveSettings,
    ) -> Result<()> {
        if y.dot(&rhs_at(data, &s)) > self.lb * (1.0 + 1e-9) && s != self.signs {
            self.ascend(data, s, settings)?;
        }
        Ok(())
    }
}

impl Default for Incumbent {
    fn default() -> Self {
        Incumbent::new()
    }
}
