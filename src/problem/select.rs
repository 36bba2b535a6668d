//! What the three problems share: which columns of the linear model become
//! variables, the clearance cones over them, and the closure equalities with
//! their redundant rows removed.

use nalgebra::{DMatrix, DVector};

use crate::linear::{Layout, LinearModel, SourceKind};
use crate::model::{Clearance, Model};

/// Which error sources an analysis takes into account.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SourceSet {
    /// Geometric errors, clearances, link flexibility and joint elasticity.
    #[default]
    All,
    /// Clearances only: geometric errors and elastic deformations are zero
    /// (the paper's bottom row of Fig. 5).
    Clearances,
}

impl SourceSet {
    pub fn name(self) -> &'static str {
        match self {
            SourceSet::All => "all",
            SourceSet::Clearances => "clearances",
        }
    }
}

/// The problem variables: a subset of the linear model's columns.
#[derive(Debug, Clone, Default)]
pub struct Columns {
    /// Column of the linear model for each problem variable.
    pub layout_col: Vec<usize>,
    pub names: Vec<String>,
    /// Typical magnitude of each variable (solver scaling hint).
    pub scale: Vec<f64>,
}

/// One clearance bound on the selected columns: ‖x\[cols\]‖ ≤ bound (a second-order cone
/// for two columns, a pair of inequalities for one).
#[derive(Debug, Clone)]
pub struct Bound {
    /// Problem-variable indices (1 or 2).
    pub cols: Vec<usize>,
    pub bound: f64,
}

