//! A bounding volume hierarchy over triangles (binned SAH, median split fallback).
//!
//! The hot loops use plain `f32` arithmetic so that unoptimised (dev) builds stay usable.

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

#[derive(Debug, Clone, Copy)]
struct Node {
    min: [f32; 3],
    max: [f32; 3],
    /// Leaf: first triangle; inner: index of the right child (the left child follows the node).
    start: u32,
    /// Number of triangles in a leaf, 0 for an inner node.
    count: u32,
}

/// Which BVH a [`Bvh`] uses (for the comparison in `examples/bvh_compare.rs`).
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BvhKind {
    /// The hand-written binary SAH BVH.
    Hand,
    /// obvhs' compressed wide BVH (CWBVH).
    Obvhs,
}

/// A BVH over a triangle list; build once, query from many threads.
#[derive(Debug, Clone)]
pub struct Bvh(Backend);

#[derive(Debug, Clone)]
enum Backend {
    Hand(Hand),
    Obvhs(Wide),
}

impl Bvh {
    /// Builds a BVH over `triangles` (their positions only).
    pub fn new(triangles: &[Triangle]) -> Bvh {
        Bvh::with_kind(triangles, BvhKind::Hand)
    }

    /// Builds a BVH of `kind` over `triangles`.
    #[doc(hidden)]
    pub fn with_kind(triangles: &[Triangle], kind: BvhKind) -> Bvh {
        match kind {
            BvhKind::Hand => Bvh(Backend::Hand(Hand::new(triangles))),
            BvhKind::Obvhs => Bvh(Backend::Obvhs(Wide::new(triangles))),
        }
    }

    /// Number of triangles indexed.
    pub fn triangle_count(&self) -> usize {
        match &self.0 {
            Backend::Hand(b) => b.order.len(),
            Backend::Obvhs(b) => b.count,
        }
    }

    /// Number of nodes (a rough measure of the tree's size).
    pub fn node_count(&self) -> usize {
        match &self.0 {
            Backend::Hand(b) => b.nodes.len(),
            Backend::Obvhs(b) => b.bvh.as_ref().map_or(0, |b| b.nodes.len()),
        }
    }

    /// The nearest hit with `t_min < t < t_max`, if any.
    pub fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        match &self.0 {
            Backend::Hand(b) => b.intersect(ray, t_min, t_max),
            Backend::Obvhs(b) => b.intersect(ray, t_min, t_max),
        }
    }

    /// True when anything lies along the ray with `t_min < t < t_max` (any-hit, early exit).
    pub fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32) -> bool {
        match &self.0 {
            Backend::Hand(b) => b.occluded(ray, t_min, t_max),
            Backend::Obvhs(b) => b.occluded(ray, t_min, t_max),
        }
    }
}

/// obvhs' CWBVH over the triangles' bounds; the triangle test is this module's.
#[derive(Debug, Clone)]
struct Wide {
    bvh: Option<obvhs::cwbvh::CwBvh>,
    /// `tris[i]` is input triangle `bvh.primitive_indices[i]`.
    tris: Vec<Packed>,
    count: usize,
}

