//! The assembly margin over the geometric-error box (docs/tolerance-file.md, "The worst
//! case over the geometric-error box"): t* as a function of the closures' right-hand
//! side, on the rows the passive motions leave, in a basis where its unit ball is round.
//!
//! With the passive motions q free, `A_c x + A_p q = b` has a solution iff `Nᵀ(A_c x − b) =
//! 0`, N an orthonormal basis of the complement of range(A_p) (r × r'). So
//! t*(b) = min { t : Ā x = b̄, x ∈ t·C } with Ā = T A_c, b̄ = T b, T = W Nᵀ; W (r' × r',
//! symmetric) makes Ā D² Āᵀ = I (D the clearance bounds), so the polar set
//! P = { y : Σₖ βₖ‖(Āᵀy)ₖ‖ ≤ 1 } is close to the unit ball and the branch and bound over
//! its directions sees cones of similar size. Every row operation is invertible: t* is
//! unchanged.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use super::build::Rows;
use super::select::{reduce, select, Bound, Equalities, Weights, INCONSISTENT};
use super::{Cone, ConicProblem, Csc};
use crate::kin::numeric_zero::{weighted, Zero};
use crate::linear::{Layout, LinearModel};
use crate::model::Model;

/// t* of every robot of the box, as data: t*(s) = gauge of `centre + e·s`, s ∈ [−1, 1]^n_b.
#[derive(Debug, Clone)]
pub struct GaugeData {
    /// r' × n: the closure rows over the bounded clearance components (passive motions
    /// eliminated, rows whitened).
    pub a: DMatrix<f64>,
    /// The clearance bounds over the columns of `a`.
    pub bounds: Vec<Bound>,
    /// A typical magnitude of each column of `a` (solver scaling hint).
    pub scale: Vec<f64>,
    /// r': the right-hand side of the robot at the centre of the box.
    pub centre: DVector<f64>,
    /// r' × n_b: the right-hand side's change when bounded component i moves from the
    /// centre to its upper bound (half the box's width).
    pub e: DMatrix<f64>,
    /// How far from consistent (what no clearance or passive motion can reach, relative
    /// to the term's own size) the centre and each column of `e` are; the closures of
    /// some robot of the box cannot hold at any scale when one exceeds [`INCONSISTENT`].
    pub unreachable: Vec<f64>,
    /// R ≥ max ‖y‖ over the polar set P: 1 / σ_min(a D), since h(aᵀy) ≥ ‖D aᵀ y‖
    /// (an L1 sum of norms is at least their L2 sum). It turns a rounding residual ρ of the
    /// rows into a proven slack t*(ρ) ≤ ‖ρ‖·R.
    pub polar_radius: f64,
    /// The out-of-range parts (weighted closure rows, m_c) of the centre (first) and of
    /// each column of `e`: they pick a robot that cannot assemble.
    pub out_of_range: Vec<DVector<f64>>,
}

impl GaugeData {
    /// Some robot of the box has closures no clearance scale can close (t*_max = ∞).
    pub fn some_unreachable(&self) -> bool {
        self.unreachable.iter().any(|&u| u > INCONSISTENT)
    }

    /// Σₖ βₖ ‖w\[colsₖ\]‖: the support function of the clearance set C at w (n).
    pub fn clearance_support(&self, w: &DVector<f64>) -> f64 {
        self.bounds
            .iter()
            .map(|b| b.bound * b.cols.iter().map(|&c| w[c] * w[c]).sum::<f64>().sqrt())
            .sum()
    }

    /// max over the bounds of ‖x\[colsₖ\]‖ / βₖ: the least scale t with x ∈ t·C.
    pub fn scale_of(&self, x: &DVector<f64>) -> f64 {
        self.bounds
            .iter()
            .map(|b| b.cols.iter().map(|&c| x[c] * x[c]).sum::<f64>().sqrt() / b.bound)
            .fold(0.0, f64::max)
    }
}

