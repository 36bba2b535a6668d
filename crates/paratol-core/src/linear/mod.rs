//! The linear error model at one assembled pose (docs/design.md §3): closure rows and
//! platform rows over the variables of the error sources, with the geometric
//! errors as constant terms.

pub mod fd;

use nalgebra::{DMatrix, DVector, Vector3, Vector6};

// The error sources sit with the kinematics, whose Jacobians are built from their twists.
pub use crate::kin::sources::{self, sources, Source, SourceKind};

use crate::kin::Data;
use crate::model::{ClosureKind, Model};

/// Where each variable source sits in the variable vector x. Depends only on the model.
#[derive(Debug, Clone)]
pub struct Layout {
    /// Variable sources, in layout order (clearance, passive, flexibility, elasticity).
    pub vars: Vec<Source>,
    /// First column of each variable source.
    pub offsets: Vec<usize>,
    /// Total number of variables.
    pub n: usize,
    /// Geometric-error sources (data, not variables).
    pub geometric: Vec<Source>,
}

impl Layout {
    /// How many error sources of `kind` the layout holds (variables and geometric data).
    pub fn count(&self, kind: SourceKind) -> usize {
        self.vars
            .iter()
            .chain(&self.geometric)
            .filter(|s| s.kind == kind)
            .count()
    }

    pub fn new(model: &Model) -> Layout {
        let (geometric, vars): (Vec<Source>, Vec<Source>) = sources(model)
            .into_iter()
            .partition(|s| s.kind == SourceKind::Geometric);
        let mut offsets = Vec::with_capacity(vars.len());
        let mut n = 0;
        for s in &vars {
            offsets.push(n);
            n += s.width();
        }
        Layout {
            vars,
            offsets,
            n,
            geometric,
        }
    }

    /// Indices (into `vars`) of the sources of one kind.
    pub fn of_kind(&self, kind: SourceKind) -> impl Iterator<Item = usize> + '_ {
        (0..self.vars.len()).filter(move |&i| self.vars[i].kind == kind)
    }

    /// The model's geometric errors stacked in `geometric` order, 6 per source
    /// (URDF joint frame, SI): the g of `LinearModel::closure_geometric_matrix`.
    pub fn geometric_stack(&self, model: &Model) -> DVector<f64> {
        let mut g = DVector::zeros(6 * self.geometric.len());
        for (i, s) in self.geometric.iter().enumerate() {
            let l = model.geometric_error[s.at].expect("geometric source has a screw");
            g.rows_mut(6 * i, 6).copy_from(&l);
        }
        g
    }

    /// The box of the geometric components, `(lo, hi)` stacked like
    /// [`Layout::geometric_stack`]: the file's `min`/`max` where it gave bounds, and
    /// lo = hi = the value of a fixed (measured) error.
    pub fn geometric_box(&self, model: &Model) -> (DVector<f64>, DVector<f64>) {
        let mut lo = self.geometric_stack(model);
        let mut hi = lo.clone();
        for (i, s) in self.geometric.iter().enumerate() {
            if let Some(b) = &model.geometric_bounds[s.at] {
                lo.rows_mut(6 * i, 6).copy_from(&b.min);
                hi.rows_mut(6 * i, 6).copy_from(&b.max);
            }
        }
        (lo, hi)
    }

    /// One name per geometric component: `geometric:leg1_elbow_offset_1:RX`.
    pub fn geometric_names(&self, model: &Model) -> Vec<String> {
        const COMP: [&str; 6] = ["RX", "RY", "RZ", "TX", "TY", "TZ"];
        let mut names = Vec::with_capacity(6 * self.geometric.len());
        for s in &self.geometric {
            names.extend(COMP.iter().map(|c| format!("{}:{c}", s.label(model))));
        }
        names
    }

    /// One name per column: `clearance:leg1_inner_e1:RX`, `passive:leg1_q2`.
    pub fn variable_names(&self, model: &Model) -> Vec<String> {
        const COMP: [&str; 6] = ["RX", "RY", "RZ", "TX", "TY", "TZ"];
        let mut names = Vec::with_capacity(self.n);
        for s in &self.vars {
            if s.width() == 1 {
                names.push(s.label(model));
            } else {
                names.extend(COMP.iter().map(|c| format!("{}:{c}", s.label(model))));
            }
        }
        names
    }
}

