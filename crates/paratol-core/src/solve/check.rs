//! Dimension and format checks of a problem before it reaches Clarabel (which would
//! panic on an inconsistent CSC matrix): each failure names the offending field.

use crate::error::{Error, Result};
use crate::problem::{Cone, ConicProblem, Csc, NormProblem};

fn err(field: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Problem {
        field: field.into(),
        message: message.into(),
    }
}

/// A well-formed m × n CSC matrix: `colptr` of length n + 1 from 0 to nnz, rows in
/// range and strictly increasing within a column, values finite.
pub fn check_csc(name: &str, c: &Csc, m: usize, n: usize) -> Result<()> {
    if c.m != m || c.n != n {
        return Err(err(
            name,
            format!("expected {m} × {n}, found {} × {}", c.m, c.n),
        ));
    }
    let nnz = c.rowval.len();
    if c.colptr.len() != n + 1 {
        return Err(err(
            format!("{name}.colptr"),
            format!(
                "expected length n + 1 = {}, found {}",
                n + 1,
                c.colptr.len()
            ),
        ));
    }
    if c.colptr[0] != 0 || c.colptr[n] != nnz || c.nzval.len() != nnz {
        return Err(err(
            format!("{name}.colptr"),
            format!(
                "must run from 0 to the entry count; found {}..{}, {} rows, {} values",
                c.colptr[0],
                c.colptr[n],
                nnz,
                c.nzval.len()
            ),
        ));
    }
    for j in 0..n {
        let (lo, hi) = (c.colptr[j], c.colptr[j + 1]);
        if lo > hi {
            return Err(err(format!("{name}.colptr[{j}]"), "decreases"));
        }
        for k in lo..hi {
            let r = c.rowval[k];
            if r >= m {
                return Err(err(
                    format!("{name}.rowval[{k}]"),
                    format!("row {r} out of range 0..{m}"),
                ));
            }
            if k > lo && c.rowval[k - 1] >= r {
                return Err(err(
                    format!("{name}.rowval[{k}]"),
                    format!("rows of column {j} must be strictly increasing"),
                ));
            }
            if !c.nzval[k].is_finite() {
                return Err(err(format!("{name}.nzval[{k}]"), "not finite"));
            }
        }
    }
    Ok(())
}

fn check_vec(name: &str, v: &[f64], len: usize) -> Result<()> {
    if v.len() != len {
        return Err(err(
            name,
            format!("expected length {len}, found {}", v.len()),
        ));
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(err(format!("{name}[{i}]"), "not finite")),
        None => Ok(()),
    }
}

/// Everything [`solve`](super::solve) needs: P n × n upper triangular, A m × n, cone
/// dimensions summing to m (second-order cones of dimension ≥ 2), `scale` > 0, and
/// `variables` empty or one name per variable.
pub fn check_problem(p: &ConicProblem) -> Result<()> {
    let (n, m) = (p.n(), p.m());
    if n == 0 {
        // Clarabel cannot factor an empty system (it panics).
        return Err(err("n", "the problem has no variables".to_string()));
    }
    check_vec("q", &p.q, n)?;
    check_vec("b", &p.b, m)?;
    check_csc("P", &p.p, n, n)?;
    check_csc("A", &p.a, m, n)?;
    for j in 0..n {
        for k in p.p.colptr[j]..p.p.colptr[j + 1] {
            if p.p.rowval[k] > j {
                return Err(err(
                    format!("P.rowval[{k}]"),
                    format!(
                        "entry ({}, {j}) below the diagonal: P holds the upper triangle only",
                        p.p.rowval[k]
                    ),
                ));
            }
        }
    }
    let rows: usize = p.cones.iter().map(|c| c.dim()).sum();
    if rows != m {
        return Err(err(
            "cones",
            format!("dimensions sum to {rows}, but A and b have {m} rows"),
        ));
    }
    if let Some(i) = p
        .cones
        .iter()
        .position(|c| matches!(c, Cone::Soc(d) if *d < 2))
    {
        return Err(err(
            format!("cones[{i}]"),
            "a second-order cone needs dimension ≥ 2",
        ));
    }
    check_vec("scale", &p.scale, n)?;
    if let Some(i) = p.scale.iter().position(|&s| s <= 0.0) {
        return Err(err(format!("scale[{i}]"), "must be > 0"));
    }
    if !p.variables.is_empty() && p.variables.len() != n {
        return Err(err(
            "variables",
            format!("expected {n} names, found {}", p.variables.len()),
        ));
    }
    Ok(())
}

