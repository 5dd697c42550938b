//! The scene model: objects with albedo, a camera, a sun and a sky colour.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::aabb::Aabb;
use crate::camera::Camera;
use crate::error::SceneError;
use crate::mesh::{Mesh, MeshData, Triangle};

/// A directional light (the sun).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DirectionalLight {
    /// Unit direction from the surface towards the light.
    pub direction: Vec3,
    /// Linear-RGB irradiance on a surface facing the light.
    pub color: Vec3,
}

impl DirectionalLight {
    /// A light with `direction` (towards the light; normalised here) and `color`.
    pub fn new(direction: Vec3, color: Vec3) -> Self {
        DirectionalLight {
            direction: direction.normalize_or(Vec3::Y),
            color,
        }
    }
}

/// One mesh with a single diffuse albedo.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// Human-readable name (for debugging and reports).
    pub name: String,
    /// The object's geometry, in world space.
    pub mesh: Mesh,
    /// Linear-RGB diffuse albedo in `[0, 1]`.
    pub albedo: Vec3,
}

/// A complete scene: geometry, camera and lights.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Scene name (a built-in name or the file stem).
    pub name: String,
    /// The objects.
    pub objects: Vec<Object>,
    /// The default camera.
    pub camera: Camera,
    /// The sun.
    pub sun: DirectionalLight,
    /// Linear-RGB radiance of the uniform sky.
    pub sky: Vec3,
}

impl Scene {
    /// Total number of triangles over all objects.
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.triangle_count()).sum()
    }

    /// Bounding box of all geometry.
    pub fn bounds(&self) -> Aabb {
        self.objects
            .iter()
            .fold(Aabb::EMPTY, |b, o| b.union(o.mesh.bounds()))
    }

    /// All triangles in world space, objects in order (triangles with out-of-range indices
    /// are skipped; a missing normal falls back to the face normal).
    pub fn triangles(&self) -> Vec<Triangle> {
        let mut out = Vec::with_capacity(self.triangle_count());
        for o in &self.objects {
            let m = &o.mesh;
            out.extend(m.indices.iter().filter_map(|t| {
                let [a, b, c] = t.map(|i| m.positions.get(i as usize).copied());
                let positions = [a?, b?, c?];
                let face = (positions[1] - positions[0])
                    .cross(positions[2] - positions[0])
                    .normalize_or(Vec3::Y);
                let normals = t.map(|i| m.normals.get(i as usize).copied().unwrap_or(face));
                Some(Triangle {
                    positions,
                    normals,
                    albedo: o.albedo,
                })
            }));
        }
        out
    }

    /// Flat vertex and index buffers for a GPU raster pass (albedo replicated per vertex).
    pub fn mesh_data(&self) -> MeshData {
        let mut d = MeshData::default();
        for o in &self.objects {
            let base = d.positions.len() as u32;
            d.positions
                .extend(o.mesh.positions.iter().map(|p| p.to_array()));
            d.normals
                .extend(o.mesh.normals.iter().map(|n| n.to_array()));
            d.albedo.extend(std::iter::repeat_n(
                o.albedo.to_array(),
                o.mesh.positions.len(),
            ));
            d.indices
                .extend(o.mesh.indices.iter().flatten().map(|&i| i + base));
        }
        d
    }

    /// Checks geometry, albedo range, camera, sun and sky; an error names the first problem.
    pub fn validate(&self) -> Result<(), SceneError> {
        let name = self.name.as_str();
        if self.triangle_count() == 0 {
            return Err(SceneError::invalid(name, "scene has no triangles"));
        }
        let total_vertices: usize = self.objects.iter().map(|o| o.mesh.positions.len()).sum();
        if total_vertices > u32::MAX as usize {
            return Err(SceneError::invalid(
                name,
                "too many vertices for u32 indices",
            ));
        }
        for o in &self.objects {
            o.mesh.validate(&format!("{name}/{}", o.name))?;
            if !(o.albedo.is_finite()
                && o.albedo.min_element() >= 0.0
                && o.albedo.max_element() <= 1.0)
            {
                return Err(SceneError::invalid(
                    name,
                    format!("object `{}` albedo must lie in [0, 1]", o.name),
                ));
            }
        }
        self.camera.validate(name)?;
        let d = self.sun.direction;
        if !d.is_finite() || (d.length() - 1.0).abs() > 1e-3 {
            return Err(SceneError::invalid(
                name,
                "sun direction must be a unit vector",
            ));
        }
        if !(self.sun.color.is_finite() && self.sun.color.min_element() >= 0.0) {
            return Err(SceneError::invalid(
                name,
                "sun colour must be finite and >= 0",
            ));
        }
        if !(self.sky.is_finite() && self.sky.min_element() >= 0.0) {
            return Err(SceneError::invalid(
                name,
                "sky colour must be finite and >= 0",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn broken_scenes_fail_validation_without_panicking() {
        let mut scene = crate::builtin("cornell").unwrap();
        scene.objects[0].mesh.indices.push([0, 1, 999]);
        assert!(scene.validate().is_err());
        // The tracer and the buffers tolerate it (the bad triangle is skipped).
        assert_eq!(scene.triangles().len(), scene.triangle_count() - 1);
        let _ = scene.mesh_data();
        let gt = crate::ground_truth(&scene, 8, 4, &Default::default());
        assert!(!gt.has_non_finite());
        scene.objects[0].mesh.compute_smooth_normals();

        let mut scene = crate::builtin("contact").unwrap();
        scene.objects[1].albedo = Vec3::splat(1.5);
        assert!(scene.validate().is_err());
        let mut scene = crate::builtin("contact").unwrap();
        scene.sun.direction = Vec3::ZERO;
        assert!(scene.validate().is_err());
        let mut scene = crate::builtin("contact").unwrap();
        scene.objects[0].mesh.positions[0] = Vec3::NAN;
        assert!(scene.validate().is_err());
    }

    #[test]
    fn mesh_data_concatenates_objects() {
        let scene = crate::builtin("contact").unwrap();
        let data = scene.mesh_data();
        let first = scene.objects[0].mesh.positions.len();
        assert_eq!(data.albedo[0], scene.objects[0].albedo.to_array());
        assert_eq!(data.albedo[first], scene.objects[1].albedo.to_array());
        let b = scene.bounds();
        assert!(
            data.positions
                .iter()
                .all(|p| b.contains(Vec3::from_array(*p)))
        );
    }
}
