//! One notion of "numerically zero" for every rank, null-space and redundancy decision
//! (mobility, redundant closure rows, passive elimination, one-point sets).
//!
//! Decisions are made on the *unprojected* data (the closure Jacobian, or the closure rows
//! of the linear model before any elimination), made dimensionless by a characteristic
//! length L of the robot: translation rows are divided by L and length columns (prismatic
//! motions, translation clearances) multiplied by L, so that every entry is O(1) and a
//! singular value compares with the largest one, σ_ref, of that weighted matrix. A singular
//! value is zero when it is at most `relative · σ_ref`, where `relative` is the larger of
//! the rounding level [`ROUNDING`] and the model's relative closure tolerance (how well the
//! geometry is known: the stated `closure_tolerance`, lengths over L and angles): a motion
//! that the closures block only within that tolerance cannot be told from a free one.
//! Singular values within a factor [`GAP`] of that line are reported, never decided
//! silently.
//!
//! Measured with `examples/spectra.rs` (weighted closure Jacobian at the initial assembly,
//! σ/σ_ref): rounding noise ≤ 8e-17 on the three bundled robots, the Omnid delta, the ten
//! Gepetto robots that load and assemble, and the hexapod and SPM fixtures (≤ 6.5e-16 at
//! other poses and before the final polish); the smallest signal is 3.2e-4 (Gepetto planar
//! delta, L = 0.123 m, zero line 8.1e-6), then 3.1e-3 (digit_like). After the passive
//! elimination of `problem::eliminate` the remainder of exactly absorbed actuator play is
//! 7.9e-16 of σ_ref (five-bar with motor play, tests/fixtures/five_bar_motor_play.yaml). A CAD export of a 3-RRR spherical
//! manipulator whose axes miss the centre by 0.07–0.34 µm (tests/fixtures/spm_3rrr_cad.urdf,
//! L = 0.141 m) has three spurious values 1.2e-6, 5.4e-7, 2.3e-7 against a zero line of
//! 7.1e-6 and a smallest signal of 0.51. [`ROUNDING`] sits 350× above the noise; the
//! default zero line (1e-6 … 8e-6) sits 40× below the smallest signal and 6× above the
//! CAD offsets.

use nalgebra::DMatrix;

use super::sources::{Source, SourceKind};
use crate::model::{JointKind, Model};

/// Relative rounding level of a weighted closure matrix or of one projection of it:
/// 1024 ε ≈ 2.3e-13 (measured noise ≤ 6.5e-16 = 3 ε).
pub const ROUNDING: f64 = 1024.0 * f64::EPSILON;

/// Singular values in (zero, GAP · zero] are near the line: counted as signal, and reported.
pub const GAP: f64 = 10.0;

// L is computed where the model is loaded (the loader needs it); its home is the model.
pub use crate::model::placements::characteristic_length;

/// The zero line of one model: its characteristic length and relative uncertainty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Zero {
    /// L, m.
    pub length: f64,
    /// max(ROUNDING, closure tolerance in lengths / L, in angles).
    pub relative: f64,
}

impl Zero {
    pub fn of(model: &Model) -> Zero {
        let t = &model.closure_tolerance;
        let l = model.length;
        Zero {
            length: l,
            relative: ROUNDING.max(t.length / l).max(t.angle),
        }
    }

    /// The absolute line for singular values of a weighted matrix whose largest singular
    /// value is `reference`, after operations that amplify rounding by `amplification`
    /// (the condition number of an eliminated block; 1 for raw data).
    pub fn line(&self, reference: f64, amplification: f64) -> f64 {
        reference * self.relative.max(ROUNDING * amplification.max(1.0))
    }

    /// Row weights of the stacked closure rows: 1 for rotation rows, 1/L for translation rows.
    pub fn closure_rows(&self, model: &Model) -> Vec<f64> {
        let mut w = Vec::new();
        for c in &model.closures {
            // Each block: its angular rows, then its linear ones (lengths).
            w.extend(std::iter::repeat_n(1.0, c.kind.angular_rows()));
            w.extend(std::iter::repeat_n(1.0 / self.length, c.kind.linear_rows()));
        }
        w
    }

    /// Weight of component k of a [rotation; translation] screw row.
    pub fn screw_row(&self, k: usize) -> f64 {
        if k < 3 {
            1.0
        } else {
            1.0 / self.length
        }
    }

    /// Column weights over q: 1 for a rotation, L for a prismatic motion.
    pub fn joint_columns(&self, model: &Model) -> Vec<f64> {
        model
            .tree
            .q_joint
            .iter()
            .map(|&j| match model.tree.joints[j].kind {
                JointKind::Prismatic => self.length,
                _ => 1.0,
            })
            .collect()
    }

