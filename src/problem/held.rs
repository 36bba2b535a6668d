//! The elastic state a max-error problem holds outside the assembly zone, read off the
//! energy solution (its primal values and the duals of its clearance cones).

use super::energy::EnergyProblem;

/// The elastic state of a pose that does not assemble rigidly, held while the clearances
/// range (the paper's "δe, δb at the energy solution").
///
/// With δe = δe* fixed, every feasible clearance state is a minimiser of the energy, so
/// complementary slackness with the energy duals applies to all of them: a clearance
/// whose contact carries load (non-zero cone dual) sits at the one contact point the
/// load exposes, in every such state. Those clearances are held at the energy solution;
/// the unloaded ones range over their whole sets. This is the paper's set exactly, and
/// unlike the raw form (δe fixed, every clearance free) it has an interior for the
/// solver: the raw set only touches the loaded clearances' boundaries.
#[derive(Debug, Clone, PartialEq)]
pub struct Held {
    /// E*, J.
    pub energy: f64,
    /// The energy solution over the energy problem's variables (SI).
    pub x: Vec<f64>,
    /// Per clearance bound of the energy problem: its contact carries load.
    pub loaded: Vec<bool>,
}

/// A clearance contact is loaded when its dual, times the clearance (a work, J), exceeds
/// this fraction of the largest one. Over the IRSbot-2 grid (17 952 contacts) the ratios
/// fall in two clusters, solver noise at 1e-16 … 1e-13 and loads at 1e-9 … 1, with a
/// thin tail between. A contact wrongly left free only makes the set larger (the upper
/// bound stays valid, the SOCPs get harder), so the threshold sits at the top of the
/// valley: with 1e-10 instead, every bound of that grid moves by less than 2e-7 rad and
/// 2e-8 m, well inside the gaps.
pub const LOADED: f64 = 1e-8;

impl Held {
    /// From the energy problem's primal x and dual z (SI, Clarabel's convention).
    pub fn from_energy(en: &EnergyProblem, energy: f64, x: &[f64], z: &[f64]) -> Held {
        let work: Vec<f64> = en
            .clearances
            .iter()
            .map(|(b, row)| {
                let load = if b.cols.len() == 1 {
                    z[*row].abs().max(z[row + 1].abs())
                } else {
                    z[row + 1..row + 1 + b.cols.len()]
                        .iter()
                        .map(|v| v * v)
                        .sum::<f64>()
                        .sqrt()
                };
                load * b.bound
            })
            .collect();
        let largest = work.iter().copied().fold(0.0, f64::max);
        Held {
            energy,
            x: x.to_vec(),
            loaded: work
                .iter()
                .map(|&w| largest > 0.0 && w > LOADED * largest)
                .collect(),
        }
    }
}
