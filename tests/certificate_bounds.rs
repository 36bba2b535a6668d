//! The bounds of the branch and bound on their edge cases: cells too small for the
//! mesh arithmetic to be trusted blindly (`solve::sphere::cell_bound` on triangles of
//! angular radius down to 1e-8 rad), a gap the SOCPs cannot reach (the bounds must stay
//! valid when the search gives up), and a closed-form norm problem built as
//! `problem::max_error` builds them: clearance cones with their proven
//! `variable_bounds`, a passive motion that no cone bounds (+∞), and the closures tying
//! them together.

use nalgebra::Vector3;

use paratol::problem::{Cone, ConicProblem, Csc, NormProblem};
use paratol::solve::sphere::{cell_bound, Mesh};
use paratol::solve::{max_norm, BoundStatus, SolveSettings};

fn vec3(d: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(d[0], d[1], d[2])
}

/// The triangle after `depth` splits of an icosahedron face, always into the middle
/// child (each split halves the angular radius), and its angular radius.
fn tiny_cell(depth: usize) -> ([[f64; 3]; 3], f64) {
    let (mut mesh, faces) = Mesh::icosahedron([0.2, -0.5, 0.8]);
    let mut t = faces[7];
    for k in 0..depth {
        t = mesh.split(t)[if k % 2 == 0 { 3 } else { 1 }];
    }
    (t.map(|i| mesh.dirs[i]), mesh.angular_radius(t))
}

#[test]
fn a_tiny_cell_bounds_a_sphere_between_its_radius_and_the_vertex_bound() {
    // Support values r at the three vertices: r·a₀ is admissible, so the bound is ≥ r,
    // and it is ≤ min hₖ/cos dₖ (every direction of the cell is within dₖ of aₖ).
    for depth in [4, 10, 16, 22, 26] {
        let (a, radius) = tiny_cell(depth);
        assert!(radius > 0.0);
        let r = 0.37;
        let b = cell_bound(a, [r; 3]);
        let hi = vertex_bound(&a, [r; 3]);
        assert!(
            b >= r * (1.0 - 1e-15) && b <= hi + 1e-9 * r,
            "depth {depth} (radius {radius:e}): bound {b} outside [{r}, {hi}]"
        );
    }
}

/// The largest of `samples` boundary points of the polytope {v = Σ μᵢ aᵢ, μ ≥ 0,
/// aₖ·v ≤ hₖ}, over cells at `depths` with support values spread by θ² (what a nearly
/// flat part of a set gives), and the cell bound they must not exceed.
fn sampled_against_bound(depths: &[usize]) -> Vec<(usize, f64, f64)> {
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut out = Vec::new();
    for &depth in depths {
        let (a, radius) = tiny_cell(depth);
        for spread in [0.0, radius * radius] {
            let h = [0, 1, 2].map(|_| 1.0 + spread * (uniform() - 0.5));
            let bound = cell_bound(a, h);
            assert!(bound <= vertex_bound(&a, h) + 1e-9, "depth {depth}");
            let mut best: f64 = 0.0;
            for _ in 0..3000 {
                let mu = [uniform(), uniform(), uniform()];
                let v: Vector3<f64> = (0..3).map(|i| mu[i] * vec3(&a[i])).sum();
                let s = (0..3)
                    .map(|k| h[k] / vec3(&a[k]).dot(&v))
                    .fold(f64::INFINITY, f64::min);
                best = best.max(s * v.norm());
            }
            out.push((depth, best, bound));
        }
    }
    out
}

#[test]
fn a_cell_bound_is_above_every_admissible_point_on_large_and_tiny_cells() {
    for (depth, best, bound) in sampled_against_bound(&[2, 4, 6, 16, 20, 24]) {
        assert!(
            best <= bound * (1.0 + 1e-14),
            "depth {depth}: sample {best} > bound {bound}"
        );
    }
}

#[test]
fn a_cell_bound_is_above_every_admissible_point_on_mid_sized_cells() {
    // Was 9e-7 relative below a sample at depth 8 (radius 2.9e-3): the Gram-matrix
    // vertex enumeration lost the apex there.
    for (depth, best, bound) in sampled_against_bound(&[8, 10, 12]) {
        assert!(
            best <= bound * (1.0 + 1e-14),
            "depth {depth}: sample {best} > bound {bound}"
        );
    }
}