/// The reduced closure system of one pose split into what [`gauge_data`] reads.
pub struct ClosureParts<'a> {
    /// The closure rows after [`super::select::reduce`] over clearance and passive columns.
    pub eq: &'a Equalities,
    /// The weights `eq` was reduced with (rows m_c, columns of `eq.a`).
    pub weights: &'a Weights,
    /// For each column of `eq.a`: true for a bounded clearance component, false for a
    /// passive motion.
    pub bounded: Vec<bool>,
    pub bounds: &'a [Bound],
    pub scale: &'a [f64],
    /// m_c: the closure right-hand side of the centre robot.
    pub rhs_centre: DVector<f64>,
    /// m_c × n_b: the right-hand side's change per bounded component at its half-width.
    pub rhs_e: DMatrix<f64>,
}

/// Builds [`GaugeData`] (see the module doc for the transformation).
pub fn gauge_data(p: &ClosureParts<'_>, zero: &Zero) -> GaugeData {
    let eq = p.eq;
    let (unreachable, out_of_range) = reachability(p);
    let cl: Vec<usize> = (0..eq.a.ncols()).filter(|&j| p.bounded[j]).collect();
    let pa: Vec<usize> = (0..eq.a.ncols()).filter(|&j| !p.bounded[j]).collect();
    let mut index = vec![usize::MAX; eq.a.ncols()];
    for (k, &j) in cl.iter().enumerate() {
        index[j] = k;
    }
    let bounds: Vec<Bound> = p
        .bounds
        .iter()
        .map(|b| Bound {
            cols: b.cols.iter().map(|&c| index[c]).collect(),
            bound: b.bound,
        })
        .collect();
    let a_c = eq.a.select_columns(cl.iter());
    let a_p = eq.a.select_columns(pa.iter());
    let w_p: Vec<f64> = pa.iter().map(|&j| p.weights.cols[j]).collect();
    let n_t = complement(&a_p, &w_p, eq.reference, zero).transpose();
    let a_bar = &n_t * &a_c;
    let t = whiten(&a_bar, &bounds) * n_t;
    let b_c = eq.map.transpose() * &p.rhs_centre;
    let e = eq.map.transpose() * &p.rhs_e;
    let a = &t * a_c;
    let polar_radius = polar_radius(&a, &bounds);
    GaugeData {
        a,
        polar_radius,
        bounds,
        scale: cl.iter().map(|&j| p.scale[j]).collect(),
        centre: &t * b_c,
        e: &t * e,
        unreachable,
        out_of_range,
    }
}

/// The part of each right-hand side term outside the range of the weighted closure rows
/// (`eq.map` holds D_r U_keep / max D_r), relative to the term.
fn reachability(p: &ClosureParts<'_>) -> (Vec<f64>, Vec<DVector<f64>>) {
    let w = &p.weights.rows;
    let unit = w.iter().copied().fold(0.0f64, f64::max);
    let unit = if unit > 0.0 { unit } else { 1.0 };
    let u = DMatrix::from_fn(p.eq.map.nrows(), p.eq.map.ncols(), |r, k| {
        p.eq.map[(r, k)] * unit / w[r]
    });
    let terms =
        std::iter::once(p.rhs_centre.clone()).chain(p.rhs_e.column_iter().map(|c| c.into_owned()));
    let mut rel = Vec::new();
    let mut out = Vec::new();
    for v in terms {
        let vw = DVector::from_fn(v.len(), |r, _| w[r] * v[r]);
        let res = &vw - &u * (u.transpose() * &vw);
        let n = vw.norm();
        rel.push(if n > 0.0 { res.norm() / n } else { 0.0 });
        out.push(res);
    }
    (rel, out)
}

