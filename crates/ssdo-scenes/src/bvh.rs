//! A bounding volume hierarchy over triangles: obvhs' compressed wide BVH (CWBVH, built with
//! PLOC and reinsertion) for the boxes, and this module's two-sided Moller-Trumbore test for
//! the triangles, so a hit's `t`, `u` and `v` do not depend on the BVH. `docs/bvh.md` has the
//! measurement that replaced the hand-written binary SAH BVH with it.

use glam::Vec3;

use crate::mesh::Triangle;

/// A ray `origin + t * dir` (`dir` need not be unit length; `t` is in units of `dir`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Start point.
    pub origin: Vec3,
    /// Direction.
    pub dir: Vec3,
}

/// The nearest intersection found along a ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Index of the hit triangle in the slice the BVH was built from.
    pub triangle: u32,
    /// Barycentric weight of the triangle's second vertex.
    pub u: f32,
    /// Barycentric weight of the triangle's third vertex.
    pub v: f32,
}

/// A triangle prepared for Moller-Trumbore intersection.
#[derive(Debug, Clone, Copy)]
struct Packed {
    v0: [f32; 3],
    e1: [f32; 3],
    e2: [f32; 3],
}

impl Packed {
    fn new(p: &[Vec3; 3]) -> Self {
        Packed {
            v0: p[0].to_array(),
            e1: (p[1] - p[0]).to_array(),
            e2: (p[2] - p[0]).to_array(),
        }
    }
}

#[inline(always)]
fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline(always)]
fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Two-sided Moller-Trumbore; returns `(t, u, v)` for `t_min < t < t_max`.
#[inline(always)]
fn hit_packed(
    tri: &Packed,
    o: [f32; 3],
    d: [f32; 3],
    t_min: f32,
    t_max: f32,
) -> Option<(f32, f32, f32)> {
    let p = cross(d, tri.e2);
    let det = dot(tri.e1, p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = sub(o, tri.v0);
    let u = dot(s, p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = cross(s, tri.e1);
    let v = dot(d, q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = dot(tri.e2, q) * inv;
    if t > t_min && t < t_max {
        Some((t, u, v))
    } else {
        None
    }
}

/// Nearest hit by testing every triangle (the reference the BVH must agree with).
pub fn intersect_brute(triangles: &[Triangle], ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
    let (o, d) = (ray.origin.to_array(), ray.dir.to_array());
    let mut best: Option<Hit> = None;
    let mut t_max = t_max;
    for (i, tri) in triangles.iter().enumerate() {
        if let Some((t, u, v)) = hit_packed(&Packed::new(&tri.positions), o, d, t_min, t_max) {
            t_max = t;
            best = Some(Hit {
                t,
                triangle: i as u32,
                u,
                v,
            });
        }
    }
    best
}

/// A BVH over a triangle list; build once, query from many threads.
#[derive(Debug, Clone)]
pub struct Bvh {
    bvh: Option<obvhs::cwbvh::CwBvh>,
    /// `tris[i]` is input triangle `bvh.primitive_indices[i]`.
    tris: Vec<Packed>,
    count: usize,
}

impl Bvh {
    /// Builds a BVH over `triangles` (their positions only).
    pub fn new(triangles: &[Triangle]) -> Bvh {
        if triangles.is_empty() {
            return Bvh {
                bvh: None,
                tris: Vec::new(),
                count: 0,
            };
        }
        let prims: Vec<obvhs::triangle::Triangle> = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.positions.map(|p| p.to_array().into());
                obvhs::triangle::Triangle {
                    v0: a,
                    v1: b,
                    v2: c,
                }
            })
            .collect();
        let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
            &prims,
            obvhs::BvhBuildParams::medium_build(),
            &mut std::time::Duration::default(),
        );
        let tris = bvh
            .primitive_indices
            .iter()
            .map(|&i| Packed::new(&triangles[i as usize].positions))
            .collect();
        Bvh {
            bvh: Some(bvh),
            tris,
            count: triangles.len(),
        }
    }

    /// obvhs' ray for `ray`: started [`BACKOFF`] behind its origin, and with each `-0.0` of
    /// its direction made `+0.0` (obvhs takes a `-0.0` for a positive direction when it picks
    /// a box's near side, but inverts it to `-1 / EPSILON`, so such a ray misses every box).
    fn ray(ray: &Ray, t_min: f32, t_max: f32) -> Option<obvhs::ray::Ray> {
        let dir = ray.dir + Vec3::ZERO; // -0.0 + 0.0 = +0.0
        (ray.origin.is_finite() && dir.is_finite() && dir != Vec3::ZERO).then(|| {
            obvhs::ray::Ray::new(
                (ray.origin - dir * BACKOFF).to_array().into(),
                dir.to_array().into(),
                t_min + BACKOFF,
                t_max + BACKOFF,
            )
        })
    }

    /// Number of triangles indexed.
    pub fn triangle_count(&self) -> usize {
        self.count
    }

    /// Number of nodes (a rough measure of the tree's size; each has up to eight children).
    pub fn node_count(&self) -> usize {
        self.bvh.as_ref().map_or(0, |b| b.nodes.len())
    }

    /// The nearest hit with `t_min < t < t_max`, if any.
    pub fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        let bvh = self.bvh.as_ref()?;
        let r = Self::ray(ray, t_min, t_max)?;
        let (o, d) = (ray.origin.to_array(), ray.dir.to_array());
        // The triangle test runs on the ray as given, against the nearest hit so far.
        let mut best: Option<(f32, usize, f32, f32)> = None;
        let mut hit = obvhs::ray::RayHit::none();
        bvh.ray_traverse(r, &mut hit, |_, i| {
            let t_max = best.map_or(t_max, |b| b.0);
            match hit_packed(&self.tris[i], o, d, t_min, t_max) {
                Some((t, u, v)) => {
                    best = Some((t, i, u, v));
                    t + BACKOFF
                }
                None => f32::INFINITY,
            }
        });
        best.map(|(t, i, u, v)| Hit {
            t,
            triangle: bvh.primitive_indices[i],
            u,
            v,
        })
    }

    /// True when anything lies along the ray with `t_min < t < t_max` (any-hit, early exit).
    pub fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32) -> bool {
        let (Some(bvh), Some(r)) = (self.bvh.as_ref(), Self::ray(ray, t_min, t_max)) else {
            return false;
        };
        let (o, d) = (ray.origin.to_array(), ray.dir.to_array());
        !bvh.ray_traverse_miss(r, |_, i| {
            // Any value below the ray's `tmax` ends the traversal as a hit.
            hit_packed(&self.tris[i], o, d, t_min, t_max)
                .map_or(f32::INFINITY, |_| f32::NEG_INFINITY)
        })
    }
}

