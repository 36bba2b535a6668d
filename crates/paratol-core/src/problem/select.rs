//! What the three problems share: which columns of the linear model become
//! variables, the clearance cones over them, and the closure equalities with
//! their redundant rows removed.

use nalgebra::{DMatrix, DVector};

use crate::kin::numeric_zero::{weighted, Decision, Spectrum, Zero};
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
/// for two or three columns, a pair of inequalities for one).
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
        let v = component_bounds(c);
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
        Clearance::Ball {
            radial_rotation: rr,
            axial_rotation: ra,
            radius: c,
        } => [rr, rr, ra, c, c, c],
    }
}

/// How the components of a clearance group into bounds: (first component, how many),
/// each a norm bound ‖x[k..k+n]‖ ≤ bound k. The radial pairs of an axisymmetric set are
/// discs, a ball's three translations one ball (a second-order cone of size 4), every
/// other component an interval.
fn groups(c: &Clearance) -> &'static [(usize, usize)] {
    match c {
        Clearance::Axisymmetric { .. } => &[(0, 2), (2, 1), (3, 2), (5, 1)],
        Clearance::Ball { .. } => &[(0, 2), (2, 1), (3, 3)],
        Clearance::Box(_) => &[(0, 1), (1, 1), (2, 1), (3, 1), (4, 1), (5, 1)],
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
                // (A ball keeps its three translations: the ball is one set, and the
                // passive motion along the axis only repeats one of its directions.)
                if let Some(k) = absorbed_component(model, s.at) {
                    if !(k >= 3 && matches!(c, Clearance::Ball { .. })) {
                        b[k] = 0.0;
                    }
                }
                for &(k, width) in groups(c) {
                    let typ = if k < 3 { ang } else { lin };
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
/// dependent rows removed through an SVD of the weighted rows D_r C D_c
/// (see [`crate::kin::numeric_zero`]): `a = U_rᵀ D_r C / max D_r`, `b` likewise. The
/// scale σ_ref of the unprojected weighted rows comes along ([`Equalities::reference`]),
/// so later decisions on these rows (passive elimination) compare with the data, not with
/// what a projection left.
#[derive(Debug, Clone)]
pub struct Equalities {
    /// r × n_sel.
    pub a: DMatrix<f64>,
    /// r.
    pub b: DVector<f64>,
    /// m_c × r: duals of the original closure rows = `map` · duals of the reduced rows
    /// (the minimum-norm choice in hyperstatic directions).
    pub map: DMatrix<f64>,
    /// ‖U_0ᵀ D_r rhs‖ relative to ‖D_r rhs‖: how far the right-hand side is from what any
    /// choice of the variables can reach. Above [`INCONSISTENT`] the closures cannot hold.
    pub inconsistency: f64,
    /// Kept singular values within [`crate::kin::numeric_zero::GAP`] of the zero line
    /// (relative to σ_ref): directions the closures block only barely.
    pub near_line: Vec<f64>,
    /// σ_ref in the scale of `a` (with the column weights): what later decisions on these
    /// rows compare with.
    pub reference: f64,
}

/// Relative threshold for [`Equalities::inconsistency`].
pub const INCONSISTENT: f64 = 1e-8;

/// What the rank decision of [`reduce`] needs besides the numbers.
#[derive(Debug, Clone)]
pub struct Weights {
    /// D_r (one per row of C) and D_c (one per column).
    pub rows: Vec<f64>,
    pub cols: Vec<f64>,
    /// The model's relative zero line ([`Zero::relative`]).
    pub relative: f64,
    /// σ_ref when C is already a projection of weighted data (None: C is the data).
    pub reference: Option<f64>,
    /// How much the operations that made C amplify rounding (1 for the data itself).
    pub amplification: f64,
}

impl Weights {
    /// The weights of the closure rows of `model` over the selected columns.
    pub fn closure(model: &Model, layout: &Layout, cols: &Columns) -> Weights {
        let zero = Zero::of(model);
        let all = zero.layout_columns(model, &layout.vars);
        Weights {
            rows: zero.closure_rows(model),
            cols: cols.layout_col.iter().map(|&c| all[c]).collect(),
            relative: zero.relative,
            reference: None,
            amplification: 1.0,
        }
    }

    /// The same over a subset of the columns.
    pub fn select(&self, cols: &[usize]) -> Weights {
        Weights {
            cols: cols.iter().map(|&c| self.cols[c]).collect(),
            ..self.clone()
        }
    }
}

/// Reduce `c x = rhs` (c: m_c × n_sel, rows in closure order).
pub fn reduce(c: &DMatrix<f64>, rhs: &DVector<f64>, w: &Weights) -> Equalities {
    let (m, n) = c.shape();
    if m == 0 {
        return Equalities {
            a: DMatrix::zeros(0, n),
            b: DVector::zeros(0),
            map: DMatrix::zeros(0, 0),
            inconsistency: 0.0,
            near_line: Vec::new(),
            reference: 0.0,
        };
    }
    let cw = weighted(c, &w.rows, &w.cols);
    let mut padded = DMatrix::zeros(m, n.max(m));
    padded.columns_mut(0, n).copy_from(&cw);
    let svd = padded.svd(true, false);
    let u = svd.u.expect("u requested");
    let s = &svd.singular_values;
    let reference = w.reference.unwrap_or_else(|| s.max());
    let zero = Zero {
        length: 1.0,
        relative: w.relative,
    };
    let spectrum = Spectrum::new(s.as_slice(), zero.line(reference, w.amplification));
    let keep: Vec<usize> = (0..s.len())
        .filter(|&i| spectrum.decisions[i] != Decision::Zero)
        .collect();
    // Output rows U_rᵀ D_r C / max(D_r): the scale of the unweighted rows (up to an
    // orthogonal change of basis), which the conic solvers are tuned on.
    let unit = w.rows.iter().copied().fold(0.0f64, f64::max);
    let unit = if unit > 0.0 { unit } else { 1.0 };
    let mut map = DMatrix::zeros(m, keep.len());
    for (k, &i) in keep.iter().enumerate() {
        for r in 0..m {
            map[(r, k)] = w.rows[r] * u[(r, i)] / unit;
        }
    }
    let a = map.transpose() * c;
    let b = map.transpose() * rhs;
    let rhs_w = DVector::from_fn(m, |r, _| w.rows[r] * rhs[r]);
    let mut residual = rhs_w.clone();
    for &i in &keep {
        let ui = u.column(i);
        residual -= ui * ui.dot(&rhs_w);
    }
    let inconsistency = if rhs_w.norm() > 0.0 {
        residual.norm() / rhs_w.norm()
    } else {
        0.0
    };
    let near_line = keep
        .iter()
        .filter(|&&i| spectrum.decisions[i] == Decision::NearLine)
        .map(|&i| s[i] / reference)
        .collect();
    Equalities {
        a,
        b,
        map,
        inconsistency,
        near_line,
        reference: reference / unit,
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
