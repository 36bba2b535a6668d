//! A conic problem as a value:
//! minimise ½ xᵀPx + qᵀx subject to Ax + s = b, s ∈ K,
//! K a product of zero, non-negative and second-order cones in row order.

use serde::{Deserialize, Serialize};

/// A sparse matrix in compressed sparse column form (0-based).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Csc {
    pub m: usize,
    pub n: usize,
    pub colptr: Vec<usize>,
    pub rowval: Vec<usize>,
    pub nzval: Vec<f64>,
}

impl Csc {
    /// An m × n matrix with no entries.
    pub fn zeros(m: usize, n: usize) -> Csc {
        Csc {
            m,
            n,
            colptr: vec![0; n + 1],
            rowval: Vec::new(),
            nzval: Vec::new(),
        }
    }

    /// From (row, col, value) triplets; duplicates are summed, zeros dropped.
    pub fn from_triplets(m: usize, n: usize, mut t: Vec<(usize, usize, f64)>) -> Csc {
        t.sort_by_key(|&(r, c, _)| (c, r));
        let mut colptr = vec![0; n + 1];
        let mut rowval: Vec<usize> = Vec::with_capacity(t.len());
        let mut nzval: Vec<f64> = Vec::with_capacity(t.len());
        let mut last: Option<(usize, usize)> = None;
        for (r, c, v) in t {
            debug_assert!(r < m && c < n);
            if last == Some((r, c)) {
                *nzval.last_mut().expect("entry exists") += v;
                continue;
            }
            rowval.push(r);
            nzval.push(v);
            colptr[c + 1] += 1;
            last = Some((r, c));
        }
        for c in 0..n {
            colptr[c + 1] += colptr[c];
        }
        let mut out = Csc {
            m,
            n,
            colptr,
            rowval,
            nzval,
        };
        out.drop_zeros();
        out
    }

    /// From a dense matrix, keeping the non-zero entries.
    pub fn from_dense(d: &nalgebra::DMatrix<f64>) -> Csc {
        let mut t = Vec::new();
        for c in 0..d.ncols() {
            for r in 0..d.nrows() {
                if d[(r, c)] != 0.0 {
                    t.push((r, c, d[(r, c)]));
                }
            }
        }
        Csc::from_triplets(d.nrows(), d.ncols(), t)
    }

    pub fn to_dense(&self) -> nalgebra::DMatrix<f64> {
        let mut d = nalgebra::DMatrix::zeros(self.m, self.n);
        for c in 0..self.n {
            for k in self.colptr[c]..self.colptr[c + 1] {
                d[(self.rowval[k], c)] += self.nzval[k];
            }
        }
        d
    }

    fn drop_zeros(&mut self) {
        let mut colptr = vec![0; self.n + 1];
        let mut rowval = Vec::with_capacity(self.rowval.len());
        let mut nzval = Vec::with_capacity(self.nzval.len());
        for c in 0..self.n {
            for k in self.colptr[c]..self.colptr[c + 1] {
                if self.nzval[k] != 0.0 {
                    rowval.push(self.rowval[k]);
                    nzval.push(self.nzval[k]);
                }
            }
            colptr[c + 1] = rowval.len();
        }
        self.colptr = colptr;
        self.rowval = rowval;
        self.nzval = nzval;
    }

    /// y = self · x.
    pub fn mul_vec(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.m];
        for (c, &xc) in x.iter().enumerate().take(self.n) {
            for k in self.colptr[c]..self.colptr[c + 1] {
                y[self.rowval[k]] += self.nzval[k] * xc;
            }
        }
        y
    }
}

/// One block of the cone K, in row order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "type", content = "dim", rename_all = "lowercase")]
pub enum Cone {
    /// s = 0 (equalities).
    Zero(usize),
    /// s ≥ 0.
    Nonneg(usize),
    /// s₀ ≥ ‖s₁..‖ (dimension ≥ 2).
    Soc(usize),
}

