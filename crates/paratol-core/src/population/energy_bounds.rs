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
use super::refine::Goal;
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
    /// The clearance groups over the rows of C_cᵀ and of `at` (first, width, β).
    groups: Vec<(usize, usize, f64)>,
    /// n_c × k: Aᵀ = C_cᵀ Pᵀ (A = P C_c moves the clearances in the passives' null space).
    at: DMatrix<f64>,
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
        let at = &cct * p.transpose();
        Some(EnergyBounds {
            p,
            h_pinv,
            h,
            groups,
            at,
        })
    }

    /// [lower, upper] bounds on E* for closure right-hand side `rhs` (m_c) after at most
    /// `steps` Frank–Wolfe steps (fewer once the width is [`COARSE`]): [`CHEAP_STEPS`] for
    /// every robot, [`FW_STEPS`] for those an order statistic may need.
    ///
    /// With v = P rhs and the clearances x in their balls, E* = min_x F(x),
    /// F(x) = ½ (v − A x)ᵀ H⁺ (v − A x) (the elastic columns close the rest at least
    /// energy). Each F(x) is an upper bound (x feasible); at w = H⁺(v − A x) weak duality
    /// gives (wᵀv − σ(w))₊² / (2 wᵀHw) below, σ(w) = Σ_B β_B ‖(Aᵀw)_B‖, and so does
    /// F(x) − (σ(w) − wᵀA x) (the Frank–Wolfe gap: F is convex). x starts at 0 and moves
    /// towards the ball vertex of −∇F with the exact line search of the quadratic.
    /// It also stops once `goal` decides the bracket (the caller needs no more of it).
    pub fn bounds(&self, rhs: &DVector<f64>, steps: usize, goal: Goal) -> (f64, f64) {
        let v = &self.p * rhs;
        // H w = v to rounding: the elastic columns close rhs (else E_el is unbounded here
        // and F gives no upper bound). A remainder at the level the closures' consistency
        // test allows (rows no variable reaches, see `problem::select::reduce`) is what
        // the solver drops too.
        let w0 = &self.h_pinv * &v;
        let reached = (&self.h * &w0 - &v).norm() <= 10.0 * INCONSISTENT * v.norm();
        let mut x = DVector::zeros(self.at.nrows());
        let mut r = v.clone();
        let mut w = w0;
        let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
        for _ in 0..steps.max(1) {
            let f = 0.5 * r.dot(&w);
            if reached {
                hi = hi.min(f);
            }
            let s_dir = &self.at * &w;
            let mut s = DVector::zeros(x.len());
            let mut sigma = 0.0;
            for &(i, n, beta) in &self.groups {
                let e = s_dir.rows(i, n).norm();
                sigma += beta * e;
                if e > 0.0 {
                    s.rows_mut(i, n).copy_from(&(s_dir.rows(i, n) * (beta / e)));
                }
            }
            let q = w.dot(&(&self.h * &w));
            if q > 0.0 {
                lo = lo.max((w.dot(&v) - sigma).max(0.0).powi(2) / (2.0 * q));
            }
            if reached {
                lo = lo.max(f - (sigma - s_dir.dot(&x)));
            }
            if hi - lo <= COARSE * hi || !reached || goal.decides(lo, hi) {
                break;
            }
            let d = &s - &x;
            let ad = self.at.tr_mul(&d);
            let had = &self.h_pinv * &ad;
            let curv = ad.dot(&had);
            if curv <= 0.0 {
                break;
            }
            let gamma = (ad.dot(&w) / curv).clamp(0.0, 1.0);
            x += &d * gamma;
            r -= &ad * gamma;
            w -= &had * gamma;
        }
        (lo.max(0.0), hi.max(lo.max(0.0)))
    }
}

/// Relative width to which [`EnergyBounds::bounds`] tightens E*'s bracket: as for t*
/// (`margin_bounds::COARSE`), a handful of candidates per order statistic.
pub const COARSE: f64 = 1e-4;

/// Frank–Wolfe steps per bracket: its gap falls like 1/steps from a start within
/// (1/t*)² of E* (the clearances are small against the right-hand side where robots must
/// be forced), so a few dozen reach [`COARSE`] on most robots that matter; the rest may
/// take more, each step a few k-vector products, far cheaper than the energy solve the
/// bracket saves.
pub const FW_STEPS: usize = 400;

/// Frank–Wolfe steps of every robot's first bracket: the first step alone brings it
/// within about (1/t*)² of E*.
pub const CHEAP_STEPS: usize = 2;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::parts::{assembly_margin, elastic_state, PoseSettings};
    use crate::analysis::Robot;
    use crate::population::robots::Robots;
    use crate::problem::SourceSet;

    /// Robots of the IRSbot-2 and the five-bar at their initial pose: each E* the solver
    /// finds lies within the bounds (a wrong sign in the dual bound or a primal point
    /// outside the clearances puts it outside), and the bounds are as tight as promised.
    #[test]
    fn energy_bounds_bracket_the_solver() {
        for path in [
            "../../tolerances/irsbot2.yaml",
            "../../tolerances/five_bar.yaml",
        ] {
            let robot = Robot::load(path.as_ref(), None).unwrap();
            let (model, layout) = (&robot.model, &robot.layout);
            let pose = robot.initial_pose();
            let bounds = EnergyBounds::new(model, layout, &pose.lin).expect("elastic columns");
            let robots = Robots::of(model, layout, 150);
            let (mut forced, mut tight) = (0, 0);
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
                let (lo, hi) = bounds.bounds(&(-&lin.closure_geometric), FW_STEPS, Goal::NONE);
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
                forced += 1;
                tight += usize::from(hi - lo <= COARSE * hi);
            }
            // Frank–Wolfe reaches the coarse width on nearly every forced IRSbot-2 (t* of
            // 15–24: clearances small against the right-hand side); near t* = 1 (the
            // five-bar) the brackets stay valid but wider, and those robots are solved.
            assert!(forced > 0, "{path}: no robot must be forced");
            if path.contains("irsbot2") {
                assert!(tight * 10 >= forced * 9, "{path}: {tight} of {forced}");
            }
        }
    }
}
