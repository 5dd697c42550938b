//! A CPU ray tracer producing the ground truth that SSDO approximates.
//!
//! Per pixel (pixel-centre primary rays, row-major, top row first) it computes depth,
//! view-space normal, albedo, local visibility and the light of one model, the one the
//! GPU methods approximate from their G-buffer. With `a` the albedo, `n` the unit shading
//! normal, `L` and `E` the sun's direction and irradiance, `L_sky` the uniform sky
//! radiance, `r` the radius and `[.]` an indicator, every point `x` has
//!
//! ```text
//! direct_G(x) = a(x)/pi * E * max(n.L, 0) + a(x) * L_sky                 (the G-buffer's direct colour)
//! V_r(x)      = (1/pi) * integral over the hemisphere of [no hit within r] cos(theta) dw
//! final(x)    = a(x)/pi * E * max(n.L, 0) + a(x) * L_sky * V_r(x) + indirect(x)
//! indirect(x) = a(x)/pi * integral over the hemisphere of [first hit y within r] direct_G(y) cos(theta) dw
//! ```
//!
//! The sun is unshadowed, as in the raster G-buffer (it has no shadow map); the sky is
//! occluded by `V_r` (eq. 5); the bounce (eq. 6) radiates each hit point's G-buffer direct
//! colour (its albedo and shading normal, unshadowed sun, unoccluded sky). Two switches in
//! [`GroundTruthParams`] change this: `shadowed_sun` shadow-tests the sun wherever it appears
//! (in `final` and in `direct_G` of the senders), and `unbounded_sky_occlusion` replaces
//! `V_r` in the sky term by the fraction of rays that escape the scene. Both integrals are
//! estimated with the same cosine-distributed rays (`pi * mean` of the integrand over cos).

use std::f32::consts::PI;
use std::sync::atomic::{AtomicU32, Ordering};

use glam::{Mat3, Vec3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bvh::{Bvh, Ray};
use crate::camera::Camera;
use crate::mesh::Triangle;
use crate::sampling::{RotatedHammersley, cosine_hemisphere, mix64, orthonormal_basis};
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
    /// When true the sun is shadow-tested both in the direct term and in the senders'
    /// radiance (`direct_G`), a second convention that needs a shadow-mapped G-buffer; when
    /// false (default) the sun is unshadowed everywhere, like the raster G-buffer.
    #[serde(default)]
    pub shadowed_sun: bool,
}

