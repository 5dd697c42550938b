//! A CPU ray tracer producing the ground truth that SSDO approximates.
//!
//! Per pixel (pixel-centre primary rays, row-major, top row first) it computes depth,
//! view-space normal, albedo, local visibility, direct light (sun with hard shadow plus sky
//! over unoccluded directions, the integral of eq. 5) and one diffuse bounce of sunlight
//! from occluders within the radius (the quantity eq. 6 estimates).

use std::f32::consts::PI;

use glam::{Mat3, Vec3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bvh::{Bvh, Ray};
use crate::camera::Camera;
use crate::mesh::Triangle;
use crate::sampling::{RotatedHammersley, cosine_hemisphere, orthonormal_basis};
use crate::scene::Scene;

/// Settings for [`ground_truth`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GroundTruthParams {
    /// Hemisphere rays per pixel (cosine-distributed). 0 gives visibility 1 and no bounce.
    pub samples: u32,
    /// Occlusion radius in world units: only geometry closer than this occludes or bounces.
    pub radius: f32,
    /// Seed for the deterministic per-pixel sample patterns.
    pub seed: u64,
    /// When true the sky term counts a direction as open only if its ray escapes the scene
    /// entirely; when false (default, the SSDO model) it uses the same radius-limited
    /// visibility as the `visibility` output.
    pub unbounded_sky_occlusion: bool,
}

impl Default for GroundTruthParams {
    fn default() -> Self {
        GroundTruthParams {
            samples: 64,
            radius: 1.0,
            seed: 0x55D0_5EED,
            unbounded_sky_occlusion: false,
        }
    }
}

/// Per-pixel ground-truth buffers, each `width * height` long, row-major, top row first.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundTruth {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Linear view-space depth (distance along -z); `f32::INFINITY` for sky pixels.
    pub depth: Vec<f32>,
    /// Unit view-space shading normal (zero for sky).
    pub normal: Vec<Vec3>,
    /// Linear-RGB albedo (zero for sky).
    pub albedo: Vec<Vec3>,
    /// Cosine-weighted fraction of hemisphere directions unoccluded within the radius (1 for sky).
    pub visibility: Vec<f32>,
    /// Direct light: `albedo/pi * (sun * max(n.L, 0) * shadow + sky over open directions)`.
    pub direct: Vec<Vec3>,
    /// One diffuse bounce of sunlight from occluders within the radius.
    pub indirect: Vec<Vec3>,
    /// `direct + indirect` (the sky colour for sky pixels).
    pub color: Vec<Vec3>,
}

impl GroundTruth {
    /// Index of pixel `(x, y)` into the buffers.
    pub fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }

    /// True when pixel `i` sees geometry (finite depth).
    pub fn is_hit(&self, i: usize) -> bool {
        self.depth[i].is_finite()
    }

    /// Number of pixels that see geometry.
    pub fn hit_count(&self) -> usize {
        self.depth.iter().filter(|d| d.is_finite()).count()
    }

    /// True when any value is NaN, or infinite anywhere but a sky pixel's depth.
    pub fn has_non_finite(&self) -> bool {
        self.depth.iter().any(|d| d.is_nan())
            || self.visibility.iter().any(|v| !v.is_finite())
            || [
                &self.normal,
                &self.albedo,
                &self.direct,
                &self.indirect,
                &self.color,
            ]
            .iter()
            .any(|buf| buf.iter().any(|v| !v.is_finite()))
    }
}

/// Display-ready 8-bit sRGB of linear values (clamped to `[0, 1]`, no tone mapping).
pub fn to_srgb8(values: &[Vec3]) -> Vec<[u8; 3]> {
    let encode = |c: f32| {
        let c = if c.is_finite() {
            c.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let s = if c <= 0.003_130_8 {
            12.92 * c
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0 + 0.5) as u8
    };
    values
        .iter()
        .map(|v| [encode(v.x), encode(v.y), encode(v.z)])
        .collect()
}

/// A surface point found by [`Tracer::trace`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceHit {
    /// Ray parameter.
    pub t: f32,
    /// World-space position.
    pub position: Vec3,
    /// Unit geometric normal, flipped to face the ray origin.
    pub geometric_normal: Vec3,
    /// Unit interpolated shading normal, on the same side as `geometric_normal`.
    pub shading_normal: Vec3,
    /// Albedo of the hit triangle.
    pub albedo: Vec3,
}

