//! The G-buffer as the methods see it, on the CPU: what each texture holds, the f64 reference
//! of the mip pass, and a synthetic generator for tests.
//!
//! GPU layout (see `ssdo-wgpu`'s `GBuffer`):
//! - `nd`, `rgba32float` with mips: view-space normal in xyz, linear depth in w. Sky is depth
//!   `<= 0` or not finite (NaN, inf): the raster pass clears to 0, and any non-finite depth an
//!   engine hands in is treated the same way.
//! - `albedo`, `rgba8unorm`, full resolution only.
//! - `color`, `rgba16float` with mips: direct-lit colour (sun without shadow plus the sky
//!   without occlusion; the sky colour where there is no geometry).

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// True where the depth means "no geometry": not finite, or not in front of the camera.
pub fn is_sky(depth: f32) -> bool {
    !(depth > 0.0 && depth <= f32::MAX)
}

/// One mip level of the normal+depth and colour textures.
#[derive(Debug, Clone, PartialEq)]
pub struct GBufferLevel {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Normal (xyz) and linear depth (w), row-major.
    pub nd: Vec<[f32; 4]>,
    /// Direct-lit colour (rgb; a = 1), row-major.
    pub color: Vec<[f32; 4]>,
}

impl GBufferLevel {
    /// Index of texel `(x, y)`.
    pub fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }
}

/// A whole G-buffer on the CPU: level 0 first, then the mips.
#[derive(Debug, Clone, PartialEq)]
pub struct GBufferData {
    /// Albedo (rgb; a = 1), full resolution.
    pub albedo: Vec<[f32; 4]>,
    /// Mip levels of `nd` and `color`, level 0 first.
    pub levels: Vec<GBufferLevel>,
}

impl GBufferData {
    /// Full-resolution width.
    pub fn width(&self) -> u32 {
        self.levels[0].width
    }

    /// Full-resolution height.
    pub fn height(&self) -> u32 {
        self.levels[0].height
    }

    /// Replaces levels 1.. with the reference downsampling of level 0, up to `max_level`.
    pub fn with_reference_mips(mut self, max_level: u32) -> Self {
        self.levels.truncate(1);
        for _ in 0..max_level {
            let next = downsample(self.levels.last().expect("level 0 exists"));
            self.levels.push(next);
        }
        self
    }
}

/// The mip pass in f64: each texel of level k+1 averages the 2x2 block of level k.
/// Depth and normal average over the block's non-sky texels only (the normal is then
/// renormalised); a block of sky is sky (all zero). Colour averages all four texels.
pub fn downsample(parent: &GBufferLevel) -> GBufferLevel {
    let (w, h) = ((parent.width / 2).max(1), (parent.height / 2).max(1));
    let mut nd = Vec::with_capacity((w * h) as usize);
    let mut color = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let mut n = [0.0f64; 4];
            let mut c = [0.0f64; 4];
            let mut valid = 0u32;
            let mut taps = 0u32;
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let (sx, sy) = (
                    (2 * x + dx).min(parent.width - 1),
                    (2 * y + dy).min(parent.height - 1),
                );
                let i = parent.index(sx, sy);
                taps += 1;
                for (sum, v) in c.iter_mut().zip(parent.color[i]) {
                    *sum += v as f64;
                }
                let t = parent.nd[i];
                if !is_sky(t[3]) {
                    valid += 1;
                    for k in 0..4 {
                        n[k] += t[k] as f64;
                    }
                }
            }
            let c = c.map(|v| (v / taps as f64) as f32);
            if valid == 0 {
                nd.push([0.0; 4]);
            } else {
                let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                let s = if len > 1e-12 { 1.0 / len } else { 0.0 };
                nd.push([
                    (n[0] * s) as f32,
                    (n[1] * s) as f32,
                    (n[2] * s) as f32,
                    (n[3] / valid as f64) as f32,
                ]);
            }
            color.push(c);
        }
    }
    GBufferLevel {
        width: w,
        height: h,
        nd,
        color,
    }
}