impl Default for GroundTruthParams {
    fn default() -> Self {
        GroundTruthParams {
            samples: 64,
            radius: 1.0,
            seed: 0x55D0_5EED,
            unbounded_sky_occlusion: false,
            shadowed_sun: false,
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
    /// The model's direct part `a/pi * E * max(n.L, 0) + a * L_sky * V_r` (sun shadow-tested
    /// only with `shadowed_sun`; `V_r` replaced by the escaping fraction with
    /// `unbounded_sky_occlusion`); the sky colour for sky pixels.
    pub direct: Vec<Vec3>,
    /// One diffuse bounce: `a/pi` times the cosine-weighted integral of the senders'
    /// `direct_G` over first hits within the radius.
    pub indirect: Vec<Vec3>,
    /// `direct + indirect` (the sky colour for sky pixels).
    pub color: Vec<Vec3>,
    /// `direct_G = a/pi * E * max(n.L, 0) + a * L_sky`: the direct colour the rasteriser
    /// should write to the G-buffer (sun shadow-tested only with `shadowed_sun`); the sky
    /// colour for sky pixels.
    pub direct_gbuffer: Vec<Vec3>,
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
                &self.direct_gbuffer,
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

    /// Sun irradiance `E * max(n.L, 0)` about the shading normal, times the shadow test when
    /// `shadowed`.
    fn sun_irradiance(&self, hit: &SurfaceHit, shadowed: bool) -> Vec3 {
        let n_dot_l = hit.shading_normal.dot(self.sun_direction).max(0.0);
        if n_dot_l <= 0.0 || (shadowed && !self.sun_visible(hit)) {
            Vec3::ZERO
        } else {
            self.sun_color * n_dot_l
        }
    }

    /// The G-buffer direct colour of a surface point, `direct_G = a/pi * E * max(n.L, 0) +
    /// a * L_sky` (sun shadow-tested when `shadowed`): what a sender radiates in the bounce.
    pub fn gbuffer_radiance(&self, hit: &SurfaceHit, shadowed: bool) -> Vec3 {
        if hit.albedo == Vec3::ZERO {
            return Vec3::ZERO;
        }
        hit.albedo * (self.sun_irradiance(hit, shadowed) * (1.0 / PI) + self.sky)
    }

    /// Samples the cosine hemisphere about `hit.shading_normal` with `params.samples` rays
    /// from the pattern for `stream` (a pixel index in [`Tracer::render`]).
    pub fn hemisphere(
        &self,
        hit: &SurfaceHit,
        params: &GroundTruthParams,
        stream: u64,
    ) -> HemisphereResult {
        self.hemisphere_sums(hit, params, stream).result()
    }

    /// The counts behind [`Tracer::hemisphere`], so batches with different seeds can be summed.
    fn hemisphere_sums(
        &self,
        hit: &SurfaceHit,
        params: &GroundTruthParams,
        stream: u64,
    ) -> HemisphereSums {
        let radius = sanitize_radius(params.radius);
        let n = hit.shading_normal;
        let origin = hit.position + hit.geometric_normal * self.epsilon;
        let (t, b) = orthonormal_basis(n);
        let pattern = RotatedHammersley::new(params.samples, params.seed, stream);
        let mut sums = HemisphereSums {
            samples: params.samples,
            ..Default::default()
        };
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
                    sums.open_local += 1;
                    sums.open_sky += 1;
                }
                Some(h) if h.t > radius => sums.open_local += 1,
                Some(h) => sums.bounce += self.gbuffer_radiance(&h, params.shadowed_sun),
            }
        }
        sums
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
        let (primary, sums) = self.first_batch(camera, width, height, params, &|_| {});
        self.finish(width, height, &primary, &sums)
    }

    /// Primary rays plus one hemisphere batch of `params.samples` rays per pixel, rows in
    /// parallel; `progress` hears of every finished row (pass 0).
    fn first_batch(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        params: &GroundTruthParams,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> (Vec<Option<Primary>>, Vec<HemisphereSums>) {
        let view_rot = Mat3::from_mat4(camera.view());
        let forward = camera.forward();
        let done = AtomicU32::new(0);
        let rows: Vec<Vec<(Option<Primary>, HemisphereSums)>> = (0..height)
            .into_par_iter()
            .map(|y| {
                let row = (0..width)
                    .map(|x| {
                        let dir = camera.pixel_ray_direction(x, y, width, height);
                        let stream = y as u64 * width as u64 + x as u64;
                        let p = self.primary(camera, forward, view_rot, dir, params);
                        let s = p
                            .map(|p| self.hemisphere_sums(&p.hit, params, stream))
                            .unwrap_or_default();
                        (p, s)
                    })
                    .collect();
                report_row(&done, height, 0, params.samples, progress);
                row
            })
            .collect();
        rows.into_iter().flatten().unzip()
    }

    /// Adds an independent batch of `params.samples` rays per pixel (pattern seeded by
    /// `params.seed`) to `sums`; `progress` reports `pass` and `samples_after`.
    #[allow(clippy::too_many_arguments)]
    fn add_batch(
        &self,
        width: u32,
        primary: &[Option<Primary>],
        sums: &mut [HemisphereSums],
        params: &GroundTruthParams,
        pass: u32,
        samples_after: u32,
        progress: &(dyn Fn(Progress) + Sync),
    ) {
        if width == 0 || primary.is_empty() {
            return;
        }
        let w = width as usize;
        let height = (primary.len() / w) as u32;
        let done = AtomicU32::new(0);
        sums.par_chunks_mut(w)
            .zip(primary.par_chunks(w))
            .enumerate()
            .for_each(|(y, (s_row, p_row))| {
                for (x, (s, p)) in s_row.iter_mut().zip(p_row).enumerate() {
                    if let Some(p) = p {
                        let stream = (y * w + x) as u64;
                        s.add(&self.hemisphere_sums(&p.hit, params, stream));
                    }
                }
                report_row(&done, height, pass, samples_after, progress);
            });
    }

    /// The buffers from primary hits and summed hemisphere counts.
    fn finish(
        &self,
        width: u32,
        height: u32,
        primary: &[Option<Primary>],
        sums: &[HemisphereSums],
    ) -> GroundTruth {
        let n = primary.len();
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
            direct_gbuffer: Vec::with_capacity(n),
        };
        for (p, s) in primary.iter().zip(sums) {
            let Some(p) = p else {
                gt.depth.push(f32::INFINITY);
                gt.normal.push(Vec3::ZERO);
                gt.albedo.push(Vec3::ZERO);
                gt.visibility.push(1.0);
                gt.direct.push(self.sky);
                gt.indirect.push(Vec3::ZERO);
                gt.color.push(self.sky);
                gt.direct_gbuffer.push(self.sky);
                continue;
            };
            let h = s.result();
            let a = p.hit.albedo;
            let sun = p.sun * (1.0 / PI);
            // a/pi * (E max(n.L,0) + integral of L_sky * V * cos), the integral = pi L_sky V.
            let direct = a * (sun + self.sky * h.sky_open);
            // a/pi * integral of direct_G(y) cos, estimated with cosine sampling as pi * mean.
            let indirect = a * h.bounce;
            gt.depth.push(p.depth);
            gt.normal.push(p.normal);
            gt.albedo.push(a);
            gt.visibility.push(h.visibility);
            gt.direct.push(direct);
            gt.indirect.push(indirect);
            gt.color.push(direct + indirect);
            gt.direct_gbuffer.push(a * (sun + self.sky));
        }
        gt
    }

    /// The primary hit along `dir` within the camera's near and far planes.
    fn primary(
        &self,
        camera: &Camera,
        forward: Vec3,
        view_rot: Mat3,
        dir: Vec3,
        params: &GroundTruthParams,
    ) -> Option<Primary> {
        // Clip against the near and far planes like the rasteriser does.
        let cos_f = dir.dot(forward);
        if cos_f.is_nan() || cos_f <= 1e-6 {
            return None;
        }
        let ray = Ray {
            origin: camera.eye,
            dir,
        };
        let hit = self.trace(&ray, camera.near / cos_f, camera.far / cos_f)?;
        Some(Primary {
            hit,
            depth: hit.t * cos_f,
            normal: (view_rot * hit.shading_normal).normalize_or_zero(),
            sun: self.sun_irradiance(&hit, params.shadowed_sun),
        })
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
    /// Mean over all samples of the senders' `direct_G` ([`Tracer::gbuffer_radiance`]) at
    /// first hits within the radius, zero for the other samples (multiply by the receiver
    /// albedo for the indirect term).
    pub bounce: Vec3,
}

