//! Procedural primitives: quads, boxes, UV spheres, cylinders, tori and heightfields.

use std::f32::consts::{PI, TAU};

use glam::{Mat4, Quat, Vec2, Vec3};

use crate::mesh::{Mesh, is_degenerate};

/// Accumulates vertices and outward-wound, non-degenerate triangles.
#[derive(Default)]
struct Builder {
    mesh: Mesh,
}

impl Builder {
    fn vertex(&mut self, p: Vec3, n: Vec3) -> u32 {
        self.mesh.positions.push(p);
        self.mesh.normals.push(n.normalize_or(Vec3::Y));
        (self.mesh.positions.len() - 1) as u32
    }

    /// Adds a triangle, flipping its winding so it faces along its vertex normals and
    /// dropping it when degenerate (e.g. at a sphere pole).
    fn tri(&mut self, a: u32, b: u32, c: u32) {
        let m = &self.mesh;
        let [pa, pb, pc] = [a, b, c].map(|i| m.positions[i as usize]);
        if is_degenerate(pa, pb, pc) {
            return;
        }
        let n = m.normals[a as usize] + m.normals[b as usize] + m.normals[c as usize];
        if (pb - pa).cross(pc - pa).dot(n) >= 0.0 {
            self.mesh.indices.push([a, b, c]);
        } else {
            self.mesh.indices.push([a, c, b]);
        }
    }
}

/// A flat quad with corners `origin`, `origin + u`, `origin + u + v`, `origin + v`, facing `u x v`.
pub fn quad(origin: Vec3, u: Vec3, v: Vec3) -> Mesh {
    let n = u.cross(v).normalize_or(Vec3::Y);
    let mut b = Builder::default();
    let i = [origin, origin + u, origin + u + v, origin + v].map(|p| b.vertex(p, n));
    b.tri(i[0], i[1], i[2]);
    b.tri(i[0], i[2], i[3]);
    b.mesh
}

/// An axis-aligned box between `min` and `max` with outward flat-shaded faces.
pub fn cuboid(min: Vec3, max: Vec3) -> Mesh {
    let (lo, hi) = (min.min(max), min.max(max));
    let c = (lo + hi) * 0.5;
    let h = (hi - lo) * 0.5;
    let mut mesh = Mesh::default();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let n = Vec3::AXES[axis] * sign;
            let u = Vec3::AXES[(axis + 1) % 3];
            let v = n.cross(u);
            let (u, v) = (u * h, v * h);
            let face_center = c + n * h;
            mesh.append(&quad(face_center - u - v, u * 2.0, v * 2.0));
        }
    }
    mesh
}

/// A box of `size` whose bottom face is centred on `base`, rotated by `yaw` radians about +y.
pub fn box_on_floor(base: Vec3, size: Vec3, yaw: f32) -> Mesh {
    let half = size * 0.5;
    let m = Mat4::from_rotation_translation(Quat::from_rotation_y(yaw), base + Vec3::Y * half.y);
    cuboid(-half, half).transformed(m)
}

