//! docs/design.md §6: the certified max-error bounds of the IRSbot-2 against dense random
//! sampling of the feasible set. At poses spread over the grid, for orientation and
//! position and for both source sets, hit-and-run samples of {x : A_eq x = b_eq, cones}
//! never exceed UB, the returned worst case is feasible and attains LB, and the best
//! sample comes within a proven distance of LB.
//!
//! The sets are the problems `analyse_pose` bounds (`problem::max_error` with the same
//! `Held`: outside the assembly zone the elastic deformations are fixed at the energy
//! solution δe* and the loaded clearance contacts at their contact points, the unloaded
//! clearances range; at most poses of the grid this leaves one point). Hit-and-run works
//! in the null space of the equality rows, scaled by the problems' `scale`; each step's
//! chord is cut exactly at every non-negative and second-order cone, and both chord ends
//! are scored too (the maximum of a convex norm lies on the boundary). Half the chains
//! start just inside the set next to the worst case w, a fraction λ of the way to a
//! strictly feasible centre c (min t with every cone bound scaled by t), half at c.
//!
//! How close the sampler must get: the norm is 1-Lipschitz in v = Gx + g, so the start
//! w + λ(c − w) scores at least ‖Gw + g‖ − λ‖G(c − w)‖, and every later point of its chain
//! can only raise the chain's best (a chord's ends score at least its interior point).
//! The best sample must reach that floor, and so LB − λ(UB + LB) (c is in the set, so
//! ‖Gc + g‖ ≤ UB): within 2λ(1 + gap/LB) of LB, λ = 1e-4 at these poses.
//! The centre chains alone reach 0.49 … 0.73 of LB in the 20-odd-dimensional clearance
//! sets (measured; hit-and-run mixes slowly toward extreme points), which is printed, not
//! asserted: it measures the sampler, not the bound.

use std::path::Path;

use nalgebra::{DMatrix, DVector};

use paratol::kin::{Data, Prescribed};
use paratol::linear::{linear_model, Layout};
use paratol::model::{load, Model, PlatformCoord};
use paratol::problem::{self, Cone, ConicProblem, Csc, ErrorPart, NormProblem, SourceSet};
use paratol::sweep::{analyse_pose, assemble_at, ErrorBound, PoseSettings};

/// Chain steps per (pose, part, source set); each step also scores both chord ends.
const STEPS: usize = 10_000;
/// Samples may exceed UB by this much, relative (rounding of the line search).
const UB_SLACK: f64 = 1e-9;
/// Feasibility and norm tolerance of the returned worst case, relative.
const WORST_TOL: f64 = 1e-9;

/// A small SplitMix64 with normal deviates (Box–Muller), so the test is reproducible.
struct Rng(u64);

impl Rng {
    fn u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self) -> f64 {
        (self.u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let u = 1.0 - self.uniform();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * self.uniform()).cos()
    }
}

/// The feasible set {x : b − A x = s ∈ K} as dense rows, split by cone.
struct Set {
    a: DMatrix<f64>,
    b: DVector<f64>,
    cones: Vec<Cone>,
}

impl Set {
    fn new(p: &ConicProblem) -> Set {
        Set {
            a: p.a.to_dense(),
            b: DVector::from_column_slice(&p.b),
            cones: p.cones.clone(),
        }
    }

    /// Rows of the zero cones (the equalities).
    fn equality_rows(&self) -> Vec<usize> {
        let mut at = 0;
        let mut rows = Vec::new();
        for c in &self.cones {
            if let Cone::Zero(d) = c {
                rows.extend(at..at + d);
            }
            at += c.dim();
        }
        rows
    }

