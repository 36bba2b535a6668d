//! Cheap two-sided bounds on E* for many right-hand sides at one pose, from the
//! closure rows C = [C_c C_p C_e] (clearance, passive, elastic columns) and the
//! stiffness K of the elastic columns:
//!
//! - without clearances the least energy that closes v is E_el(v) = ½ (Pv)ᵀ H⁺ (Pv),
//!   P = Qᵀ with Q a basis of null(C_pᵀ) and H = P C_e K⁻¹ C_eᵀ Pᵀ (a quadratic form);
//! - the clearances reach rhs/t* on their own, so with an upper bound U ≥ t* ≥ 1 of
//!   t* the rest is elastic: E* ≤ (1 − 1/U)² E_el(rhs);
//! - any y ∈ null(C_pᵀ) gives, by weak duality, E* ≥ (yᵀrhs − σ(y))₊² / (2 yᵀC_eK⁻¹C_eᵀy)
//!   with σ(y) = Σ_B β_B ‖(C_cᵀy)_B‖; y = Pᵀ H⁺ P rhs (the dual of E_el) is used.
//!
//! Like `margin_bounds`, these decide which robots need an energy solve; every reported
//! E* is the solver's.

use nalgebra::{DMatrix, DVector};

use super::margin_bounds::null_of_transpose;
use crate::kin::numeric_zero::ROUNDING;
use crate::linear::{Layout, LinearModel, SourceKind};
use crate::model::Model;
use crate::problem::energy::elastic_blocks;
use crate::problem::select::{select, INCONSISTENT};

/// The bounds of one pose's energy problem.
#[derive(Debug, Clone)]
pub struct EnergyBounds {
    /// k × m_c: P.
    p: DMatrix<f64>,
    /// k × k: H⁺.
    h_pinv: DMatrix<f64>,
    /// k × k: H.
    h: DMatrix<f64>,
    /// n_c × m_c: C_cᵀ, and the clearance groups over its rows (first, width, β).
    cct: DMatrix<f64>,
    groups: Vec<(usize, usize, f64)>,
}

impl EnergyBounds {
    /// None when the pose has no elastic column (E* is then 0 or ∞: solved).
    pub fn new(model: &Model, layout: &Layout, lin: &LinearModel) -> Option<EnergyBounds> {
        let (columns, bounds) = select(model, layout, true);
        let kind = |col: usize| {
            let k = layout.offsets.partition_point(|&o| o <= col) - 1;
            layout.vars[k].kind
        };
        let c = lin.closure.select_columns(columns.layout_col.iter());
        let m = c.nrows();
        let blocks = elastic_blocks(model, layout, &columns);
        if blocks.is_empty() || m == 0 {
            return None;
        }
        // Free columns: the passives, and any elastic column without a stiffness.
        let stiff: Vec<usize> = blocks.iter().flat_map(|(f, _)| *f..*f + 6).collect();
        let passive: Vec<usize> = (0..columns.layout_col.len())
            .filter(|&i| match kind(columns.layout_col[i]) {
                SourceKind::Passive => true,
                SourceKind::Flexibility | SourceKind::Elasticity => !stiff.contains(&i),
                _ => false,
            })
            .collect();
        let q = null_of_transpose(&c, &passive);
        let p = q.transpose();
        // C_e K⁻¹ C_eᵀ, block by block (each K symmetric positive definite).
        let mut g = DMatrix::zeros(m, m);
        for (first, k) in &blocks {
            let ce = c.columns(*first, 6);
            let kinv = k.try_inverse()?;
            g += ce * kinv * ce.transpose();
        }
        let h = &p * g * p.transpose();
        let h = 0.5 * (&h + h.transpose());
        let top = h.amax();
        let h_pinv = h
            .clone()
            .svd(true, true)
            .pseudo_inverse(ROUNDING * top.max(f64::MIN_POSITIVE))
            .ok()?;
        let mut rows = Vec::new();
        let mut groups = Vec::with_capacity(bounds.len());
        for b in &bounds {
            groups.push((rows.len(), b.cols.len(), b.bound));
            rows.extend(b.cols.iter().map(|&col| c.column(col).transpose()));
        }
        let cct = if rows.is_empty() {
            DMatrix::zeros(0, m)
        } else {
            DMatrix::from_rows(&rows)
        };
        Some(EnergyBounds {
            p,
            h_pinv,
            h,
            cct,
            groups,
        })
    }