/// N (r × r'): an orthonormal basis of the complement of range(A_p), its rank decided
/// on the weighted columns against the closure rows' zero line.
fn complement(a_p: &DMatrix<f64>, w_p: &[f64], reference: f64, zero: &Zero) -> DMatrix<f64> {
    let r = a_p.nrows();
    if a_p.ncols() == 0 || r == 0 {
        return DMatrix::identity(r, r);
    }
    let ones = vec![1.0; r];
    let aw = weighted(a_p, &ones, w_p);
    let svd = aw.svd(true, false);
    let u = svd.u.expect("u requested");
    let line = Zero {
        length: 1.0,
        relative: zero.relative,
    }
    .line(reference, 1.0);
    let mut proj = DMatrix::identity(r, r);
    for (i, s) in svd.singular_values.iter().enumerate() {
        if *s > line {
            let ui = u.column(i);
            proj -= ui * ui.transpose();
        }
    }
    let eig = SymmetricEigen::new(proj);
    let keep: Vec<usize> = (0..r).filter(|&i| eig.eigenvalues[i] > 0.5).collect();
    eig.eigenvectors.select_columns(keep.iter())
}

/// W = (Ā D² Āᵀ)^(−1/2) (r' × r'), D² the squared bound of each column; directions the
/// clearances barely reach keep their own scale (eigenvalues floored at 1e-24 of the
/// largest), so W stays invertible.
fn whiten(a_bar: &DMatrix<f64>, bounds: &[Bound]) -> DMatrix<f64> {
    let r = a_bar.nrows();
    let mut d2 = vec![0.0; a_bar.ncols()];
    for b in bounds {
        for &c in &b.cols {
            d2[c] = b.bound * b.bound;
        }
    }
    let m: DMatrix<f64> = DMatrix::from_fn(r, r, |i, k| {
        (0..a_bar.ncols())
            .map(|j| a_bar[(i, j)] * d2[j] * a_bar[(k, j)])
            .sum::<f64>()
    });
    let eig = SymmetricEigen::new(m);
    let top = eig.eigenvalues.iter().copied().fold(0.0f64, f64::max);
    if top <= 0.0 {
        return DMatrix::identity(r, r);
    }
    let floor = top * 1e-24;
    let inv_sqrt = DVector::from_iterator(
        r,
        eig.eigenvalues
            .iter()
            .map(|l: &f64| 1.0 / l.max(floor).sqrt()),
    );
    &eig.eigenvectors * DMatrix::from_diagonal(&inv_sqrt) * eig.eigenvectors.transpose()
}

/// 1 / σ_min(a D) (∞ when a D is rank deficient, 0 without rows).
fn polar_radius(a: &DMatrix<f64>, bounds: &[Bound]) -> f64 {
    if a.nrows() == 0 {
        return 0.0;
    }
    let mut ad = a.clone();
    for b in bounds {
        for &c in &b.cols {
            ad.column_mut(c).scale_mut(b.bound);
        }
    }
    let mut padded = DMatrix::zeros(a.nrows(), a.ncols().max(a.nrows()));
    padded.columns_mut(0, a.ncols()).copy_from(&ad);
    let s = padded.singular_values().min();
    if s > 0.0 {
        1.0 / s
    } else {
        f64::INFINITY
    }
}

/// min t over (x, t, μ) subject to `a x + k μ = b`, x ∈ t·C, t ≥ 0, μ ≥ 0 (`k`: r' × p,
/// None for p = 0). Variables: x (n), t, then μ. With p = 0 it is t*(b).
pub fn gauge_problem(data: &GaugeData, b: &DVector<f64>, k: Option<&DMatrix<f64>>) -> ConicProblem {
    let (r, n) = data.a.shape();
    let p = k.map_or(0, |k| k.ncols());
    let nv = n + 1 + p;
    let t = n;
    let mut a = DMatrix::zeros(r, nv);
    a.columns_mut(0, n).copy_from(&data.a);
    if let Some(k) = k {
        a.columns_mut(n + 1, p).copy_from(k);
    }
    let mut rows = Rows::new(nv);
    rows.equalities(&a, b);
    rows.nonneg(t);
    for j in 0..p {
        rows.nonneg(n + 1 + j);
    }
    for bound in &data.bounds {
        rows.clearance(bound, Some(t));
    }
    let mut names: Vec<String> = (0..n).map(|j| format!("x{j}")).collect();
    names.push("clearance_scale".into());
    names.extend((0..p).map(|j| format!("cone_multiplier{j}")));
    let mut scale = data.scale.clone();
    scale.extend(std::iter::repeat_n(1.0, 1 + p));
    let mut q = vec![0.0; nv];
    q[t] = 1.0;
    rows.finish(Csc::zeros(nv, nv), q, names, scale)
}