/// Typical clearance angle and length of a model (for scaling hints).
fn typical(model: &Model) -> (f64, f64) {
    let (mut ang, mut lin) = (Vec::new(), Vec::new());
    for c in model.clearance.iter().flatten() {
        let v = match *c {
            Clearance::Axisymmetric {
                radial_rotation,
                axial_rotation,
                radial_translation,
                axial_translation,
            } => [
                radial_rotation,
                radial_rotation,
                axial_rotation,
                radial_translation,
                radial_translation,
                axial_translation,
            ],
            Clearance::Box(b) => b,
        };
        ang.extend(v[..3].iter().copied().filter(|&x| x > 0.0));
        lin.extend(v[3..].iter().copied().filter(|&x| x > 0.0));
    }
    let median = |mut v: Vec<f64>, default: f64| {
        if v.is_empty() {
            return default;
        }
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    (median(ang, 1e-4), median(lin, 1e-5))
}

/// The bound of each clearance component (0 = no variable), aligned frame.
pub fn component_bounds(c: &Clearance) -> [f64; 6] {
    match *c {
        Clearance::Axisymmetric {
            radial_rotation: rr,
            axial_rotation: ra,
            radial_translation: tr,
            axial_translation: ta,
        } => [rr, rr, ra, tr, tr, ta],
        Clearance::Box(b) => b,
    }
}

/// The clearance component (aligned frame, rotation first) that a passive joint's free
/// motion absorbs, if the joint is passive.
fn absorbed_component(model: &Model, joint: usize) -> Option<usize> {
    if model.roles[joint] != crate::model::JointRole::Passive {
        return None;
    }
    match model.tree.joints[joint].kind {
        crate::model::JointKind::Prismatic => Some(5),
        k if k.is_rotational() => Some(2),
        _ => None,
    }
}

/// Select the variables: clearance components with a non-zero bound, passive
/// motions, and — when `elastic` — link flexibility and joint elasticity.
/// Returns the columns and the clearance bounds over them.
pub fn select(model: &Model, layout: &Layout, elastic: bool) -> (Columns, Vec<Bound>) {
    let (ang, lin) = typical(model);
    let names = layout.variable_names(model);
    let mut cols = Columns::default();
    let mut bounds = Vec::new();
    let push = |cols: &mut Columns, col: usize, scale: f64| {
        cols.layout_col.push(col);
        cols.names.push(names[col].clone());
        cols.scale.push(scale);
        cols.layout_col.len() - 1
    };
    for (s, &off) in layout.vars.iter().zip(&layout.offsets) {
        match s.kind {
            SourceKind::Clearance => {
                let c = model.clearance[s.at].as_ref().expect("clearance source");
                let mut b = component_bounds(c);
                // Play along a passive joint's own motion (axial rotation of a revolute,
                // axial translation of a prismatic) is the same screw as that motion,
                // which is free: it changes nothing and has no variable.
                if let Some(k) = absorbed_component(model, s.at) {
                    b[k] = 0.0;
                }
                let radial = matches!(c, Clearance::Axisymmetric { .. });
                let mut k = 0;
                while k < 6 {
                    let typ = if k < 3 { ang } else { lin };
                    let pair = radial && (k == 0 || k == 3);
                    let width = if pair { 2 } else { 1 };
                    if b[k] > 0.0 {
                        let scale = b[k].min(10.0 * typ);
                        let idx: Vec<usize> = (k..k + width)
                            .map(|i| push(&mut cols, off + i, scale))
                            .collect();
                        bounds.push(Bound {
                            cols: idx,
                            bound: b[k],
                        });
                    }
                    k += width;
                }
            }
            SourceKind::Passive => {
                let prismatic = model.tree.joints[s.at].kind == crate::model::JointKind::Prismatic;
                push(&mut cols, off, if prismatic { lin } else { ang });
            }
            SourceKind::Flexibility | SourceKind::Elasticity if elastic => {
                for i in 0..6 {
                    push(&mut cols, off + i, if i < 3 { ang } else { lin });
                }
            }
            _ => {}
        }
    }
    (cols, bounds)
}

/// The closure equalities `a x = b` over the selected columns, with linearly
/// dependent rows removed through an SVD: `a = U_rᵀ C`, `b = U_rᵀ rhs`.
#[derive(Debug, Clone)]
pub struct Equalities {
    /// r × n_sel.
    pub a: DMatrix<f64>,
    /// r.
    pub b: DVector<f64>,
    /// m_c × r: duals of the original closure rows = `map` · duals of the reduced rows
    /// (the minimum-norm choice in hyperstatic directions).
    pub map: DMatrix<f64>,
    /// ‖U_0ᵀ rhs‖ relative to ‖rhs‖: how far the right-hand side is from what any
    /// choice of the variables can reach. Above [`INCONSISTENT`] the closures cannot hold.
    pub inconsistency: f64,
}

/// Relative threshold for [`Equalities::inconsistency`].
pub const INCONSISTENT: f64 = 1e-8;

/// Reduce `c x = rhs` (c: m_c × n_sel, rows in closure order).
pub fn reduce(c: &DMatrix<f64>, rhs: &DVector<f64>) -> Equalities {
    let (m, n) = c.shape();
    if m == 0 {
        return Equalities {
            a: DMatrix::zeros(0, n),
            b: DVector::zeros(0),
            map: DMatrix::zeros(0, 0),
            inconsistency: 0.0,
        };
    }
    // Column-scaled copy so that the rank decision does not depend on units.
    let mut padded = DMatrix::zeros(m, n.max(m));
    padded.columns_mut(0, n).copy_from(c);
    let svd = padded.svd(true, false);
    let u = svd.u.expect("u requested");
    let s_max = svd.singular_values.max();
    let tol = 1e-10 * s_max.max(1e-300);
    let keep: Vec<usize> = (0..svd.singular_values.len())
        .filter(|&i| svd.singular_values[i] > tol)
        .collect();
    let mut map = DMatrix::zeros(m, keep.len());
    for (k, &i) in keep.iter().enumerate() {
        map.column_mut(k).copy_from(&u.column(i));
    }
    let a = map.transpose() * c;
    let b = map.transpose() * rhs;
    let residual = rhs - &map * &b;
    let inconsistency = if rhs.norm() > 0.0 {
        residual.norm() / rhs.norm()
    } else {
        0.0
    };
    Equalities {
        a,
        b,
        map,
        inconsistency,
    }
}

/// The closure rows restricted to the selected columns, and their right-hand side
/// `−(geometric part)` when geometric errors count.
pub fn closure_system(
    lin: &LinearModel,
    cols: &Columns,
    sources: SourceSet,
) -> (DMatrix<f64>, DVector<f64>) {
    let c = lin.closure.select_columns(cols.layout_col.iter());
    let rhs = match sources {
        SourceSet::All => -&lin.closure_geometric,
        SourceSet::Clearances => DVector::zeros(lin.closure_geometric.len()),
    };
    (c, rhs)
}
