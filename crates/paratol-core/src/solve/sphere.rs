//! Spherical triangles for the branch and bound over directions: an icosahedron's 20
//! faces projected on the unit sphere, split 4-to-1 at normalised edge midpoints
//! (shared between neighbours), and the bound of ‖v‖ over one cell from the support
//! values at its vertices ([`cell_bound`], proven in its module).

use nalgebra::{Rotation3, Unit, Vector3};
use std::collections::HashMap;

mod cell;
pub use cell::cell_bound;

/// The smallest non-zero angle [`Mesh::angular_radius`] returns, rad: the arccosine of
/// the largest double below 1, acos(1 − ε/2) = √ε (ε = [`f64::EPSILON`], to the last bit;
/// the next term, ε^1.5/24, is below half its ulp). A true radius below about √(ε/2) has a
/// cosine that rounds to 1 and reads as 0, so a radius below this constant is one the
/// computation cannot tell from 0.
pub const RADIUS_RESOLUTION: f64 = 1.0 / (1u64 << 26) as f64;

/// A unit direction in the output space of G.
pub type Dir = [f64; 3];

/// The vertices of a subdivided icosahedron; a triangle is three vertex indices.
#[derive(Debug, Clone)]
pub struct Mesh {
    /// Unit directions; an index into this is a vertex.
    pub dirs: Vec<Dir>,
    midpoints: HashMap<(usize, usize), usize>,
}

fn normalise(v: Vector3<f64>) -> Dir {
    let n = v.norm();
    [v.x / n, v.y / n, v.z / n]
}

fn vec3(d: &Dir) -> Vector3<f64> {
    Vector3::new(d[0], d[1], d[2])
}

impl Mesh {
    /// The icosahedron rotated so that its first vertex points along `first` (any
    /// non-zero vector; the z axis when zero), with its 20 faces.
    pub fn icosahedron(first: Dir) -> (Mesh, Vec<[usize; 3]>) {
        let phi = 0.5 * (1.0 + 5f64.sqrt());
        let mut raw = Vec::new();
        for s1 in [1.0, -1.0] {
            for s2 in [1.0, -1.0] {
                raw.push(Vector3::new(0.0, s1, s2 * phi));
                raw.push(Vector3::new(s1, s2 * phi, 0.0));
                raw.push(Vector3::new(s2 * phi, 0.0, s1));
            }
        }
        let target = vec3(&first);
        let rot = if target.norm() > 0.0 {
            Rotation3::rotation_between(&raw[0], &target).unwrap_or_else(|| {
                Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            })
        } else {
            Rotation3::rotation_between(&raw[0], &Vector3::z()).unwrap_or_else(Rotation3::identity)
        };
        let mut faces = Vec::with_capacity(20);
        for i in 0..12 {
            for j in i + 1..12 {
                for k in j + 1..12 {
                    let edge =
                        |a: usize, b: usize| ((raw[a] - raw[b]).norm_squared() - 4.0).abs() < 1e-9;
                    if edge(i, j) && edge(j, k) && edge(i, k) {
                        faces.push([i, j, k]);
                    }
                }
            }
        }
        let dirs = raw.iter().map(|v| normalise(rot * v)).collect();
        let mesh = Mesh {
            dirs,
            midpoints: HashMap::new(),
        };
        (mesh, faces)
    }

    /// The octahedron rotated so that its first vertex points along `first` (any non-zero
    /// vector; the z axis when zero), with its 8 faces (octants). Vertices 0, 1, 2 are
    /// three orthogonal directions, 3, 4, 5 their opposites. An octant's bound from its
    /// three vertices is the corner of the box [0, h₀] × [0, h₁] × [0, h₂]: for a set whose
    /// image is all but a point, 6 SOCPs certify where the icosahedron takes 12.
    pub fn octahedron(first: Dir) -> (Mesh, Vec<[usize; 3]>) {
        let target = vec3(&first);
        let d0 = if target.norm() > 0.0 {
            target.normalize()
        } else {
            Vector3::z()
        };
        let helper = if d0.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let d1 = d0.cross(&helper).normalize();
        let d2 = d0.cross(&d1);
        let dirs: Vec<Dir> = [d0, d1, d2, -d0, -d1, -d2]
            .iter()
            .map(|v| normalise(*v))
            .collect();
        let mut faces = Vec::with_capacity(8);
        for a in [0, 3] {
            for b in [1, 4] {
                for c in [2, 5] {
                    faces.push([a, b, c]);
                }
            }
        }
        let mesh = Mesh {
            dirs,
            midpoints: HashMap::new(),
        };
        (mesh, faces)
    }

