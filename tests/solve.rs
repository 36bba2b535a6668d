//! The solver stage against closed forms: a QP with known multipliers in SI-tiny units,
//! max-norm bounds on sets with known maxima, random sampling, singular / infeasible
//! outcomes, JSON round trips and malformed input.

use paratol::problem::{Cone, ConicProblem, Csc, NormProblem};
use paratol::solve::{
    max_norm, solve, support, BoundStatus, NormBound, NotCertifiedReason, SolveSettings, Status,
};

/// Rows of `A x + s = b, s ∈ K` built one constraint at a time.
struct Rows {
    n: usize,
    t: Vec<(usize, usize, f64)>,
    b: Vec<f64>,
    cones: Vec<Cone>,
}

impl Rows {
    fn new(n: usize) -> Rows {
        Rows {
            n,
            t: Vec::new(),
            b: Vec::new(),
            cones: Vec::new(),
        }
    }
    fn row(&mut self, a: &[f64], b: f64) {
        let r = self.b.len();
        for (j, &v) in a.iter().enumerate() {
            self.t.push((r, j, v));
        }
        self.b.push(b);
    }
    /// a·x = b.
    fn eq(&mut self, a: &[f64], b: f64) {
        self.row(a, b);
        self.cones.push(Cone::Zero(1));
    }
    /// a·x ≤ b.
    fn le(&mut self, a: &[f64], b: f64) {
        self.row(a, b);
        self.cones.push(Cone::Nonneg(1));
    }
    /// ‖M x + m‖ ≤ t, M given by rows (aᵢ, mᵢ): s = (t, m + M x).
    fn soc(&mut self, t: f64, rows: &[(Vec<f64>, f64)]) {
        self.row(&vec![0.0; self.n], t);
        for (a, m) in rows {
            let neg: Vec<f64> = a.iter().map(|v| -v).collect();
            self.row(&neg, *m);
        }
        self.cones.push(Cone::Soc(rows.len() + 1));
    }
    fn problem(self, p: Csc, q: Vec<f64>, scale: f64) -> ConicProblem {
        let m = self.b.len();
        ConicProblem {
            p,
            q,
            a: Csc::from_triplets(m, self.n, self.t),
            b: self.b,
            cones: self.cones,
            variables: (0..self.n).map(|j| format!("x{j}")).collect(),
            scale: vec![scale; self.n],
        }
    }
    fn norm(self, g: [[f64; 3]; 3], offset: [f64; 3], scale: f64) -> NormProblem {
        let n = self.n;
        let g = g.iter().map(|r| r.to_vec()).collect();
        NormProblem {
            feasible: self.problem(Csc::zeros(n, n), vec![0.0; n], scale),
            norm_rows: g,
            norm_offset: offset.to_vec(),
            variable_bounds: Vec::new(),
        }
    }
}

fn unit(n: usize, i: usize, v: f64) -> Vec<f64> {
    let mut e = vec![0.0; n];
    e[i] = v;
    e
}

/// |xᵢ| ≤ cᵢ.
fn boxed(c: &[f64]) -> Rows {
    let mut r = Rows::new(c.len());
    for (i, &ci) in c.iter().enumerate() {
        r.le(&unit(c.len(), i, 1.0), ci);
        r.le(&unit(c.len(), i, -1.0), ci);
    }
    r
}

/// ‖x‖ ≤ radius in R³.
fn ball(radius: f64) -> Rows {
    let mut r = Rows::new(3);
    r.soc(
        radius,
        &[
            (unit(3, 0, 1.0), 0.0),
            (unit(3, 1, 1.0), 0.0),
            (unit(3, 2, 1.0), 0.0),
        ],
    );
    r
}

const I3: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn settings() -> SolveSettings {
    SolveSettings::default()
}

