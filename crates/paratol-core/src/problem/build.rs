//! A small row-by-row builder of `Ax + s = b, s ∈ K` in Clarabel's convention.

use nalgebra::{DMatrix, DVector};

use super::select::Bound;
use super::{Cone, ConicProblem, Csc};

/// Accumulates constraint rows; cones are kept in row order, neighbours of the
/// same kind merged.
#[derive(Debug, Default)]
pub struct Rows {
    n: usize,
    triplets: Vec<(usize, usize, f64)>,
    b: Vec<f64>,
    cones: Vec<Cone>,
}

impl Rows {
    pub fn new(n: usize) -> Rows {
        Rows {
            n,
            ..Rows::default()
        }
    }

    /// Rows so far.
    pub fn len(&self) -> usize {
        self.b.len()
    }

    fn push_cone(&mut self, cone: Cone) {
        match (self.cones.last_mut(), cone) {
            (Some(Cone::Zero(d)), Cone::Zero(k)) | (Some(Cone::Nonneg(d)), Cone::Nonneg(k)) => {
                *d += k
            }
            _ => self.cones.push(cone),
        }
    }

    fn row(&mut self, entries: &[(usize, f64)], b: f64) {
        let r = self.b.len();
        for &(c, v) in entries {
            debug_assert!(c < self.n);
            if v != 0.0 {
                self.triplets.push((r, c, v));
            }
        }
        self.b.push(b);
    }

    /// `a x = b` (zero cone), a dense block over the first columns.
    pub fn equalities(&mut self, a: &DMatrix<f64>, b: &DVector<f64>) {
        for i in 0..a.nrows() {
            let entries: Vec<(usize, f64)> = (0..a.ncols()).map(|j| (j, a[(i, j)])).collect();
            self.row(&entries, b[i]);
        }
        if a.nrows() > 0 {
            self.push_cone(Cone::Zero(a.nrows()));
        }
    }

    /// Rows `Σ aᵢⱼ xⱼ + sᵢ = bᵢ` (sparse entries) forming one cone block `cone` (whose
    /// dimension must be the number of rows).
    pub fn block(&mut self, rows: &[(Vec<(usize, f64)>, f64)], cone: Cone) {
        debug_assert_eq!(rows.len(), cone.dim());
        for (entries, b) in rows {
            self.row(entries, *b);
        }
        if !rows.is_empty() {
            self.push_cone(cone);
        }
    }

    /// `x[col] ≥ 0`.
    pub fn nonneg(&mut self, col: usize) {
        self.row(&[(col, -1.0)], 0.0);
        self.push_cone(Cone::Nonneg(1));
    }

    /// A clearance bound scaled by variable `t` (assembly) or by 1 (`t = None`):
    /// ‖x[cols]‖ ≤ bound·t.
    pub fn clearance(&mut self, bound: &Bound, t: Option<usize>) {
        let head = |rows: &mut Rows, sign: f64, col: Option<usize>| {
            let mut e = Vec::new();
            if let Some(c) = col {
                e.push((c, sign));
            }
            match t {
                Some(tc) => {
                    e.push((tc, -bound.bound));
                    rows.row(&e, 0.0)
                }
                None => rows.row(&e, bound.bound),
            }
        };
        if bound.cols.len() == 1 {
            head(self, 1.0, Some(bound.cols[0]));
            head(self, -1.0, Some(bound.cols[0]));
            self.push_cone(Cone::Nonneg(2));
        } else {
            head(self, 0.0, None);
            for &c in &bound.cols {
                self.row(&[(c, -1.0)], 0.0);
            }
            self.push_cone(Cone::Soc(1 + bound.cols.len()));
        }
    }

    /// The finished problem with objective ½xᵀPx + qᵀx.
    pub fn finish(
        self,
        p: Csc,
        q: Vec<f64>,
        variables: Vec<String>,
        scale: Vec<f64>,
    ) -> ConicProblem {
        let m = self.b.len();
        ConicProblem {
            p,
            q,
            a: Csc::from_triplets(m, self.n, self.triplets),
            b: self.b,
            cones: self.cones,
            variables,
            scale,
        }
    }
}
