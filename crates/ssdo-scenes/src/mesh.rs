//! Indexed triangle meshes and flat triangles (the GPU-ready buffers are
//! [`ssdo_core::MeshData`]).

use glam::{Mat3, Mat4, Vec3};

use crate::aabb::Aabb;
use crate::error::SceneError;

/// An indexed triangle mesh with one position and one unit normal per vertex.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions (world units).
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<Vec3>,
    /// Counter-clockwise (front-facing) triangles as vertex indices.
    pub indices: Vec<[u32; 3]>,
}

/// One triangle with its vertex positions, vertex normals and albedo, in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triangle {
    /// The three corner positions.
    pub positions: [Vec3; 3],
    /// The three corner normals (unit length).
    pub normals: [Vec3; 3],
    /// Linear-RGB diffuse albedo.
    pub albedo: Vec3,
}

impl Triangle {
    /// The unnormalised geometric normal `(p1 - p0) x (p2 - p0)` (length = twice the area).
    pub fn cross(&self) -> Vec3 {
        let [a, b, c] = self.positions;
        (b - a).cross(c - a)
    }

    /// Triangle area.
    pub fn area(&self) -> f32 {
        0.5 * self.cross().length()
    }
}

/// True when the triangle `a, b, c` has (numerically) zero area.
pub fn is_degenerate(a: Vec3, b: Vec3, c: Vec3) -> bool {
    let e1 = b - a;
    let e2 = c - a;
    let cross = e1.cross(e2).length_squared();
    // |e1 x e2| = |e1| |e2| sin(angle): degenerate when sin(angle) is at round-off level.
    let scale = e1.length_squared() * e2.length_squared();
    !(cross.is_finite() && cross > scale * (f32::EPSILON * f32::EPSILON) * 16.0 && cross > 0.0)
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// Bounding box of all vertices.
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.positions.iter().copied())
    }

    /// Appends `other`'s vertices and triangles to this mesh.
    pub fn append(&mut self, other: &Mesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.indices.extend(
            other
                .indices
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }

    /// This mesh with positions transformed by the affine `m` and normals by its inverse transpose.
    pub fn transformed(&self, m: Mat4) -> Mesh {
        let normal_m = Mat3::from_mat4(m).inverse().transpose();
        let flip = Mat3::from_mat4(m).determinant() < 0.0;
        Mesh {
            positions: self
                .positions
                .iter()
                .map(|&p| m.transform_point3(p))
                .collect(),
            normals: self
                .normals
                .iter()
                .map(|&n| (normal_m * n).normalize_or_zero())
                .collect(),
            indices: if flip {
                self.indices.iter().map(|t| [t[0], t[2], t[1]]).collect()
            } else {
                self.indices.clone()
            },
        }
    }

    /// Recomputes every vertex normal as the area-weighted average of its triangles' normals.
    pub fn compute_smooth_normals(&mut self) {
        self.normals = smooth_normals(&self.positions, &self.indices, |_| true, &[]);
    }

    /// Checks index ranges, finiteness, normal lengths and that no triangle is degenerate.
    pub fn validate(&self, scene: &str) -> Result<(), SceneError> {
        if self.normals.len() != self.positions.len() {
            return Err(SceneError::invalid(
                scene,
                format!(
                    "{} normals for {} positions",
                    self.normals.len(),
                    self.positions.len()
                ),
            ));
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(SceneError::invalid(
                scene,
                format!("vertex {i} has a non-finite position"),
            ));
        }
        if let Some(i) = self
            .normals
            .iter()
            .position(|n| !n.is_finite() || (n.length() - 1.0).abs() > 1e-3)
        {
            return Err(SceneError::invalid(
                scene,
                format!("vertex {i} has a normal that is not unit length"),
            ));
        }
        let count = self.positions.len();
        for (t, tri) in self.indices.iter().enumerate() {
            if tri.iter().any(|&i| i as usize >= count) {
                return Err(SceneError::invalid(
                    scene,
                    format!("triangle {t} refers to a vertex past {count}"),
                ));
            }
            let [a, b, c] = tri.map(|i| self.positions[i as usize]);
            if is_degenerate(a, b, c) {
                return Err(SceneError::invalid(
                    scene,
                    format!("triangle {t} is degenerate"),
                ));
            }
        }
        Ok(())
    }
}

/// Area-weighted smooth normals for the vertices where `wanted(vertex)` holds; the other
/// vertices keep `existing[vertex]` (or get `+Y` if `existing` is too short).
pub(crate) fn smooth_normals(
    positions: &[Vec3],
    indices: &[[u32; 3]],
    wanted: impl Fn(usize) -> bool,
    existing: &[Vec3],
) -> Vec<Vec3> {
    let mut acc = vec![Vec3::ZERO; positions.len()];
    let mut fallback = vec![Vec3::ZERO; positions.len()];
    let count = positions.len();
    for tri in indices
        .iter()
        .filter(|t| t.iter().all(|&i| (i as usize) < count))
    {
        let [a, b, c] = tri.map(|i| positions[i as usize]);
        let n = (b - a).cross(c - a);
        for &i in tri {
            acc[i as usize] += n;
            if fallback[i as usize] == Vec3::ZERO {
                fallback[i as usize] = n.normalize_or_zero();
            }
        }
    }
    (0..positions.len())
        .map(|i| {
            if !wanted(i) {
                return existing.get(i).copied().unwrap_or(Vec3::Y);
            }
            let n = acc[i].normalize_or_zero();
            if n != Vec3::ZERO {
                n
            } else if fallback[i] != Vec3::ZERO {
                // Opposite faces cancelled out: use the first face's normal.
                fallback[i]
            } else {
                Vec3::Y
            }
        })
        .collect()
}