/// Rows of a conic problem built one at a time (s = b − A x).
struct Rows {
    n: usize,
    t: Vec<(usize, usize, f64)>,
    b: Vec<f64>,
    cones: Vec<Cone>,
}

impl Rows {
    fn row(&mut self, coef: &[(usize, f64)], b: f64) {
        let i = self.b.len();
        self.t.extend(coef.iter().map(|&(j, v)| (i, j, v)));
        self.b.push(b);
    }
}

/// A passive motion q = x₀ + x₁ + x₂ taken up by three clearance variables: |x₀| ≤ c₀ and
/// |x₁| ≤ c₁ (boxes), ‖(x₂, x₃)‖ ≤ r (a radial clearance), q free. The platform error is
/// v = (q, x₃, 0) + (g, 0, 0): its largest norm is at x₀ = c₀, x₁ = c₁, x₂ = r, x₃ = 0
/// ((C + r cos φ)² + r² sin² φ is largest at φ = 0), V* = g + c₀ + c₁ + r for g ≥ 0.
/// Variables (x₀, x₁, x₂, x₃, q); `variable_bounds` as max_error writes them.
fn passive_and_clearances(c: [f64; 2], r: f64, g: f64) -> (NormProblem, f64) {
    let n = 5;
    let mut rows = Rows {
        n,
        t: Vec::new(),
        b: Vec::new(),
        cones: Vec::new(),
    };
    rows.row(&[(4, 1.0), (0, -1.0), (1, -1.0), (2, -1.0)], 0.0);
    rows.cones.push(Cone::Zero(1));
    for (j, &cj) in c.iter().enumerate() {
        rows.row(&[(j, 1.0)], cj);
        rows.row(&[(j, -1.0)], cj);
    }
    rows.cones.push(Cone::Nonneg(4));
    rows.row(&[], r);
    rows.row(&[(2, -1.0)], 0.0);
    rows.row(&[(3, -1.0)], 0.0);
    rows.cones.push(Cone::Soc(3));
    let m = rows.b.len();
    let feasible = ConicProblem {
        p: Csc::zeros(n, n),
        q: vec![0.0; n],
        a: Csc::from_triplets(m, rows.n, rows.t),
        b: rows.b,
        cones: rows.cones,
        variables: ["c0", "c1", "r:x", "r:y", "passive"]
            .map(String::from)
            .to_vec(),
        scale: vec![c[0], c[1], r, r, c[0] + c[1] + r],
    };
    let problem = NormProblem {
        feasible,
        norm_rows: vec![
            vec![0.0, 0.0, 0.0, 0.0, 1.0],
            vec![0.0, 0.0, 0.0, 1.0, 0.0],
            vec![0.0; 5],
        ],
        norm_offset: vec![g, 0.0, 0.0],
        variable_bounds: vec![c[0], c[1], r, r, f64::INFINITY],
    };
    (problem, g + c[0] + c[1] + r)
}

#[test]
fn a_closed_form_norm_problem_with_real_variable_bounds_is_certified() {
    // Micrometre clearances, as on a robot: c = (29 µm, 12 µm), r = 0.755 mrad·0.45 m.
    let settings = SolveSettings::default();
    for g in [0.0, 2e-5] {
        let (p, truth) = passive_and_clearances([29e-6, 12e-6], 3.4e-4, g);
        let gap = 1e-9;
        let b = max_norm(&p, gap, g == 0.0, &settings).expect("well-formed");
        assert_eq!(b.status, BoundStatus::Certified, "g = {g}: {b:?}");
        assert!(
            b.lb <= truth * (1.0 + 1e-10) && truth <= b.ub,
            "g = {g}: {b:?}"
        );
        assert!(b.ub - b.lb <= gap);
        // The worst case: every clearance at its limit, the passive motion their sum.
        let x = &b.x_at_lb;
        assert!(
            (x[4] - (x[0] + x[1] + x[2])).abs() <= 1e-12 * truth,
            "{x:?}"
        );
        assert!((x[4] - (truth - g)).abs() <= 2.0 * gap, "{x:?}");
    }
}

