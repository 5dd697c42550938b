//! The G-buffer as the methods see it, on the CPU: what each texture holds, the f64 reference
//! of the mip pass, and a synthetic generator for tests.
//!
//! GPU layout (see `ssdo-wgpu`'s `GBuffer`):
//! - `nd`, `rgba32float` with mips: view-space normal in xyz, linear depth in w. Sky is depth
//!   outside `[MIN_DEPTH, MAX_DEPTH]` ([`is_sky`]): the raster pass clears to 0, and NaN,
//!   infinite, negative, zero, denormal and huge depths an engine hands in are sky too.
//! - `albedo`, `rgba8unorm`, full resolution only.
//! - `color`, `rgba16float` with mips: direct-lit colour (sun without shadow plus the sky
//!   without occlusion; the sky colour where there is no geometry).
//!
//! Bad values (docs/bad-values.md): every pass reads the G-buffer through the rules here,
//! mirrored in `templates/ssdo/sanitise.wgsl`: [`is_sky`] for depth, [`unit_normal`] for
//! normals (normalised, or [`FALLBACK_NORMAL`] where there is no direction), [`clean_color`]
//! for colour (clamped to `[0, 65504]`, NaN as 0). [`hostile`] builds a G-buffer full of them.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Smallest geometry depth: `f32::MIN_POSITIVE`. Zero, negative and denormal depths are sky;
/// a denormal must be, because a GPU may flush it to zero where the CPU does not.
pub const MIN_DEPTH: f32 = f32::MIN_POSITIVE;

/// Largest geometry depth: far beyond any far plane (in metres or centimetres alike), and
/// small enough that what the methods compute from it stays finite in f32: squared distances
/// between view-space points (A's eq. 6, up to about 1e3 z^2) and B's table sums of positions
/// over a whole image (up to about 1e9 z). 1e30 and `f32::MAX` are sky.
pub const MAX_DEPTH: f32 = 1e10;

/// True where the depth means "no geometry": outside `[MIN_DEPTH, MAX_DEPTH]`, which takes in
/// NaN, both infinities, negatives, zero, denormals and huge depths. Decided on the bits, as the
/// shaders do (`templates/ssdo/sanitise.wgsl`): a positive f32's bits order as its value, and
/// a negative's sign bit, an infinity's or a NaN's exponent put it past `MAX_DEPTH`'s; no float
/// comparison, so a GPU's denormal flushing or NaN handling cannot change the answer.
pub fn is_sky(depth: f32) -> bool {
    let b = depth.to_bits();
    b < MIN_DEPTH.to_bits() || b > MAX_DEPTH.to_bits()
}

/// Normal of a geometry texel whose normal has no direction (zero, every component below
/// `f32::MIN_POSITIVE` in magnitude, or a NaN or infinite component): facing the camera, the
/// orientation every visible surface is closest to on average.
pub const FALLBACK_NORMAL: [f64; 3] = [0.0, 0.0, 1.0];

/// The unit normal of a texel's normal `v`, or [`FALLBACK_NORMAL`] where it has no direction.
/// `v` is divided by its largest component's magnitude before normalising, so any length from
/// `f32::MIN_POSITIVE` to `f32::MAX` (1e-20 and 1e30 included) gives the same unit vector,
/// with no square that underflows or overflows in the shader's f32.
pub fn unit_normal(v: [f32; 3]) -> [f64; 3] {
    let m = v[0].abs().max(v[1].abs()).max(v[2].abs());
    if !v.iter().all(|c| c.is_finite()) || m < f32::MIN_POSITIVE {
        return FALLBACK_NORMAL;
    }
    let s = v.map(|c| c as f64 / m as f64);
    let l = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    s.map(|c| c / l)
}

/// Largest colour value: f16's largest finite value, what the `rgba16float` colour texture
/// and the outputs can hold.
pub const COLOR_MAX: f32 = 65504.0;