    /// The worst violation of each kind at x: (equalities relative to max(‖b‖∞, Σ|A_ij x_j|),
    /// cone rows relative to the cone's bound, i.e. its b entries).
    fn violation(&self, x: &DVector<f64>) -> (f64, f64) {
        let s = &self.b - &self.a * x;
        let terms = self.a.abs() * x.abs();
        let b_max = self.b.amax();
        let (mut eq, mut cone) = (0.0f64, 0.0f64);
        let mut at = 0;
        for c in &self.cones {
            let d = c.dim();
            let block = s.rows(at, d);
            let bound = self.b.rows(at, d).amax().max(f64::MIN_POSITIVE);
            match c {
                Cone::Zero(_) => {
                    for i in at..at + d {
                        eq = eq.max(s[i].abs() / b_max.max(terms[i]).max(f64::MIN_POSITIVE));
                    }
                }
                Cone::Nonneg(_) => cone = cone.max(-block.min() / bound),
                Cone::Soc(_) => cone = cone.max((block.rows(1, d - 1).norm() - block[0]) / bound),
            }
            at += d;
        }
        (eq, cone)
    }

    /// The interval [lo, hi] of α with b − A(x + α d) ∈ K (every cone row), x inside.
    fn chord(&self, x: &DVector<f64>, d: &DVector<f64>) -> (f64, f64) {
        let s = &self.b - &self.a * x;
        let ds = -(&self.a * d);
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut limit = |r: f64| {
            if r > 0.0 {
                hi = hi.min(r);
            } else if r < 0.0 {
                lo = lo.max(r);
            }
        };
        let mut at = 0;
        for c in &self.cones {
            let dim = c.dim();
            match c {
                Cone::Zero(_) => {}
                Cone::Nonneg(_) => {
                    for i in at..at + dim {
                        if ds[i] != 0.0 {
                            limit(-s[i].max(0.0) / ds[i]);
                        }
                    }
                }
                Cone::Soc(_) => {
                    // (h0 + α h1)² − ‖w0 + α w1‖² ≥ 0 and h0 + α h1 ≥ 0: the nearest roots.
                    let (h0, h1) = (s[at], ds[at]);
                    let (w0, w1) = (s.rows(at + 1, dim - 1), ds.rows(at + 1, dim - 1));
                    let qa = h1 * h1 - w1.norm_squared();
                    let qb = 2.0 * (h0 * h1 - w0.dot(&w1));
                    let qc = (h0 * h0 - w0.norm_squared()).max(0.0);
                    if h1 != 0.0 {
                        limit(-h0 / h1);
                    }
                    if qa.abs() <= 1e-300 {
                        if qb != 0.0 {
                            limit(-qc / qb);
                        }
                    } else {
                        let disc = qb * qb - 4.0 * qa * qc;
                        if disc >= 0.0 {
                            // Stable roots of qa α² + qb α + qc.
                            let t = -0.5 * (qb + qb.signum() * disc.sqrt());
                            if t != 0.0 {
                                limit(qc / t);
                                limit(t / qa);
                            }
                        }
                    }
                }
            }
            at += dim;
        }
        (lo.min(0.0), hi.max(0.0))
    }
}

/// An orthonormal basis (n × k) of the null space of `e` (r × n).
fn null_space(e: &DMatrix<f64>) -> DMatrix<f64> {
    let (r, n) = e.shape();
    let mut padded = DMatrix::zeros(r.max(n), n);
    padded.rows_mut(0, r).copy_from(e);
    let svd = padded.svd(false, true);
    let vt = svd.v_t.expect("v_t requested");
    let tol = 1e-10 * svd.singular_values.max().max(f64::MIN_POSITIVE);
    let keep: Vec<usize> = (0..n).filter(|&i| svd.singular_values[i] <= tol).collect();
    DMatrix::from_fn(n, keep.len(), |row, k| vt[(keep[k], row)])
}

/// A strictly feasible point: minimise t with every cone row's bound scaled by t
/// (s = t b − A x ∈ K), equalities kept. Returns (x, t*); interior when t* < 1.
fn centre(p: &ConicProblem) -> (DVector<f64>, f64) {
    let (m, n) = (p.m(), p.n());
    let eq: Vec<bool> = p
        .cones
        .iter()
        .flat_map(|c| std::iter::repeat_n(matches!(c, Cone::Zero(_)), c.dim()))
        .collect();
    let dense = p.a.to_dense();
    let mut t = Vec::new();
    for j in 0..n {
        for i in 0..m {
            t.push((i, j, dense[(i, j)]));
        }
    }
    for i in (0..m).filter(|&i| !eq[i]) {
        t.push((i, n, -p.b[i]));
    }
    let b = (0..m).map(|i| if eq[i] { p.b[i] } else { 0.0 }).collect();
    let mut q = vec![0.0; n + 1];
    q[n] = 1.0;
    let mut scale = p.scale.clone();
    scale.push(1.0);
    let aux = ConicProblem {
        p: Csc::zeros(n + 1, n + 1),
        q,
        a: Csc::from_triplets(m, n + 1, t),
        b,
        cones: p.cones.clone(),
        variables: Vec::new(),
        scale,
    };
    let sol =
        paratol::solve::solve(&aux, &Default::default()).expect("well-formed auxiliary problem");
    assert!(sol.status.is_solved(), "centre problem: {}", sol.status);
    (DVector::from_column_slice(&sol.x[..n]), sol.x[n])
}

