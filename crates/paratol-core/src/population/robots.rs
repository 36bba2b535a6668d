//! The robots of a population: the geometric-error box of the model and the draws
//! from it, stacked like `Layout::geometric_stack` (6 per geometric source, URDF joint
//! frame, SI).

use nalgebra::{DMatrix, DVector};

use super::draw;
use crate::linear::Layout;
use crate::model::{Distribution, Model};

/// The draws' box and laws; draw k is a pure function of (seed, k).
#[derive(Debug, Clone)]
pub struct Robots {
    pub seed: u64,
    /// Robots drawn (indices 0..n).
    pub n: usize,
    /// The box, 6·n_g each (lo = hi for a fixed `value:`).
    pub lo: DVector<f64>,
    pub hi: DVector<f64>,
    /// Per component: drawn from the truncated normal (else uniform).
    pub normal: Vec<bool>,
    /// `geometric:<joint>:RX` … per component.
    pub names: Vec<String>,
}

impl Robots {
    /// The population of `model` (its `geometric_errors:` spec) with `n` robots.
    pub fn of(model: &Model, layout: &Layout, n: usize) -> Robots {
        let (lo, hi) = layout.geometric_box(model);
        let mut normal = Vec::with_capacity(lo.len());
        for s in &layout.geometric {
            let law = model.geometric_bounds[s.at]
                .as_ref()
                .map_or(Distribution::Uniform, |b| b.distribution);
            normal.extend([law == Distribution::Normal; 6]);
        }
        Robots {
            seed: model.population.seed,
            n,
            lo,
            hi,
            normal,
            names: layout.geometric_names(model),
        }
    }

    /// Geometric components that are drawn (lo < hi).
    pub fn bounded(&self) -> usize {
        self.lo.iter().zip(&self.hi).filter(|(l, h)| l < h).count()
    }

    /// Robot k's geometric errors.
    pub fn draw(&self, k: usize) -> DVector<f64> {
        DVector::from_vec(draw::draw(
            self.seed,
            k as u64,
            self.lo.as_slice(),
            self.hi.as_slice(),
            &self.normal,
        ))
    }

    /// Robots `ks` as the columns of one matrix (6·n_g × ks.len()).
    pub fn matrix(&self, ks: &[usize]) -> DMatrix<f64> {
        let mut g = DMatrix::zeros(self.lo.len(), ks.len());
        for (j, &k) in ks.iter().enumerate() {
            g.set_column(j, &self.draw(k));
        }
        g
    }
}