    /// Column weights over the linear model's variables, the variable sources `vars` in
    /// layout order (`Layout::vars`): components 0..3 of a 6-wide source are rotations,
    /// 3..6 translations; a passive motion as its joint.
    pub fn layout_columns(&self, model: &Model, vars: &[Source]) -> Vec<f64> {
        let mut w = Vec::with_capacity(vars.iter().map(Source::width).sum());
        for s in vars {
            if s.width() == 1 {
                let prismatic = s.kind == SourceKind::Passive
                    && model.tree.joints[s.at].kind == JointKind::Prismatic;
                w.push(if prismatic { self.length } else { 1.0 });
            } else {
                w.extend((0..s.width()).map(|k| if k < 3 { 1.0 } else { self.length }));
            }
        }
        w
    }
}

/// D_r A D_c.
pub fn weighted(a: &DMatrix<f64>, rows: &[f64], cols: &[f64]) -> DMatrix<f64> {
    DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| rows[i] * a[(i, j)] * cols[j])
}

/// How one singular value was decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decision {
    /// At or below the zero line: a free direction.
    Zero,
    /// Above it but within [`GAP`]: counted as signal, reported.
    NearLine,
    Signal,
}

/// The decision on one spectrum (singular values in decreasing order).
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    pub rank: usize,
    pub line: f64,
    pub decisions: Vec<Decision>,
}

impl Spectrum {
    pub fn new(singular: &[f64], line: f64) -> Spectrum {
        let decisions: Vec<Decision> = singular
            .iter()
            .map(|&s| {
                if s <= line {
                    Decision::Zero
                } else if s <= GAP * line {
                    Decision::NearLine
                } else {
                    Decision::Signal
                }
            })
            .collect();
        Spectrum {
            rank: decisions.iter().filter(|&&d| d != Decision::Zero).count(),
            line,
            decisions,
        }
    }

    /// Indices whose singular value lies between the rounding level and GAP · line:
    /// neither clearly noise nor clearly signal.
    pub fn between(&self, singular: &[f64], reference: f64) -> Vec<usize> {
        (0..singular.len())
            .filter(|&i| singular[i] > ROUNDING * reference && singular[i] <= GAP * self.line)
            .collect()
    }
}

/// Singular values (decreasing) with the matching right singular vectors as columns of
/// V (n × n; rows of A padded with zeros so that the basis is complete).
pub fn svd_full(a: &DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (m, n) = a.shape();
    if n == 0 {
        // No joint variable: nothing to decompose (nalgebra refuses an empty matrix).
        return (Vec::new(), DMatrix::zeros(m, 0), DMatrix::zeros(0, 0));
    }
    let size = m.max(n);
    let mut padded = DMatrix::zeros(size, n);
    padded.rows_mut(0, m).copy_from(a);
    let svd = padded.svd(true, true);
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&i, &j| svd.singular_values[j].total_cmp(&svd.singular_values[i]));
    let u = svd.u.unwrap_or_else(|| DMatrix::zeros(size, n));
    let vt = svd.v_t.unwrap_or_else(|| DMatrix::zeros(n, n));
    let s: Vec<f64> = order.iter().map(|&i| svd.singular_values[i]).collect();
    let mut v = DMatrix::zeros(n, order.len());
    let mut uu = DMatrix::zeros(m, order.len());
    for (k, &i) in order.iter().enumerate() {
        v.column_mut(k).copy_from(&vt.row(i).transpose());
        uu.column_mut(k).copy_from(&u.column(i).rows(0, m));
    }
    (s, uu, v)
}

/// Indices of the largest components of a unit vector (above a third of the largest).
pub fn main_components(v: &[f64]) -> Vec<usize> {
    let big = v.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    (0..v.len())
        .filter(|&i| big > 0.0 && v[i].abs() >= big / 3.0)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn singular_values_are_zero_near_or_signal_against_the_line() {
        let s = [1.0, 0.5, 5e-6, 1e-7, 1e-17];
        let sp = Spectrum::new(&s, 1e-6);
        assert_eq!(sp.rank, 3);
        use Decision::*;
        assert_eq!(sp.decisions, vec![Signal, Signal, NearLine, Zero, Zero]);
        // Reported: the two between rounding and 10 × the line, not the rounding itself.
        assert_eq!(sp.between(&s, 1.0), vec![2, 3]);
    }

    #[test]
    fn weights_make_lengths_commensurate_with_angles() {
        let z = Zero {
            length: 0.5,
            relative: 1e-6,
        };
        assert_eq!((z.screw_row(2), z.screw_row(3)), (1.0, 2.0));
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.25, 1.0]);
        // Row 2 is a translation (× 1/L), column 2 a length (× L).
        let w = weighted(&a, &[1.0, 2.0], &[1.0, 0.5]);
        assert_eq!(w, DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.5, 1.0]));
        // The line never drops below rounding, however well the geometry is known.
        let exact = Zero {
            length: 1.0,
            relative: 0.0,
        };
        assert_eq!(exact.line(2.0, 1.0), 2.0 * ROUNDING);
        assert_eq!(exact.line(2.0, 1e3), 2.0 * ROUNDING * 1e3);
    }
}