/// A scene's triangles and BVH, reusable for several renders.
#[derive(Debug, Clone)]
pub struct Tracer {
    triangles: Vec<Triangle>,
    bvh: Bvh,
    sun_direction: Vec3,
    sun_color: Vec3,
    sky: Vec3,
    /// Offset along the normal for secondary ray origins (scales with the scene).
    epsilon: f32,
}

impl Tracer {
    /// Builds the BVH for `scene`.
    pub fn new(scene: &Scene) -> Tracer {
        let triangles = scene.triangles();
        let bvh = Bvh::new(&triangles);
        let b = scene.bounds();
        let scale = if b.is_empty() {
            1.0
        } else {
            b.diagonal() + b.min.abs().max(b.max.abs()).max_element()
        };
        Tracer {
            triangles,
            bvh,
            sun_direction: scene.sun.direction.normalize_or(Vec3::Y),
            sun_color: scene.sun.color,
            sky: scene.sky,
            epsilon: (scale * 2e-5).max(1e-6),
        }
    }

    /// The BVH in use.
    pub fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// The nearest surface along `ray` with `t_min < t < t_max`.
    pub fn trace(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<SurfaceHit> {
        let hit = self.bvh.intersect(ray, t_min, t_max)?;
        let tri = &self.triangles[hit.triangle as usize];
        let mut ng = tri.cross().normalize_or(-ray.dir.normalize_or(Vec3::Y));
        let [n0, n1, n2] = tri.normals;
        let mut ns = (n0 * (1.0 - hit.u - hit.v) + n1 * hit.u + n2 * hit.v).normalize_or(ng);
        if ng.dot(ray.dir) > 0.0 {
            ng = -ng;
            ns = -ns;
        }
        Some(SurfaceHit {
            t: hit.t,
            position: ray.origin + ray.dir * hit.t,
            geometric_normal: ng,
            shading_normal: ns,
            albedo: tri.albedo,
        })
    }

    /// True when the sun is visible from `hit` (and in front of its geometric surface).
    fn sun_visible(&self, hit: &SurfaceHit) -> bool {
        let l = self.sun_direction;
        if hit.geometric_normal.dot(l) <= 0.0 {
            return false;
        }
        let ray = Ray {
            origin: hit.position + hit.geometric_normal * self.epsilon,
            dir: l,
        };
        !self.bvh.occluded(&ray, 0.0, f32::INFINITY)
    }

    /// Samples the cosine hemisphere about `hit.shading_normal` with `params.samples` rays
    /// from the pattern for `stream` (a pixel index in [`Tracer::render`]).
    pub fn hemisphere(
        &self,
        hit: &SurfaceHit,
        params: &GroundTruthParams,
        stream: u64,
    ) -> HemisphereResult {
        let radius = sanitize_radius(params.radius);
        let n = hit.shading_normal;
        let l = self.sun_direction;
        let origin = hit.position + hit.geometric_normal * self.epsilon;
        let (t, b) = orthonormal_basis(n);
        let pattern = RotatedHammersley::new(params.samples, params.seed, stream);
        let (mut open_local, mut open_sky) = (0u32, 0u32);
        let mut bounce = Vec3::ZERO;
        let t_max = if params.unbounded_sky_occlusion {
            f32::INFINITY
        } else {
            radius
        };
        for i in 0..params.samples {
            let (u1, u2) = pattern.get(i);
            let local = cosine_hemisphere(u1, u2);
            let d = t * local.x + b * local.y + n * local.z;
            if d.dot(hit.geometric_normal) <= 0.0 {
                // Below the true surface (smooth-normal hemisphere): blocked by the surface itself.
                continue;
            }
            let ray = Ray { origin, dir: d };
            match self.trace(&ray, 0.0, t_max) {
                None => {
                    open_local += 1;
                    open_sky += 1;
                }
                Some(h) if h.t > radius => open_local += 1,
                Some(h) => {
                    let ndl = h.shading_normal.dot(l).max(0.0);
                    if ndl > 0.0 && h.albedo != Vec3::ZERO && self.sun_visible(&h) {
                        bounce += h.albedo * (1.0 / PI) * self.sun_color * ndl;
                    }
                }
            }
        }
        if params.samples == 0 {
            return HemisphereResult {
                visibility: 1.0,
                sky_open: 1.0,
                bounce: Vec3::ZERO,
            };
        }
        let inv = 1.0 / params.samples as f32;
        let visibility = open_local as f32 * inv;
        HemisphereResult {
            visibility,
            sky_open: if params.unbounded_sky_occlusion {
                open_sky as f32 * inv
            } else {
                visibility
            },
            bounce: bounce * inv,
        }
    }

    /// Local visibility at a world-space point with unit normal `normal` (a flat surface).
    pub fn visibility_at(&self, position: Vec3, normal: Vec3, params: &GroundTruthParams) -> f32 {
        let n = normal.normalize_or(Vec3::Y);
        let hit = SurfaceHit {
            t: 0.0,
            position,
            geometric_normal: n,
            shading_normal: n,
            albedo: Vec3::ONE,
        };
        self.hemisphere(&hit, params, 0).visibility
    }

    /// Renders the ground truth seen by `camera` at `width` x `height`.
    pub fn render(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        params: &GroundTruthParams,
    ) -> GroundTruth {
        let view_rot = Mat3::from_mat4(camera.view());
        let forward = camera.forward();
        let rows: Vec<Vec<Pixel>> = (0..height)
            .into_par_iter()
            .map(|y| {
                (0..width)
                    .map(|x| {
                        let dir = camera.pixel_ray_direction(x, y, width, height);
                        let stream = y as u64 * width as u64 + x as u64;
                        self.shade(camera, forward, view_rot, dir, stream, params)
                    })
                    .collect()
            })
            .collect();
        let n = width as usize * height as usize;
        let mut gt = GroundTruth {
            width,
            height,
            depth: Vec::with_capacity(n),
            normal: Vec::with_capacity(n),
            albedo: Vec::with_capacity(n),
            visibility: Vec::with_capacity(n),
            direct: Vec::with_capacity(n),
            indirect: Vec::with_capacity(n),
            color: Vec::with_capacity(n),
        };
        for p in rows.into_iter().flatten() {
            gt.depth.push(p.depth);
            gt.normal.push(p.normal);
            gt.albedo.push(p.albedo);
            gt.visibility.push(p.visibility);
            gt.direct.push(p.direct);
            gt.indirect.push(p.indirect);
            gt.color.push(p.direct + p.indirect);
        }
        gt
    }

    fn shade(
        &self,
        camera: &Camera,
        forward: Vec3,
        view_rot: Mat3,
        dir: Vec3,
        stream: u64,
        params: &GroundTruthParams,
    ) -> Pixel {
        let sky_pixel = Pixel {
            depth: f32::INFINITY,
            normal: Vec3::ZERO,
            albedo: Vec3::ZERO,
            visibility: 1.0,
            direct: self.sky,
            indirect: Vec3::ZERO,
        };
        // Clip against the near and far planes like the rasteriser does.
        let cos_f = dir.dot(forward);
        if cos_f.is_nan() || cos_f <= 1e-6 {
            return sky_pixel;
        }
        let primary = Ray {
            origin: camera.eye,
            dir,
        };
        let Some(hit) = self.trace(&primary, camera.near / cos_f, camera.far / cos_f) else {
            return sky_pixel;
        };
        let n = hit.shading_normal;
        let l = self.sun_direction;
        let n_dot_l = n.dot(l).max(0.0);
        let sun = if n_dot_l > 0.0 && self.sun_visible(&hit) {
            self.sun_color * n_dot_l
        } else {
            Vec3::ZERO
        };

        let h = self.hemisphere(&hit, params, stream);
        // albedo/pi * (sun E + integral of sky * V * cos) with the integral = pi * sky * sky_open.
        let direct = hit.albedo * (sun * (1.0 / PI) + self.sky * h.sky_open);
        // albedo/pi * integral of L_hit * cos, estimated with cosine sampling as pi * mean(L_hit).
        let indirect = hit.albedo * h.bounce;
        Pixel {
            depth: hit.t * cos_f,
            normal: (view_rot * n).normalize_or_zero(),
            albedo: hit.albedo,
            visibility: h.visibility,
            direct,
            indirect,
        }
    }
}

/// What the hemisphere above one surface point sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HemisphereResult {
    /// Cosine-weighted fraction of directions unoccluded within the radius.
    pub visibility: f32,
    /// Cosine-weighted fraction of directions whose rays escape the scene (equals
    /// `visibility` unless `unbounded_sky_occlusion` is set).
    pub sky_open: f32,
    /// Mean over all samples of the sunlight radiance reflected by occluders within the
    /// radius (multiply by the receiver albedo for the indirect term).
    pub bounce: Vec3,
}