/// The linear model at one pose. Closure k holds when
/// `closure[rows_k] · x + closure_geometric[rows_k] = 0`; the platform moves by
/// `platform · x + platform_geometric` (rotation first, base axes at the platform origin).
#[derive(Debug, Clone)]
pub struct LinearModel {
    /// m_c × n, rows of all closures stacked (weld 6 rows [rot; trans], point 3 rows \\[trans\\],
    /// revolute and prismatic 5: see `closure_selection`), base axes at the closure point.
    pub closure: DMatrix<f64>,
    /// m_c: the geometric errors' contribution to the closure rows,
    /// `closure_geometric_matrix · g + closure_mismatch` for the model's errors g.
    pub closure_geometric: DVector<f64>,
    /// m_c × 6·n_g: the closure rows over the geometric components (columns in
    /// `Layout::geometric` order, 6 per source: RX RY RZ TX TY TZ in the URDF joint frame).
    pub closure_geometric_matrix: DMatrix<f64>,
    /// m_c: the mismatch the nominal assembly left at the cuts (a CAD export within
    /// `closure_tolerance`), a measured error that every robot of a population shares.
    pub closure_mismatch: DVector<f64>,
    /// First row of each closure in `closure`.
    pub closure_offsets: Vec<usize>,
    /// Closure points o_a (base frame), where each closure's rows are expressed.
    pub closure_points: Vec<Vector3<f64>>,
    /// Per closure, its rows × 6 selection S (base axes at o_a): the rows are S times
    /// the relative screw [δθ; δp] of frame a against frame b, and S^T times their
    /// duals is the wrench through the cut.
    pub closure_selection: Vec<DMatrix<f64>>,
    /// 6 × n, platform displacement per variable, base axes at the platform origin.
    pub platform: DMatrix<f64>,
    /// The geometric errors' contribution to the platform displacement,
    /// `platform_geometric_matrix · g`.
    pub platform_geometric: Vector6<f64>,
    /// 6 × 6·n_g: the platform displacement over the geometric components (base axes at
    /// the platform origin; columns as in `closure_geometric_matrix`).
    pub platform_geometric_matrix: DMatrix<f64>,
    /// Platform origin (base frame).
    pub platform_point: Vector3<f64>,
    /// The rows of the end effectors after the first (`Model::extra_platforms`, same
    /// order); [`LinearModel::at_effector`] swaps one in for `platform`.
    pub extra_platforms: Vec<EffectorRows>,
}

/// Σ over the sources moving `link` of M_{F←s}, base axes at `o_f`: the 6 × n rows over
/// the variables, and the 6 × 6·n_g rows over the geometric components (columns in
/// `layout.geometric` order) with their product by the model's errors, summed source by
/// source as before the matrix existed (the single robot's figures keep their last
/// bits); sources for which `skip` holds are left out.
pub(crate) fn frame_rows(
    model: &Model,
    data: &Data,
    layout: &Layout,
    link: usize,
    o_f: &Vector3<f64>,
    skip: &dyn Fn(&Source) -> bool,
) -> (DMatrix<f64>, DMatrix<f64>, Vector6<f64>) {
    let mut rows = DMatrix::zeros(6, layout.n);
    for (s, &col) in layout.vars.iter().zip(&layout.offsets) {
        if s.moves(model, link) && !skip(s) {
            let mut view = rows.view_mut((0, col), (6, s.width()));
            view += s.block(model, data, o_f);
        }
    }
    let mut geometric = DMatrix::zeros(6, 6 * layout.geometric.len());
    let mut constant = Vector6::zeros();
    for (i, s) in layout.geometric.iter().enumerate() {
        if s.moves(model, link) && !skip(s) {
            let block = s.block(model, data, o_f);
            let l = model.geometric_error[s.at].expect("geometric source has a screw");
            constant += &block * l;
            geometric.view_mut((0, 6 * i), (6, 6)).copy_from(&block);
        }
    }
    (rows, geometric, constant)
}

/// The closure's residual pose_difference(T_0b, T_0a) (rotation, then o_a − o_b) when it
/// is above rounding (ROUNDING · L, and ROUNDING rad), else zero: exact robots keep an
/// exactly zero right-hand side (and their symmetric sets).
fn significant_mismatch(
    model: &Model,
    data: &Data,
    c: &crate::model::Closure,
    sel: &DMatrix<f64>,
) -> DVector<f64> {
    use crate::kin::numeric_zero::ROUNDING;
    let d = crate::kin::screw::pose_difference(&data.frame(&c.b), &data.frame(&c.a));
    // The closure's own rows of the mismatch (a revolute cut's spin is not one).
    let r = sel * d;
    let na = c.kind.angular_rows();
    let ang = r.rows(0, na).norm();
    let lin = r.rows(na, c.kind.linear_rows()).norm();
    if lin > ROUNDING * model.length || ang > ROUNDING {
        r
    } else {
        DVector::zeros(c.kind.rows())
    }
}