fn norm_at(p: &NormProblem, x: &DVector<f64>) -> f64 {
    (0..3)
        .map(|i| {
            (p.norm_rows[i]
                .iter()
                .zip(x.iter())
                .map(|(g, x)| g * x)
                .sum::<f64>()
                + p.norm_offset[i])
                .powi(2)
        })
        .sum::<f64>()
        .sqrt()
}

/// What one (pose, part, source set) gave.
struct Outcome {
    /// The best sampled norm / LB.
    ratio: f64,
    /// The centre's bound scale t* (< 1: the set has an interior).
    t_star: f64,
    /// Checks that failed, with their numbers.
    failures: Vec<String>,
}

/// x moved onto {E x = e} (least squares), E = the equality rows.
fn onto_equalities(set: &Set, rows: &[usize], x: &DVector<f64>) -> DVector<f64> {
    let e = DMatrix::from_fn(rows.len(), x.len(), |i, j| set.a[(rows[i], j)]);
    let r = DVector::from_fn(rows.len(), |i, _| set.b[rows[i]]) - &e * x;
    let fix = e
        .svd(true, true)
        .solve(&r, 1e-12)
        .expect("u and v_t computed");
    x + fix
}

/// The feasible set with the clearances that touch their boundary at `x0` (the held energy
/// state; within 1e-5 of their clearance) fixed there, their cone rows dropped. Outside the assembly zone the max-error
/// set is the paper's (every clearance free) and the loaded contacts only touch their
/// cones: the set has no interior for hit-and-run. Fixing them samples a subset, which
/// can only lower the best sample: a sample above UB is still a failure.
fn pinned(p: &ConicProblem, x0: &[f64]) -> ConicProblem {
    let dense = p.a.to_dense();
    let x = DVector::from_column_slice(x0);
    let s = DVector::from_column_slice(&p.b) - &dense * &x;
    let columns: Vec<Vec<usize>> = (0..p.m())
        .map(|i| (0..p.n()).filter(|&j| dense[(i, j)] != 0.0).collect())
        .collect();
    let cols_of = |i: usize| columns[i].iter().copied();
    let mut fixed = vec![false; p.n()];
    let mut drop = vec![false; p.m()];
    let mut at = 0;
    for c in &p.cones {
        let d = c.dim();
        match c {
            Cone::Zero(_) => {}
            Cone::Nonneg(_) => {
                for i in at..at + d {
                    if columns[i].len() == 1 && s[i] <= 1e-5 * p.b[i].abs() {
                        fixed[columns[i][0]] = true;
                    }
                }
            }
            Cone::Soc(_) => {
                if s[at] - s.rows(at + 1, d - 1).norm() <= 1e-5 * p.b[at].abs() {
                    (at..at + d).for_each(|i| drop[i] = true);
                    for i in at + 1..at + d {
                        cols_of(i).for_each(|j| fixed[j] = true);
                    }
                }
            }
        }
        at += d;
    }
    // A cone row over fixed columns only is dropped (it holds at x0).
    for (d, cols) in drop.iter_mut().zip(&columns) {
        if !cols.is_empty() && cols.iter().all(|&j| fixed[j]) {
            *d = true;
        }
    }
    let mut t = Vec::new();
    let mut b = Vec::new();
    let mut cones = Vec::new();
    for j in (0..p.n()).filter(|&j| fixed[j]) {
        t.push((b.len(), j, 1.0));
        b.push(x0[j]);
    }
    if !b.is_empty() {
        cones.push(Cone::Zero(b.len()));
    }
    let mut at = 0;
    for c in &p.cones {
        let d = c.dim();
        let kept: Vec<usize> = (at..at + d)
            .filter(|&i| !drop[i] || matches!(c, Cone::Zero(_)))
            .collect();
        for &i in &kept {
            cols_of(i).for_each(|j| t.push((b.len(), j, dense[(i, j)])));
            b.push(p.b[i]);
        }
        if !kept.is_empty() {
            cones.push(match c {
                Cone::Zero(_) => Cone::Zero(kept.len()),
                Cone::Nonneg(_) => Cone::Nonneg(kept.len()),
                Cone::Soc(_) => Cone::Soc(kept.len()),
            });
        }
        at += d;
    }
    ConicProblem {
        p: Csc::zeros(p.n(), p.n()),
        q: vec![0.0; p.n()],
        a: Csc::from_triplets(b.len(), p.n(), t),
        b,
        cones,
        variables: p.variables.clone(),
        scale: p.scale.clone(),
    }
}