struct Pixel {
    depth: f32,
    normal: Vec3,
    albedo: Vec3,
    visibility: f32,
    direct: Vec3,
    indirect: Vec3,
}

/// NaN and negative radii mean "nothing occludes".
fn sanitize_radius(r: f32) -> f32 {
    if r.is_nan() { 0.0 } else { r.max(0.0) }
}

/// Ray-traces `scene` from its camera at `width` x `height` (see [`GroundTruth`]).
pub fn ground_truth(
    scene: &Scene,
    width: u32,
    height: u32,
    params: &GroundTruthParams,
) -> GroundTruth {
    Tracer::new(scene).render(&scene.camera, width, height, params)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{DirectionalLight, Object};
    use crate::shapes::{box_on_floor, quad};

    fn plane_scene(extra: Vec<Object>) -> Scene {
        let mut objects = vec![Object {
            name: "plane".into(),
            mesh: quad(
                Vec3::new(-50.0, 0.0, -50.0),
                Vec3::Z * 100.0,
                Vec3::X * 100.0,
            ),
            albedo: Vec3::new(0.5, 0.6, 0.7),
        }];
        objects.extend(extra);
        Scene {
            name: "plane".into(),
            objects,
            camera: Camera {
                eye: Vec3::new(0.0, 4.0, 4.0),
                target: Vec3::ZERO,
                up: Vec3::Y,
                fov_y_radians: 1.0,
                near: 0.1,
                far: 100.0,
            },
            sun: DirectionalLight::new(Vec3::Y, Vec3::new(3.0, 2.0, 1.0)),
            sky: Vec3::new(0.2, 0.3, 0.4),
        }
    }

    fn params(samples: u32) -> GroundTruthParams {
        GroundTruthParams {
            samples,
            ..Default::default()
        }
    }

    #[test]
    fn open_plane_is_fully_visible_and_matches_the_analytic_light() {
        let scene = plane_scene(vec![]);
        let gt = ground_truth(&scene, 24, 16, &params(32));
        assert!(gt.hit_count() > 24 * 16 / 2);
        let a = Vec3::new(0.5, 0.6, 0.7);
        let expected = a * (scene.sun.color / PI + scene.sky);
        for i in 0..gt.depth.len() {
            if !gt.is_hit(i) {
                assert_eq!(gt.color[i], scene.sky);
                assert_eq!(gt.depth[i], f32::INFINITY);
                continue;
            }
            assert_eq!(gt.visibility[i], 1.0, "pixel {i}");
            assert!((gt.direct[i] - expected).abs().max_element() < 1e-5);
            assert_eq!(gt.indirect[i], Vec3::ZERO);
            assert_eq!(gt.color[i], gt.direct[i] + gt.indirect[i]);
            // Plane normal +y seen from above and in front: view-space y > 0, z > 0.
            assert!(gt.normal[i].y > 0.0 && gt.normal[i].z > 0.0);
            assert!(gt.depth[i] > 0.1 && gt.depth[i] < 100.0);
        }
        // The centre pixel ray hits the origin: depth = distance to the target.
        let centre = ground_truth(&scene, 1, 1, &params(0));
        assert!((centre.depth[0] - 32f32.sqrt()).abs() < 1e-4);
    }

    #[test]
    fn crease_between_box_and_floor_is_occluded() {
        let cube = Object {
            name: "cube".into(),
            mesh: box_on_floor(Vec3::ZERO, Vec3::splat(2.0), 0.0),
            albedo: Vec3::splat(0.8),
        };
        let scene = plane_scene(vec![cube]);
        let tracer = Tracer::new(&scene);
        let p = params(256);
        let at_crease = tracer.visibility_at(Vec3::new(1.01, 0.0, 0.0), Vec3::Y, &p);
        let on_wall = tracer.visibility_at(Vec3::new(1.0, 0.01, 0.0), Vec3::X, &p);
        let far_away = tracer.visibility_at(Vec3::new(6.0, 0.0, 0.0), Vec3::Y, &p);
        let on_top = tracer.visibility_at(Vec3::new(0.0, 2.0, 0.0), Vec3::Y, &p);
        // An infinite wall at the edge blocks half the hemisphere: cosine-weighted 0.5.
        assert!(at_crease < 0.75 && at_crease > 0.4, "crease {at_crease}");
        assert!(on_wall < 0.75 && on_wall > 0.4, "wall {on_wall}");
        assert_eq!(far_away, 1.0);
        assert_eq!(on_top, 1.0);
        // And in a render, the pixels nearest the box are darker than the open floor.
        let gt = tracer.render(&scene.camera, 32, 24, &params(32));
        let min_vis = gt
            .visibility
            .iter()
            .zip(&gt.depth)
            .filter(|(_, d)| d.is_finite())
            .map(|(v, _)| *v)
            .fold(1.0f32, f32::min);
        assert!(min_vis < 0.8, "min visibility {min_vis}");
        assert!(!gt.has_non_finite());
    }

    #[test]
    fn deterministic_for_a_seed() {
        let scene = crate::builtin("contact").unwrap();
        let a = ground_truth(&scene, 20, 12, &params(8));
        let b = ground_truth(&scene, 20, 12, &params(8));
        assert_eq!(a, b);
        let c = ground_truth(
            &scene,
            20,
            12,
            &GroundTruthParams {
                seed: 7,
                ..params(8)
            },
        );
        assert_ne!(a.visibility, c.visibility);
        assert_eq!(a.depth, c.depth);
    }

    #[test]
    fn no_nan_for_odd_parameters() {
        let scene = crate::builtin("cornell").unwrap();
        for p in [
            params(0),
            GroundTruthParams {
                radius: f32::NAN,
                ..params(4)
            },
            GroundTruthParams {
                radius: -1.0,
                ..params(4)
            },
            GroundTruthParams {
                radius: f32::INFINITY,
                ..params(4)
            },
            GroundTruthParams {
                unbounded_sky_occlusion: true,
                ..params(4)
            },
        ] {
            let gt = ground_truth(&scene, 16, 9, &p);
            assert!(!gt.has_non_finite(), "{p:?}");
            assert!(gt.visibility.iter().all(|v| (0.0..=1.0).contains(v)));
        }
        let empty = ground_truth(&scene, 0, 0, &params(4));
        assert!(empty.depth.is_empty());
    }

    #[test]
    fn unbounded_sky_occlusion_darkens_the_closed_room() {
        let scene = crate::builtin("cornell").unwrap();
        let local = ground_truth(&scene, 16, 9, &params(16));
        let global = ground_truth(
            &scene,
            16,
            9,
            &GroundTruthParams {
                unbounded_sky_occlusion: true,
                ..params(16)
            },
        );
        assert_eq!(local.visibility, global.visibility);
        let sum = |g: &GroundTruth| g.direct.iter().map(|c| c.element_sum()).sum::<f32>();
        assert!(sum(&global) < sum(&local));
    }

    #[test]
    fn srgb_encoding_clamps() {
        let out = to_srgb8(&[Vec3::new(-1.0, 0.5, 2.0), Vec3::splat(f32::NAN)]);
        assert_eq!(out[0][0], 0);
        assert_eq!(out[0][2], 255);
        assert!((186..=189).contains(&out[0][1]));
        assert_eq!(out[1], [0, 0, 0]);
    }
}