#[test]
fn the_variable_bounds_keep_the_bound_independent_of_the_assumed_size() {
    // With the proven bounds only the passive variable relies on the assumed size R, and
    // its residual is removed through the closure row, so the certified interval does not
    // move when R grows by six orders; it must hold the truth for every R.
    let (p, truth) = passive_and_clearances([29e-6, 12e-6], 3.4e-4, 0.0);
    let gap = 1e-9;
    let mut ubs = Vec::new();
    for r in [1e3, 1e9] {
        let settings = SolveSettings {
            variable_bound: r,
            ..SolveSettings::default()
        };
        let b = max_norm(&p, gap, true, &settings).expect("well-formed");
        assert_eq!(b.status, BoundStatus::Certified, "R = {r}: {b:?}");
        assert!(truth <= b.ub && b.ub - truth <= gap, "R = {r}: {b:?}");
        ubs.push(b.ub);
    }
    assert!((ubs[0] - ubs[1]).abs() <= gap, "{ubs:?}");
}

#[test]
fn a_gap_below_the_solver_accuracy_ends_with_valid_bounds() {
    // 1e-14 of the value is below what the SOCPs resolve: the search splits until its
    // SOCP cap or a cell too small to split, and says so, but LB ≤ V* ≤ UB still holds.
    let (p, truth) = passive_and_clearances([29e-6, 12e-6], 3.4e-4, 2e-5);
    let settings = SolveSettings {
        max_socps: 400,
        ..SolveSettings::default()
    };
    let b = max_norm(&p, 1e-14 * truth, false, &settings).expect("well-formed");
    assert!(b.lb <= truth * (1.0 + 1e-10) && truth <= b.ub, "{b:?}");
    assert!(b.ub - truth <= 1e-9 * truth, "{b:?}");
    if b.status == BoundStatus::Certified {
        assert!(b.ub - b.lb <= 1e-14 * truth);
    } else {
        assert!(matches!(b.status, BoundStatus::NotConverged(_)), "{b:?}");
    }
}