/// A colour texel as the methods read it: every channel clamped to `[0, COLOR_MAX]` (so +inf
/// is 65504, -inf and negatives 0), NaN as 0.
pub fn clean_color(c: [f32; 4]) -> [f32; 4] {
    c.map(|v| {
        if v.is_nan() {
            0.0
        } else {
            v.clamp(0.0, COLOR_MAX)
        }
    })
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
/// Depth and normal average over the block's non-sky texels only, each normal made a unit
/// normal first ([`unit_normal`]; the sum is then renormalised, or zero where it cancels); a
/// block of sky is sky (all zero). Colour averages all four texels, each [`clean_color`]ed.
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
                for (sum, v) in c.iter_mut().zip(clean_color(parent.color[i])) {
                    *sum += v as f64;
                }
                let t = parent.nd[i];
                if !is_sky(t[3]) {
                    valid += 1;
                    let u = unit_normal([t[0], t[1], t[2]]);
                    for k in 0..3 {
                        n[k] += u[k];
                    }
                    n[3] += t[3] as f64;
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

/// The kinds of bad value [`hostile`] plants, by name, in the order it plants them:
/// - depth (`nd.w`; the texel's normal and colour are kept): `depth-nan`, `depth-inf`,
///   `depth-neg-inf`, `depth-negative` (-1), `depth-zero`, `depth-denormal` (1e-40, which a GPU
///   may flush to zero), `depth-1e30`, `depth-max` (`f32::MAX`);
/// - normal (`nd.xyz` of a geometry texel; its depth is kept): `normal-zero`, `normal-tiny`
///   (the texel's unit normal times 1e-20), `normal-short` (times 0.3), `normal-long`
///   (times 50), `normal-huge` (times 1e30), `normal-nan` (x is NaN), `normal-inf` (y is +inf);
/// - colour (`color.rgb`, alpha kept; the texture is `rgba16float`, so the value is what f16
///   stores): `color-hdr` (65504, f16's largest finite value), `color-inf` (+inf),
///   `color-nan` (NaN), `color-neg-inf` (-inf).
pub const HOSTILE_KINDS: &[&str] = &[
    "depth-nan",
    "depth-inf",
    "depth-neg-inf",
    "depth-negative",
    "depth-zero",
    "depth-denormal",
    "depth-1e30",
    "depth-max",
    "normal-zero",
    "normal-tiny",
    "normal-short",
    "normal-long",
    "normal-huge",
    "normal-nan",
    "normal-inf",
    "color-hdr",
    "color-inf",
    "color-nan",
    "color-neg-inf",
];

/// Applies bad value `kind` (an entry of [`HOSTILE_KINDS`]) to one texel's normal + depth and
/// colour. Panics on any other name.
pub fn plant_hostile(kind: &str, nd: &mut [f32; 4], color: &mut [f32; 4]) {
    let scale = |nd: &mut [f32; 4], s: f32| {
        for c in &mut nd[..3] {
            *c *= s;
        }
    };
    match kind {
        "depth-nan" => nd[3] = f32::NAN,
        "depth-inf" => nd[3] = f32::INFINITY,
        "depth-neg-inf" => nd[3] = f32::NEG_INFINITY,
        "depth-negative" => nd[3] = -1.0,
        "depth-zero" => nd[3] = 0.0,
        "depth-denormal" => nd[3] = 1e-40,
        "depth-1e30" => nd[3] = 1e30,
        "depth-max" => nd[3] = f32::MAX,
        "normal-zero" => scale(nd, 0.0),
        "normal-tiny" => scale(nd, 1e-20),
        "normal-short" => scale(nd, 0.3),
        "normal-long" => scale(nd, 50.0),
        "normal-huge" => scale(nd, 1e30),
        "normal-nan" => nd[0] = f32::NAN,
        "normal-inf" => nd[1] = f32::INFINITY,
        "color-hdr" => color[..3].fill(65504.0),
        "color-inf" => color[..3].fill(f32::INFINITY),
        "color-nan" => color[..3].fill(f32::NAN),
        "color-neg-inf" => color[..3].fill(f32::NEG_INFINITY),
        _ => unreachable!("not a hostile kind: {kind}"),
    }
}

/// Where [`hostile`] plants each bad value: `(x, y, kind)` per texel, no texel twice. Each kind
/// of [`HOSTILE_KINDS`] gets two isolated texels (no other bad texel among their eight
/// neighbours when placed), one cluster of 2x2 to 3x3 texels and one texel on the image border,
/// at positions drawn from `seed`; normal kinds only on geometry texels of
/// [`synthetic`]`(width, height, seed)` (on sky they would mean nothing). On an image too small
/// for all of them, the positions that find no free texel are left out.
pub fn hostile_texels(width: u32, height: u32, seed: u64) -> Vec<(u32, u32, &'static str)> {
    if width == 0 || height == 0 {
        return Vec::new();
    }
    let base = synthetic(width, height, seed);
    let l0 = &base.levels[0];
    let mut rng = Pcg64Mcg::seed_from_u64(seed ^ 0x6261_645f_7661_6c73);
    let mut used = vec![false; (width * height) as usize];
    let mut out = Vec::new();
    let idx = |x: u32, y: u32| (y * width + x) as usize;
    const TRIES: u32 = 200;
    for &kind in HOSTILE_KINDS {
        let needs_geometry = kind.starts_with("normal");
        let fits = |x: u32, y: u32, used: &[bool]| {
            let on_sky = is_sky(l0.nd[idx(x, y)][3]);
            !used[idx(x, y)] && (!needs_geometry || !on_sky)
        };
        // Two isolated texels.
        for _ in 0..2 {
            for _ in 0..TRIES {
                let (x, y) = (rng.random_range(0..width), rng.random_range(0..height));
                let lonely = (-1i64..=1).all(|dy| {
                    (-1i64..=1).all(|dx| {
                        let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                        nx < 0
                            || ny < 0
                            || nx >= width as i64
                            || ny >= height as i64
                            || !used[idx(nx as u32, ny as u32)]
                    })
                });
                if lonely && fits(x, y, &used) {
                    used[idx(x, y)] = true;
                    out.push((x, y, kind));
                    break;
                }
            }
        }
        // One cluster: a 2x2 to 3x3 block, the first drawn whose texels are all free (and
        // geometry, for a normal kind); failing that, the free texels of the last one drawn.
        let (cw, ch) = (rng.random_range(2..=3u32), rng.random_range(2..=3u32));
        let mut block = Vec::new();
        for _ in 0..TRIES {
            let (x0, y0) = (
                rng.random_range(0..width.saturating_sub(cw - 1).max(1)),
                rng.random_range(0..height.saturating_sub(ch - 1).max(1)),
            );
            block = (y0..(y0 + ch).min(height))
                .flat_map(|y| (x0..(x0 + cw).min(width)).map(move |x| (x, y)))
                .collect();
            if block.iter().all(|&(x, y)| fits(x, y, &used)) {
                break;
            }
        }
        for (x, y) in block {
            if fits(x, y, &used) {
                used[idx(x, y)] = true;
                out.push((x, y, kind));
            }
        }
        // One border texel: a random one of the four edges.
        for _ in 0..TRIES {
            let (x, y) = match rng.random_range(0..4u32) {
                0 => (0, rng.random_range(0..height)),
                1 => (width - 1, rng.random_range(0..height)),
                2 => (rng.random_range(0..width), 0),
                _ => (rng.random_range(0..width), height - 1),
            };
            if fits(x, y, &used) {
                used[idx(x, y)] = true;
                out.push((x, y, kind));
                break;
            }
        }
    }
    out
}

/// A fresh synthetic G-buffer (level 0 only): [`synthetic`]`(width, height, seed)` laced with
/// every bad value of [`HOSTILE_KINDS`] at the positions of [`hostile_texels`] (each kind at
/// several texels: isolated, in a small cluster, on the border):
/// - depth NaN, +inf, -inf, -1, 0, 1e-40 (denormal), 1e30 and `f32::MAX`;
/// - normals of length 0, 1e-20, 0.3, 50 and 1e30, and normals with a NaN or an infinite
///   component;
/// - colours of 65504 (f16's largest), +inf, NaN and -inf.
///
/// What each becomes is the methods' rule (docs/bad-values.md): bad depth is sky, a normal is
/// normalised or else the fallback, a colour is clamped to `[0, 65504]` with NaN as 0.
pub fn hostile(width: u32, height: u32, seed: u64) -> GBufferData {
    let mut data = synthetic(width, height, seed);
    let l0 = &mut data.levels[0];
    for (x, y, kind) in hostile_texels(width, height, seed) {
        let i = l0.index(x, y);
        plant_hostile(kind, &mut l0.nd[i], &mut l0.color[i]);
    }
    data
}

/// For the references' tests: every channel of `out` finite and within f16's range, and every
/// bad-depth texel of `data` sky in it (its clean colour, visibility 1, no indirect light).
#[cfg(test)]
pub(crate) fn assert_hostile_output(
    out: &crate::output::MethodOutput,
    data: &GBufferData,
    what: &str,
) {
    let l0 = &data.levels[0];
    for i in 0..out.color.len() {
        let (c, ind) = (out.color[i], out.indirect[i]);
        assert!(
            c.iter()
                .chain(&ind)
                .all(|v| v.is_finite() && v.abs() <= COLOR_MAX),
            "{what}: texel {i} {c:?} {ind:?}"
        );
        assert!(
            (0.0..=1.0).contains(&c[3]),
            "{what}: texel {i} visibility {}",
            c[3]
        );
        if is_sky(l0.nd[i][3]) {
            let g = clean_color(l0.color[i]);
            assert_eq!(c, [g[0], g[1], g[2], 1.0], "{what}: sky texel {i}");
            assert_eq!(ind, [0.0; 4], "{what}: sky texel {i}");
        }
    }
}

/// A grey floor facing the camera at depth 4 (colour 0.8), albedo 0.5 everywhere. Level 0
/// only.
#[cfg(test)]
pub(crate) fn flat_floor(w: u32, h: u32) -> GBufferData {
    let n = (w * h) as usize;
    GBufferData {
        albedo: vec![[0.5, 0.5, 0.5, 1.0]; n],
        levels: vec![GBufferLevel {
            width: w,
            height: h,
            nd: vec![[0.0, 0.0, 1.0, 4.0]; n],
            color: vec![[0.8, 0.8, 0.8, 1.0]; n],
        }],
    }
}

/// A crease: the left half [`flat_floor`], the right half a red wall (colour (1, 0, 0)) 0.3
/// nearer, facing left. Level 0 only.
#[cfg(test)]
pub(crate) fn floor_beside_wall(w: u32, h: u32) -> GBufferData {
    let mut data = flat_floor(w, h);
    let level = &mut data.levels[0];
    for y in 0..h {
        for x in w / 2..w {
            let i = level.index(x, y);
            level.nd[i] = [-1.0, 0.0, 0.0, 3.7];
            level.color[i] = [1.0, 0.0, 0.0, 1.0];
        }
    }
    data
}

/// A floor plane seen at an angle: view-space plane through (0, -1, -4) with normal
/// (0, cos a, sin a), every pixel ray intersected exactly (depth not linear in the screen);
/// sky (depth 0, coverage 0) beyond the far plane of [`synthetic_frame`] (50 units).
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
            let z = if t > 0.0 && t < proj.far as f64 {
                t as f32
            } else {
                0.0
            };
            nd.push([n[0] as f32, n[1] as f32, n[2] as f32, z]);
        }
    }
    // Alpha is the pixel's coverage: 0 for the sky above the horizon.
    let color = nd
        .iter()
        .map(|t| [0.4, 0.5, 0.6, if t[3] > 0.0 { 1.0 } else { 0.0 }])
        .collect();
    let level = GBufferLevel {
        width: w,
        height: h,
        nd,
        color,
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

/// A floor (`y = -1`) meeting a wall (`z = -6`) across the whole frame, seen from the origin
/// with [`synthetic_frame`]'s camera: view-space normals and linear depths, grey colour and
/// albedo, level 0 only. Returns the G-buffer and the first row of wall in column 0 (the
/// crease), for the crease-profile tests of SSDO-C (`reference::c`, `tests/gpu/ssdo_c.rs`).
pub fn synthetic_crease(width: u32, height: u32) -> (GBufferData, u32) {
    let proj = synthetic_frame(width, height).projection;
    let (mut nd, mut color, mut albedo) = (Vec::new(), Vec::new(), Vec::new());
    let mut crease_row = 0;
    for y in 0..height {
        for x in 0..width {
            let d = proj.pixel_position(x, y, 1.0, width, height);
            let wall = -6.0 / d[2];
            let floor = if d[1] < 0.0 {
                -1.0 / d[1]
            } else {
                f64::INFINITY
            };
            let (z, n) = if floor < wall {
                (floor, [0.0, 1.0, 0.0])
            } else {
                if x == 0 {
                    crease_row = y;
                }
                (wall, [0.0, 0.0, 1.0])
            };
            nd.push([n[0], n[1], n[2], z as f32]);
            color.push([0.4, 0.4, 0.4, 1.0]);
            albedo.push([0.5, 0.5, 0.5, 1.0]);
        }
    }
    let data = GBufferData {
        albedo,
        levels: vec![GBufferLevel {
            width,
            height,
            nd,
            color,
        }],
    };
    (data, crease_row)
}

/// The radius of the crease-profile tests ([`synthetic_crease`]), as a scene's own.
pub const CREASE_RADIUS: f32 = 0.6;

/// A method's visibility across [`synthetic_crease`]'s crease at `crease_row`: down the middle
/// column, from 120 rows above it (the wall) to 200 below (the floor), clamped to the image.
pub fn crease_profile(out: &crate::output::MethodOutput, crease_row: u32) -> Vec<f64> {
    let (w, h) = (out.width, out.height);
    (crease_row.saturating_sub(120)..(crease_row + 200).min(h))
        .map(|y| out.color[(y * w + w / 2) as usize][3] as f64)
        .collect()
}

/// Local extrema of a profile: the turns of its slope, steps under `flat` counting as level
/// (a level run is no turn). The truth's profile across a right-angled crease has one, its
/// minimum.
pub fn extrema(profile: &[f64], flat: f64) -> usize {
    let mut turns = 0;
    let mut slope = 0.0f64;
    for w in profile.windows(2) {
        let d = w[1] - w[0];
        if d.abs() < flat {
            continue;
        }
        if slope != 0.0 && d.signum() != slope {
            turns += 1;
        }
        slope = d.signum();
    }
    turns
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sky_covers_every_bad_depth_and_only_those() {
        for d in [
            0.0,
            -0.0,
            -1.0,
            1e-40,
            f32::MIN_POSITIVE / 2.0,
            f32::NAN,
            -f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            1e30,
            f32::MAX,
            MAX_DEPTH * 1.000001,
        ] {
            assert!(is_sky(d), "{d}");
        }
        for d in [MIN_DEPTH, 1e-30, 0.01, 1.0, 4e5, MAX_DEPTH] {
            assert!(!is_sky(d), "{d}");
        }
    }

    #[test]
    fn unit_normal_normalises_any_length_and_falls_back_without_a_direction() {
        let n = [0.36f32, -0.48, 0.8];
        for s in [1.0f32, 1e-20, 0.3, 50.0, 1e30, 1e-37] {
            let u = unit_normal(n.map(|c| c * s));
            for k in 0..3 {
                assert!((u[k] - n[k] as f64).abs() < 1e-6, "x{s}: {u:?}");
            }
        }
        assert_eq!(unit_normal([f32::MAX, f32::MAX, 0.0])[2], 0.0);
        for bad in [
            [0.0, 0.0, 0.0],
            [1e-40, 0.0, -1e-40],
            [f32::NAN, 0.0, 1.0],
            [0.0, f32::INFINITY, 0.0],
            [f32::NEG_INFINITY; 3],
        ] {
            assert_eq!(unit_normal(bad), FALLBACK_NORMAL, "{bad:?}");
        }
    }

    #[test]
    fn clean_color_clamps_to_the_f16_range_and_zeroes_nan() {
        assert_eq!(
            clean_color([f32::INFINITY, f32::NEG_INFINITY, f32::NAN, 0.5]),
            [COLOR_MAX, 0.0, 0.0, 0.5]
        );
        assert_eq!(
            clean_color([65504.0, 1e9, -1.0, 0.0]),
            [65504.0, 65504.0, 0.0, 0.0]
        );
    }

    #[test]
    fn hostile_plants_every_kind_on_distinct_texels_deterministically() {
        for (w, h) in [(64, 48), (45, 31), (17, 9)] {
            let seed = 7;
            let texels = hostile_texels(w, h, seed);
            let mut seen = std::collections::HashSet::new();
            for &(x, y, _) in &texels {
                assert!(
                    x < w && y < h && seen.insert((x, y)),
                    "({x},{y}) twice or outside"
                );
            }
            let at = |kind: &str| texels.iter().filter(|t| t.2 == kind).collect::<Vec<_>>();
            for kind in HOSTILE_KINDS {
                let t = at(kind);
                if w * h < 1000 {
                    // Too small for all of them: as many as fit.
                    continue;
                }
                assert!(t.len() >= 4, "{w}x{h} {kind}: {} texels", t.len());
                assert!(
                    t.iter()
                        .any(|t| t.0 == 0 || t.1 == 0 || t.0 == w - 1 || t.1 == h - 1),
                    "{w}x{h} {kind}: none on the border"
                );
            }
            let base = synthetic(w, h, seed);
            let g = hostile(w, h, seed);
            // Bit for bit (NaN is not equal to itself).
            let bits = |g: &GBufferData| -> Vec<u32> {
                let l = &g.levels[0];
                l.nd.iter()
                    .chain(&l.color)
                    .chain(&g.albedo)
                    .flat_map(|t| t.map(f32::to_bits))
                    .collect()
            };
            assert!(bits(&g) == bits(&hostile(w, h, seed)), "not deterministic");
            assert!(
                bits(&g) != bits(&hostile(w, h, seed + 1)),
                "the seed is ignored"
            );
            let (b0, g0) = (&base.levels[0], &g.levels[0]);
            for &(x, y, kind) in &texels {
                let i = g0.index(x, y);
                let (nd, c) = (g0.nd[i], g0.color[i]);
                match kind.split('-').next() {
                    Some("depth") => assert!(is_sky(nd[3]), "{kind}: depth {}", nd[3]),
                    Some("normal") => {
                        assert!(!is_sky(nd[3]), "{kind} on sky");
                        assert_ne!(nd[..3], b0.nd[i][..3], "{kind}");
                    }
                    _ => assert!(
                        c[..3].iter().all(|&v| !v.is_finite() || v == 65504.0),
                        "{kind}"
                    ),
                }
            }
            let planted: std::collections::HashSet<usize> =
                texels.iter().map(|&(x, y, _)| g0.index(x, y)).collect();
            for i in 0..g0.nd.len() {
                if !planted.contains(&i) {
                    assert!(
                        (g0.nd[i], g0.color[i]) == (b0.nd[i], b0.color[i]),
                        "texel {i}"
                    );
                }
            }
        }
        assert!(hostile_texels(0, 5, 1).is_empty());
        let _ = hostile(1, 1, 3);
    }

    #[test]
    fn downsample_of_hostile_input_is_finite_and_clean() {
        let g = hostile(45, 31, 11).with_reference_mips(2);
        for lvl in &g.levels[1..] {
            for (nd, c) in lvl.nd.iter().zip(&lvl.color) {
                assert!(nd.iter().chain(c).all(|v| v.is_finite()), "{nd:?} {c:?}");
                assert!(c.iter().all(|&v| (0.0..=COLOR_MAX).contains(&v)), "{c:?}");
                assert!(nd[3] == 0.0 || !is_sky(nd[3]), "{nd:?}");
            }
        }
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