/// Samples the feasible set of `p` and checks `bound` against it; `pin`: the held energy
/// state (outside the assembly zone), whose touching contacts are fixed when the set has
/// no interior (see [`pinned`]).
fn check_bound(
    what: &str,
    p: &NormProblem,
    bound: &ErrorBound,
    worst: &[f64],
    pin: Option<&[f64]>,
    rng: &mut Rng,
) -> Outcome {
    let mut failures = Vec::new();
    // A bound that stopped early (`not_converged`) still claims LB ≤ max ≤ UB: check it too.
    assert!(
        bound.ub.is_finite() && bound.lb <= bound.ub,
        "{what}: {} [{}, {}]",
        bound.status,
        bound.lb,
        bound.ub
    );
    let set = Set::new(&p.feasible);
    let n = p.feasible.n();
    // The returned worst case: feasible and attaining LB.
    let worst = DVector::from_column_slice(worst);
    assert_eq!(worst.len(), n, "{what}: worst case length");
    let (eq, cone) = set.violation(&worst);
    if eq > WORST_TOL {
        failures.push(format!(
            "{what}: the worst case violates an equality by {eq:.2e} (relative)"
        ));
    }
    if cone > WORST_TOL {
        failures.push(format!(
            "{what}: the worst case violates a cone by {cone:.2e} (relative to its bound)"
        ));
    }
    let at_worst = norm_at(p, &worst);
    if (at_worst - bound.lb).abs() > WORST_TOL * bound.lb {
        failures.push(format!(
            "{what}: ‖Gx+g‖ at the worst case {at_worst:e} ≠ LB {:e}",
            bound.lb
        ));
    }
    let mut sampled = centre(&p.feasible);
    let pinned_set = pin
        .filter(|_| sampled.1 >= 1.0 - 1e-6)
        .map(|x0| pinned(&p.feasible, x0));
    let set = pinned_set.as_ref().map_or(set, Set::new);
    // Hit-and-run in the scaled null space of the equalities, from points on them.
    let rows = set.equality_rows();
    let d = DMatrix::from_diagonal(&DVector::from_column_slice(&p.feasible.scale));
    let e = DMatrix::from_fn(rows.len(), n, |i, j| set.a[(rows[i], j)]) * &d;
    let basis = if n == 0 {
        DMatrix::zeros(0, 0)
    } else {
        &d * null_space(&e)
    };
    if basis.ncols() == 0 {
        // The closures fix every variable: the set is the worst case alone, checked
        // above, and the bound is exact. (With pinned contacts only the sampled subset is
        // a point, and the set is thin, not one point: the gap applies.)
        if pinned_set.is_none() && bound.ub - bound.lb > 1e-12 * bound.ub.abs() {
            failures.push(format!(
                "{what}: a one-point set has LB {:e} < UB {:e}",
                bound.lb, bound.ub
            ));
        }
        return Outcome {
            ratio: 1.0,
            t_star: f64::NAN,
            failures,
        };
    }
    if let Some(q) = &pinned_set {
        sampled = centre(q);
    }
    let (c, t_star) = sampled;
    assert!(
        t_star < 1.0 - 1e-6,
        "{what}: the feasible set has no interior (t* = {t_star})"
    );
    let c = onto_equalities(&set, &rows, &c);
    let near_worst = onto_equalities(&set, &rows, &worst);
    let chains = 10;
    let mut lambdas = 0.0f64;
    let mut best = f64::NEG_INFINITY;
    let mut best_centre = f64::NEG_INFINITY;
    for k in 0..chains {
        let mut chain_best = f64::NEG_INFINITY;
        // Half the chains start next to the worst case, half at the centre.
        // (as near as lies inside: the worst case is only feasible to the solver's tolerance).
        let start = |lambda: f64| &near_worst + (&c - &near_worst) * lambda;
        let lambda = if k % 2 == 0 {
            [1e-4, 1e-3, 1e-2, 1e-1, 0.5]
                .into_iter()
                .find(|&l| set.violation(&start(l)).1 <= 0.0)
                .unwrap_or(1.0)
        } else {
            1.0
        };
        let mut x = start(lambda);
        let (_, outside) = set.violation(&x);
        assert!(
            outside <= 0.0,
            "{what}: chain {k} starts outside the set by {outside:e}"
        );
        if k % 2 == 0 {
            lambdas = lambdas.max(lambda);
        }
        for _ in 0..STEPS / chains {
            let xi = DVector::from_fn(basis.ncols(), |_, _| rng.normal());
            let dir = &basis * xi;
            let (lo, hi) = set.chord(&x, &dir);
            assert!(
                lo.is_finite() && hi.is_finite(),
                "{what}: unbounded chord ({lo}, {hi})"
            );
            for y in [&x + &dir * lo, &x + &dir * hi] {
                chain_best = chain_best.max(norm_at(p, &y));
            }
            x += &dir * (lo + (hi - lo) * rng.uniform());
            chain_best = chain_best.max(norm_at(p, &x));
        }
        best = best.max(chain_best);
        if k % 2 == 1 {
            best_centre = best_centre.max(chain_best);
        }
        let (eq, cone) = set.violation(&x);
        assert!(
            eq <= 1e-12 && cone <= 1e-12,
            "{what}: the chain left the feasible set by {eq:e}, {cone:e}"
        );
    }
    // The floor the chains started at the worst case guarantee (module doc).
    let dv: Vec<f64> = (0..3)
        .map(|i| {
            p.norm_rows[i]
                .iter()
                .zip((&c - &near_worst).iter())
                .map(|(g, d)| g * d)
                .sum::<f64>()
        })
        .collect();
    let reach = norm_at(p, &near_worst) - lambdas * dv.iter().map(|d| d * d).sum::<f64>().sqrt();
    if best < reach * (1.0 - UB_SLACK) {
        failures.push(format!(
            "{what}: the best sample {best:e} is below the floor {reach:e} of its start"
        ));
    }
    // ‖G(c − w)‖ ≤ ‖Gc + g‖ + ‖Gw + g‖ ≤ UB + LB: the stated fraction, 2λ(1 + gap/LB).
    let stated = bound.lb - lambdas * (bound.ub + bound.lb);
    if best < stated - WORST_TOL * bound.lb {
        failures.push(format!(
            "{what}: the best sample {best:e} is below LB − λ(UB + LB) = {stated:e} (λ = {lambdas})"
        ));
    }
    if best > bound.ub * (1.0 + UB_SLACK) {
        failures.push(format!(
            "{what}: a feasible sample has norm {best:e} > UB {:e}",
            bound.ub
        ));
    }
    eprintln!(
        "{what}: chains started at the worst case moved {lambdas} of the way to the centre; \
         the centre chains reached {:.6} LB",
        best_centre / bound.lb
    );
    Outcome {
        ratio: best / bound.lb,
        t_star,
        failures,
    }
}