/// The vertex bound that does hold: min over k of hₖ / cos dₖ, dₖ the largest angle from
/// aₖ to another vertex (every direction of the cell is within dₖ of aₖ).
fn vertex_bound(a: &[[f64; 3]; 3], h: [f64; 3]) -> f64 {
    (0..3)
        .map(|k| {
            let cos_d = (0..3)
                .map(|j| vec3(&a[k]).dot(&vec3(&a[j])))
                .fold(1.0, f64::min);
            h[k] / cos_d
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_cell_bound_can_be_looser_than_the_centre_support_over_cos_theta() {
    // The set: three points of norm 1 in the directions of the vertices pushed out to
    // twice their angle from the centre u₀. The support at each vertex exceeds the one at
    // u₀ by more than 1/cos θ, so the cell bound exceeds h(u₀)/cos θ — the old remark in
    // bnb.rs said it never does — while staying under min hₖ/cos dₖ and above every
    // point of the set seen in the cell.
    let (mut mesh, faces) = Mesh::icosahedron([0.0, 0.0, 1.0]);
    let mut t = faces[3];
    for _ in 0..4 {
        t = mesh.split(t)[3];
    }
    let a = t.map(|i| mesh.dirs[i]);
    let theta = mesh.angular_radius(t);
    let u0 = (vec3(&a[0]) + vec3(&a[1]) + vec3(&a[2])).normalize();
    let points: Vec<Vector3<f64>> = a
        .iter()
        .map(|ak| (u0 + (vec3(ak) - u0) * 2.0).normalize())
        .collect();
    let support = |u: &Vector3<f64>| points.iter().map(|p| u.dot(p)).fold(f64::MIN, f64::max);
    let h = a.map(|ak| support(&vec3(&ak)));
    let bound = cell_bound(a, h);
    let centre = support(&u0) / theta.cos();
    assert!(
        bound > centre * (1.0 + 1e-6),
        "cell bound {bound} not above h(u₀)/cos θ = {centre}"
    );
    assert!(bound <= vertex_bound(&a, h) * (1.0 + 1e-12));
    // Valid: points of the set (segments between the three points) whose direction is
    // in the cell's cone never exceed it.
    let inv = nalgebra::Matrix3::from_columns(&[vec3(&a[0]), vec3(&a[1]), vec3(&a[2])])
        .try_inverse()
        .expect("independent vertices");
    for i in 0..=200 {
        for (p, q) in [(0, 1), (1, 2), (2, 0)] {
            let v = points[p] + (points[q] - points[p]) * (i as f64 / 200.0);
            if (inv * v).iter().all(|&m| m >= 0.0) {
                assert!(v.norm() <= bound * (1.0 + 1e-12));
            }
        }
    }
}

/// Double-double numbers (hi + lo, |lo| ≤ ½ ulp(hi)): about 106 bits, enough to place
/// the polytope's vertices exactly to 1e-18 even on cells of radius 1e-7.
#[derive(Clone, Copy, Debug)]
struct Dd(f64, f64);

impl Dd {
    fn from(x: f64) -> Dd {
        Dd(x, 0.0)
    }
    fn two_sum(a: f64, b: f64) -> Dd {
        let s = a + b;
        let bb = s - a;
        Dd(s, (a - (s - bb)) + (b - bb))
    }
    fn add(self, o: Dd) -> Dd {
        let s = Dd::two_sum(self.0, o.0);
        let t = Dd::two_sum(self.1, o.1);
        let s = Dd::two_sum(s.0, s.1 + t.0);
        Dd::two_sum(s.0, s.1 + t.1)
    }
    fn neg(self) -> Dd {
        Dd(-self.0, -self.1)
    }
    fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }
    fn mul(self, o: Dd) -> Dd {
        let p = self.0 * o.0;
        let e = self.0.mul_add(o.0, -p);
        Dd::two_sum(p, e + (self.0 * o.1 + self.1 * o.0))
    }
    fn div(self, o: Dd) -> Dd {
        let q1 = self.0 / o.0;
        let r = self.sub(o.mul(Dd::from(q1)));
        let q2 = r.0 / o.0;
        let r = r.sub(o.mul(Dd::from(q2)));
        Dd::two_sum(q1, q2).add(Dd::from(r.0 / o.0))
    }
    fn sqrt(self) -> Dd {
        if self.0 <= 0.0 {
            return Dd::from(0.0);
        }
        let x = Dd::from(self.0.sqrt());
        x.add(self.sub(x.mul(x)).div(x.add(x)))
    }
}

type Dd3 = [Dd; 3];

fn dot(a: &Dd3, b: &Dd3) -> Dd {
    a[0].mul(b[0]).add(a[1].mul(b[1])).add(a[2].mul(b[2]))
}

fn cross(a: &Dd3, b: &Dd3) -> Dd3 {
    [
        a[1].mul(b[2]).sub(a[2].mul(b[1])),
        a[2].mul(b[0]).sub(a[0].mul(b[2])),
        a[0].mul(b[1]).sub(a[1].mul(b[0])),
    ]
}

/// The vertices of {v in cone(a), aₖ·v ≤ hₖ}, found in v-space (not through the Gram
/// matrix): every triple of the six planes (faces nᵢ·v = 0 with nᵢ = aⱼ × aₖ, tops
/// aₖ·v = hₖ) solved by Cramer's rule in double-double, kept when it satisfies all six
/// to 1e-20 of their scale. An over-accepted point is within 1e-20 of the polytope.
fn vertices_dd(a: &[[f64; 3]; 3], h: [f64; 3]) -> Vec<Dd3> {
    let av: [Dd3; 3] = a.map(|d| d.map(Dd::from));
    let mut planes: Vec<(Dd3, Dd)> = Vec::new();
    for i in 0..3 {
        let n = cross(&av[(i + 1) % 3], &av[(i + 2) % 3]);
        let n = if dot(&n, &av[i]).0 < 0.0 {
            n.map(Dd::neg)
        } else {
            n
        };
        planes.push((n.map(Dd::neg), Dd::from(0.0))); // −nᵢ·v ≤ 0
    }
    for k in 0..3 {
        planes.push((av[k], Dd::from(h[k])));
    }
    let scale = h.iter().fold(0.0, |m: f64, x| m.max(*x));
    let mut out = Vec::new();
    for p in 0..6 {
        for q in p + 1..6 {
            for r in q + 1..6 {
                let (n0, n1, n2) = (&planes[p].0, &planes[q].0, &planes[r].0);
                let c12 = cross(n1, n2);
                let det = dot(n0, &c12);
                if det.0 == 0.0 {
                    continue;
                }
                let (c20, c01) = (cross(n2, n0), cross(n0, n1));
                let v: Dd3 = [0, 1, 2].map(|i| {
                    planes[p]
                        .1
                        .mul(c12[i])
                        .add(planes[q].1.mul(c20[i]))
                        .add(planes[r].1.mul(c01[i]))
                        .div(det)
                });
                let norm = dot(&v, &v).sqrt();
                let feasible = planes.iter().all(|(n, b)| {
                    let size = dot(n, n).sqrt().0 * norm.0 + b.0.abs();
                    dot(n, &v).sub(*b).0 <= 1e-20 * size.max(scale)
                });
                if feasible {
                    out.push(v);
                }
            }
        }
    }
    out
}

/// A triangle of angular radius about `radius` around a random direction, with a
/// random, not too flat shape.
fn random_cell(radius: f64, uniform: &mut impl FnMut() -> f64) -> [[f64; 3]; 3] {
    let z = 2.0 * uniform() - 1.0;
    let phi = std::f64::consts::TAU * uniform();
    let c = Vector3::new(
        (1.0 - z * z).sqrt() * phi.cos(),
        (1.0 - z * z).sqrt() * phi.sin(),
        z,
    );
    let e1 = c.cross(&Vector3::new(0.3, -0.5, 0.8)).normalize();
    let e2 = c.cross(&e1);
    let turn = std::f64::consts::TAU * uniform();
    [0, 1, 2].map(|k| {
        let ang = turn + std::f64::consts::TAU * (k as f64 + 0.6 * (uniform() - 0.5)) / 3.0;
        let r = radius * (0.5 + uniform());
        let d = (c * r.cos() + (e1 * ang.cos() + e2 * ang.sin()) * r.sin()).normalize();
        [d.x, d.y, d.z]
    })
}

#[test]
fn a_cell_bound_is_above_every_vertex_and_sample_and_within_1e_13_of_the_largest() {
    // Random cells from 1e-1 to 1e-7 rad and support values: equal, spread like a
    // smooth set (θ²), spread like a kink (θ), very unequal (1 : 1e3 : 1e6) and one
    // near 0. The bound must be ≥ every vertex computed independently in double-double
    // (compared exactly, no slack) and every sampled boundary point, ≤ the vertex bound
    // min hₖ/cos dₖ, and within 1e-13 of the largest vertex norm (tight).
    let mut seed = 0x853c_49e6_748f_ea9bu64;
    let mut uniform = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut worst_excess: f64 = 0.0;
    for e in 1..=7 {
        let radius = 10f64.powi(-e);
        for trial in 0..24 {
            let a = random_cell(radius * (1.0 + uniform()), &mut uniform);
            let h: [f64; 3] = match trial % 6 {
                0 => [1.0; 3],
                1 => [0, 1, 2].map(|_| 1.0 + radius * radius * (uniform() - 0.5)),
                2 => [0, 1, 2].map(|_| 1.0 + radius * (uniform() - 0.5)),
                3 => [1.0, 1e3, 1e6].map(|x| x * (0.5 + uniform())),
                4 => [1.0, 1.0 + uniform(), 1e-12 * uniform()],
                _ => [0, 1, 2].map(|_| 1e-3 * (0.5 + uniform())),
            };
            let bound = cell_bound(a, h);
            let largest = vertices_dd(&a, h)
                .iter()
                .map(|v| dot(v, v).sqrt())
                .fold(Dd::from(0.0), |m, n| if n.sub(m).0 > 0.0 { n } else { m });
            let ctx = format!("radius {radius:e}, h {h:?}: bound {bound:e}");
            assert!(
                Dd::from(bound).sub(largest).0 >= 0.0,
                "{ctx} below vertex {largest:?}"
            );
            let excess = Dd::from(bound).sub(largest).0 / largest.0.max(f64::MIN_POSITIVE);
            worst_excess = worst_excess.max(excess);
            assert!(
                excess <= 1e-13,
                "{ctx}: {excess:e} above the largest vertex"
            );
            assert!(bound <= vertex_bound(&a, h) * (1.0 + 1e-14), "{ctx}");
            for _ in 0..300 {
                let mu = [uniform(), uniform(), uniform()];
                let v: Vector3<f64> = (0..3).map(|i| mu[i] * vec3(&a[i])).sum();
                let s = (0..3)
                    .map(|k| h[k] / vec3(&a[k]).dot(&v))
                    .fold(f64::INFINITY, f64::min);
                assert!(s * v.norm() <= bound * (1.0 + 1e-14), "{ctx}");
            }
        }
    }
    eprintln!("largest relative excess over the largest vertex: {worst_excess:e}");
}