/// A UV sphere with smooth normals (`segments` around, `rings` from pole to pole).
pub fn uv_sphere(center: Vec3, radius: f32, segments: u32, rings: u32) -> Mesh {
    let segments = segments.max(3);
    let rings = rings.max(2);
    let mut b = Builder::default();
    let mut grid = Vec::with_capacity(((rings + 1) * (segments + 1)) as usize);
    for i in 0..=rings {
        let theta = PI * i as f32 / rings as f32;
        for j in 0..=segments {
            let phi = TAU * j as f32 / segments as f32;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            grid.push(b.vertex(center + n * radius, n));
        }
    }
    let at = |i: u32, j: u32| grid[(i * (segments + 1) + j) as usize];
    for i in 0..rings {
        for j in 0..segments {
            let (a, bb, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
            b.tri(a, bb, c);
            b.tri(a, c, d);
        }
    }
    b.mesh
}

/// A closed cylinder standing on `base` (centre of the bottom cap), smooth sides, flat caps.
pub fn cylinder(base: Vec3, radius: f32, height: f32, segments: u32) -> Mesh {
    let segments = segments.max(3);
    let mut b = Builder::default();
    let top = base + Vec3::Y * height;
    let ring = |j: u32| {
        let phi = TAU * j as f32 / segments as f32;
        Vec3::new(phi.cos(), 0.0, phi.sin())
    };
    // Sides.
    let side: Vec<(u32, u32)> = (0..=segments)
        .map(|j| {
            let n = ring(j);
            (
                b.vertex(base + n * radius, n),
                b.vertex(top + n * radius, n),
            )
        })
        .collect();
    for j in 0..segments as usize {
        let (b0, t0) = side[j];
        let (b1, t1) = side[j + 1];
        b.tri(b0, b1, t1);
        b.tri(b0, t1, t0);
    }
    // Caps.
    for (center, n) in [(base, Vec3::NEG_Y), (top, Vec3::Y)] {
        let c = b.vertex(center, n);
        let rim: Vec<u32> = (0..=segments)
            .map(|j| b.vertex(center + ring(j) * radius, n))
            .collect();
        for j in 0..segments as usize {
            b.tri(c, rim[j], rim[j + 1]);
        }
    }
    b.mesh
}

/// A torus lying flat (axis +y) around `center`, ring radius `major`, tube radius `minor`,
/// smooth normals (`segments` around the ring, `sides` around the tube).
pub fn torus(center: Vec3, major: f32, minor: f32, segments: u32, sides: u32) -> Mesh {
    let segments = segments.max(3);
    let sides = sides.max(3);
    let mut b = Builder::default();
    let mut grid = Vec::with_capacity(((segments + 1) * (sides + 1)) as usize);
    for i in 0..=segments {
        let phi = TAU * i as f32 / segments as f32;
        let radial = Vec3::new(phi.cos(), 0.0, phi.sin());
        for j in 0..=sides {
            let theta = TAU * j as f32 / sides as f32;
            let n = radial * theta.cos() + Vec3::Y * theta.sin();
            grid.push(b.vertex(center + radial * major + n * minor, n));
        }
    }
    let at = |i: u32, j: u32| grid[(i * (sides + 1) + j) as usize];
    for i in 0..segments {
        for j in 0..sides {
            let (a, bb, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
            b.tri(a, bb, c);
            b.tri(a, c, d);
        }
    }
    b.mesh
}

/// An upward-facing heightfield: `nx` x `nz` quads over the x/z rectangle from `min` to
/// `min + size` (both given as `(x, z)`), each vertex at `y = height(x, z)`, with smooth
/// (area-weighted) vertex normals.
pub fn heightfield(
    min: Vec2,
    size: Vec2,
    nx: u32,
    nz: u32,
    height: impl Fn(f32, f32) -> f32,
) -> Mesh {
    let (nx, nz) = (nx.max(1), nz.max(1));
    let mut mesh = Mesh::default();
    for i in 0..=nx {
        let x = min.x + size.x * i as f32 / nx as f32;
        for j in 0..=nz {
            let z = min.y + size.y * j as f32 / nz as f32;
            mesh.positions.push(Vec3::new(x, height(x, z), z));
        }
    }
    let at = |i: u32, j: u32| i * (nz + 1) + j;
    for i in 0..nx {
        for j in 0..nz {
            // (+z, then +x) winding faces +y.
            let (a, b, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
            mesh.indices.push([a, b, c]);
            mesh.indices.push([a, c, d]);
        }
    }
    mesh.compute_smooth_normals();
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Signed volume of a closed mesh (positive when wound outwards).
    fn volume(m: &Mesh) -> f32 {
        m.indices
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.positions[i as usize]);
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    fn wound_along_normals(m: &Mesh) -> bool {
        m.indices.iter().all(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let n = m.normals[t[0] as usize] + m.normals[t[1] as usize] + m.normals[t[2] as usize];
            (b - a).cross(c - a).dot(n) > 0.0
        })
    }

    #[test]
    fn primitives_are_closed_outward_and_valid() {
        let cases = [
            (cuboid(Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0)), 6.0, 1e-4),
            (box_on_floor(Vec3::ZERO, Vec3::splat(2.0), 0.7), 8.0, 1e-3),
            (
                uv_sphere(Vec3::new(1.0, 2.0, 3.0), 1.0, 64, 32),
                4.0 / 3.0 * PI,
                0.02,
            ),
            (cylinder(Vec3::ZERO, 0.5, 2.0, 64), PI * 0.25 * 2.0, 0.02),
            (
                torus(Vec3::new(0.5, 1.0, -2.0), 1.0, 0.25, 64, 32),
                2.0 * PI * PI * 1.0 * 0.25 * 0.25,
                0.02,
            ),
        ];
        for (mesh, expected, tol) in cases {
            mesh.validate("shape").unwrap();
            assert!(wound_along_normals(&mesh));
            let v = volume(&mesh);
            assert!(
                (v - expected).abs() / expected < tol,
                "volume {v} vs {expected}"
            );
        }
        let q = quad(Vec3::ZERO, Vec3::Z, Vec3::X);
        assert_eq!(q.normals, vec![Vec3::Y; 4]);
        assert!(wound_along_normals(&q));
    }

    #[test]
    fn heightfield_follows_the_function_and_faces_up() {
        let h = |x: f32, z: f32| 0.3 * (x * 1.3).sin() + 0.2 * (z * 0.7).cos();
        let m = heightfield(Vec2::new(-2.0, -1.0), Vec2::new(4.0, 3.0), 20, 15, h);
        m.validate("heightfield").unwrap();
        assert_eq!(m.positions.len(), 21 * 16);
        assert_eq!(m.triangle_count(), 2 * 20 * 15);
        assert!(wound_along_normals(&m));
        assert!(m.positions.iter().all(|p| (p.y - h(p.x, p.z)).abs() < 1e-6));
        let b = m.bounds();
        assert!((b.min.x + 2.0).abs() < 1e-6 && (b.max.z - 2.0).abs() < 1e-6);
        // Smooth normals follow the analytic gradient away from the border.
        let i = 10 * 16 + 7;
        let p = m.positions[i];
        let analytic =
            Vec3::new(-0.39 * (p.x * 1.3).cos(), 1.0, 0.14 * (p.z * 0.7).sin()).normalize();
        assert!(
            m.normals[i].dot(analytic) > 0.995,
            "{} vs {analytic}",
            m.normals[i]
        );
    }
}