/// The bounded components of the geometric-error box of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometricBox {
    /// (lo + hi) / 2 over the whole stack (6·n_g, `Layout::geometric` order); a fixed
    /// (`value:`) error is its own centre.
    pub centre: DVector<f64>,
    /// Indices into the stack of the components with hi > lo.
    pub components: Vec<usize>,
    /// (hi − lo) / 2 of each bounded component.
    pub radius: Vec<f64>,
    /// One name per stack entry (`geometric:<joint>:RX`).
    pub names: Vec<String>,
    /// The box's bounds over the whole stack.
    pub lo: DVector<f64>,
    pub hi: DVector<f64>,
}

impl GeometricBox {
    pub fn of(model: &Model, layout: &Layout) -> GeometricBox {
        let (lo, hi) = layout.geometric_box(model);
        let centre = (&lo + &hi) * 0.5;
        let components: Vec<usize> = (0..lo.len()).filter(|&i| hi[i] > lo[i]).collect();
        let radius = components.iter().map(|&i| 0.5 * (hi[i] - lo[i])).collect();
        GeometricBox {
            centre,
            components,
            radius,
            names: layout.geometric_names(model),
            lo,
            hi,
        }
    }

    /// The robot at a vertex: the stack with bounded component i at its upper bound
    /// where sᵢ > 0, at its lower bound elsewhere (the bounds exactly as given).
    pub fn vertex(&self, signs: &[f64]) -> DVector<f64> {
        let mut g = self.centre.clone();
        for (&c, &s) in self.components.iter().zip(signs) {
            g[c] = if s > 0.0 { self.hi[c] } else { self.lo[c] };
        }
        g
    }
}

/// [`GaugeData`] of one pose: t* of every robot of `gbox` as a function of its vertex
/// coordinates (clearances and passive motions as in the assembly problem).
pub fn assembly_gauge(
    model: &Model,
    layout: &Layout,
    lin: &LinearModel,
    gbox: &GeometricBox,
) -> GaugeData {
    let (columns, bounds) = select(model, layout, false);
    let c = lin.closure.select_columns(columns.layout_col.iter());
    let gm = &lin.closure_geometric_matrix;
    let rhs_centre = -(gm * &gbox.centre + &lin.closure_mismatch);
    let mut rhs_e = DMatrix::zeros(gm.nrows(), gbox.components.len());
    for (k, (&comp, &r)) in gbox.components.iter().zip(&gbox.radius).enumerate() {
        rhs_e.set_column(k, &(gm.column(comp) * -r));
    }
    let weights = Weights::closure(model, layout, &columns);
    let eq = reduce(&c, &rhs_centre, &weights);
    let mut bounded = vec![false; columns.layout_col.len()];
    for b in &bounds {
        for &k in &b.cols {
            bounded[k] = true;
        }
    }
    let parts = ClosureParts {
        eq: &eq,
        weights: &weights,
        bounded,
        bounds: &bounds,
        scale: &columns.scale,
        rhs_centre,
        rhs_e,
    };
    gauge_data(&parts, &Zero::of(model))
}

/// Where the variables of [`affine_problem`] sit: block j's x at `j·n ..`, then the norm
/// bounds u (one per clearance bound and block), then t, then μ.
#[derive(Debug, Clone, Copy)]
pub struct AffineLayout {
    pub n: usize,
    /// Blocks: the right-hand side (0) and one per direction.
    pub blocks: usize,
    pub bounds: usize,
}