/// How far behind a ray's origin (in units of its direction) obvhs starts it. obvhs' CWBVH
/// box test ignores the ray's `tmin` and culls every box the ray leaves before t = 1e-4
/// (`cwbvh::node::EPSILON`), which would hide what lies within 1e-4 of a secondary ray's
/// origin: the contact creases the truth is about. Started twice that far back, no box the
/// ray meets at t >= 0 is culled; hits are still found and measured on the ray as given.
const BACKOFF: f32 = 2e-4;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{mix64, unit_f32};

    struct Rng(u64);
    impl Rng {
        fn f(&mut self) -> f32 {
            self.0 = mix64(self.0);
            unit_f32(self.0)
        }
        fn v(&mut self, lo: f32, hi: f32) -> Vec3 {
            Vec3::new(self.f(), self.f(), self.f()) * (hi - lo) + Vec3::splat(lo)
        }
        fn dir(&mut self) -> Vec3 {
            loop {
                let d = self.v(-1.0, 1.0);
                if d.length_squared() > 1e-4 && d.length_squared() <= 1.0 {
                    return d.normalize();
                }
            }
        }
    }

    fn soup(rng: &mut Rng, n: usize) -> Vec<Triangle> {
        (0..n)
            .map(|_| {
                let c = rng.v(-5.0, 5.0);
                let size = 0.05 + rng.f() * 1.5;
                Triangle {
                    positions: [
                        c + rng.v(-size, size),
                        c + rng.v(-size, size),
                        c + rng.v(-size, size),
                    ],
                    normals: [Vec3::Y; 3],
                    albedo: Vec3::ONE,
                }
            })
            .collect()
    }

    #[test]
    fn nearest_hit_matches_brute_force_on_random_soup() {
        random_soup();
    }

    fn random_soup() {
        let mut rng = Rng(0xB0B);
        let tris = soup(&mut rng, 600);
        let bvh = Bvh::new(&tris);
        assert_eq!(bvh.triangle_count(), 600);
        let mut hits = 0;
        for _ in 0..400 {
            let ray = Ray {
                origin: rng.v(-7.0, 7.0),
                dir: rng.dir(),
            };
            let t_max = if rng.f() < 0.3 { 3.0 } else { f32::INFINITY };
            let expected = intersect_brute(&tris, &ray, 0.0, t_max);
            let got = bvh.intersect(&ray, 0.0, t_max);
            assert_eq!(got, expected, "ray {ray:?}");
            assert_eq!(bvh.occluded(&ray, 0.0, t_max), expected.is_some());
            hits += expected.is_some() as usize;
        }
        assert!(hits > 50, "too few hits ({hits}) to be a meaningful test");
    }

    #[test]
    fn nearest_hit_matches_brute_force_in_builtin_scenes() {
        builtin_scenes();
    }

    fn builtin_scenes() {
        let mut rng = Rng(0xC0FFEE);
        for name in crate::BUILTIN_NAMES {
            let scene = crate::builtin(name).unwrap();
            let tris = scene.triangles();
            let bvh = Bvh::new(&tris);
            let b = scene.bounds();
            for _ in 0..200 {
                let origin = b.min + (b.max - b.min) * Vec3::new(rng.f(), rng.f(), rng.f());
                let ray = Ray {
                    origin,
                    dir: rng.dir(),
                };
                let expected = intersect_brute(&tris, &ray, 1e-4, f32::INFINITY);
                let got = bvh.intersect(&ray, 1e-4, f32::INFINITY);
                // Shared edges can tie; the distance must agree exactly either way.
                assert_eq!(got.map(|h| h.t), expected.map(|h| h.t), "{name}: {ray:?}");
            }
        }
    }

    #[test]
    fn empty_bvh_never_hits() {
        empty();
    }

    fn empty() {
        let bvh = Bvh::new(&[]);
        let ray = Ray {
            origin: Vec3::ZERO,
            dir: Vec3::X,
        };
        assert!(bvh.intersect(&ray, 0.0, f32::INFINITY).is_none());
        assert!(!bvh.occluded(&ray, 0.0, f32::INFINITY));
    }

    #[test]
    fn rays_along_negative_zero_components_hit() {
        // Two large plates; `-Vec3::Y` is (-0.0, -1.0, -0.0).
        let plate = |y: f32| {
            let m =
                crate::shapes::quad(Vec3::new(-50.0, y, -50.0), Vec3::Z * 100.0, Vec3::X * 100.0);
            m.indices
                .iter()
                .map(|t| Triangle {
                    positions: t.map(|i| m.positions[i as usize]),
                    normals: [Vec3::Y; 3],
                    albedo: Vec3::ONE,
                })
                .collect::<Vec<_>>()
        };
        let tris = [plate(0.0), plate(1.0)].concat();
        let bvh = Bvh::new(&tris);
        for dir in [-Vec3::Y, Vec3::new(-0.0, -1.0, 0.0), -Vec3::X, -Vec3::Z] {
            let ray = Ray {
                origin: Vec3::new(0.3, 0.5, -2.0),
                dir,
            };
            let expected = intersect_brute(&tris, &ray, 0.0, f32::INFINITY);
            assert_eq!(bvh.intersect(&ray, 0.0, f32::INFINITY), expected, "{ray:?}");
            assert_eq!(bvh.occluded(&ray, 0.0, f32::INFINITY), expected.is_some());
        }
    }

    #[test]
    fn axis_aligned_rays_hit_axis_aligned_boxes() {
        axis_aligned();
    }

    #[test]
    fn geometry_right_at_a_ray_origin_is_hit() {
        // A floor and a wall meeting in a crease; rays start 1e-5 above the floor and
        // 1e-5 to 1e-6 from the wall, going into it or along the floor.
        let floor = crate::shapes::quad(Vec3::new(-1.0, 0.0, -1.0), Vec3::Z * 2.0, Vec3::X * 2.0);
        let wall = crate::shapes::quad(Vec3::new(0.0, 0.0, -1.0), Vec3::Y * 2.0, Vec3::Z * 2.0);
        let tris: Vec<Triangle> = [floor, wall]
            .iter()
            .flat_map(|m| {
                m.indices.iter().map(|t| Triangle {
                    positions: t.map(|i| m.positions[i as usize]),
                    normals: [Vec3::Y; 3],
                    albedo: Vec3::ONE,
                })
            })
            .collect();
        let bvh = Bvh::new(&tris);
        for gap in [1e-5, 3e-6, 1e-6] {
            for dir in [
                Vec3::X,
                Vec3::new(1.0, 1.0, 0.3),
                Vec3::new(1.0, -1e-3, 0.0),
                Vec3::NEG_Y,
            ] {
                let ray = Ray {
                    origin: Vec3::new(-gap, 1e-5, 0.2),
                    dir: dir.normalize(),
                };
                let expected = intersect_brute(&tris, &ray, 0.0, f32::INFINITY);
                assert!(expected.is_some_and(|h| h.t < 1e-4), "{ray:?}");
                let got = bvh.intersect(&ray, 0.0, f32::INFINITY);
                assert_eq!(got.map(|h| h.t), expected.map(|h| h.t), "{ray:?}");
                assert!(bvh.occluded(&ray, 0.0, f32::INFINITY), "{ray:?}");
                assert!(
                    !bvh.occluded(&ray, 0.0, expected.unwrap().t * 0.5),
                    "{ray:?}"
                );
            }
        }
    }

    fn axis_aligned() {
        let tris: Vec<Triangle> = {
            let m = crate::shapes::cuboid(Vec3::ZERO, Vec3::ONE);
            m.indices
                .iter()
                .map(|t| Triangle {
                    positions: t.map(|i| m.positions[i as usize]),
                    normals: [Vec3::Y; 3],
                    albedo: Vec3::ONE,
                })
                .collect()
        };
        let bvh = Bvh::new(&tris);
        // Ray along +x lying exactly in the box's z = 0 face plane (0 * inf in a naive slab test).
        let ray = Ray {
            origin: Vec3::new(-1.0, 0.5, 0.0),
            dir: Vec3::X,
        };
        assert_eq!(
            bvh.intersect(&ray, 0.0, f32::INFINITY).map(|h| h.t),
            intersect_brute(&tris, &ray, 0.0, f32::INFINITY).map(|h| h.t)
        );
        let ray = Ray {
            origin: Vec3::new(0.5, 5.0, 0.5),
            dir: Vec3::NEG_Y,
        };
        assert_eq!(
            bvh.intersect(&ray, 0.0, f32::INFINITY).map(|h| h.t),
            Some(4.0)
        );
    }
}