impl LinearModel {
    /// The same pose for another robot of the population: geometric errors `g` (stacked
    /// like [`Layout::geometric_stack`]), the same matrices, the right-hand sides of `g`.
    /// Exact: the nominal assembly and every matrix are independent of the geometric
    /// errors, which enter the first-order model as data only.
    pub fn with_geometric(&self, g: &DVector<f64>) -> LinearModel {
        assert_eq!(
            g.len(),
            self.closure_geometric_matrix.ncols(),
            "one value per geometric component"
        );
        let mut out = self.clone();
        out.closure_geometric = &self.closure_geometric_matrix * g + &self.closure_mismatch;
        out.platform_geometric =
            Vector6::from_iterator((&self.platform_geometric_matrix * g).iter().copied());
        for e in &mut out.extra_platforms {
            e.platform_geometric =
                Vector6::from_iterator((&e.platform_geometric_matrix * g).iter().copied());
        }
        out
    }
}

/// Builds the linear model at the pose held in `data` (forward kinematics done).
/// `platform`: the model's platform frame, when there is one.
pub fn linear_model(model: &Model, data: &Data, layout: &Layout) -> LinearModel {
    let n = layout.n;
    let m_c: usize = model.closures.iter().map(|c| c.kind.rows()).sum();
    let n_g = 6 * layout.geometric.len();
    let mut closure = DMatrix::zeros(m_c, n);
    let mut closure_geometric_matrix = DMatrix::zeros(m_c, n_g);
    let mut closure_mismatch = DVector::zeros(m_c);
    let mut closure_geometric = DVector::zeros(m_c);
    let mut closure_offsets = Vec::new();
    let mut closure_points = Vec::new();
    let mut row = 0;
    let mut closure_selection = Vec::new();
    for c in &model.closures {
        let t_0_a = data.frame(&c.a);
        let o_a = t_0_a.translation.vector;
        if let Some(cp) = &c.coupling {
            // A `<mimic>` coupling: one row over the two joints' own motions.
            let (r, g) = coupling::rows(model, data, layout, cp);
            closure.rows_mut(row, 1).copy_from(&r);
            closure_geometric[row] = g;
            closure_offsets.push(row);
            closure_points.push(o_a);
            closure_selection.push(c.selection(&t_0_a, &o_a));
            row += 1;
            continue;
        }
        // Side b at its own origin (equal to o_a once assembled), except across a
        // prismatic cut, whose frames lie apart along the axis: there both sides are
        // taken at o_a, the point of the selection's relative screw.
        let o_b_own = data.frame(&c.b).translation.vector;
        let o_b = match c.kind {
            ClosureKind::Prismatic => o_a,
            _ => o_b_own,
        };
        let shared = |s: &Source| s.moves(model, c.a.link) && s.moves(model, c.b.link);
        let (rows_a, m_a, g_a) = frame_rows(model, data, layout, c.a.link, &o_a, &shared);
        let (rows_b, m_b, g_b) = frame_rows(model, data, layout, c.b.link, &o_b, &shared);
        let sel = c.selection(&t_0_a, &o_b_own);
        // A mismatch left by the assembly (a CAD export within `closure_tolerance`) is a
        // measured geometric error at the cut: closure k holds when r_k + δa − δb = 0.
        let mismatch = significant_mismatch(model, data, c, &sel);
        let k = c.kind.rows();
        closure
            .rows_mut(row, k)
            .copy_from(&(&sel * (rows_a - rows_b)));
        closure_geometric_matrix
            .rows_mut(row, k)
            .copy_from(&(&sel * (m_a - m_b)));
        closure_geometric
            .rows_mut(row, k)
            .copy_from(&(&sel * (g_a - g_b) + &mismatch));
        closure_mismatch.rows_mut(row, k).copy_from(&mismatch);
        closure_offsets.push(row);
        closure_points.push(o_a);
        closure_selection.push(sel);
        row += k;
    }
    let (mut platform, mut platform_geometric_matrix) =
        (DMatrix::zeros(6, n), DMatrix::zeros(6, n_g));
    let mut platform_geometric = Vector6::zeros();
    let mut platform_point = Vector3::zeros();
    if let Some(p) = &model.platform {
        platform_point = data.frame(p).translation.vector;
        (platform, platform_geometric_matrix, platform_geometric) =
            frame_rows(model, data, layout, p.link, &platform_point, &|_| false);
    }
    LinearModel {
        closure,
        closure_geometric,
        closure_geometric_matrix,
        closure_mismatch,
        closure_offsets,
        closure_points,
        closure_selection,
        platform,
        platform_geometric,
        platform_geometric_matrix,
        platform_point,
        extra_platforms: effectors::extra_rows(model, data, layout),
    }
}
mod coupling;
mod effectors;
pub use effectors::EffectorRows;
#[cfg(test)]
mod tests;
