//! The scene model: objects with albedo, a camera, a sun and a sky colour.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::aabb::Aabb;
use crate::camera::Camera;
use crate::error::SceneError;
use crate::mesh::{Mesh, Triangle};
use crate::shapes::quad;
use ssdo_core::uniforms::RasterParams;
use ssdo_core::{FrameInfo, MeshData, Projection, SceneFrame};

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
    /// World radius of the occlusion the scene is meant to be judged with; None: derive it from the bounds.
    pub radius: Option<f32>,
}

/// Derived radius over bounds diagonal: about the scale of contact creases for a single object, 1/20 of its diagonal.
pub const DEFAULT_RADIUS_FRACTION: f32 = 0.05;

/// Side of the square [`Scene::with_ground`] adds, as a multiple of the larger of the
/// scene's x and z extents.
pub const GROUND_EXTENT: f32 = 3.0;

/// Albedo of the quad [`Scene::with_ground`] adds.
pub const GROUND_ALBEDO: Vec3 = Vec3::splat(0.6);

/// Where [`Scene::reach`] took the occlusion radius from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ReachSource {
    /// The scene's own [`Scene::radius`] hint.
    Scene,
    /// [`DEFAULT_RADIUS_FRACTION`] of the bounds diagonal (1.0 for empty bounds).
    BoundsDiagonal,
}

impl Scene {
    /// The occlusion radius and where it came from.
    pub fn reach(&self) -> (f32, ReachSource) {
        if let Some(r) = self.radius {
            return (r, ReachSource::Scene);
        }
        let d = self.bounds().diagonal();
        let r = if d.is_finite() && d > 0.0 {
            DEFAULT_RADIUS_FRACTION * d
        } else {
            1.0
        };
        (r, ReachSource::BoundsDiagonal)
    }

    /// This scene with a ground quad under its bounds, `GROUND_EXTENT` times its footprint wide.
    ///
    /// The quad, object "ground" with albedo [`GROUND_ALBEDO`], is square, horizontal, centred
    /// under the bounds and lies 1e-4 of the diagonal below their bottom (so it does not
    /// z-fight with a flat bottom face); its side is [`GROUND_EXTENT`] times the larger of the
    /// x and z extents. The radius is pinned to [`Scene::reach`] of the scene without the
    /// ground, so the ground does not inflate a derived radius. An empty scene gets a
    /// `GROUND_EXTENT`-wide quad at the origin.
    pub fn with_ground(mut self) -> Scene {
        let (radius, _) = self.reach();
        let b = self.bounds();
        let (center, bottom, footprint) = if b.is_empty() || !b.diagonal().is_finite() {
            (Vec3::ZERO, 0.0, 1.0)
        } else {
            let s = b.size();
            let f = s.x.max(s.z);
            let f = if f > 0.0 { f } else { b.diagonal().max(1.0) };
            (b.center(), b.min.y - 1e-4 * b.diagonal(), f)
        };
        let side = GROUND_EXTENT * footprint;
        let origin = Vec3::new(center.x - side * 0.5, bottom, center.z - side * 0.5);
        self.objects.push(Object {
            name: "ground".to_string(),
            mesh: quad(origin, Vec3::Z * side, Vec3::X * side),
            albedo: GROUND_ALBEDO,
        });
        self.radius = Some(radius);
        self
    }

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