impl AffineLayout {
    pub fn x(&self, block: usize, col: usize) -> usize {
        block * self.n + col
    }
    pub fn u(&self, bound: usize, block: usize) -> usize {
        self.blocks * self.n + bound * self.blocks + block
    }
    pub fn t(&self) -> usize {
        self.blocks * self.n + self.bounds * self.blocks
    }
    pub fn mu(&self, j: usize) -> usize {
        self.t() + 1 + j
    }
}

/// The affine-rule bound of max over s ∈ [−1, 1]^m of t*(b₀ + k μ + Σⱼ sⱼ dⱼ) (μ ≥ 0 free):
/// min t over blocks x⁽⁰⁾…x⁽ᵐ⁾ with `a x⁽⁰⁾ + k μ = b₀`, `a x⁽ʲ⁾ = dⱼ`, and for every
/// clearance bound Σⱼ ‖x⁽ʲ⁾ₖ‖ ≤ βₖ t. Then x(s) = x⁽⁰⁾ + Σ sⱼ x⁽ʲ⁾ closes every
/// robot s within t·C, so t bounds all of them (`dirs`: r' × m; `k`: r' × p or None).
pub fn affine_problem(
    data: &GaugeData,
    b0: &DVector<f64>,
    dirs: &DMatrix<f64>,
    k: Option<&DMatrix<f64>>,
) -> (ConicProblem, AffineLayout) {
    let (r, n) = data.a.shape();
    let lay = AffineLayout {
        n,
        blocks: dirs.ncols() + 1,
        bounds: data.bounds.len(),
    };
    let p = k.map_or(0, |k| k.ncols());
    let nv = lay.t() + 1 + p;
    let mut rows = Rows::new(nv);
    for j in 0..lay.blocks {
        let eq: Vec<(Vec<(usize, f64)>, f64)> = (0..r)
            .map(|i| {
                let mut e: Vec<(usize, f64)> =
                    (0..n).map(|c| (lay.x(j, c), data.a[(i, c)])).collect();
                if let (0, Some(k)) = (j, k) {
                    e.extend((0..p).map(|m| (lay.mu(m), k[(i, m)])));
                }
                let rhs = if j == 0 { b0[i] } else { dirs[(i, j - 1)] };
                (e, rhs)
            })
            .collect();
        rows.block(&eq, Cone::Zero(r));
    }
    rows.block(&[(vec![(lay.t(), -1.0)], 0.0)], Cone::Nonneg(1));
    for m in 0..p {
        rows.block(&[(vec![(lay.mu(m), -1.0)], 0.0)], Cone::Nonneg(1));
    }
    for (kb, bound) in data.bounds.iter().enumerate() {
        for j in 0..lay.blocks {
            let u = lay.u(kb, j);
            if bound.cols.len() == 1 {
                let x = lay.x(j, bound.cols[0]);
                let pair = [
                    (vec![(x, 1.0), (u, -1.0)], 0.0),
                    (vec![(x, -1.0), (u, -1.0)], 0.0),
                ];
                rows.block(&pair, Cone::Nonneg(2));
            } else {
                let mut soc = vec![(vec![(u, -1.0)], 0.0)];
                soc.extend(bound.cols.iter().map(|&c| (vec![(lay.x(j, c), -1.0)], 0.0)));
                let d = soc.len();
                rows.block(&soc, Cone::Soc(d));
            }
        }
        let mut sum: Vec<(usize, f64)> = (0..lay.blocks).map(|j| (lay.u(kb, j), 1.0)).collect();
        sum.push((lay.t(), -bound.bound));
        rows.block(&[(sum, 0.0)], Cone::Nonneg(1));
    }
    let mut scale = Vec::with_capacity(nv);
    for _ in 0..lay.blocks {
        scale.extend_from_slice(&data.scale);
    }
    for b in &data.bounds {
        scale.extend(std::iter::repeat_n(b.bound, lay.blocks));
    }
    scale.extend(std::iter::repeat_n(1.0, 1 + p));
    let names = (0..nv).map(|i| format!("v{i}")).collect();
    let mut q = vec![0.0; nv];
    q[lay.t()] = 1.0;
    (rows.finish(Csc::zeros(nv, nv), q, names, scale), lay)
}