/// The held worst case, completed with the held elastic state and loaded clearances, is
/// a state of the energy problem (closures and every clearance met) of energy E*: it
/// is in the paper's set. A loaded clearance held at the wrong value, or a held column
/// moved to the right-hand side with the wrong sign, breaks the closures here.
fn check_held(
    what: &str,
    model: &Model,
    layout: &Layout,
    lin: &paratol::linear::LinearModel,
    held: &problem::Held,
    bound: &ErrorBound,
) -> Vec<String> {
    let en = problem::energy(model, layout, lin, SourceSet::All);
    let x = &bound.worst;
    let mut failures = Vec::new();
    assert_eq!(
        x.len(),
        en.problem.n(),
        "{what}: completed worst case length"
    );
    let names_match = bound.names == en.problem.variables;
    assert!(
        names_match,
        "{what}: completed names differ from the energy problem's"
    );
    let v = paratol::solve::check::violation(&en.problem, x);
    if v > WORST_TOL {
        failures.push(format!(
            "{what}: the completed worst case violates the energy problem by {v:.2e}"
        ));
    }
    // ½xᵀPx with P stored as its upper triangle.
    let p = &en.problem.p;
    let mut energy = 0.0;
    for j in 0..p.n {
        for k in p.colptr[j]..p.colptr[j + 1] {
            let i = p.rowval[k];
            let twice = if i == j { 1.0 } else { 2.0 };
            energy += 0.5 * twice * p.nzval[k] * x[i] * x[j];
        }
    }
    if (energy - held.energy).abs() > 1e-9 * held.energy {
        failures.push(format!(
            "{what}: the completed worst case has energy {energy:e} J ≠ E* = {:e} J",
            held.energy
        ));
    }
    failures
}