/// Per-pixel counts over one or more batches of hemisphere rays.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct HemisphereSums {
    samples: u32,
    open_local: u32,
    open_sky: u32,
    bounce: Vec3,
}

impl HemisphereSums {
    fn add(&mut self, other: &HemisphereSums) {
        self.samples += other.samples;
        self.open_local += other.open_local;
        self.open_sky += other.open_sky;
        self.bounce += other.bounce;
    }

    /// Means over all samples; no samples give visibility 1 and no bounce.
    fn result(&self) -> HemisphereResult {
        if self.samples == 0 {
            return HemisphereResult {
                visibility: 1.0,
                sky_open: 1.0,
                bounce: Vec3::ZERO,
            };
        }
        let inv = 1.0 / self.samples as f32;
        HemisphereResult {
            visibility: self.open_local as f32 * inv,
            sky_open: self.open_sky as f32 * inv,
            bounce: self.bounce * inv,
        }
    }
}

/// What a pixel's primary ray found.
#[derive(Debug, Clone, Copy)]
struct Primary {
    hit: SurfaceHit,
    depth: f32,
    /// View-space shading normal.
    normal: Vec3,
    /// `E * max(n.L, 0)` (shadow-tested with `shadowed_sun`).
    sun: Vec3,
}

/// Counts one finished row and tells `progress`.
fn report_row(
    done: &AtomicU32,
    total_rows: u32,
    pass: u32,
    samples: u32,
    progress: &(dyn Fn(Progress) + Sync),
) {
    let done_rows = done.fetch_add(1, Ordering::Relaxed) + 1;
    progress(Progress {
        done_rows,
        total_rows,
        samples,
        pass,
    });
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

/// Default RMS visibility noise for [`ground_truth_adaptive`]: 1%, well below the few-percent
/// errors the screen-space methods show against the truth, so its noise does not blur a comparison.
pub const DEFAULT_TARGET_NOISE: f32 = 0.01;

/// Version of the tracer's output, part of every [`crate::truth_cache`] key: bump it with any
/// change that alters a buffer the tracer produces. 2: one light model (unshadowed sun,
/// sky occluded by `V_r`, senders radiate their G-buffer `direct_G`), `direct_gbuffer`.
pub const TRACER_VERSION: u32 = 2;

/// The visibility noise of a render made with `samples` rays per pixel: per hit pixel the
/// standard error `sqrt(v (1 - v) / N)` of a mean of `N` cosine-sampled binary rays, as an
/// RMS over hit pixels (0 without hit pixels). For the stratified patterns used here it
/// is an upper bound on the typical error.
pub fn visibility_noise(truth: &GroundTruth, samples: u32) -> f32 {
    let n = samples.max(1) as f64;
    let (mut sum, mut count) = (0.0f64, 0usize);
    for (v, d) in truth.visibility.iter().zip(&truth.depth) {
        if d.is_finite() {
            let v = *v as f64;
            sum += v * (1.0 - v) / n;
            count += 1;
        }
    }
    (sum / count.max(1) as f64).sqrt() as f32
}

/// Where [`ground_truth_adaptive`] is: called after every finished row of every pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// Rows of this pass finished so far (rows finish in any order).
    pub done_rows: u32,
    /// Rows in a pass (the image height).
    pub total_rows: u32,
    /// Rays per pixel once this pass is done.
    pub samples: u32,
    /// 0 for the first pass (primary rays and `params.samples` rays), then 1, 2, ...
    pub pass: u32,
}