    /// [lower, upper] bounds on E* for closure right-hand side `rhs` (m_c) given an
    /// upper bound `t_hi` of its t* (> 1: the robot does not assemble rigidly).
    pub fn bounds(&self, rhs: &DVector<f64>, t_hi: f64) -> (f64, f64) {
        let v = &self.p * rhs;
        let w = &self.h_pinv * &v;
        // H w = v to rounding: the elastic columns close rhs (else E_el is unbounded here
        // and these bounds say nothing).
        // H w = v: the elastic columns close rhs, E_el = ½ vᵀw. A remainder at the level
        // the closures' consistency test allows (rows no variable reaches, see
        // `problem::select::reduce`) is what the solver drops too; a larger one means
        // only the clearances reach part of rhs, and E_el gives no upper bound.
        let reached = (&self.h * &w - &v).norm() <= 10.0 * INCONSISTENT * v.norm();
        let e_el = 0.5 * v.dot(&w);
        let hi = if reached && t_hi.is_finite() && t_hi >= 1.0 {
            (1.0 - 1.0 / t_hi).powi(2) * e_el
        } else {
            f64::INFINITY
        };
        let y = self.p.transpose() * &w;
        let s = &self.cct * &y;
        let sigma: f64 = self
            .groups
            .iter()
            .map(|&(i, n, beta)| beta * s.rows(i, n).norm())
            .sum();
        // Weak duality at y = Pᵀw for any w: (yᵀrhs − σ)₊² / (2 yᵀC_eK⁻¹C_eᵀy).
        let q = w.dot(&(&self.h * &w));
        let lo = if q > 0.0 {
            (v.dot(&w) - sigma).max(0.0).powi(2) / (2.0 * q)
        } else {
            0.0
        };
        (lo, hi.max(lo))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::parts::{assembly_margin, elastic_state, PoseSettings};
    use crate::analysis::Robot;
    use crate::population::robots::Robots;
    use crate::problem::SourceSet;

    /// Robots of the IRSbot-2 and the five-bar at their initial pose: each E* the solver
    /// finds lies within the bounds (given its own t*), and the bounds are not vacuous.
    #[test]
    fn energy_bounds_bracket_the_solver() {
        for path in ["tolerances/irsbot2.yaml", "tolerances/five_bar.yaml"] {
            let robot = Robot::load(path.as_ref(), None).unwrap();
            let (model, layout) = (&robot.model, &robot.layout);
            let pose = robot.initial_pose();
            let bounds = EnergyBounds::new(model, layout, &pose.lin).expect("elastic columns");
            let robots = Robots::of(model, layout, 12);
            let settings = PoseSettings::new(SourceSet::All);
            for k in 0..robots.n {
                let lin = pose.lin.with_geometric(&robots.draw(k));
                let t = assembly_margin(model, layout, &lin, &settings)
                    .unwrap()
                    .value;
                if t <= 1.0 {
                    continue;
                }
                let e = elastic_state(model, layout, &lin, &settings)
                    .unwrap()
                    .energy;
                let (lo, hi) = bounds.bounds(&(-&lin.closure_geometric), t);
                assert!(
                    lo <= e * (1.0 + 1e-6),
                    "{path} #{k}: lower {lo} above E* {e}"
                );
                assert!(
                    e <= hi * (1.0 + 1e-6),
                    "{path} #{k}: upper {hi} below E* {e}"
                );
                // The elastic columns close every robot here: the upper bound is finite.
                assert!(hi.is_finite(), "{path} #{k}: [{lo}, {hi}]");
            }
        }
    }
}