/// LB ≤ truth ≤ UB, UB − LB ≤ gap, and LB is the norm at the returned point.
fn assert_certified(b: &NormBound, truth: f64, gap: f64, g: &[Vec<f64>], offset: &[f64]) {
    assert_eq!(b.status, BoundStatus::Certified, "{b:?}");
    // The LB point is feasible to the solver's tolerance (tol_feas = 1e-10) only.
    let slack = 1e-10 * truth;
    assert!(b.lb <= truth + slack, "lb {} > truth {truth}", b.lb);
    assert!(truth <= b.ub, "truth {truth} > ub {}", b.ub);
    assert!(b.ub - b.lb <= gap, "ub − lb = {} > gap {gap}", b.ub - b.lb);
    let v: Vec<f64> = (0..3)
        .map(|i| g[i].iter().zip(&b.x_at_lb).map(|(a, x)| a * x).sum::<f64>() + offset[i])
        .collect();
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(
        (norm - b.lb).abs() <= 1e-12 * truth,
        "‖Gx+g‖ {norm} vs lb {}",
        b.lb
    );
}

fn certify(p: &NormProblem, truth: f64, symmetric: bool, gaps: &[f64]) -> Vec<NormBound> {
    gaps.iter()
        .map(|&gap| {
            let b = max_norm(p, gap, symmetric, &settings()).unwrap();
            assert_certified(&b, truth, gap, &p.norm_rows, &p.norm_offset);
            b
        })
        .collect()
}

// ---------------------------------------------------------------- the QP

/// min ½k‖x‖² − k w x₁ − 2kρ x₃ s.t. x₁ + x₂ = e, x₄ ≥ f, |x₃| ≤ ρ (a 2-D SOC), in
/// units of 1e-5. By hand: x = ((w+e)/2, (e−w)/2, ρ, f); multipliers (Px + q + Aᵀz = 0)
/// z_eq = k(w−e)/2, z_ineq = kf, z_soc = (kρ, −kρ).
fn qp_case() -> (ConicProblem, Vec<f64>, Vec<f64>) {
    let (k, e, w, rho, f) = (2e8, 2e-5, 6e-5, 1.5e-5, 1e-5);
    let mut r = Rows::new(4);
    r.eq(&[1.0, 1.0, 0.0, 0.0], e);
    r.le(&[0.0, 0.0, 0.0, -1.0], -f);
    r.soc(rho, &[(unit(4, 2, 1.0), 0.0)]);
    let p = Csc::from_triplets(4, 4, (0..4).map(|i| (i, i, k)).collect());
    let q = vec![-k * w, 0.0, -2.0 * k * rho, 0.0];
    let x = vec![(w + e) / 2.0, (e - w) / 2.0, rho, f];
    let z = vec![k * (w - e) / 2.0, k * f, k * rho, -k * rho];
    (r.problem(p, q, 1e-5), x, z)
}

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

#[test]
fn qp_optimum_and_multipliers_round_trip_the_scaling() {
    let (prob, x_ref, z_ref) = qp_case();
    let sol = solve(&prob, &settings()).unwrap();
    assert_eq!(sol.status, Status::Solved);
    for (x, xr) in sol.x.iter().zip(&x_ref) {
        assert!(rel(*x, *xr, 1e-5) < 1e-8, "x {x} vs {xr}");
    }
    for (z, zr) in sol.z.iter().zip(&z_ref) {
        assert!(rel(*z, *zr, 4e3) < 1e-6, "z {z} vs {zr}");
    }
    let obj: f64 = 0.5 * 2e8 * x_ref.iter().map(|v| v * v).sum::<f64>()
        + prob.q.iter().zip(&x_ref).map(|(q, x)| q * x).sum::<f64>();
    assert!(
        rel(sol.primal_objective, obj, obj.abs()) < 1e-8,
        "{} vs {obj}",
        sol.primal_objective
    );
    assert!(
        rel(sol.dual_objective, obj, obj.abs()) < 1e-8,
        "{} vs {obj}",
        sol.dual_objective
    );
    // s = b − Ax and the stationarity Px + q + Aᵀz = 0, in SI.
    let ax = prob.a.mul_vec(&sol.x);
    for ((s, b), ax) in sol.s.iter().zip(&prob.b).zip(&ax) {
        assert!(rel(*s, b - ax, 1e-5) < 1e-9);
    }
    let at = Csc::from_dense(&prob.a.to_dense().transpose());
    let atz = at.mul_vec(&sol.z);
    let px = prob.p.mul_vec(&sol.x);
    for j in 0..4 {
        assert!(
            rel(px[j] + prob.q[j] + atz[j], 0.0, 2e8 * 1e-5) < 1e-8,
            "stationarity row {j}"
        );
    }
}