/// The result of [`ground_truth_adaptive`].
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveTruth {
    /// The render, with `samples` rays per pixel.
    pub truth: GroundTruth,
    /// Rays per pixel in `truth`.
    pub samples: u32,
    /// Its [`visibility_noise`].
    pub noise: f32,
    /// True when `noise <= target_noise`.
    pub reached: bool,
}

/// Seed of the `pass`-th batch: the params' seed first, then independent derived seeds.
fn batch_seed(seed: u64, pass: u32) -> u64 {
    if pass == 0 {
        seed
    } else {
        mix64(seed ^ mix64(0xBA7C_0000_0000 | pass as u64))
    }
}

/// Renders with `params.samples` rays per pixel, then while the [`visibility_noise`] is
/// above `target_noise` and fewer than `max_samples` rays were cast, doubles the rays per
/// pixel (capped at `max_samples`) by adding an independent batch with a derived seed and
/// averaging. Deterministic for the same inputs; with no extra batch the truth equals
/// [`Tracer::render`]. Primary rays are traced once.
#[allow(clippy::too_many_arguments)]
pub fn ground_truth_adaptive(
    tracer: &Tracer,
    camera: &Camera,
    width: u32,
    height: u32,
    params: &GroundTruthParams,
    target_noise: f32,
    max_samples: u32,
    progress: &(dyn Fn(Progress) + Sync),
) -> AdaptiveTruth {
    let (primary, mut sums) = tracer.first_batch(camera, width, height, params, progress);
    let mut samples = params.samples;
    let mut truth = tracer.finish(width, height, &primary, &sums);
    let mut noise = visibility_noise(&truth, samples);
    let mut pass = 0;
    // A NaN target is never reached: refine up to `max_samples`.
    let reached = |noise: f32| noise <= target_noise;
    while !reached(noise) && samples < max_samples {
        pass += 1;
        let extra = samples.max(1).min(max_samples - samples);
        let batch = GroundTruthParams {
            samples: extra,
            seed: batch_seed(params.seed, pass),
            ..*params
        };
        tracer.add_batch(
            width,
            &primary,
            &mut sums,
            &batch,
            pass,
            samples + extra,
            progress,
        );
        samples += extra;
        truth = tracer.finish(width, height, &primary, &sums);
        noise = visibility_noise(&truth, samples);
    }
    AdaptiveTruth {
        truth,
        samples,
        noise,
        reached: reached(noise),
    }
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
            radius: None,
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
            // Unoccluded: the model's direct part equals the G-buffer's direct colour.
            assert_eq!(gt.direct_gbuffer[i], gt.direct[i]);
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

    // ---- The light model, per pixel ------------------------------------------------------

    /// `plane_scene`'s scene with other objects, sun and sky (no new `Scene` literal).
    fn scene_of(objects: Vec<Object>, sun: DirectionalLight, sky: Vec3) -> Scene {
        let mut scene = plane_scene(vec![]);
        scene.objects = objects;
        scene.sun = sun;
        scene.sky = sky;
        scene
    }

    fn object(name: &str, mesh: crate::mesh::Mesh, albedo: Vec3) -> Object {
        Object {
            name: name.into(),
            mesh,
            albedo,
        }
    }

    /// A horizontal square of half-size `half` at height `y`, facing +y.
    fn horizontal(y: f32, half: f32) -> crate::mesh::Mesh {
        quad(
            Vec3::new(-half, y, -half),
            Vec3::Z * (2.0 * half),
            Vec3::X * (2.0 * half),
        )
    }

    fn box_scene(sun: Vec3) -> Scene {
        let mut scene = plane_scene(vec![object(
            "cube",
            box_on_floor(Vec3::ZERO, Vec3::splat(2.0), 0.3),
            Vec3::new(0.9, 0.3, 0.2),
        )]);
        scene.sun = DirectionalLight::new(sun, Vec3::new(3.0, 2.5, 2.0));
        scene
    }

    #[test]
    fn every_pixel_follows_the_light_model() {
        let scene = box_scene(Vec3::new(1.0, 1.2, 0.6));
        let tracer = Tracer::new(&scene);
        let p = GroundTruthParams {
            radius: 1.5,
            ..params(32)
        };
        let gt = tracer.render(&scene.camera, 40, 30, &p);
        let view_rot = Mat3::from_mat4(scene.camera.view());
        let l_view = view_rot * scene.sun.direction;
        let (e, sky) = (scene.sun.color, scene.sky);
        let mut bounced = 0;
        for i in 0..gt.depth.len() {
            if !gt.is_hit(i) {
                assert_eq!(gt.direct_gbuffer[i], sky);
                assert_eq!(gt.color[i], sky);
                continue;
            }
            let a = gt.albedo[i];
            let sun = e / PI * gt.normal[i].dot(l_view).max(0.0);
            let g = a * (sun + sky);
            let d = a * (sun + sky * gt.visibility[i]);
            assert!(
                (gt.direct_gbuffer[i] - g).abs().max_element() < 1e-4,
                "pixel {i}"
            );
            assert!((gt.direct[i] - d).abs().max_element() < 1e-4, "pixel {i}");
            assert_eq!(gt.color[i], gt.direct[i] + gt.indirect[i]);
            // The bounce only comes from blocked directions, each sending at most
            // max(direct_G) over the scene (albedo <= 1 times E/pi + sky).
            let most = (e / PI + sky) * (1.0 - gt.visibility[i]) + 1e-5;
            assert!(gt.indirect[i].cmple(a * most).all(), "pixel {i}");
            if gt.indirect[i].max_element() > 0.0 {
                bounced += 1;
            }
        }
        assert!(bounced > 20, "only {bounced} pixels receive a bounce");

        // The shadowed convention: never brighter, and darker in the box's shadow.
        let shadowed = tracer.render(
            &scene.camera,
            40,
            30,
            &GroundTruthParams {
                shadowed_sun: true,
                ..p
            },
        );
        assert_eq!(shadowed.visibility, gt.visibility);
        let mut in_shadow = 0;
        for i in 0..gt.depth.len() {
            assert!(shadowed.direct[i].cmple(gt.direct[i]).all());
            assert!(shadowed.direct_gbuffer[i].cmple(gt.direct_gbuffer[i]).all());
            assert!(shadowed.indirect[i].cmple(gt.indirect[i]).all());
            if gt.is_hit(i) {
                let lost = gt.direct_gbuffer[i] - shadowed.direct_gbuffer[i];
                assert!(
                    (lost - (gt.direct[i] - shadowed.direct[i]))
                        .abs()
                        .max_element()
                        < 1e-5
                );
                if lost.max_element() > 1e-3 {
                    in_shadow += 1;
                }
            }
        }
        assert!(
            in_shadow > 20,
            "only {in_shadow} pixels in the box's shadow"
        );
    }

    // ---- Closed forms ----------------------------------------------------------------------

    const N: u32 = 4096;

    fn closed_form_params(radius: f32) -> GroundTruthParams {
        GroundTruthParams {
            samples: N,
            radius,
            seed: 0x00C1_05ED,
            ..Default::default()
        }
    }

    fn up_hit(position: Vec3) -> SurfaceHit {
        SurfaceHit {
            t: 0.0,
            position,
            geometric_normal: Vec3::Y,
            shading_normal: Vec3::Y,
            albedo: Vec3::ONE,
        }
    }

    /// Standard error of a mean of `N` binary rays with probability `v`.
    fn std_err(v: f64) -> f64 {
        (v * (1.0 - v) / N as f64).sqrt()
    }

    /// Asserts `measured` within 3 standard errors of `expected` (exact where that is 0).
    fn assert_within_3se(what: &str, measured: f64, expected: f64, se: f64) {
        let dev = (measured - expected).abs();
        eprintln!(
            "{what}: measured {measured:.5}, expected {expected:.5}, 3 SE {:.5}",
            3.0 * se
        );
        assert!(
            dev <= 3.0 * se + 1e-6,
            "{what}: {measured} vs {expected} (3 SE = {})",
            3.0 * se
        );
    }

    /// Cosine-weighted visibility at a floor point a distance `d` from an infinite wall with
    /// radius `r`. Cosine sampling projects to a uniform point of the unit disk (Malley), a
    /// direction hits the wall within r iff its horizontal component towards the wall exceeds
    /// c = d / r, so the occluded part is a circular segment: (acos c - c sqrt(1 - c^2)) / pi.
    fn wall_visibility(d: f64, r: f64) -> f64 {
        let c = (d / r).min(1.0);
        1.0 - (c.acos() - c * (1.0 - c * c).sqrt()) / std::f64::consts::PI
    }

    /// The same by midpoint quadrature over (theta, phi): (1/pi) sum [open] cos sin dtheta dphi.
    fn wall_visibility_quadrature(d: f64, r: f64) -> f64 {
        let (nt, np) = (1500, 1500);
        let (dt, dp) = (
            std::f64::consts::FRAC_PI_2 / nt as f64,
            std::f64::consts::TAU / np as f64,
        );
        let mut sum = 0.0;
        for i in 0..nt {
            let theta = (i as f64 + 0.5) * dt;
            let (s, c) = theta.sin_cos();
            for j in 0..np {
                let towards_wall = s * ((j as f64 + 0.5) * dp).cos();
                let blocked = towards_wall > 0.0 && d / towards_wall < r;
                if !blocked {
                    sum += c * s;
                }
            }
        }
        sum * dt * dp / std::f64::consts::PI
    }

    #[test]
    fn open_infinite_plane_is_fully_visible_without_bounce() {
        let scene = scene_of(
            vec![object("floor", horizontal(0.0, 5e3), Vec3::splat(0.5))],
            DirectionalLight::new(Vec3::new(0.3, 1.0, 0.2), Vec3::ONE),
            Vec3::splat(0.5),
        );
        let tracer = Tracer::new(&scene);
        for unbounded in [false, true] {
            let p = GroundTruthParams {
                unbounded_sky_occlusion: unbounded,
                ..closed_form_params(1e6)
            };
            for pos in [Vec3::ZERO, Vec3::new(123.0, 0.0, -77.0)] {
                let h = tracer.hemisphere(&up_hit(pos), &p, 3);
                assert_eq!(h.visibility, 1.0);
                assert_eq!(h.sky_open, 1.0);
                assert_eq!(h.bounce, Vec3::ZERO);
                assert_eq!(tracer.visibility_at(pos, Vec3::Y, &p), 1.0);
            }
        }
    }

    #[test]
    fn foot_of_an_infinite_wall_sees_half_the_cosine_hemisphere() {
        let scene = scene_of(
            vec![
                object("floor", horizontal(0.0, 5e3), Vec3::splat(0.5)),
                object(
                    "wall",
                    quad(Vec3::new(0.0, 0.0, -5e3), Vec3::Y * 1e4, Vec3::Z * 1e4),
                    Vec3::splat(0.5),
                ),
            ],
            DirectionalLight::new(Vec3::Y, Vec3::ONE),
            Vec3::splat(0.5),
        );
        let tracer = Tracer::new(&scene);
        for (k, seed) in [1u64, 2, 3].into_iter().enumerate() {
            let p = GroundTruthParams {
                seed,
                ..closed_form_params(1e6)
            };
            let v = tracer.visibility_at(Vec3::new(1e-2, 0.0, 0.0), Vec3::Y, &p) as f64;
            assert_within_3se(&format!("wall foot #{k}"), v, 0.5, std_err(0.5));
        }
    }

    #[test]
    fn floor_near_an_infinite_wall_matches_the_circular_segment() {
        for (d, r) in [
            (0.5f32, 1.0f32),
            (1.0, 4.0),
            (2.0, 2.5),
            (0.2, 0.21),
            (3.0, 2.0),
        ] {
            let expected = wall_visibility(d as f64, r as f64);
            let quadrature = wall_visibility_quadrature(d as f64, r as f64);
            assert!(
                (expected - quadrature).abs() < 2e-3,
                "{expected} vs {quadrature}"
            );
            let scene = scene_of(
                vec![
                    object("floor", horizontal(0.0, 100.0), Vec3::splat(0.5)),
                    object(
                        "wall",
                        quad(Vec3::new(-d, 0.0, -100.0), Vec3::Y * 100.0, Vec3::Z * 200.0),
                        Vec3::splat(0.5),
                    ),
                ],
                DirectionalLight::new(Vec3::Y, Vec3::ONE),
                Vec3::splat(0.5),
            );
            let tracer = Tracer::new(&scene);
            let v = tracer.visibility_at(Vec3::ZERO, Vec3::Y, &closed_form_params(r)) as f64;
            assert_within_3se(&format!("wall d={d} r={r}"), v, expected, std_err(expected));
        }
    }

    /// Floor (albedo 0.4, 0.5, 0.6) at y = 0 and ceiling (albedo 0.8, 0.6, 0.2) at y = h.
    fn plates(h: f32, sun: Vec3) -> (Scene, Vec3, Vec3) {
        let ceiling_albedo = Vec3::new(0.8, 0.6, 0.2);
        let scene = scene_of(
            vec![
                object("floor", horizontal(0.0, 50.0), Vec3::new(0.4, 0.5, 0.6)),
                object("ceiling", horizontal(h, 50.0), ceiling_albedo),
            ],
            DirectionalLight::new(sun, Vec3::new(2.0, 3.0, 4.0)),
            Vec3::new(0.3, 0.2, 0.1),
        );
        let sky = scene.sky;
        (scene, ceiling_albedo, sky)
    }

    #[test]
    fn parallel_planes_have_visibility_h_over_r_squared_and_a_uniform_bounce() {
        let h = 1.0f32;
        for r in [1.25f32, 2.0, 4.0] {
            // Sun from above: the ceiling's underside faces away, so it sends only sky.
            let (scene, a_c, sky) = plates(h, Vec3::Y);
            let tracer = Tracer::new(&scene);
            // Secondary rays start `epsilon` above the floor.
            let gap = (h - tracer.epsilon) as f64;
            let v_exact = (gap / r as f64).powi(2);
            let p = closed_form_params(r);
            let res = tracer.hemisphere(&up_hit(Vec3::ZERO), &p, 11);
            let v = res.visibility as f64;
            assert_within_3se(
                &format!("plates h/r={}", h / r),
                v,
                v_exact,
                std_err(v_exact),
            );
            let l = a_c * sky;
            for c in 0..3 {
                let expected = l[c] as f64 * (1.0 - v_exact);
                let se = l[c] as f64 * std_err(v_exact);
                assert_within_3se(
                    &format!("  bounce[{c}]"),
                    res.bounce[c] as f64,
                    expected,
                    se,
                );
            }
            // Each blocked ray carries exactly L: the bounce is L (1 - V) of the same rays.
            assert!(
                (res.bounce - l * (1.0 - res.visibility))
                    .abs()
                    .max_element()
                    < 1e-5
            );

            // Sun from below: the underside sends a_c (E/pi + sky) unshadowed, but only
            // a_c sky when the sun is shadow-tested (the floor blocks it).
            let (scene, a_c, sky) = plates(h, -Vec3::Y);
            let tracer = Tracer::new(&scene);
            for (shadowed_sun, l) in [
                (false, a_c * (scene.sun.color / PI + sky)),
                (true, a_c * sky),
            ] {
                let p = GroundTruthParams {
                    shadowed_sun,
                    ..closed_form_params(r)
                };
                let res = tracer.hemisphere(&up_hit(Vec3::ZERO), &p, 11);
                for c in 0..3 {
                    let expected = l[c] as f64 * (1.0 - v_exact);
                    let se = l[c] as f64 * std_err(v_exact);
                    let what = format!("  sun below, shadowed {shadowed_sun}, bounce[{c}]");
                    assert_within_3se(&what, res.bounce[c] as f64, expected, se);
                }
            }
        }
    }

    #[test]
    fn parallel_planes_in_a_render_follow_the_model() {
        // A camera between the plates looking at the floor; sun from above.
        let (mut scene, a_c, sky) = plates(1.0, Vec3::new(0.2, 1.0, 0.1));
        scene.camera = Camera {
            eye: Vec3::new(0.0, 0.9, 0.0),
            target: Vec3::new(0.3, 0.0, -0.2),
            up: Vec3::Z,
            fov_y_radians: 0.6,
            near: 0.01,
            far: 10.0,
        };
        let tracer = Tracer::new(&scene);
        let r = 2.0;
        let gt = tracer.render(&scene.camera, 8, 6, &closed_form_params(r));
        let v_exact = ((1.0 - tracer.epsilon) / r).powi(2);
        let a_f = Vec3::new(0.4, 0.5, 0.6);
        let sun = scene.sun.color / PI * scene.sun.direction.y;
        let l = a_c * sky;
        assert_eq!(gt.hit_count(), 48);
        let sum_v: f32 = gt.visibility.iter().sum();
        let mean_v = (sum_v / 48.0) as f64;
        // The mean over 48 pixels' independent patterns: standard error / sqrt(48).
        let se = std_err(v_exact as f64) / 48f64.sqrt();
        assert_within_3se("render plates mean V", mean_v, v_exact as f64, se);
        for i in 0..48 {
            assert_eq!(gt.albedo[i], a_f);
            assert!(
                (gt.direct_gbuffer[i] - a_f * (sun + sky))
                    .abs()
                    .max_element()
                    < 1e-5
            );
            let direct = a_f * (sun + sky * gt.visibility[i]);
            assert!((gt.direct[i] - direct).abs().max_element() < 1e-5);
            let indirect = a_f * l * (1.0 - gt.visibility[i]);
            assert!((gt.indirect[i] - indirect).abs().max_element() < 1e-5);
        }
        // Unbounded sky occlusion: the plates are 50 wide, so almost nothing escapes.
        let closed = tracer.render(
            &scene.camera,
            8,
            6,
            &GroundTruthParams {
                unbounded_sky_occlusion: true,
                ..closed_form_params(r)
            },
        );
        assert_eq!(closed.visibility, gt.visibility);
        assert_eq!(closed.indirect, gt.indirect);
        for i in 0..48 {
            assert!((closed.direct[i] - a_f * sun).abs().max_element() < 0.01 * sky.max_element());
        }
    }

    // ---- Noise and adaptive sampling -------------------------------------------------------

    #[test]
    fn visibility_noise_is_the_binomial_standard_error_over_hit_pixels() {
        let scene = plane_scene(vec![]);
        let mut gt = ground_truth(&scene, 3, 1, &params(0));
        gt.depth = vec![1.0, 2.0, f32::INFINITY];
        gt.visibility = vec![0.5, 1.0, 0.3];
        let expected = (0.25f64 / 100.0 / 2.0).sqrt() as f32;
        assert!((visibility_noise(&gt, 100) - expected).abs() < 1e-7);
        assert_eq!(visibility_noise(&gt, 0), (0.25f32 / 2.0).sqrt());
        gt.depth = vec![f32::INFINITY; 3];
        assert_eq!(visibility_noise(&gt, 100), 0.0);
    }

    #[test]
    fn adaptive_doubles_until_the_target_and_is_deterministic() {
        let scene = crate::builtin("contact").unwrap();
        let tracer = Tracer::new(&scene);
        let p = params(8);
        let calls = std::sync::Mutex::new(Vec::new());
        let record = |pr: Progress| calls.lock().unwrap().push(pr);
        let run = |progress: &(dyn Fn(Progress) + Sync)| {
            ground_truth_adaptive(&tracer, &scene.camera, 24, 16, &p, 0.02, 1024, progress)
        };
        let a = run(&record);
        assert!(a.reached && a.noise <= 0.02, "{} at {}", a.noise, a.samples);
        assert!(
            a.samples > 8 && a.samples.is_power_of_two(),
            "{}",
            a.samples
        );
        assert_eq!(a.noise, visibility_noise(&a.truth, a.samples));
        assert!(!a.truth.has_non_finite());
        let calls = calls.into_inner().unwrap();
        let passes = a.samples.trailing_zeros() - 3 + 1;
        assert_eq!(calls.len(), (16 * passes) as usize);
        for pass in 0..passes {
            let of_pass: Vec<_> = calls.iter().filter(|c| c.pass == pass).collect();
            assert_eq!(of_pass.len(), 16);
            assert!(
                of_pass
                    .iter()
                    .all(|c| c.total_rows == 16 && c.samples == 8 << pass)
            );
            assert_eq!(of_pass.iter().map(|c| c.done_rows).max(), Some(16));
        }
        // The pass before the last was still above the target.
        let before = ground_truth_adaptive(
            &tracer,
            &scene.camera,
            24,
            16,
            &p,
            0.0,
            a.samples / 2,
            &|_| {},
        );
        assert!(before.noise > 0.02);
        let b = run(&|_| {});
        assert_eq!(a, b);
    }

    #[test]
    fn adaptive_accumulates_independent_batches() {
        let scene = crate::builtin("contact").unwrap();
        let tracer = Tracer::new(&scene);
        let p = params(8);
        // Target already met: one pass, the plain render.
        let one = ground_truth_adaptive(&tracer, &scene.camera, 20, 12, &p, 1.0, 64, &|_| {});
        assert_eq!((one.samples, one.reached), (8, true));
        assert_eq!(one.truth, tracer.render(&scene.camera, 20, 12, &p));
        // Two passes: the mean of the render and one with the derived seed.
        let two = ground_truth_adaptive(&tracer, &scene.camera, 20, 12, &p, 0.0, 16, &|_| {});
        assert_eq!(two.samples, 16);
        assert!(!two.reached);
        let second = tracer.render(
            &scene.camera,
            20,
            12,
            &GroundTruthParams {
                seed: batch_seed(p.seed, 1),
                ..p
            },
        );
        assert_ne!(second.visibility, one.truth.visibility);
        for i in 0..two.truth.visibility.len() {
            let mean = (one.truth.visibility[i] + second.visibility[i]) / 2.0;
            assert_eq!(two.truth.visibility[i], mean);
            let mean = (one.truth.indirect[i] + second.indirect[i]) / 2.0;
            assert!((two.truth.indirect[i] - mean).abs().max_element() < 1e-5);
        }
        assert_eq!(two.truth.depth, one.truth.depth);
        assert_eq!(two.truth.direct_gbuffer, one.truth.direct_gbuffer);
        // The cap is not a power of two times the start: 8, 16, 20.
        let capped = ground_truth_adaptive(&tracer, &scene.camera, 20, 12, &p, 0.0, 20, &|_| {});
        assert_eq!(capped.samples, 20);
        // No samples at all, or no pixels: nothing to refine.
        let none =
            ground_truth_adaptive(&tracer, &scene.camera, 20, 12, &params(0), 0.0, 64, &|_| {});
        assert_eq!((none.samples, none.noise, none.reached), (0, 0.0, true));
        let empty = ground_truth_adaptive(&tracer, &scene.camera, 0, 0, &p, 0.0, 64, &|_| {});
        assert!(empty.truth.depth.is_empty() && empty.reached);
    }
}