impl Wide {
    fn new(triangles: &[Triangle]) -> Wide {
        if triangles.is_empty() {
            return Wide {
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
        Wide {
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

    fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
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

    fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32) -> bool {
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

/// The hand-written binary BVH.
#[derive(Debug, Clone)]
struct Hand {
    nodes: Vec<Node>,
    tris: Vec<Packed>,
    /// `order[i]` is the input index of `tris[i]`.
    order: Vec<u32>,
}

const STACK: usize = 128;
/// Past this depth the builder switches to median splits, which halve the count each level,
/// so the tree depth stays far below `STACK`.
const SAH_MAX_DEPTH: usize = 48;
const BINS: usize = 12;
const LEAF_MAX: usize = 4;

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

/// `1 / x`, with zero mapped to a huge finite value of the same sign so the slab test never
/// computes `0 * inf` (a ray lying in a box face plane); this only makes the box test
/// conservative, the triangle tests stay exact.
#[inline(always)]
fn safe_inv(x: f32) -> f32 {
    if x.abs() > 1e-20 {
        1.0 / x
    } else {
        1e20f32.copysign(x)
    }
}

/// Entry distance of the ray into the box, or `None` if it misses within `(t_min, t_max)`.
#[inline(always)]
fn slab(node: &Node, o: [f32; 3], inv: [f32; 3], t_min: f32, t_max: f32) -> Option<f32> {
    let mut lo = t_min;
    let mut hi = t_max;
    for a in 0..3 {
        let t1 = (node.min[a] - o[a]) * inv[a];
        let t2 = (node.max[a] - o[a]) * inv[a];
        lo = lo.max(t1.min(t2));
        hi = hi.min(t1.max(t2));
    }
    if lo <= hi { Some(lo) } else { None }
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

struct BuildItem {
    min: Vec3,
    max: Vec3,
    centroid: Vec3,
    index: u32,
}

impl Hand {
    fn new(triangles: &[Triangle]) -> Hand {
        let mut items: Vec<BuildItem> = triangles
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let [a, b, c] = t.positions;
                let min = a.min(b).min(c);
                let max = a.max(b).max(c);
                BuildItem {
                    min,
                    max,
                    centroid: (min + max) * 0.5,
                    index: i as u32,
                }
            })
            .collect();
        let mut bvh = Hand {
            nodes: Vec::with_capacity(2 * triangles.len().max(1)),
            tris: Vec::new(),
            order: Vec::new(),
        };
        if !items.is_empty() {
            bvh.build_at(&mut items, 0, 0);
        }
        bvh.order = items.iter().map(|it| it.index).collect();
        bvh.tris = bvh
            .order
            .iter()
            .map(|&i| Packed::new(&triangles[i as usize].positions))
            .collect();
        bvh
    }

    /// Builds the subtree over `items` (reordering them); `offset` is `items[0]`'s position.
    fn build_at(&mut self, items: &mut [BuildItem], offset: usize, depth: usize) -> usize {
        let (mut min, mut max) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        let (mut cmin, mut cmax) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for it in items.iter() {
            min = min.min(it.min);
            max = max.max(it.max);
            cmin = cmin.min(it.centroid);
            cmax = cmax.max(it.centroid);
        }
        let node_index = self.nodes.len();
        self.nodes.push(Node {
            min: min.to_array(),
            max: max.to_array(),
            start: offset as u32,
            count: items.len() as u32,
        });
        if items.len() <= LEAF_MAX {
            return node_index;
        }
        let extent = cmax - cmin;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        if extent[axis] <= 0.0 {
            // All centroids coincide: no split can separate them.
            return node_index;
        }
        let sah = if depth < SAH_MAX_DEPTH {
            sah_split(items, axis, cmin[axis], extent[axis])
        } else {
            None
        };
        let mid = sah.unwrap_or_else(|| {
            let mid = items.len() / 2;
            items.select_nth_unstable_by(mid, |a, b| a.centroid[axis].total_cmp(&b.centroid[axis]));
            mid
        });
        let (left, right) = items.split_at_mut(mid);
        self.nodes[node_index].count = 0;
        self.build_at(left, offset, depth + 1);
        let right_index = self.build_at(right, offset + mid, depth + 1);
        self.nodes[node_index].start = right_index as u32;
        node_index
    }

    fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        if self.nodes.is_empty() {
            return None;
        }
        let o = ray.origin.to_array();
        let d = ray.dir.to_array();
        let inv = [safe_inv(d[0]), safe_inv(d[1]), safe_inv(d[2])];
        let mut best: Option<(f32, u32, f32, f32)> = None;
        let mut t_max = t_max;
        let mut stack = [0u32; STACK];
        let mut sp = 0usize;
        slab(&self.nodes[0], o, inv, t_min, t_max)?;
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if n.count > 0 {
                let start = n.start as usize;
                for i in start..start + n.count as usize {
                    if let Some((t, u, v)) = hit_packed(&self.tris[i], o, d, t_min, t_max) {
                        t_max = t;
                        best = Some((t, i as u32, u, v));
                    }
                }
            } else {
                let (l, r) = (node + 1, n.start as usize);
                let tl = slab(&self.nodes[l], o, inv, t_min, t_max);
                let tr = slab(&self.nodes[r], o, inv, t_min, t_max);
                match (tl, tr) {
                    (Some(a), Some(b)) => {
                        let (near, far) = if a <= b { (l, r) } else { (r, l) };
                        stack[sp] = far as u32;
                        sp += 1;
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = l;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = r;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop the next subtree that can still hold a nearer hit.
            loop {
                if sp == 0 {
                    return best.map(|(t, i, u, v)| Hit {
                        t,
                        triangle: self.order[i as usize],
                        u,
                        v,
                    });
                }
                sp -= 1;
                let candidate = stack[sp] as usize;
                if slab(&self.nodes[candidate], o, inv, t_min, t_max).is_some() {
                    node = candidate;
                    break;
                }
            }
        }
    }

    fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let o = ray.origin.to_array();
        let d = ray.dir.to_array();
        let inv = [safe_inv(d[0]), safe_inv(d[1]), safe_inv(d[2])];
        let mut stack = [0u32; STACK];
        let mut sp = 0usize;
        stack[sp] = 0;
        sp += 1;
        while sp > 0 {
            sp -= 1;
            let index = stack[sp] as usize;
            let n = &self.nodes[index];
            if slab(n, o, inv, t_min, t_max).is_none() {
                continue;
            }
            if n.count > 0 {
                let start = n.start as usize;
                for i in start..start + n.count as usize {
                    if hit_packed(&self.tris[i], o, d, t_min, t_max).is_some() {
                        return true;
                    }
                }
            } else {
                // The left child directly follows its parent; `start` is the right child.
                stack[sp] = n.start;
                stack[sp + 1] = (index + 1) as u32;
                sp += 2;
            }
        }
        false
    }
}

/// Binned SAH: partitions `items` along `axis` and returns the split position, or `None`
/// when no split beats keeping a leaf (or the bins cannot separate the items).
fn sah_split(items: &mut [BuildItem], axis: usize, cmin: f32, extent: f32) -> Option<usize> {
    let mut counts = [0usize; BINS];
    let mut bounds = [(Vec3::INFINITY, Vec3::NEG_INFINITY); BINS];
    let scale = BINS as f32 / extent;
    let bin_of = |c: f32| (((c - cmin) * scale) as usize).min(BINS - 1);
    for it in items.iter() {
        let b = bin_of(it.centroid[axis]);
        counts[b] += 1;
        bounds[b].0 = bounds[b].0.min(it.min);
        bounds[b].1 = bounds[b].1.max(it.max);
    }
    let area = |lo: Vec3, hi: Vec3| {
        let e = (hi - lo).max(Vec3::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    };
    // Sweep from the right to get the cost of every right-hand side.
    let mut right_cost = [0.0f32; BINS];
    let (mut lo, mut hi, mut n) = (Vec3::INFINITY, Vec3::NEG_INFINITY, 0usize);
    for b in (1..BINS).rev() {
        lo = lo.min(bounds[b].0);
        hi = hi.max(bounds[b].1);
        n += counts[b];
        right_cost[b] = if n > 0 { area(lo, hi) * n as f32 } else { 0.0 };
    }
    let (mut lo, mut hi, mut n) = (Vec3::INFINITY, Vec3::NEG_INFINITY, 0usize);
    let mut best: Option<(f32, usize)> = None;
    for b in 0..BINS - 1 {
        lo = lo.min(bounds[b].0);
        hi = hi.max(bounds[b].1);
        n += counts[b];
        if n == 0 || n == items.len() {
            continue;
        }
        let cost = area(lo, hi) * n as f32 + right_cost[b + 1];
        if best.is_none_or(|(c, _)| cost < c) {
            best = Some((cost, b));
        }
    }
    let (_, split_bin) = best?;
    // Partition in place: items in bins <= split_bin first.
    let mut i = 0;
    let mut j = items.len();
    while i < j {
        if bin_of(items[i].centroid[axis]) <= split_bin {
            i += 1;
        } else {
            j -= 1;
            items.swap(i, j);
        }
    }
    if i == 0 || i == items.len() {
        return None;
    }
    Some(i)
}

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

    const KINDS: [BvhKind; 2] = [BvhKind::Hand, BvhKind::Obvhs];

    #[test]
    fn nearest_hit_matches_brute_force_on_random_soup() {
        for kind in KINDS {
            random_soup(kind);
        }
    }

    fn random_soup(kind: BvhKind) {
        let mut rng = Rng(0xB0B);
        let tris = soup(&mut rng, 600);
        let bvh = Bvh::with_kind(&tris, kind);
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
            assert_eq!(got, expected, "{kind:?} ray {ray:?}");
            assert_eq!(bvh.occluded(&ray, 0.0, t_max), expected.is_some());
            hits += expected.is_some() as usize;
        }
        assert!(hits > 50, "too few hits ({hits}) to be a meaningful test");
    }

    #[test]
    fn nearest_hit_matches_brute_force_in_builtin_scenes() {
        for kind in KINDS {
            builtin_scenes(kind);
        }
    }

    fn builtin_scenes(kind: BvhKind) {
        let mut rng = Rng(0xC0FFEE);
        for name in crate::BUILTIN_NAMES {
            let scene = crate::builtin(name).unwrap();
            let tris = scene.triangles();
            let bvh = Bvh::with_kind(&tris, kind);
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
                assert_eq!(
                    got.map(|h| h.t),
                    expected.map(|h| h.t),
                    "{kind:?} {name}: {ray:?}"
                );
            }
        }
    }

    #[test]
    fn empty_bvh_never_hits() {
        for kind in KINDS {
            empty(kind);
        }
    }

    fn empty(kind: BvhKind) {
        let bvh = Bvh::with_kind(&[], kind);
        let ray = Ray {
            origin: Vec3::ZERO,
            dir: Vec3::X,
        };
        assert!(bvh.intersect(&ray, 0.0, f32::INFINITY).is_none());
        assert!(!bvh.occluded(&ray, 0.0, f32::INFINITY));
    }

    #[test]
    fn rays_along_negative_zero_components_hit() {
        for kind in KINDS {
            negative_zero(kind);
        }
    }

    fn negative_zero(kind: BvhKind) {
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
        let bvh = Bvh::with_kind(&tris, kind);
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
        for kind in KINDS {
            axis_aligned(kind);
        }
    }

    #[test]
    fn geometry_right_at_a_ray_origin_is_hit() {
        for kind in KINDS {
            // A floor and a wall meeting in a crease; rays start 1e-5 above the floor and
            // 1e-5 to 1e-6 from the wall, going into it or along the floor.
            let floor =
                crate::shapes::quad(Vec3::new(-1.0, 0.0, -1.0), Vec3::Z * 2.0, Vec3::X * 2.0);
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
            let bvh = Bvh::with_kind(&tris, kind);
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
                    assert_eq!(got.map(|h| h.t), expected.map(|h| h.t), "{kind:?} {ray:?}");
                    assert!(bvh.occluded(&ray, 0.0, f32::INFINITY), "{kind:?} {ray:?}");
                    assert!(
                        !bvh.occluded(&ray, 0.0, expected.unwrap().t * 0.5),
                        "{kind:?} {ray:?}"
                    );
                }
            }
        }
    }

    fn axis_aligned(kind: BvhKind) {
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
        let bvh = Bvh::with_kind(&tris, kind);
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