#[test]
fn json_round_trip_gives_the_same_optimum() {
    let (prob, _, _) = qp_case();
    let text = serde_json::to_string(&prob).unwrap();
    let back: ConicProblem = serde_json::from_str(&text).unwrap();
    assert_eq!(back, prob);
    let (a, b) = (
        solve(&prob, &settings()).unwrap(),
        solve(&back, &settings()).unwrap(),
    );
    assert!(
        rel(
            a.primal_objective,
            b.primal_objective,
            a.primal_objective.abs()
        ) < 1e-9
    );

    let np = boxed(&[2e-5, 1e-5, 3e-5]).norm(I3, [1e-6, 0.0, -2e-6], 1e-5);
    let back: NormProblem = serde_json::from_str(&serde_json::to_string(&np).unwrap()).unwrap();
    assert_eq!(back, np);
    let (a, b) = (
        max_norm(&np, 1e-10, false, &settings()).unwrap(),
        max_norm(&back, 1e-10, false, &settings()).unwrap(),
    );
    assert!(rel(a.ub, b.ub, a.ub) < 1e-9 && rel(a.lb, b.lb, a.lb) < 1e-9);
}

// ---------------------------------------------------------------- support function

#[test]
fn support_bound_is_above_and_close_to_the_closed_form() {
    let c = [2e-5, 1e-5, 3e-5];
    let np = boxed(&c).norm(I3, [0.0; 3], 1e-5);
    let u = [0.48, -0.6, 0.64];
    let s = support(&np, u, &settings()).unwrap();
    let h: f64 = u.iter().zip(&c).map(|(u, c)| u.abs() * c).sum();
    assert!(s.value.ub >= h, "{} < {h}", s.value.ub);
    assert!(s.value.ub - h < 1e-8 * h, "slack {:e}", s.value.ub - h);
    let r = 2.9e-5;
    let s = support(&ball(r).norm(I3, [0.0; 3], r), [0.0, 0.6, 0.8], &settings()).unwrap();
    assert!(
        s.value.ub >= r && s.value.ub - r < 1e-8 * r,
        "{:e}",
        s.value.ub - r
    );
}

// ---------------------------------------------------------------- closed-form maxima

const GAPS: [f64; 2] = [1e-6, 1e-9];

#[test]
fn box_maximum_is_its_corner() {
    let c = 2e-5;
    let np = boxed(&[c, c, c]).norm(I3, [0.0; 3], 1e-5);
    let truth = c * 3f64.sqrt();
    certify(&np, truth, true, &[GAPS[1], 1e-6 * truth]);
    certify(&np, truth, false, &GAPS);
}

#[test]
fn ball_cut_by_a_plane_through_the_origin_has_its_radius() {
    let r = 2.9e-5;
    let mut rows = ball(r);
    rows.eq(&[0.36, 0.48, 0.8], 0.0);
    let np = rows.norm(I3, [0.0; 3], r);
    certify(&np, r, true, &GAPS);
}

#[test]
fn offset_disc_with_an_offset_along_its_normal() {
    // {‖x‖ ≤ r, n·x = d} with g = γn: ‖x + g‖² = ‖x‖² + 2γd + γ², largest on the rim.
    let (r, d, gamma) = (2.9e-5, 1e-5, 4e-6);
    let n = [0.36, 0.48, 0.8];
    let mut rows = ball(r);
    rows.eq(&n, d);
    let np = rows.norm(I3, n.map(|v| gamma * v), r);
    let truth = (r * r + 2.0 * gamma * d + gamma * gamma).sqrt();
    certify(&np, truth, false, &GAPS);
}

#[test]
fn shifted_box_reaches_the_corner_away_from_the_offset() {
    let c = [2e-5, 1e-5, 3e-5];
    let g = [5e-6, -8e-6, 2e-6];
    let np = boxed(&c).norm(I3, g, 1e-5);
    let corner: Vec<f64> = (0..3).map(|i| g[i] + c[i] * g[i].signum()).collect();
    let truth = corner.iter().map(|v| v * v).sum::<f64>().sqrt();
    for b in certify(&np, truth, false, &GAPS) {
        for i in 0..3 {
            assert!(
                (b.v_at_lb[i] - corner[i]).abs() < 1e-3 * truth,
                "{:?} vs {corner:?}",
                b.v_at_lb
            );
        }
    }
}