impl Cone {
    pub fn dim(self) -> usize {
        match self {
            Cone::Zero(d) | Cone::Nonneg(d) | Cone::Soc(d) => d,
        }
    }
}

/// minimise ½ xᵀPx + qᵀx  s.t.  Ax + s = b, s ∈ K. SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConicProblem {
    /// n × n, upper triangle only (Clarabel's convention).
    #[serde(rename = "P")]
    pub p: Csc,
    pub q: Vec<f64>,
    /// m × n.
    #[serde(rename = "A")]
    pub a: Csc,
    pub b: Vec<f64>,
    pub cones: Vec<Cone>,
    /// One name per variable, e.g. `clearance:leg1_inner_1:RX`.
    pub variables: Vec<String>,
    /// A typical magnitude of each variable (> 0), for the solver's scaling.
    pub scale: Vec<f64>,
}

impl ConicProblem {
    pub fn n(&self) -> usize {
        self.q.len()
    }
    pub fn m(&self) -> usize {
        self.b.len()
    }
}

/// maximise ‖G x + g‖ over the feasible set of `feasible` (whose P and q are zero).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NormProblem {
    #[serde(flatten)]
    pub feasible: ConicProblem,
    /// G: 3 rows of length n, dense.
    pub norm_rows: Vec<Vec<f64>>,
    /// g: 3 values.
    pub norm_offset: Vec<f64>,
    /// Proven bounds |xⱼ| ≤ Xⱼ implied by the constraints (SI; +∞ for a variable the
    /// cones do not bound, e.g. a passive joint motion); empty when unknown. They make
    /// the branch and bound's upper bound rigorous without assuming a size of the set.
    /// In JSON an unbounded variable is `null` (JSON has no infinity).
    #[serde(default, with = "unbounded_as_null")]
    pub variable_bounds: Vec<f64>,
}

/// Serialises +∞ as `null` and reads `null` back as +∞.
mod unbounded_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|x| x.is_finite().then_some(*x)))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let raw: Vec<Option<f64>> = Vec::deserialize(d)?;
        Ok(raw
            .into_iter()
            .map(|x| x.unwrap_or(f64::INFINITY))
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triplets_sum_duplicates_and_round_trip_dense() {
        let c = Csc::from_triplets(
            2,
            3,
            vec![(1, 2, 1.0), (0, 0, 2.0), (1, 2, 3.0), (0, 1, 0.0)],
        );
        assert_eq!(c.colptr, vec![0, 1, 1, 2]);
        assert_eq!(c.nzval, vec![2.0, 4.0]);
        let d = c.to_dense();
        assert_eq!(Csc::from_dense(&d), c);
        assert_eq!(c.mul_vec(&[1.0, 5.0, 2.0]), vec![2.0, 8.0]);
    }

    #[test]
    fn cones_serialise_as_the_export_contract() {
        let j = serde_json::to_string(&vec![Cone::Zero(3), Cone::Soc(3)]).unwrap();
        assert_eq!(j, r#"[{"type":"zero","dim":3},{"type":"soc","dim":3}]"#);
    }

    #[test]
    fn unbounded_variables_round_trip_through_json_as_null() {
        let f = ConicProblem {
            p: Csc::zeros(2, 2),
            q: vec![0.0; 2],
            a: Csc::zeros(0, 2),
            b: vec![],
            cones: vec![],
            variables: vec!["a".into(), "b".into()],
            scale: vec![1.0; 2],
        };
        let np = NormProblem {
            feasible: f,
            norm_rows: vec![vec![1.0, 0.0]; 3],
            norm_offset: vec![0.0; 3],
            variable_bounds: vec![2.5, f64::INFINITY],
        };
        let text = serde_json::to_string(&np).unwrap();
        assert!(text.contains(r#""variable_bounds":[2.5,null]"#), "{text}");
        let back: NormProblem = serde_json::from_str(&text).unwrap();
        assert_eq!(back.variable_bounds, vec![2.5, f64::INFINITY]);
    }
}