    /// The frame of the scene's own camera and lights at a size: the raster pass's uniforms
    /// and what the methods need (projection, view-space light, sky).
    pub fn frame(&self, width: u32, height: u32) -> SceneFrame {
        let cam = &self.camera;
        let aspect = width as f32 / height.max(1) as f32;
        let view = cam.view();
        let proj = cam.projection(aspect);
        let light = view
            .transform_vector3(self.sun.direction)
            .normalize_or(Vec3::Z);
        let v4 = |v: Vec3| [v.x, v.y, v.z, 0.0];
        SceneFrame {
            raster: RasterParams {
                view: view.to_cols_array_2d(),
                proj: proj.to_cols_array_2d(),
                light_dir: v4(light),
                light_color: v4(self.sun.color),
                sky_color: v4(self.sky),
            },
            info: FrameInfo {
                width,
                height,
                projection: Projection {
                    p00: proj.x_axis.x,
                    p11: proj.y_axis.y,
                    near: cam.near,
                    far: cam.far,
                },
                light_dir: light.to_array(),
                light_color: self.sun.color.to_array(),
                sky_color: self.sky.to_array(),
            },
        }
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
        if let Some(r) = self.radius
            && !(r.is_finite() && r > 0.0)
        {
            return Err(SceneError::invalid(
                name,
                format!("radius must be finite and > 0, found {r}"),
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

    #[test]
    fn reach_prefers_the_hint_and_derives_from_the_bounds_otherwise() {
        let mut scene = crate::builtin("contact").unwrap();
        assert_eq!(scene.reach(), (0.6, ReachSource::Scene));
        scene.radius = None;
        let (r, src) = scene.reach();
        assert_eq!(src, ReachSource::BoundsDiagonal);
        let d = scene.bounds().diagonal();
        assert!(
            (r - DEFAULT_RADIUS_FRACTION * d).abs() < 1e-6 && d > 30.0,
            "{r} {d}"
        );
        scene.objects.clear();
        assert_eq!(scene.reach(), (1.0, ReachSource::BoundsDiagonal));

        let mut scene = crate::builtin("contact").unwrap();
        for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            scene.radius = Some(bad);
            let err = scene.validate().unwrap_err().to_string();
            assert!(err.contains("radius"), "{err}");
        }
        scene.radius = None;
        scene.validate().unwrap();
    }

    #[test]
    fn with_ground_adds_a_quad_under_the_bounds_and_keeps_the_rest() {
        let mut scene = crate::builtin("contact").unwrap();
        // Lift the scene off y = 0 and drop the floor, so the ground is the only base.
        scene.objects.remove(0);
        for o in &mut scene.objects {
            for p in &mut o.mesh.positions {
                *p += Vec3::new(3.0, 2.0, -1.0);
            }
        }
        scene.radius = None;
        let before = scene.clone();
        let b = before.bounds();
        let (derived, _) = before.reach();
        let grounded = before.clone().with_ground();
        assert_eq!(grounded.objects.len(), before.objects.len() + 1);
        assert_eq!(grounded.objects[..before.objects.len()], before.objects[..]);
        assert_eq!(
            (&grounded.camera, &grounded.sun, grounded.sky),
            (&before.camera, &before.sun, before.sky)
        );
        let ground = grounded.objects.last().unwrap();
        assert_eq!(ground.name, "ground");
        assert_eq!(ground.albedo, GROUND_ALBEDO);
        ground.mesh.validate("ground").unwrap();
        let gb = ground.mesh.bounds();
        // Horizontal, just below the old bottom, facing up.
        assert_eq!(gb.min.y, gb.max.y);
        assert!(gb.max.y < b.min.y && gb.max.y > b.min.y - 1e-3 * b.diagonal());
        assert!(ground.mesh.normals.iter().all(|&n| n == Vec3::Y));
        // Centred under the bounds, GROUND_EXTENT times the larger footprint extent wide.
        let s = b.size();
        let side = GROUND_EXTENT * s.x.max(s.z);
        let gs = gb.size();
        assert!(
            (gs.x - side).abs() < 1e-4 && (gs.z - side).abs() < 1e-4,
            "{gs} vs {side}"
        );
        let (gc, c) = (gb.center(), b.center());
        assert!((gc.x - c.x).abs() < 1e-4 && (gc.z - c.z).abs() < 1e-4);
        assert!(
            gb.min.x < b.min.x && gb.max.x > b.max.x && gb.min.z < b.min.z && gb.max.z > b.max.z
        );
        // The radius is that of the scene without the ground.
        assert_eq!(grounded.reach(), (derived, ReachSource::Scene));
        assert!(grounded.bounds().diagonal() > b.diagonal() * 1.5);
        // A hint survives unchanged.
        let hinted = crate::builtin("cornell").unwrap().with_ground();
        hinted.validate().unwrap();
        assert_eq!(hinted.radius, Some(0.6));
        // An empty scene still gets a ground.
        let mut empty = before.clone();
        empty.objects.clear();
        let empty = empty.with_ground();
        assert_eq!(empty.objects.len(), 1);
        assert_eq!(empty.radius, Some(1.0));
    }
}