    /// The vertex at the normalised midpoint of a and b (made once, then shared).
    pub fn midpoint(&mut self, a: usize, b: usize) -> usize {
        let key = (a.min(b), a.max(b));
        if let Some(&m) = self.midpoints.get(&key) {
            return m;
        }
        let d = normalise(vec3(&self.dirs[key.0]) + vec3(&self.dirs[key.1]));
        self.dirs.push(d);
        let id = self.dirs.len() - 1;
        self.midpoints.insert(key, id);
        id
    }

    /// The four children of a triangle: three corners and the middle one.
    pub fn split(&mut self, [a, b, c]: [usize; 3]) -> [[usize; 3]; 4] {
        let (ab, bc, ca) = (
            self.midpoint(a, b),
            self.midpoint(b, c),
            self.midpoint(c, a),
        );
        [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
    }

    /// The faces whose centre has a positive component along a direction `e`: one of
    /// each antipodal pair of icosahedron (or octahedron) faces.
    ///
    /// `e` is a fixed combination of the first three vertices, so it turns with the
    /// mesh and no face centre is orthogonal to it (checked in the tests).
    pub fn hemisphere(&self, faces: &[[usize; 3]]) -> Vec<[usize; 3]> {
        let e = 0.7 * vec3(&self.dirs[0]) + 0.2 * vec3(&self.dirs[1]) + 0.1 * vec3(&self.dirs[2]);
        faces
            .iter()
            .copied()
            .filter(|t| {
                t.iter()
                    .map(|&i| vec3(&self.dirs[i]))
                    .sum::<Vector3<f64>>()
                    .dot(&e)
                    > 0.0
            })
            .collect()
    }

    /// The triangle's largest angle between its centre direction and a vertex (rad):
    /// either 0 or at least [`RADIUS_RESOLUTION`].
    pub fn angular_radius(&self, t: [usize; 3]) -> f64 {
        let c = Unit::new_normalize(t.iter().map(|&i| vec3(&self.dirs[i])).sum::<Vector3<f64>>());
        t.iter()
            .map(|&i| c.dot(&vec3(&self.dirs[i])).clamp(-1.0, 1.0).acos())
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_radius_resolution_is_the_smallest_nonzero_radius_the_computation_gives() {
        assert_eq!(RADIUS_RESOLUTION, f64::EPSILON.sqrt());
        let below_one = 1.0 - 0.5 * f64::EPSILON;
        assert_eq!(below_one.acos(), RADIUS_RESOLUTION);
        assert_eq!(1.0f64.acos(), 0.0);
        // A triangle of true radius 5e-9 rad about the x axis reads 0; one of 3e-8 rad
        // reads at least the resolution.
        for (r, reads_zero) in [(5e-9, true), (3e-8, false)] {
            let dirs = (0..3)
                .map(|k| {
                    let a = f64::from(k) * 2.0 * std::f64::consts::PI / 3.0;
                    normalise(Vector3::new(1.0, r * a.cos(), r * a.sin()))
                })
                .collect();
            let mesh = Mesh {
                dirs,
                midpoints: HashMap::new(),
            };
            let radius = mesh.angular_radius([0, 1, 2]);
            assert_eq!(radius == 0.0, reads_zero, "{r}: {radius}");
            assert!(radius == 0.0 || radius >= RADIUS_RESOLUTION, "{radius}");
        }
    }

    #[test]
    fn octahedron_has_8_octants_and_a_hemisphere_takes_4() {
        let (mesh, faces) = Mesh::octahedron([0.3, -0.2, 0.9]);
        assert_eq!(faces.len(), 8);
        assert!((vec3(&mesh.dirs[0]) - Vector3::new(0.3, -0.2, 0.9).normalize()).norm() < 1e-12);
        for i in 0..3 {
            for j in 0..3 {
                let d = vec3(&mesh.dirs[i]).dot(&vec3(&mesh.dirs[j]));
                assert!((d - f64::from(u8::from(i == j))).abs() < 1e-12);
            }
            assert!((vec3(&mesh.dirs[i]) + vec3(&mesh.dirs[i + 3])).norm() < 1e-12);
        }
        let half = mesh.hemisphere(&faces);
        assert_eq!(half.len(), 4);
        let centre = |t: &[usize; 3]| t.iter().map(|&i| vec3(&mesh.dirs[i])).sum::<Vector3<f64>>();
        for f in &faces {
            let c = centre(f);
            assert!(half
                .iter()
                .any(|h| (centre(h) - c).norm() < 1e-9 || (centre(h) + c).norm() < 1e-9));
        }
        // An octant's bound is the box corner.
        let b = cell_bound([mesh.dirs[0], mesh.dirs[1], mesh.dirs[2]], [3.0, 1.0, 2.0]);
        assert!((b - 14f64.sqrt()).abs() < 1e-12, "{b}");
    }

    #[test]
    fn icosahedron_has_20_faces_and_a_hemisphere_takes_one_of_each_antipodal_pair() {
        let (mesh, faces) = Mesh::icosahedron([0.3, -0.2, 0.9]);
        assert_eq!(faces.len(), 20);
        assert!((vec3(&mesh.dirs[0]) - Vector3::new(0.3, -0.2, 0.9).normalize()).norm() < 1e-12);
        let half = mesh.hemisphere(&faces);
        assert_eq!(half.len(), 10);
        // Every face or its antipode is in the half: the half and its mirror cover all.
        let centre = |t: &[usize; 3]| t.iter().map(|&i| vec3(&mesh.dirs[i])).sum::<Vector3<f64>>();
        for f in &faces {
            let c = centre(f);
            let covered = half
                .iter()
                .any(|h| (centre(h) - c).norm() < 1e-9 || (centre(h) + c).norm() < 1e-9);
            assert!(covered);
        }
        for f in &faces {
            let r = mesh.angular_radius(*f);
            assert!((r - 0.6523581397843682).abs() < 1e-9, "{r}"); // circumradius of a face
        }
    }

    #[test]
    fn hemisphere_is_half_for_any_orientation() {
        for first in [
            [1.0, 0.0, 0.0],
            [0.0, 0.0, -1.0],
            [0.2, 0.9, -0.4],
            [0.0; 3],
        ] {
            let (mesh, faces) = Mesh::icosahedron(first);
            assert_eq!(mesh.hemisphere(&faces).len(), 10, "{first:?}");
        }
    }

    #[test]
    fn cell_bound_is_above_every_admissible_point_and_nearly_reached() {
        // Points v = Σ μᵢ aᵢ (μ ≥ 0) scaled onto the polytope's boundary: never above
        // the bound, and the best of many comes close to it.
        let (mut mesh, faces) = Mesh::icosahedron([0.1, 0.7, 0.3]);
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for level in 0..4 {
            let mut t = faces[level * 3];
            for _ in 0..level {
                t = mesh.split(t)[(level + 1) % 4];
            }
            let a = t.map(|i| mesh.dirs[i]);
            let h = [0, 1, 2].map(|_| 0.5 + uniform());
            let bound = cell_bound(a, h);
            let mut best: f64 = 0.0;
            for _ in 0..20_000 {
                let mu = [uniform(), uniform(), uniform()];
                let v: Vector3<f64> = (0..3).map(|i| mu[i] * vec3(&a[i])).sum();
                let s = (0..3)
                    .map(|k| h[k] / vec3(&a[k]).dot(&v))
                    .fold(f64::INFINITY, f64::min);
                best = best.max(s * v.norm());
            }
            assert!(best <= bound * (1.0 + 1e-12), "{best} > {bound}");
            assert!(
                best >= 0.98 * bound,
                "level {level}: {best} far below {bound}"
            );
        }
    }

    #[test]
    fn cell_bound_of_a_sphere_is_its_circumscribed_value() {
        // Support values r at three vertices of a small equilateral cell: the polytope's
        // farthest point is where the three tangent planes meet, at r / cos(circumradius).
        let (mut mesh, faces) = Mesh::icosahedron([0.0, 0.0, 1.0]);
        let mut t = faces[0];
        for _ in 0..3 {
            t = mesh.split(t)[3];
        }
        let a = t.map(|i| mesh.dirs[i]);
        let centre = (vec3(&a[0]) + vec3(&a[1]) + vec3(&a[2])).normalize();
        let cos_max = a.iter().map(|d| centre.dot(&vec3(d))).fold(1.0, f64::min);
        let b = cell_bound(a, [2.0, 2.0, 2.0]);
        assert!(
            (b - 2.0 / cos_max).abs() < 1e-12,
            "{b} vs {}",
            2.0 / cos_max
        );
        assert_eq!(cell_bound(a, [2.0, -1e-30, 2.0]), f64::NEG_INFINITY);
        // A set that touches only the first vertex direction: bound = h₀ there.
        let b = cell_bound(
            a,
            [
                1.0,
                vec3(&a[0]).dot(&vec3(&a[1])),
                vec3(&a[0]).dot(&vec3(&a[2])),
            ],
        );
        assert!((b - 1.0).abs() < 1e-9, "{b}");
    }
}