#[test]
fn projection_of_a_coupled_six_dimensional_box() {
    // |xᵢ| ≤ cᵢ, x₁ = x₄ + x₅, G = [I 0]: |x₁| ≤ min(c₁, c₄ + c₅).
    let c = [4e-5, 1e-5, 2e-5, 1e-5, 1.5e-5, 3e-5];
    let mut rows = boxed(&c);
    rows.eq(&[1.0, 0.0, 0.0, -1.0, -1.0, 0.0], 0.0);
    let mut g = [[0.0; 6]; 3];
    (0..3).for_each(|i| g[i][i] = 1.0);
    let n = 6;
    let np = NormProblem {
        feasible: rows.problem(Csc::zeros(n, n), vec![0.0; n], 1e-5),
        norm_rows: g.iter().map(|r| r.to_vec()).collect(),
        norm_offset: vec![0.0; 3],
        variable_bounds: Vec::new(),
    };
    let x1 = c[0].min(c[3] + c[4]);
    let truth = (x1 * x1 + c[1] * c[1] + c[2] * c[2]).sqrt();
    certify(&np, truth, true, &GAPS);
    certify(&np, truth, false, &GAPS);
}

#[test]
fn rank_two_image_has_a_flat_direction() {
    // A square |x₁|, |x₂| ≤ c mapped isometrically onto a tilted plane; x₃ is unseen.
    let c = 2e-5;
    let (a, b) = ([0.6, 0.0, 0.8], [0.0, 1.0, 0.0]);
    let g = [[a[0], b[0], 0.0], [a[1], b[1], 0.0], [a[2], b[2], 0.0]];
    let np = boxed(&[c, c, c]).norm(g, [0.0; 3], 1e-5);
    certify(&np, c * 2f64.sqrt(), true, &GAPS);
}

// ---------------------------------------------------------------- random sampling

/// xorshift64*: reproducible without a dependency.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

/// A random polytope ∩ ball in R⁴ around the origin: aᵢ·x ≤ bᵢ and ‖x − x₀‖ ≤ R.
struct RandomSet {
    halfspaces: Vec<(Vec<f64>, f64)>,
    centre: Vec<f64>,
    radius: f64,
}

impl RandomSet {
    fn new(rng: &mut Rng) -> RandomSet {
        let n = 4;
        let halfspaces = (0..8)
            .map(|_| {
                let a: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
                let na = a.iter().map(|v| v * v).sum::<f64>().sqrt();
                (a, (0.5 + rng.uniform()) * 1e-5 * na)
            })
            .collect();
        let centre = (0..n).map(|_| 4e-6 * (rng.uniform() - 0.5)).collect();
        RandomSet {
            halfspaces,
            centre,
            radius: 2e-5,
        }
    }
    fn rows(&self) -> Rows {
        let mut r = Rows::new(4);
        for (a, b) in &self.halfspaces {
            r.le(a, *b);
        }
        let soc: Vec<(Vec<f64>, f64)> =
            (0..4).map(|i| (unit(4, i, 1.0), -self.centre[i])).collect();
        r.soc(self.radius, &soc);
        r
    }
    /// The largest violation of any constraint at x (m).
    fn violation(&self, x: &[f64]) -> f64 {
        let lin = self
            .halfspaces
            .iter()
            .map(|(a, b)| a.iter().zip(x).map(|(a, x)| a * x).sum::<f64>() - b);
        let d = x
            .iter()
            .zip(&self.centre)
            .map(|(x, c)| (x - c).powi(2))
            .sum::<f64>()
            .sqrt();
        lin.fold(d - self.radius, f64::max)
    }
    /// The chord {x + t d} ∩ set as [t_lo, t_hi].
    fn chord(&self, x: &[f64], d: &[f64]) -> (f64, f64) {
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
        let y: Vec<f64> = x.iter().zip(&self.centre).map(|(x, c)| x - c).collect();
        let (qa, qb, qc) = (
            dot(d, d),
            2.0 * dot(&y, d),
            dot(&y, &y) - self.radius.powi(2),
        );
        let root = (qb * qb - 4.0 * qa * qc).max(0.0).sqrt();
        let (mut lo, mut hi) = ((-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa));
        for (a, b) in &self.halfspaces {
            let (ad, room) = (dot(a, d), b - dot(a, x));
            if ad > 0.0 {
                hi = hi.min(room / ad);
            } else if ad < 0.0 {
                lo = lo.max(room / ad);
            }
        }
        (lo, hi)
    }
}