#[test]
fn samples_of_the_feasible_set_stay_below_the_certified_bound() {
    let sidecar = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/irsbot2.yaml");
    let model: Model = load(&sidecar, None).expect("IRSbot-2 loads");
    let graph = paratol::graph::build(&model);
    let layout = Layout::new(&model);
    let mut data = Data::new(&model);
    let mut rng = Rng(2014);
    let mut failures = Vec::new();
    let poses = [
        (-0.375, -0.565),
        (-0.2, -0.49),
        (0.0, -0.44),
        (0.125, -0.39),
        (0.3, -0.515),
        // Outside the assembly zone with unloaded contacts left to range: the held set
        // is more than a point here (at the five above it is one point).
        (0.375, -0.515),
    ];
    for (x, z) in poses {
        let target = [
            Prescribed::Platform(PlatformCoord::X, x),
            Prescribed::Platform(PlatformCoord::Z, z),
        ];
        assert!(
            assemble_at(&model, &mut data, &target).converged,
            "({x}, {z}) assembles"
        );
        let lin = linear_model(&model, &data, &layout);
        for sources in [SourceSet::All, SourceSet::Clearances] {
            let settings = PoseSettings {
                sources,
                solve: Default::default(),
                cache: None,
            };
            let analysis =
                analyse_pose(&model, &graph, &layout, &data, &settings).expect("pose analysis");
            // The same problems as analyse_pose builds: outside the assembly zone, the
            // energy held at (just above) the minimum E*.
            let held = analysis.held.as_ref();
            for (part, bound) in [
                (ErrorPart::Orientation, &analysis.orientation),
                (ErrorPart::Position, &analysis.position),
            ] {
                let me = problem::max_error(&model, &layout, &lin, sources, part, held);
                let what = format!("({x}, {z}) {} {part:?}", sources.name());
                let Outcome {
                    ratio,
                    t_star,
                    failures: f,
                } = check_bound(
                    &what,
                    &me.problem,
                    bound,
                    &me.restrict(&bound.worst),
                    held.map(|h| me.restrict(&h.x)).as_deref(),
                    &mut rng,
                );
                failures.extend(f);
                if let Some(h) = held {
                    failures.extend(check_held(&what, &model, &layout, &lin, h, bound));
                }
                let samples = if t_star.is_nan() {
                    "the one point".to_string()
                } else {
                    format!("{} samples", 3 * STEPS)
                };
                eprintln!(
                    "{what}: {}, LB {:.6e} UB {:.6e}, best of {samples} = {ratio:.6} LB (energy {}, centre at t* = {t_star:.6})",
                    bound.status,
                    bound.lb,
                    bound.ub,
                    if held.is_some() { "held at E*" } else { "free" }
                );
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} failed checks:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