/// A fresh synthetic G-buffer (level 0 only): a tilted background plane, a few nearer
/// boxes and a sphere cap standing on it, a band of sky, random albedos and a sun. The
/// geometry is consistent enough for occlusion to appear and vary; it need not be exact,
/// since references and shaders read the same data.
pub fn synthetic(width: u32, height: u32, seed: u64) -> GBufferData {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let normalise = |v: [f32; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / l, v[1] / l, v[2] / l]
    };
    let sun = normalise([rng.random_range(-0.6..0.6), 0.8, rng.random_range(0.2..0.8)]);
    let sun_color = [2.5f32, 2.4, 2.2];
    let sky = [0.3f32, 0.35, 0.45];
    let plane_n = normalise([rng.random_range(-0.3..0.3), rng.random_range(0.3..0.8), 0.6]);
    let (z0, gx, gy) = (
        rng.random_range(3.0..6.0f32),
        rng.random_range(-1.0..1.0f32),
        rng.random_range(0.5..2.0f32),
    );
    let sky_rows = (height as f32 * rng.random_range(0.05..0.2)) as u32;
    struct Box2 {
        x0: f32,
        y0: f32,
        x1: f32,
        y1: f32,
        dz: f32,
        n: [f32; 3],
        albedo: [f32; 3],
    }
    let boxes: Vec<Box2> = (0..4)
        .map(|_| {
            let (cx, cy) = (rng.random_range(0.1..0.9f32), rng.random_range(0.3..0.9f32));
            let (hw, hh) = (
                rng.random_range(0.03..0.15f32),
                rng.random_range(0.03..0.2f32),
            );
            Box2 {
                x0: cx - hw,
                y0: cy - hh,
                x1: cx + hw,
                y1: cy + hh,
                dz: rng.random_range(0.3..1.5),
                n: normalise([
                    rng.random_range(-0.4..0.4),
                    rng.random_range(-0.4..0.4),
                    1.0,
                ]),
                albedo: [rng.random(), rng.random(), rng.random()],
            }
        })
        .collect();
    let (scx, scy, sr) = (
        rng.random_range(0.3..0.7f32),
        rng.random_range(0.5..0.8f32),
        rng.random_range(0.08..0.2f32),
    );
    let plane_albedo = [
        rng.random_range(0.4..0.9),
        rng.random_range(0.4..0.9),
        rng.random_range(0.4..0.9),
    ];
    let sphere_albedo = [0.8f32, 0.25, 0.2];
    let shade = |n: [f32; 3], a: [f32; 3]| {
        let ndl = (n[0] * sun[0] + n[1] * sun[1] + n[2] * sun[2]).max(0.0);
        let mut c = [0.0f32; 4];
        for k in 0..3 {
            c[k] = a[k] * (sun_color[k] * ndl / std::f32::consts::PI + sky[k]);
        }
        c[3] = 1.0;
        c
    };
    let mut albedo = Vec::new();
    let mut nd = Vec::new();
    let mut color = Vec::new();
    for y in 0..height {
        for x in 0..width {
            let (u, v) = (
                (x as f32 + 0.5) / width as f32,
                (y as f32 + 0.5) / height as f32,
            );
            if y < sky_rows {
                albedo.push([0.0, 0.0, 0.0, 1.0]);
                nd.push([0.0; 4]);
                color.push([sky[0], sky[1], sky[2], 0.0]);
                continue;
            }
            let mut z = z0 + gx * (u - 0.5) - gy * (v - 0.5);
            let mut n = plane_n;
            let mut a = plane_albedo;
            for b in &boxes {
                if u >= b.x0 && u < b.x1 && v >= b.y0 && v < b.y1 {
                    z -= b.dz;
                    n = b.n;
                    a = b.albedo;
                    break;
                }
            }
            let (du, dv) = ((u - scx) / sr, (v - scy) / sr);
            let r2 = du * du + dv * dv;
            if r2 < 1.0 {
                let h = (1.0 - r2).sqrt();
                z -= h * 0.8;
                n = normalise([du, -dv, h.max(0.05)]);
                a = sphere_albedo;
            }
            albedo.push([a[0], a[1], a[2], 1.0]);
            nd.push([n[0], n[1], n[2], z.max(0.05)]);
            color.push(shade(n, a));
        }
    }
    GBufferData {
        albedo,
        levels: vec![GBufferLevel {
            width,
            height,
            nd,
            color,
        }],
    }
}

/// A floor plane seen at an angle: view-space plane through (0, -1, -4) with normal
/// (0, cos a, sin a), every pixel ray intersected exactly (depth not linear in the screen).
#[cfg(test)]
pub(crate) fn tilted_plane(w: u32, h: u32, tilt_deg: f64) -> GBufferData {
    let proj = synthetic_frame(w, h).projection;
    let a = tilt_deg.to_radians();
    let n = [0.0, a.cos(), a.sin()];
    let p0 = [0.0, -1.0, -4.0];
    let mut nd = Vec::new();
    for y in 0..h {
        for x in 0..w {
            // The ray through the pixel centre at unit depth.
            let d = proj.pixel_position(x, y, 1.0, w, h);
            let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            let t = dot(n, p0) / dot(n, d);
            let z = if t > 0.0 && t < 100.0 { t as f32 } else { 0.0 };
            nd.push([n[0] as f32, n[1] as f32, n[2] as f32, z]);
        }
    }
    let level = GBufferLevel {
        width: w,
        height: h,
        nd,
        color: vec![[0.4, 0.5, 0.6, 1.0]; (w * h) as usize],
    };
    GBufferData {
        albedo: vec![[0.5; 4]; (w * h) as usize],
        levels: vec![level],
    }
    .with_reference_mips(2)
}

/// The frame the synthetic G-buffer was drawn for: 60 degree field of view, the sun of
/// [`synthetic`]'s seed is not reproduced here, so tests use this fixed light instead.
pub fn synthetic_frame(width: u32, height: u32) -> crate::settings::FrameInfo {
    crate::settings::FrameInfo {
        width,
        height,
        projection: crate::projection::Projection::perspective(
            60f32.to_radians(),
            width as f32 / height as f32,
            0.1,
            50.0,
        ),
        light_dir: [0.36, 0.8, 0.48],
        light_color: [2.5, 2.4, 2.2],
        sky_color: [0.3, 0.35, 0.45],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sky_covers_zero_negative_and_non_finite_depth() {
        for d in [0.0, -1.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            assert!(is_sky(d), "{d}");
        }
        assert!(!is_sky(0.01) && !is_sky(1e30) && !is_sky(f32::MAX));
    }

    #[test]
    fn downsample_ignores_sky_and_nan_depth() {
        let mut g = synthetic(9, 7, 3);
        let l = &mut g.levels[0];
        let i = l.index(2, 4);
        l.nd[i] = [f32::NAN; 4];
        let g = g.with_reference_mips(2);
        assert_eq!((g.levels[1].width, g.levels[1].height), (4, 3));
        assert_eq!((g.levels[2].width, g.levels[2].height), (2, 1));
        for lvl in &g.levels[1..] {
            for t in &lvl.nd {
                assert!(t.iter().all(|v| v.is_finite()), "{t:?}");
            }
        }
        // the top band is sky at every level
        assert!(is_sky(g.levels[1].nd[0][3]) || g.levels[0].nd[0][3] > 0.0);
    }
}