#[test]
fn hit_and_run_samples_never_exceed_the_upper_bound() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for _ in 0..3 {
        let set = RandomSet::new(&mut rng);
        let g: Vec<Vec<f64>> = (0..3)
            .map(|_| (0..4).map(|_| rng.normal()).collect())
            .collect();
        let offset: Vec<f64> = (0..3).map(|_| 3e-6 * rng.normal()).collect();
        let np = NormProblem {
            feasible: set.rows().problem(Csc::zeros(4, 4), vec![0.0; 4], 1e-5),
            norm_rows: g.clone(),
            norm_offset: offset.clone(),
            variable_bounds: Vec::new(),
        };
        let gap = 1e-9;
        let b = max_norm(&np, gap, false, &settings()).unwrap();
        assert_eq!(b.status, BoundStatus::Certified, "{b:?}");
        assert!(b.ub - b.lb <= gap);
        assert!(
            set.violation(&b.x_at_lb) < 1e-14,
            "x_at_lb infeasible by {:e}",
            set.violation(&b.x_at_lb)
        );
        let norm = |x: &[f64]| {
            (0..3)
                .map(|i| (g[i].iter().zip(x).map(|(a, x)| a * x).sum::<f64>() + offset[i]).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let (mut x, mut best) = (vec![0.0; 4], 0.0f64);
        for _ in 0..10_000 {
            let d: Vec<f64> = (0..4).map(|_| rng.normal()).collect();
            let (lo, hi) = set.chord(&x, &d);
            // Both chord ends (on the boundary, where the maxima are) and a uniform point.
            for t in [lo, hi] {
                let end: Vec<f64> = x.iter().zip(&d).map(|(x, d)| x + t * d).collect();
                best = best.max(norm(&end));
            }
            let t = lo + (hi - lo) * rng.uniform();
            x.iter_mut().zip(&d).for_each(|(x, d)| *x += t * d);
            assert!(set.violation(&x) < 1e-15);
            best = best.max(norm(&x));
        }
        assert!(best <= b.ub, "sample {best:e} above ub {:e}", b.ub);
        // The sampler reaches the boundary (else the check above would be idle).
        assert!(
            best >= 0.9 * b.lb,
            "samples only reach {best:e} of lb {:e}",
            b.lb
        );
        println!("best sample / lb = {}", best / b.lb);
    }
}

// ---------------------------------------------------------------- outcomes

#[test]
fn unbounded_set_is_singular() {
    let mut rows = Rows::new(3);
    rows.le(&[1.0, 0.0, 0.0], 1e-5); // x₁ unbounded below
    for i in 1..3 {
        rows.le(&unit(3, i, 1.0), 1e-5);
        rows.le(&unit(3, i, -1.0), 1e-5);
    }
    let b = max_norm(&rows.norm(I3, [0.0; 3], 1e-5), 1e-9, false, &settings()).unwrap();
    assert_eq!(b.status, BoundStatus::Singular);
    assert_eq!(b.ub, f64::INFINITY);
}

#[test]
fn empty_set_is_infeasible() {
    let mut rows = Rows::new(3);
    rows.le(&[1.0, 0.0, 0.0], -1e-5);
    rows.le(&[-1.0, 0.0, 0.0], -1e-5); // x₁ ≤ −1e-5 and x₁ ≥ 1e-5
    let np = rows.norm(I3, [0.0; 3], 1e-5);
    let b = max_norm(&np, 1e-9, false, &settings()).unwrap();
    assert_eq!(b.status, BoundStatus::Infeasible);
    // Solving it directly is an outcome too, not an error.
    let sol = solve(&np.feasible, &settings()).unwrap();
    assert!(sol.status.is_primal_infeasible(), "{}", sol.status);
}

#[test]
fn socp_cap_stops_with_valid_bounds() {
    let r = 2.9e-5;
    let np = ball(r).norm(I3, [0.0; 3], r);
    let s = SolveSettings {
        max_socps: 40,
        ..settings()
    };
    let b = max_norm(&np, 1e-15, true, &s).unwrap();
    assert_eq!(
        b.status,
        BoundStatus::NotConverged(NotCertifiedReason::SocpCap { cap: 40 })
    );
    // The message names the setting that would help.
    assert!(
        b.status.to_string().contains("orientation_gap"),
        "{}",
        b.status
    );
    assert!(b.socps <= 40);
    assert!(b.lb <= r * (1.0 + 1e-12) && r <= b.ub, "{} {}", b.lb, b.ub);
}

// ---------------------------------------------------------------- malformed input

#[test]
fn malformed_problems_name_the_field() {
    let (prob, _, _) = qp_case();
    let cases: Vec<(ConicProblem, &str)> = vec![
        (
            ConicProblem {
                cones: vec![Cone::Zero(1)],
                ..prob.clone()
            },
            "cones",
        ),
        (
            ConicProblem {
                scale: vec![1e-5, 0.0, 1e-5, 1e-5],
                ..prob.clone()
            },
            "scale[1]",
        ),
        (
            ConicProblem {
                p: Csc::from_triplets(4, 4, vec![(1, 0, 1.0)]),
                ..prob.clone()
            },
            "P.rowval",
        ),
        (
            ConicProblem {
                b: vec![0.0; 3],
                ..prob.clone()
            },
            "b",
        ),
        (
            ConicProblem {
                q: vec![f64::NAN, 0.0, 0.0, 0.0],
                ..prob.clone()
            },
            "q[0]",
        ),
        (
            {
                let mut p = prob.clone();
                p.a.rowval[0] = 99;
                p
            },
            "A.rowval[0]",
        ),
        (
            {
                let mut p = prob.clone();
                p.a.colptr.pop();
                p
            },
            "A.colptr",
        ),
    ];
    for (p, field) in cases {
        let msg = solve(&p, &settings()).unwrap_err().to_string();
        assert!(msg.contains(field), "`{msg}` does not name `{field}`");
    }
    let np = boxed(&[1e-5; 3]).norm(I3, [1e-6, 0.0, 0.0], 1e-5);
    assert!(
        max_norm(&np, 1e-9, true, &settings()).is_err(),
        "symmetric with g ≠ 0"
    );
    assert!(max_norm(&np, 0.0, false, &settings()).is_err(), "zero gap");
}

// ---------------------------------------------------------------- figures

/// Prints SOCP counts and times (no assertion on time): `cargo test --release --test
/// solve figures -- --ignored --nocapture`.
#[test]
#[ignore]
fn figures() {
    let c = 2e-5;
    let r = 2.9e-5;
    let mut disc = ball(r);
    disc.eq(&[0.36, 0.48, 0.8], 0.0);
    let cases = [
        (
            "box",
            boxed(&[c, c, c]).norm(I3, [0.0; 3], 1e-5),
            c * 3f64.sqrt(),
        ),
        ("ball", ball(r).norm(I3, [0.0; 3], r), r),
        ("disc", disc.norm(I3, [0.0; 3], r), r),
    ];
    let u: [f64; 3] = [0.48, -0.6, 0.64];
    let h = [u[0].abs() * c + u[1].abs() * c + u[2].abs() * c, r];
    for ((name, np, _), h) in cases.iter().zip(h) {
        let s = support(np, u, &settings()).unwrap();
        println!(
            "{name:5} support slack (ub − h)/h = {:.1e}",
            (s.value.ub - h) / h
        );
    }
    for (name, np, truth) in &cases {
        for symmetric in [true, false] {
            for gap in [1e-6, 1e-9, 1e-10, 1e-11] {
                let t = std::time::Instant::now();
                let b = max_norm(np, gap, symmetric, &settings()).unwrap();
                let dt = t.elapsed().as_secs_f64();
                println!(
                    "{name:5} sym={symmetric:5} gap={gap:e} ({:.0e} rel): {:?} socps={} cells={} \
                     {:.1} µs/socp, ub-truth={:.2e}",
                    gap / truth,
                    b.status,
                    b.socps,
                    b.cells,
                    1e6 * dt / b.socps as f64,
                    b.ub - truth
                );
            }
        }
    }
}