/// [`check_problem`] on the feasible set, P = 0 and q = 0, G 3 × n and g of length 3.
pub fn check_norm_problem(p: &NormProblem) -> Result<()> {
    let f = &p.feasible;
    check_problem(f)?;
    if !f.p.nzval.is_empty() || f.q.iter().any(|&v| v != 0.0) {
        return Err(err("P, q", "must be zero in a norm problem"));
    }
    if p.norm_rows.len() != 3 {
        return Err(err(
            "norm_rows",
            format!("expected 3 rows, found {}", p.norm_rows.len()),
        ));
    }
    for (i, row) in p.norm_rows.iter().enumerate() {
        check_vec(&format!("norm_rows[{i}]"), row, f.n())?;
    }
    check_vec("norm_offset", &p.norm_offset, 3)
}

/// The largest relative violation of `Ax + s = b, s ∈ K` at `x` (SI): equality rows
/// relative to max(|bᵢ|, Σⱼ|Aᵢⱼxⱼ|), cone rows relative to the largest magnitude in
/// the cone block. 0 for a point that is exactly feasible.
pub fn violation(p: &ConicProblem, x: &[f64]) -> f64 {
    violation_with(p, x, false)
}

/// [`violation`] with each cone row's magnitude also counting Σⱼ|Aᵢⱼ| scaleⱼ, the row at
/// the variables' typical magnitudes: a cone row near its apex (an assembly scale
/// t* = −2e-12 where the clearances are 1e-5 m) is judged against the problem's scale,
/// not against its own rounding. Equality rows keep the relative measure: a closure
/// residual is judged against the closure's own error and terms.
pub fn violation_at_scale(p: &ConicProblem, x: &[f64]) -> f64 {
    violation_with(p, x, true)
}

fn violation_with(p: &ConicProblem, x: &[f64], at_scale: bool) -> f64 {
    let ax = p.a.mul_vec(x);
    let mut mag = vec![0.0f64; p.m()];
    let mut typical = vec![0.0f64; p.m()];
    for (c, &xc) in x.iter().enumerate().take(p.n()) {
        let d = if at_scale { p.scale[c] } else { 0.0 };
        for k in p.a.colptr[c]..p.a.colptr[c + 1] {
            mag[p.a.rowval[k]] += (p.a.nzval[k] * xc).abs();
            typical[p.a.rowval[k]] += p.a.nzval[k].abs() * d;
        }
    }
    let mut row = 0;
    for cone in &p.cones {
        if !matches!(cone, Cone::Zero(_)) {
            let block = row..row + cone.dim();
            for (m, t) in mag[block.clone()].iter_mut().zip(&typical[block]) {
                *m = m.max(*t);
            }
        }
        row += cone.dim();
    }
    let s: Vec<f64> = p.b.iter().zip(&ax).map(|(b, a)| b - a).collect();
    let scale = |i: usize| mag[i].max(p.b[i].abs()).max(f64::MIN_POSITIVE);
    let mut worst = 0.0f64;
    let mut row = 0;
    for cone in &p.cones {
        let d = cone.dim();
        match cone {
            Cone::Zero(_) => {
                for (i, si) in s.iter().enumerate().skip(row).take(d) {
                    worst = worst.max(si.abs() / scale(i));
                }
            }
            Cone::Nonneg(_) => {
                for (i, si) in s.iter().enumerate().skip(row).take(d) {
                    worst = worst.max((-si).max(0.0) / scale(i));
                }
            }
            Cone::Soc(_) => {
                let tail = s[row + 1..row + d]
                    .iter()
                    .map(|v| v * v)
                    .sum::<f64>()
                    .sqrt();
                let m = (row..row + d).map(scale).fold(0.0, f64::max);
                worst = worst.max((tail - s[row]).max(0.0) / m);
            }
        }
        row += d;
    }
    worst
}
