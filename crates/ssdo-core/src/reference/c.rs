//! SSDO-C in f64: the reference its GPU passes are tested against.
//!
//! The mirror, step for step, of `templates/ssdo_c_blur.wgsl.tera` (run twice: along x, then
//! along y) and `templates/ssdo_c_shade.wgsl.tera`:
//!
//! 1. **Blur** at mip `m` (`mip_size(w, h, m)` texels). Each pass averages `kernel` taps along
//!    its axis, [`tap_stride`] texels apart (from the mip's own depth at the centre texel, so
//!    the footprint reaches the radius); a tap between texels splits its weight between the two
//!    ([`tap_split`]). The first pass gives each texel the view-space position of its centre at
//!    its depth, and both passes average it too. A tap at offset `j` weighs
//!    `g(j) * exp(-t^2) * (n . n')^k` with
//!    `g(j) = exp(-j^2 / (2 sigma^2))`, `sigma = kernel / 4` texels ([`SPATIAL_SIGMA_PER_KERNEL`]),
//!    `t = (z' - z) / max(z * blur_depth_sigma, MIN_DEPTH_SCALE)` and `k = average_normal_power`,
//!    all relative to the centre texel, whose weight is exactly 1. With `k <= 0` (the default 0)
//!    the normal plays no part at all (`(n . n')^k` is 1 and taps facing away are kept): the
//!    average must reach across a crease, whose far side is what makes the occlusion. With
//!    `k > 0` taps facing away (`n . n' <= 0`) are dropped. Sky taps and taps outside the image
//!    are skipped (weight 0: outside taps
//!    are not clamped, so the edge texel does not count several times); the sums are divided by
//!    the weight sum; the average normal is renormalised. A sky centre writes sky (all zeros).
//!    The second pass reads the first pass's output, so its depth and normal weights compare
//!    blurred values; it stores, per texel, `(c_avg, D)` with `D = directional(n_avg, light, p)`
//!    (eq. 7) and `(x, y, mu)`, the average position; sky stores zeros.
//! 2. **Shade** at full resolution. Sky pixels keep their colour (visibility 1, no indirect).
//!    Otherwise `(x, y, mu)` is read by a bilinear lookup at the pixel centre (sky texels and
//!    texels more than [`UPSAMPLE_DEPTH_CUT`] depth boxes from the pixel skipped, the rest
//!    renormalised, clamped to the edge), and `(c_avg, D)` from the nearest texel
//!    `min(x >> m, w_m - 1)`: a nearest `mu` would differ from a tilted plane's full-resolution
//!    depth by half a texel of slope and stripe it with false occlusion; `c_avg` and `D` are
//!    smooth, so their steps do not show, and the lookup reads 4 depths instead of 4 texels.
//!    A lookup that finds nothing gives no occlusion. Else `r = min(radius, h / pixels_per_unit(z))`
//!    with the footprint half width `h = kernel / 2 * 2^m * stride` pixels, and
//!    `occ = statvo(z, mu, r)` along the view ray blended (`normal_frame`) with
//!    `statvo(0, -height, r)` along the normal, `height` the average position's height above the
//!    pixel's tangent plane; cut to 0 by the edge fix where `|z - mu| / z > edge_threshold`
//!    (ramped in over the last [`EDGE_RAMP`] of it: [`edge_keep`]);
//!    then the shading of `crate::statvo::shade`. A sky nearest
//!    texel gives `D = 0` and `c_avg = 0`, which leave the pixel's colour as it is (no
//!    darkening; the bleed is scaled by `c_avg`), as `occ = 0, c_avg = c` would.
//!
//! With `-horizons` the occlusion and the bounce come from four horizons instead
//! (`horizon_occlusion`): per pixel, or with `-coarse` once per mip texel at its centre pixel
//! (`templates/ssdo_c_horizons.wgsl.tera`, `coarse_horizons`) and interpolated with the depth
//! lookup's weights; with `-diag` too every other texel's axes are the diagonals
//! ([`turned`]) and the interpolation is a tent over 3x3 texels ([`tent_weights`]).
//!
//! Bad G-buffer values follow `crate::gbuffer`'s rules (docs/bad-values.md): bad depth is sky,
//! every normal read (the mip texels' and the pixel's) is `unit_normal`, every colour read is
//! `clean_color`ed, and the outputs are clamped to f16's range (`output::storable`).

use crate::chords::{Vertex, chord_rise};
use crate::error::Refusal;
use crate::gbuffer::{GBufferData, GBufferLevel, clean_color, is_sky, unit_normal};
use crate::image_pass::mip_size;
use crate::output::MethodOutput;
use crate::settings::SsdoParams;
use crate::shading::{HORIZON_REACH, MIN_BLOCKED, OutputWriter, dot, projection};
use crate::ssdo_c::CVariant;
use crate::statvo::{directional, seen_color, shade, statvo};

/// Spatial sigma of the blur in texels per tap of the kernel: `sigma = kernel / 4`, so the
/// footprint's half width `kernel / 2` (the `r` of StatVO) is two sigmas and the Gaussian's
/// mass beyond the footprint is under 5%.
pub const SPATIAL_SIGMA_PER_KERNEL: f64 = 0.25;

/// Floor of the depth weight's scale `z * blur_depth_sigma`: a sigma of 0 (a user's setting)
/// would make the centre tap's weight 0/0; with the floor it becomes a hard depth test.
pub const MIN_DEPTH_SCALE: f64 = 1e-20;

/// Shortest summed normal that is renormalised (the mip pass's rule); shorter sums, where
/// normals cancel, give a zero normal instead of NaN.
pub const MIN_NORMAL_LENGTH: f64 = 1e-12;

/// One texel of a blurred buffer: normal (xyz) + depth (w), colour (rgba). Sky is all zeros.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Avg {
    /// Average normal (unit, or zero) and average depth.
    pub nd: [f64; 4],
    /// Average colour.
    pub color: [f64; 4],
    /// Average view-space x and y of the taps' texel centres.
    pub pos: [f64; 2],
    /// The texel's own coverage (not averaged).
    pub coverage: f32,
}

/// The spatial weights of a kernel, offsets `-(kernel - 1) / 2 ..= (kernel - 1) / 2`, rounded
/// to f32 as the shader holds them (the centre is 1).
pub fn spatial_weights(kernel: u32) -> Vec<f64> {
    let half = (kernel / 2) as i64;
    let sigma = kernel as f64 * SPATIAL_SIGMA_PER_KERNEL;
    (-half..=half)
        .map(|j| (-((j * j) as f64) / (2.0 * sigma * sigma)).exp() as f32 as f64)
        .collect()
}

/// Half width of the blur's footprint in full-resolution pixels at stride 1: `kernel / 2`
/// texels of mip `m`.
pub fn footprint_half_px(v: &CVariant) -> f64 {
    v.kernel as f64 * 0.5 * (1u32 << v.mip) as f64
}

/// Coverage (the G-buffer colour's alpha: the share of a mip texel's pixels that hold
/// geometry) at and above which a texel is whole. A partly covered texel, on a silhouette,
/// averages the depth of its covered pixels but sits at its own centre, off the surface, so
/// its position would lift the centroid off a plane: the blur drops it as a neighbour and the
/// upsampling as a tap (a pixel left with none is unoccluded).
pub const FULL_COVERAGE: f32 = 0.999;

/// Largest spacing of the blur's taps, in texels: 8 gives a 5-tap kernel at mip 2 a reach of
/// 64 pixels; beyond it the taps would skip whole features between them.
pub const MAX_STRIDE: f32 = 8.0;

/// The spacing of the blur's taps, in texels of mip `mip`, at depth `z` (an f32 value of the
/// G-buffer, computed in f32 as the shader does): the radius's size in texels over the
/// kernel's half width in taps, in `[1, MAX_STRIDE]`. So the blur reaches the radius at every
/// depth, as A's hemisphere and B's box do. Not rounded: a tap between texels splits its
/// weight between the two (rounded strides drew bands where the stride stepped).
pub fn tap_stride(params: &SsdoParams, z: f32, mip: u32, kernel: u32) -> f32 {
    let texels =
        params.radius * params.proj[1] * params.height as f32 / (2.0 * z * (1u32 << mip) as f32);
    let half = (kernel / 2).max(1) as f32;
    (texels / half).clamp(1.0, MAX_STRIDE)
}

/// Where tap `j` of a blur with stride `stride` lands: the texel offset below it and the
/// share of the tap's weight that goes to the texel above (f32, as the shader computes it).
pub fn tap_split(j: i64, stride: f32) -> (i64, f64) {
    let pos = j as f32 * stride;
    let lo = pos.floor();
    (lo as i64, (pos - lo) as f64)
}

/// The G-buffer level `mip` of a `width x height` image as the blur's first pass reads it,
/// each texel with the view-space position of its centre at its depth, its normal made a unit
/// normal and its colour clean (`crate::gbuffer`'s rules): sky texels (every bad depth
/// included) become all zeros, so no non-finite value reaches the arithmetic.
fn sanitise(
    level: &GBufferLevel,
    mip: u32,
    width: u32,
    height: u32,
    params: &SsdoParams,
) -> Vec<Avg> {
    let proj = projection(params);
    level
        .nd
        .iter()
        .zip(&level.color)
        .enumerate()
        .map(|(i, (nd, c))| {
            if is_sky(nd[3]) {
                return Avg::default();
            }
            let (tx, ty) = (i as u32 % level.width, i as u32 / level.width);
            let q = proj.texel_position(tx, ty, mip, nd[3] as f64, width, height);
            let n = unit_normal([nd[0], nd[1], nd[2]]);
            let c = clean_color(*c);
            Avg {
                nd: [n[0], n[1], n[2], nd[3] as f64],
                color: c.map(f64::from),
                pos: [q[0], q[1]],
                coverage: c[3],
            }
        })
        .collect()
}

/// One pass of the aware blur over a `width x height` buffer, along x or along y; the taps of
/// texel `i` are [`tap_stride`] of `level.nd[i]`'s depth apart.
fn blur_pass(
    src: &[Avg],
    level: &GBufferLevel,
    v: &CVariant,
    horizontal: bool,
    params: &SsdoParams,
) -> Vec<Avg> {
    let (width, height, kernel) = (level.width, level.height, v.kernel);
    let weights = spatial_weights(kernel);
    let power = params.average_normal_power as f64;
    let half = (kernel / 2) as i64;
    let (w, h) = (width as i64, height as i64);
    let mut out = vec![Avg::default(); src.len()];
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let c = src[i];
            if is_sky(c.nd[3] as f32) {
                continue;
            }
            let inv_scale = 1.0 / (c.nd[3] * params.blur_depth_sigma as f64).max(MIN_DEPTH_SCALE);
            let stride = tap_stride(params, level.nd[i][3], v.mip, kernel);
            let (mut nd, mut color, mut pos, mut wsum) = (c.nd, c.color, c.pos, 1.0);
            for j in -half..=half {
                if j == 0 {
                    continue;
                }
                // The tap between texels `lo` and `lo + 1` along the axis, its weight split.
                let (lo, f) = tap_split(j, stride);
                for (o, share) in [(lo, 1.0 - f), (lo + 1, f)] {
                    let (qx, qy) = if horizontal { (x + o, y) } else { (x, y + o) };
                    if qx < 0 || qy < 0 || qx >= w || qy >= h {
                        continue;
                    }
                    let t = src[(qy * w + qx) as usize];
                    if is_sky(t.nd[3] as f32) || t.coverage < FULL_COVERAGE {
                        continue;
                    }
                    let dz = (t.nd[3] - c.nd[3]) * inv_scale;
                    let wt = weights[(j + half) as usize]
                        * (share as f32 as f64)
                        * (-dz * dz).exp()
                        * normal_weight(c.nd, t.nd, power);
                    for k in 0..4 {
                        nd[k] += wt * t.nd[k];
                        color[k] += wt * t.color[k];
                    }
                    pos[0] += wt * t.pos[0];
                    pos[1] += wt * t.pos[1];
                    wsum += wt;
                }
            }
            let n = [nd[0], nd[1], nd[2]];
            let len = dot(n, n).sqrt();
            let s = if len > MIN_NORMAL_LENGTH {
                1.0 / len
            } else {
                0.0
            };
            out[i] = Avg {
                nd: [n[0] * s, n[1] * s, n[2] * s, nd[3] / wsum],
                color: color.map(|v| v / wsum),
                pos: pos.map(|v| v / wsum),
                coverage: c.coverage,
            };
        }
    }
    out
}

/// Both blur passes over mip `v.mip` of a G-buffer: the buffer the shading pass reads.
/// Refused for a variant outside the space, a G-buffer without level `v.mip`, or levels of
/// the wrong size.
pub fn blur(data: &GBufferData, v: &CVariant, params: &SsdoParams) -> Result<Vec<Avg>, Refusal> {
    v.check_structure()?;
    let level = data.levels.get(v.mip as usize).ok_or_else(|| {
        Refusal::new(
            "mip",
            v.mip,
            format!("below the G-buffer's {} levels", data.levels.len()),
        )
    })?;
    let l0 = &data.levels[0];
    let (w, h) = mip_size(l0.width, l0.height, v.mip);
    for (k, l) in [(0, l0), (v.mip, level)] {
        let want = mip_size(l0.width, l0.height, k);
        let n = (want.0 * want.1) as usize;
        if (l.width, l.height) != want || l.nd.len() != n || l.color.len() != n {
            return Err(Refusal::new(
                "G-buffer level",
                format!("{k}: {}x{} with {} texels", l.width, l.height, l.nd.len()),
                format!(
                    "{}x{} with {n} normal+depth and colour texels",
                    want.0, want.1
                ),
            ));
        }
    }
    debug_assert_eq!((level.width, level.height), (w, h));
    let source = sanitise(level, v.mip, l0.width, l0.height, params);
    let across = blur_pass(&source, level, v, true, params);
    Ok(blur_pass(&across, level, v, false, params))
}

/// How far, in depth boxes `r`, a blurred texel's depth may lie from the pixel's before the
/// depth-aware upsampling drops it: beyond it the texel belongs to another surface across a
/// silhouette (psi is 0 for it on its own), and mixing it in would draw an outline of false
/// occlusion along the edge in steps of the mip's texels.
pub const UPSAMPLE_DEPTH_CUT: f64 = 2.0;

/// The depth-aware bilinear lookup of the blurred (x, y, depth) at full-resolution pixel
/// `(x, y)` of depth `z` with depth box `r`: the four texels around the pixel centre's position at mip
/// `mip`, clamped to the edge, sky texels, partly covered ones ([`FULL_COVERAGE`]) and
/// texels more than [`UPSAMPLE_DEPTH_CUT`] `r` from `z` skipped and the rest renormalised;
/// `None` when none is left.
#[allow(clippy::too_many_arguments)]
fn lookup_depth(
    buffer: &[Avg],
    mip: u32,
    width: u32,
    height: u32,
    x: u32,
    y: u32,
    z: f64,
    r: f64,
) -> Option<[f64; 3]> {
    let (mut sum, mut wsum) = ([0.0; 3], 0.0);
    for (i, w) in lookup_weights(buffer, mip, width, height, x, y, z, r) {
        let t = buffer[i];
        for (k, v) in [t.pos[0], t.pos[1], t.nd[3]].into_iter().enumerate() {
            sum[k] += w * v;
        }
        wsum += w;
    }
    (wsum > 0.0).then(|| sum.map(|v| v / wsum))
}

/// The four texels of [`lookup_depth`]'s bilinear lookup at full-resolution pixel `(x, y)`
/// (clamped to the edge) with their weights: 0 for a skipped one (sky, more than
/// [`UPSAMPLE_DEPTH_CUT`] boxes from `z`, or only partly covered).
#[allow(clippy::too_many_arguments)]
fn lookup_weights(
    buffer: &[Avg],
    mip: u32,
    width: u32,
    height: u32,
    x: u32,
    y: u32,
    z: f64,
    r: f64,
) -> [(usize, f64); 4] {
    let (mw, mh) = mip_size(width, height, mip);
    let scale = (1u32 << mip) as f64;
    let q = [
        (x as f64 + 0.5) / scale - 0.5,
        (y as f64 + 0.5) / scale - 0.5,
    ];
    let base = q.map(f64::floor);
    let f = [q[0] - base[0], q[1] - base[1]];
    [(0, 0), (1, 0), (0, 1), (1, 1)].map(|(dx, dy)| {
        let tx = (base[0] as i64 + dx).clamp(0, mw as i64 - 1);
        let ty = (base[1] as i64 + dy).clamp(0, mh as i64 - 1);
        let wx = if dx == 0 { 1.0 - f[0] } else { f[0] };
        let wy = if dy == 0 { 1.0 - f[1] } else { f[1] };
        let i = (ty * mw as i64 + tx) as usize;
        (
            i,
            if skipped(&buffer[i], z, r) {
                0.0
            } else {
                wx * wy
            },
        )
    })
}

/// Whether the depth-aware lookups skip blurred texel `t` for a pixel of depth `z` with depth
/// box `r`: sky, more than [`UPSAMPLE_DEPTH_CUT`] boxes from `z`, or only partly covered
/// ([`FULL_COVERAGE`]).
fn skipped(t: &Avg, z: f64, r: f64) -> bool {
    let mu = t.nd[3];
    is_sky(mu as f32)
        || (mu - z).abs() > (UPSAMPLE_DEPTH_CUT as f32 as f64) * r
        || t.coverage < FULL_COVERAGE
}

/// Each component of a unit diagonal, `1 / sqrt(2)`: an axis turned by 45 degrees on
/// [`turned`]'s texels is `(x - y, x + y) * DIAGONAL`.
pub const DIAGONAL: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// Whether mip texel `(tx, ty)` turns its four horizons onto the diagonals (`-diag`): the
/// odd squares of a checkerboard.
pub fn turned(tx: u32, ty: u32) -> bool {
    (tx + ty) & 1 == 1
}

/// The nine texels of the horizons' tent at full-resolution pixel `(x, y)` (`-diag`), with
/// their weights: the pixel's own texel `(x >> mip, y >> mip)` and its eight neighbours
/// (clamped to the edge), weighing `((1 - g) / 2, 1 / 2, g / 2)` along each axis, `g` the
/// pixel centre's position inside its own texel (0..1). It is the bilinear lookup of the
/// texels' 2x2 means at their corners, so the two squares of [`turned`]'s checkerboard weigh
/// exactly half each wherever the pixel lies; skipped texels weigh 0, as in the bilinear
/// lookup (sky, more than [`UPSAMPLE_DEPTH_CUT`] boxes from `z`, or only partly covered).
#[allow(clippy::too_many_arguments)]
pub fn tent_weights(
    buffer: &[Avg],
    mip: u32,
    width: u32,
    height: u32,
    x: u32,
    y: u32,
    z: f64,
    r: f64,
) -> [(usize, f64); 9] {
    let (mw, mh) = mip_size(width, height, mip);
    let scale = (1u32 << mip) as f64;
    let own = [(x >> mip) as i64, (y >> mip) as i64];
    let g = [
        (x as f64 + 0.5) / scale - own[0] as f64,
        (y as f64 + 0.5) / scale - own[1] as f64,
    ];
    let tent = |d: i64, g: f64| match d {
        -1 => (1.0 - g) * 0.5,
        0 => 0.5,
        _ => g * 0.5,
    };
    std::array::from_fn(|k| {
        let (dx, dy) = (k as i64 % 3 - 1, k as i64 / 3 - 1);
        let tx = (own[0] + dx).clamp(0, mw as i64 - 1);
        let ty = (own[1] + dy).clamp(0, mh as i64 - 1);
        let i = (ty * mw as i64 + tx) as usize;
        let w = tent(dx, g[0]) * tent(dy, g[1]);
        (i, if skipped(&buffer[i], z, r) { 0.0 } else { w })
    })
}

/// The four horizons of every texel of the blurred mip (`CVariant::coarse`), each at its
/// centre pixel ([`centre_pixel`]) with that pixel's view position and normal: `(blocked,
/// bounce * blocked)` as [`horizon_occlusion`] gives them (the bounce premultiplied, so that the
/// shading interpolates both linearly), with `c_avg` the texel's own; zeros where the centre
/// pixel is sky.
fn coarse_horizons(
    buffer: &[Avg],
    l0: &GBufferLevel,
    v: &CVariant,
    params: &SsdoParams,
) -> Vec<(f64, [f64; 3])> {
    let (width, height) = (l0.width, l0.height);
    let (mw, mh) = mip_size(width, height, v.mip);
    let mut out = Vec::with_capacity((mw * mh) as usize);
    for ty in 0..mh {
        for tx in 0..mw {
            let (cx, cy) = centre_pixel(tx, ty, v.mip, width, height);
            let nd = l0.nd[l0.index(cx, cy)];
            if is_sky(nd[3]) {
                out.push((0.0, [0.0; 3]));
                continue;
            }
            let p = projection(params).pixel_position(cx, cy, nd[3] as f64, width, height);
            let n = unit_normal([nd[0], nd[1], nd[2]]);
            let (c_avg, _) = nearest_color_d(buffer, v, params, width, height, cx, cy);
            let (blocked, bounce) = horizon_occlusion(buffer, l0, v, params, (cx, cy), p, n, c_avg);
            out.push((blocked, bounce.map(|c| c * blocked)));
        }
    }
    out
}

/// `(c_avg, D)` of the texel nearest to full-resolution pixel `(x, y)` (the frame's mean colour
/// for `c_avg` without the colour blur); zeros for sky.
fn nearest_color_d(
    buffer: &[Avg],
    v: &CVariant,
    params: &SsdoParams,
    width: u32,
    height: u32,
    x: u32,
    y: u32,
) -> ([f64; 3], f64) {
    let (mw, mh) = mip_size(width, height, v.mip);
    let (tx, ty) = ((x >> v.mip).min(mw - 1), (y >> v.mip).min(mh - 1));
    let a = buffer[(ty * mw + tx) as usize];
    if is_sky(a.nd[3] as f32) {
        return ([0.0; 3], 0.0);
    }
    let light = [0, 1, 2].map(|k| params.light_dir[k] as f64);
    let d = directional(
        [a.nd[0], a.nd[1], a.nd[2]],
        light,
        params.directional_power as f64,
    );
    if !v.color {
        // No colour blur: the frame's mean colour stands in.
        return ([0, 1, 2].map(|k| params.mean_color[k] as f64), d);
    }
    ([a.color[0], a.color[1], a.color[2]], d)
}

/// Points along each screen axis at which the four-horizon occlusion (`CVariant::horizons`)
/// reads the blurred positions: at `k / HORIZON_STEPS` of the radius's size in pixels,
/// `k = 1..=HORIZON_STEPS`. Three: one point near the pixel (a crease), one at the radius and
/// one between, 48 blurred depths and colours per pixel. The default of `CVariant::steps`.
pub const HORIZON_STEPS: u32 = 3;

/// Width of the edge fix's ramp, as a share of `edge_threshold`: a texel whose
/// relative depth disagreement `rel` is at most `(1 - EDGE_RAMP)` times the threshold counts
/// fully, one at the threshold or beyond not at all, linearly between ([`edge_keep`]).
pub const EDGE_RAMP: f64 = 0.25;

/// Smallest ramp width [`edge_keep`] divides by (an `edge_threshold` of 0 keeps nothing).
pub const MIN_EDGE_RAMP: f64 = 1e-6;

/// How much the edge fix keeps of a horizons texel, or of a pixel's occlusion, at relative
/// depth disagreement `rel = |z_c - mu| / z_c`: `clamp((threshold - rel) / max(threshold EDGE_RAMP,
/// MIN_EDGE_RAMP), 0, 1)`. Continuous, so the GPU and the f64 reference cannot round a texel
/// to opposite sides of a hard cut; what the cut dropped (`rel > threshold`) stays dropped.
pub fn edge_keep(rel: f64, threshold: f64) -> f64 {
    ((threshold - rel) / (threshold * EDGE_RAMP).max(MIN_EDGE_RAMP)).clamp(0.0, 1.0)
}

/// The full-resolution pixel at the centre of mip-`mip` texel `(tx, ty)`:
/// `t * 2^mip + 2^mip / 2`, clamped to the image.
pub fn centre_pixel(tx: u32, ty: u32, mip: u32, width: u32, height: u32) -> (u32, u32) {
    let half = (1u32 << mip) / 2;
    (
        ((tx << mip) + half).min(width - 1),
        ((ty << mip) + half).min(height - 1),
    )
}

/// The elevation of a point at `d` (length `len`) from the pixel above its tangent plane,
/// normal `n`: `max(n . d / len, 0)`, faded from full at one radius `r` to none at
/// [`HORIZON_REACH`] radii; 0 at the pixel itself.
fn elevation(d: [f64; 3], len: f64, n: [f64; 3], r: f64) -> f64 {
    if len <= 0.0 {
        return 0.0;
    }
    let fade = ((HORIZON_REACH * r - len) / ((HORIZON_REACH - 1.0) * r)).clamp(0.0, 1.0);
    (dot(n, d) / len).max(0.0) * fade
}

/// One point of a horizon at continuous full-resolution position `s` (pixels), seen from view
/// position `p` with normal `n` and radius `r`: each of the bilinear lookup's four texels at
/// mip `mip` (outside the mip, of sky or only partly covered: skipped) rises
/// `e = max(n . d / |d|, 0) * fade` above the tangent plane, `d` from `p` to the texel's blurred
/// centroid `(x, y, -mu)` and `fade` 1 within one radius, 0 at
/// [`HORIZON_REACH`] radii ([`elevation`]). With the edge fix, a texel whose blurred depth
/// `mu` and the full-resolution depth `z_c` at its centre pixel ([`centre_pixel`]) disagree,
/// `|z_c - mu| / z_c > edge_threshold`, straddles a silhouette, and its centroid floats between
/// the surfaces: its elevation and its chord vertex move to those of the centre pixel's own
/// position `c` (a sky `z_c` skips the texel), ramped in: `e = e_c + k (e - e_c)`,
/// `k` = [`edge_keep`], so no rounding flips a texel from one to the other. Elevations blend,
/// not positions: a centre pixel that is the pixel itself rises 0, where a blended position
/// would point along the centroid however small `k` (skipping such texels, as until
/// 2026-12-24, lost every occluder smaller than a texel). Returns the elevation `sum w e`
/// over the kept texels (skipped ones rise nothing, so the output is continuous where texels turn to sky;
/// elevations are interpolated, not positions, so a column in front of a wall is no occluder
/// halfway between them) and the sums `sum w e^2` and `sum w e^2 c` that weigh the texels'
/// colours: `c` the texel's blurred colour as its average normal `n_t` shows it to the pixel
/// ([`seen_color`]: towards its far side where `n_t` faces away). With `-point`
/// ([`CVariant::point`]) only the texel the point falls in counts, at weight 1.
#[allow(clippy::too_many_arguments)]
fn horizon_point(
    buffer: &[Avg],
    l0: &GBufferLevel,
    v: &CVariant,
    params: &SsdoParams,
    s: [f64; 2],
    p: [f64; 3],
    n: [f64; 3],
) -> HorizonPoint {
    let r = params.radius as f64;
    let (width, height) = (l0.width, l0.height);
    let (mw, mh) = mip_size(width, height, v.mip);
    let scale = (1u32 << v.mip) as f64;
    // Far outside the mip, every texel is skipped anyway; the clamp keeps the indices small.
    let q = [
        (s[0] / scale - 0.5).clamp(-2.0, mw as f64 + 1.0),
        (s[1] / scale - 0.5).clamp(-2.0, mh as f64 + 1.0),
    ];
    // `-point`: the one texel the point falls in, at full weight (its nearest texel centre).
    let (base, f, taps): (_, _, &[(i64, i64)]) = if v.point {
        (q.map(|x| (x + 0.5).floor()), [0.0; 2], &[(0, 0)])
    } else {
        let base = q.map(f64::floor);
        (
            base,
            [q[0] - base[0], q[1] - base[1]],
            &[(0, 0), (1, 0), (0, 1), (1, 1)],
        )
    };
    let mut pt = HorizonPoint::default();
    for &(dx, dy) in taps {
        let (tx, ty) = (base[0] as i64 + dx, base[1] as i64 + dy);
        if tx < 0 || ty < 0 || tx >= mw as i64 || ty >= mh as i64 {
            continue;
        }
        let t = buffer[(ty * mw as i64 + tx) as usize];
        if is_sky(t.nd[3] as f32) || t.coverage < FULL_COVERAGE {
            continue;
        }
        let d = [t.pos[0] - p[0], t.pos[1] - p[1], -t.nd[3] - p[2]];
        let len = dot(d, d).sqrt();
        if len <= 0.0 {
            continue;
        }
        let mut e = elevation(d, len, n, r);
        let mut at = d;
        if v.edge_fix {
            let (cx, cy) = centre_pixel(tx as u32, ty as u32, v.mip, width, height);
            let zc = l0.nd[l0.index(cx, cy)][3];
            if is_sky(zc) {
                continue;
            }
            let keep = edge_keep(
                (zc as f64 - t.nd[3]).abs() / zc as f64,
                params.edge_threshold as f64,
            );
            if keep < 1.0 {
                let c = projection(params).pixel_position(cx, cy, zc as f64, width, height);
                let dc = [c[0] - p[0], c[1] - p[1], c[2] - p[2]];
                let ec = elevation(dc, dot(dc, dc).sqrt(), n, r);
                e = ec + (e - ec) * keep;
                at = [0, 1, 2].map(|k| dc[k] + (d[k] - dc[k]) * keep);
            }
        }
        let w =
            (if dx == 0 { 1.0 - f[0] } else { f[0] }) * (if dy == 0 { 1.0 - f[1] } else { f[1] });
        let c = if v.color {
            [t.color[0], t.color[1], t.color[2]]
        } else {
            [0, 1, 2].map(|k| params.mean_color[k] as f64)
        };
        // A texel facing away from the pixel shows it the blocker's far side.
        let c = seen_color(params, c, [t.nd[0], t.nd[1], t.nd[2]], d, len);
        pt.rise += w * e;
        pt.weight += w * e * e;
        pt.share += w;
        for k in 0..3 {
            pt.color[k] += w * e * e * c[k];
            pt.tint[k] += w * c[k];
            pt.at[k] += w * at[k];
            pt.normal[k] += w * t.nd[k];
        }
    }
    pt
}

/// What [`horizon_point`] sums over a point's kept texels, each weighted by its bilinear
/// weight `w`.
#[derive(Debug, Clone, Copy, Default)]
struct HorizonPoint {
    /// `sum w e`: the point's elevation.
    rise: f64,
    /// `sum w e^2`.
    weight: f64,
    /// `sum w e^2 c`.
    color: [f64; 3],
    /// `sum w`: how much of the point was kept (1 for a whole texel, or a whole bilinear
    /// lookup, that nothing skipped).
    share: f64,
    /// `sum w d`: the kept texels' centroids, from the pixel.
    at: [f64; 3],
    /// `sum w n_t`: their average normals.
    normal: [f64; 3],
    /// `sum w c`: their colours as they show to the pixel.
    tint: [f64; 3],
}

/// A point's polyline vertex (`CVariant::chords`): its kept centroid, its renormalised normal,
/// its share and its colour as it shows to the pixel (all zero where nothing was kept).
fn vertex(pt: &HorizonPoint) -> Vertex {
    if pt.share <= 0.0 {
        return Vertex::default();
    }
    let len = dot(pt.normal, pt.normal).sqrt();
    let normal = if len > MIN_NORMAL_LENGTH {
        pt.normal.map(|x| x / len)
    } else {
        [0.0; 3]
    };
    Vertex {
        at: pt.at.map(|x| x / pt.share),
        normal,
        share: pt.share,
        color: pt.tint.map(|x| x / pt.share),
    }
}

/// The four horizons of full-resolution pixel `(x, y)` at view position `p`, normal `n`
/// (`CVariant::horizons`): along each screen axis (left, right, up, down), `CVariant::steps`
/// points out to the radius's size in pixels ([`horizon_point`]); per axis the highest point's
/// elevation is the horizon's sine (with `-chords`, or the rise of the polyline from the pixel
/// through the points where it leaves the radius, [`crate::chords::chord_rise`], if higher)
/// and the axis's colour the texels' colours weighted by `e^2` (and each chord's far end's by
/// its rise squared). Returns the blocked share (the mean `sin^2`) and the bounce colour (the axes'
/// colours weighted by their `sin^2`; `c_avg` where the sum is at most
/// `MIN_BLOCKED`).
#[allow(clippy::too_many_arguments)]
fn horizon_occlusion(
    buffer: &[Avg],
    l0: &GBufferLevel,
    v: &CVariant,
    params: &SsdoParams,
    (x, y): (u32, u32),
    p: [f64; 3],
    n: [f64; 3],
    c_avg: [f64; 3],
) -> (f64, [f64; 3]) {
    let r_px = params.radius as f64 * params.proj[1] as f64 * l0.height as f64 / (2.0 * -p[2]);
    let (mut blocked, mut color) = (0.0, [0.0; 3]);
    let turn = v.diagonals && turned(x >> v.mip, y >> v.mip);
    for axis in [[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]] {
        let dir = if turn {
            // The axis turned by 45 degrees (DIAGONAL rounded to f32, as the shader holds it).
            let s = DIAGONAL as f32 as f64;
            [(axis[0] - axis[1]) * s, (axis[0] + axis[1]) * s]
        } else {
            axis
        };
        let (mut best, mut weight, mut c) = (0.0f64, 0.0, [0.0; 3]);
        let mut a = Vertex::pixel(n);
        for k in 1..=v.steps {
            let t = k as f64 / v.steps as f64 * r_px;
            let s = [x as f64 + 0.5 + dir[0] * t, y as f64 + 0.5 + dir[1] * t];
            let pt = horizon_point(buffer, l0, v, params, s, p, n);
            best = best.max(pt.rise);
            if v.chords {
                // A chord that rises weighs in as a point does, with its far end's colour.
                let b = vertex(&pt);
                let rise = chord_rise(&a, &b, n, params.radius as f64);
                best = best.max(rise);
                weight += rise * rise;
                for (c, &x) in c.iter_mut().zip(&b.color) {
                    *c += rise * rise * x;
                }
                a = b;
            }
            weight += pt.weight;
            for (c, &x) in c.iter_mut().zip(&pt.color) {
                *c += x;
            }
        }
        if weight > 0.0 {
            blocked += best * best;
            for (color, &c) in color.iter_mut().zip(&c) {
                *color += best * best * c / weight;
            }
        }
    }
    let bounce = if blocked > MIN_BLOCKED {
        color.map(|x| x / blocked)
    } else {
        c_avg
    };
    (blocked * 0.25, bounce)
}

/// SSDO-C of a G-buffer (all levels, as read back from the GPU) with a frame's uniforms.
/// Refused as [`blur`] is.
pub fn reference(
    data: &GBufferData,
    params: &SsdoParams,
    v: &CVariant,
) -> Result<MethodOutput, Refusal> {
    let blurred = blur(data, v, params)?;
    let l0 = &data.levels[0];
    let coarse = if v.coarse {
        coarse_horizons(&blurred, l0, v, params)
    } else {
        Vec::new()
    };
    let (width, height) = (l0.width, l0.height);
    let half_px = footprint_half_px(v) as f32 as f64;
    let mut out = OutputWriter::new(width, height);
    for y in 0..height {
        for x in 0..width {
            let i = l0.index(x, y);
            let (nd, c) = (l0.nd[i], clean_color(l0.color[i]));
            if is_sky(nd[3]) {
                out.sky(c);
                continue;
            }
            let z = nd[3] as f64;
            let c = [c[0] as f64, c[1] as f64, c[2] as f64];
            let (mut c_avg, d) = nearest_color_d(&blurred, v, params, width, height, x, y);
            let mut occ = 0.0;
            let p = projection(params).pixel_position(x, y, z, width, height);
            let n = unit_normal([nd[0], nd[1], nd[2]]);
            if v.horizons && !v.coarse {
                let (blocked, bounce) =
                    horizon_occlusion(&blurred, l0, v, params, (x, y), p, n, c_avg);
                occ = blocked;
                c_avg = bounce;
            }
            // The radius, capped by the footprint's world size at the pixel's tap stride (as
            // the shader).
            let stride = tap_stride(params, nd[3], v.mip, v.kernel) as f64;
            let r = (params.radius as f64)
                .min(half_px * stride * 2.0 * z / (params.proj[1] as f64 * height as f64));
            if v.coarse {
                // The footprint's horizons, interpolated with the depth lookup's weights; the
                // bounce where they block anything (the per-pixel form's MIN_BLOCKED on the
                // sum of four sin^2, a quarter of it on the blocked share).
                let (mut wsum, mut blocked, mut bounce) = (0.0, 0.0, [0.0; 3]);
                let (tent, bilinear);
                let weights: &[(usize, f64)] = if v.diagonals {
                    tent = tent_weights(&blurred, v.mip, width, height, x, y, z, r);
                    &tent
                } else {
                    bilinear = lookup_weights(&blurred, v.mip, width, height, x, y, z, r);
                    &bilinear
                };
                for &(i, w) in weights {
                    wsum += w;
                    blocked += w * coarse[i].0;
                    for (b, &c) in bounce.iter_mut().zip(&coarse[i].1) {
                        *b += w * c;
                    }
                }
                if wsum > 0.0 {
                    occ = blocked / wsum;
                    if blocked > 0.25 * MIN_BLOCKED * wsum {
                        c_avg = bounce.map(|c| c / blocked);
                    }
                }
            }
            if !v.horizons
                && let Some([cx, cy, mu]) = lookup_depth(&blurred, v.mip, width, height, x, y, z, r)
            {
                // Eq. 2 along the view ray, or along the normal: the height of the
                // neighbourhood's centroid above the pixel's tangent plane.
                let height = dot(n, [cx - p[0], cy - p[1], -mu - p[2]]);
                let k = params.normal_frame as f64;
                occ = statvo(z, mu, r) * (1.0 - k) + statvo(0.0, -height, r) * k;
                // Edge fix: the mip average straddles a silhouette (mip-m jaggies over a
                // full-resolution edge), so eq. 2's occlusion of it is not this pixel's.
                // The horizons' occlusion does not come from mu: their edge fix is in the
                // points (horizon_point; this cut, until 2026-12-24, erased the occlusion
                // beside every contact).
                if v.edge_fix {
                    occ *= edge_keep((z - mu).abs() / z, params.edge_threshold as f64);
                }
            }
            let al = data.albedo[i];
            let a = [al[0] as f64, al[1] as f64, al[2] as f64];
            let s = shade(params, c, a, occ, d, c_avg);
            out.shaded(s.color, s.visibility, s.indirect);
        }
    }
    Ok(out.finish())
}

/// The normal weight of a tap: `max(n . n', 0)^k` for `k > 0`; 1 (no normal test at all)
/// for `k <= 0`.
fn normal_weight(centre: [f64; 4], tap: [f64; 4], k: f64) -> f64 {
    if k <= 0.0 {
        return 1.0;
    }
    let cosine = centre[0] * tap[0] + centre[1] * tap[1] + centre[2] * tap[2];
    if cosine > 0.0 { cosine.powf(k) } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gbuffer::{synthetic, synthetic_frame};
    use crate::settings::SsdoSettings;
    use crate::statvo::far_side;

    fn params(w: u32, h: u32) -> SsdoParams {
        SsdoParams::new(&synthetic_frame(w, h), &SsdoSettings::default())
    }

    /// The tent of `-diag` sums to 1 and, away from the image's edge texels (where its taps
    /// are clamped), weighs the checkerboard's two squares exactly half each at every pixel of
    /// a texel; a texel of another depth, of sky or partly covered weighs nothing.
    #[test]
    fn the_tent_weighs_both_squares_of_the_checkerboard_half() {
        let mut rng = 0x2545f491u32;
        let mut next = move || {
            rng ^= rng << 13;
            rng ^= rng >> 17;
            rng ^= rng << 5;
            rng as f64 / u32::MAX as f64
        };
        for mip in 1..=crate::image_pass::MAX_MIP {
            let (width, height) = (37 << mip, 23 << mip);
            let (mw, mh) = mip_size(width, height, mip);
            let z = 4.0;
            let buffer: Vec<Avg> = (0..mw * mh)
                .map(|_| Avg {
                    nd: [0.0, 0.0, 1.0, z + 0.1 * (next() - 0.5)],
                    coverage: 1.0,
                    ..Default::default()
                })
                .collect();
            for (x, y) in [(0, 0), (width - 1, height - 1), (77, 41), (78, 40), (3, 2)] {
                for dx in 0..1 << mip {
                    let (x, y) = ((x + dx).min(width - 1), y);
                    let w = tent_weights(&buffer, mip, width, height, x, y, z, 1.0);
                    let total: f64 = w.iter().map(|t| t.1).sum();
                    let odd: f64 = w
                        .iter()
                        .filter(|(i, _)| turned(*i as u32 % mw, *i as u32 / mw))
                        .map(|t| t.1)
                        .sum();
                    assert!((total - 1.0).abs() < 1e-12, "mip {mip} ({x}, {y}): {total}");
                    // At the edge the clamped taps fall on the edge texels: no balance there.
                    let (tx, ty) = (x >> mip, y >> mip);
                    if tx > 0 && ty > 0 && tx + 1 < mw && ty + 1 < mh {
                        assert!((odd - 0.5).abs() < 1e-12, "mip {mip} ({x}, {y}): {odd}");
                    }
                }
            }
            // A neighbour across a silhouette, of sky or partly covered is dropped.
            let (x, y) = (5 << mip, 7 << mip);
            let own = (7 * mw + 5) as usize;
            for (k, bad) in [own - 1, own + 1, own + mw as usize]
                .into_iter()
                .enumerate()
            {
                let mut b = buffer.clone();
                match k {
                    0 => b[bad].nd[3] = z + 5.0,
                    1 => b[bad] = Avg::default(),
                    _ => b[bad].coverage = 0.5,
                }
                let w = tent_weights(&b, mip, width, height, x, y, z, 1.0);
                assert!(w.iter().all(|&(i, w)| i != bad || w == 0.0), "{k}");
                assert!(w.iter().any(|&(i, w)| i == own && w > 0.0), "{k}");
            }
        }
    }

    /// With the edge fix, a blocker smaller than a mip texel still darkens the floor beside
    /// it: the texel holding it straddles a silhouette, and its points rise to the blocker's
    /// centre pixel instead of vanishing (as they did until 2026-12-24), per pixel and once
    /// per texel at mip 2. A floor without it stays open.
    #[test]
    fn the_edge_fix_keeps_a_blocker_smaller_than_a_texel() {
        let (w, h) = (64, 32);
        let floor = |post: bool| {
            let mut data = crate::gbuffer::flat_floor(w, h);
            // 2x2 pixels of mip 2's texel (9, 3), its centre pixel (38, 14) among them: the
            // texel's mean depth 3.8 is 19% off the centre's 3.2, past edge_threshold (0.1).
            let level = &mut data.levels[0];
            for (x, y) in [(37, 13), (38, 13), (37, 14), (38, 14)]
                .into_iter()
                .filter(|_| post)
            {
                let i = level.index(x, y);
                level.nd[i][3] = 3.2;
            }
            data.with_reference_mips(2)
        };
        let p = params(w, h);
        for v in [
            CVariant {
                mip: 2,
                ..CVariant::default()
            },
            CVariant {
                mip: 2,
                coarse: true,
                point: true,
                chords: true,
                steps: 2,
                ..CVariant::default()
            },
        ] {
            assert!(v.edge_fix, "{v}");
            // The darkest floor pixel of the row beside the post (not the post's own).
            let darkest = |data: &GBufferData| {
                let out = reference(data, &p, &v).unwrap();
                (24..36)
                    .map(|x| out.color[(14 * w + x) as usize][3])
                    .fold(1.0f32, f32::min)
            };
            let open = darkest(&floor(false));
            let beside = darkest(&floor(true));
            assert!(open > 0.999, "{v}: the open floor down to {open}");
            // Skipping the post's texel left 0.997 in both forms.
            assert!(beside < 0.98, "{v}: beside the post {beside}");
        }
    }

    #[test]
    fn hostile_input_gives_finite_output_and_bad_depth_is_sky() {
        for (w, h, seed) in [(64, 48, 1), (45, 31, 2)] {
            let data = crate::gbuffer::hostile(w, h, seed).with_reference_mips(2);
            for settings in [
                SsdoSettings::default(),
                SsdoSettings {
                    paper_shading: 1.0,
                    average_normal_power: 8.0,
                    ..SsdoSettings::default()
                },
            ] {
                let p = SsdoParams::new(&synthetic_frame(w, h), &settings);
                for v in CVariant::space() {
                    let out = reference(&data, &p, &v).unwrap();
                    crate::gbuffer::assert_hostile_output(&out, &data, &format!("{w}x{h} {v}"));
                }
            }
        }
    }

    #[test]
    fn reference_c_a_tilted_plane_never_occludes_itself_along_the_normal() {
        let (w, h) = (96, 64);
        let data = crate::gbuffer::tilted_plane(w, h, 20.0);
        let geometry = data.levels[0].nd.iter().filter(|t| !is_sky(t[3])).count();
        assert!(geometry > (w * h / 2) as usize, "{geometry}");
        let mut settings = SsdoSettings::default();
        let darkest = |s: &SsdoSettings| {
            let p = SsdoParams::new(&synthetic_frame(w, h), s);
            let out = reference(&data, &p, &CVariant::paper_default()).unwrap();
            out.color.iter().map(|c| c[3]).fold(1.0f32, f32::min)
        };
        settings.normal_frame = 1.0;
        let along_normal = darkest(&settings);
        settings.normal_frame = 0.0;
        let along_view = darkest(&settings);
        // Along the normal the plane's centroid lies on it; along the view ray its depths
        // (convex in the screen) put the mean behind or before the pixel.
        assert!(
            along_normal > 0.999,
            "normal frame: visibility down to {along_normal}"
        );
        assert!(
            along_view < 0.99,
            "view frame: visibility down to {along_view}"
        );
    }

    #[test]
    fn reference_c_horizons_leave_a_tilted_plane_open() {
        let (w, h) = (96, 64);
        let data = crate::gbuffer::tilted_plane(w, h, 20.0);
        let out = reference(&data, &params(w, h), &CVariant::default()).unwrap();
        let darkest = out.color.iter().map(|c| c[3]).fold(1.0f32, f32::min);
        assert!(darkest > 0.999, "horizons: visibility down to {darkest}");
    }

    #[test]
    fn reference_c_horizons_darken_beside_a_wall_and_bounce_the_walls_colour() {
        // Left: a grey floor facing the camera at depth 4; right: a red wall 0.3 nearer,
        // facing left. Beside the wall the horizon towards it rises and the bounce is the
        // blurred colour where it rises: with the normal weight on, mostly the wall's (red; the
        // bilinear lookups beside the crease mix in some floor), where eq. 2's one centroid
        // takes the neighbourhood's colour, more of it grey.
        let (w, h) = (64, 32);
        let data = crate::gbuffer::floor_beside_wall(w, h).with_reference_mips(2);
        let settings = SsdoSettings {
            average_normal_power: 8.0,
            ..SsdoSettings::default()
        };
        let p = SsdoParams::new(&synthetic_frame(w, h), &settings);
        let at = (h / 2 * w + w / 2 - 1) as usize;
        let far = (h / 2 * w + 1) as usize;
        let v = CVariant {
            edge_fix: false,
            ..CVariant::default()
        };
        let horizons = reference(&data, &p, &v).unwrap();
        let (c, i) = (horizons.color[at], horizons.indirect[at]);
        assert!(c[3] < 0.95 && horizons.color[far][3] > c[3], "{c:?}");
        let paper = reference(&data, &p, &v.paper()).unwrap();
        let pi = paper.indirect[at];
        assert!(i[0] > 2.0 * i[1] && i[1] == i[2], "{i:?}");
        assert!(i[0] / i[1] > 1.5 * pi[0] / pi[1], "{i:?} against {pi:?}");
    }

    #[test]
    fn edge_keep_ramps_from_the_threshold_and_has_no_step() {
        assert_eq!(edge_keep(0.0, 0.1), 1.0);
        assert!(edge_keep(0.1 * (1.0 - EDGE_RAMP), 0.1) > 1.0 - 1e-12);
        assert_eq!(edge_keep(0.05, 0.1), 1.0);
        assert!((edge_keep(0.1 * (1.0 - EDGE_RAMP / 2.0), 0.1) - 0.5).abs() < 1e-12);
        assert!(edge_keep(0.1, 0.1) < 1e-12);
        assert_eq!(edge_keep(1.0, 0.1), 0.0);
        // A threshold of 0 keeps nothing, and never divides by zero.
        assert_eq!(edge_keep(0.0, 0.0), 0.0);
        assert_eq!(edge_keep(1e-3, 0.0), 0.0);
        // No step anywhere: neighbouring arguments give neighbouring shares.
        for i in 0..1000 {
            let rel = i as f64 * 2e-4;
            let step = (edge_keep(rel + 1e-9, 0.1) - edge_keep(rel, 0.1)).abs();
            assert!(
                step <= 1e-9 / (0.1 * EDGE_RAMP) + 1e-12,
                "a step of {step} at {rel}"
            );
        }
    }

    #[test]
    fn reference_c_a_wall_seen_from_behind_bounces_its_far_side() {
        // The red wall beside the floor, turned to face the camera and the sun but away from
        // the floor (normal (0.6, 0, 0.8), n . L = 0.6): the floor sees its far side, lit by
        // the sky alone. far_side = 1 scales each such texel's colour by
        // sky / (sky + E n.L / pi), so the bounce stays red and grows darker.
        let (w, h) = (64, 32);
        let mut data = crate::gbuffer::floor_beside_wall(w, h);
        let l0 = &mut data.levels[0];
        for y in 0..h {
            for x in w / 2..w {
                let i = l0.index(x, y);
                l0.nd[i] = [0.6, 0.0, 0.8, 3.7];
            }
        }
        let data = data.with_reference_mips(2);
        let v = CVariant {
            edge_fix: false,
            ..CVariant::default()
        };
        let run = |k: f32| {
            let s = SsdoSettings {
                far_side: k,
                average_normal_power: 8.0,
                ..SsdoSettings::default()
            };
            let p = SsdoParams::new(&synthetic_frame(w, h), &s);
            reference(&data, &p, &v).unwrap()
        };
        let (own, far) = (run(0.0), run(1.0));
        let at = (h / 2 * w + w / 2 - 2) as usize;
        let (a, b) = (own.indirect[at], far.indirect[at]);
        assert!(a[0] > 0.0 && b[0] < 0.9 * a[0], "{a:?} -> {b:?}");
        assert_eq!(own.color[at][3], far.color[at][3], "the visibility changed");
        // The far side of a surface with no normal is the surface itself, and a face turned
        // from the sun keeps its colour on both sides.
        let p = SsdoParams::new(&synthetic_frame(w, h), &SsdoSettings::default());
        assert_eq!(far_side(&p, [0.3, 0.2, 0.1], [0.0; 3]), [0.3, 0.2, 0.1]);
        let l = [0, 1, 2].map(|k| p.light_dir[k] as f64);
        let perpendicular = unit_normal([l[1] as f32, -l[0] as f32, 0.0]);
        let f = far_side(&p, [0.3, 0.2, 0.1], perpendicular);
        assert!(
            f.iter()
                .zip([0.3, 0.2, 0.1])
                .all(|(a, b)| (a - b).abs() < 1e-6),
            "{f:?}"
        );
    }

    /// A flat, fronto-parallel wall at depth `z` with one colour.
    fn wall(w: u32, h: u32, z: f32) -> GBufferData {
        let level = GBufferLevel {
            width: w,
            height: h,
            nd: vec![[0.0, 0.0, 1.0, z]; (w * h) as usize],
            color: vec![[0.4, 0.5, 0.6, 1.0]; (w * h) as usize],
        };
        GBufferData {
            albedo: vec![[0.5; 4]; (w * h) as usize],
            levels: vec![level],
        }
        .with_reference_mips(2)
    }

    #[test]
    fn reference_c_weights_are_a_gaussian_of_a_quarter_kernel() {
        let w = spatial_weights(5);
        assert_eq!(w.len(), 5);
        assert_eq!(w[2], 1.0);
        // sigma = 1.25: exp(-4 / 3.125) at offset 2.
        assert!((w[0] - (-1.28f64).exp()).abs() < 1e-7 && w[0] == w[4]);
        assert_eq!(
            footprint_half_px(&CVariant {
                kernel: 7,
                mip: 2,
                edge_fix: false,
                ..CVariant::default()
            }),
            14.0
        );
    }

    #[test]
    fn reference_c_flat_wall_is_unoccluded_and_keeps_its_colour() {
        let (w, h) = (24, 16);
        let p = params(w, h);
        for v in CVariant::space() {
            let out = reference(&wall(w, h, 4.0), &p, &v).unwrap();
            for (c, ind) in out.color.iter().zip(&out.indirect) {
                assert!((c[3] - 1.0).abs() < 1e-6, "{v}: visibility {}", c[3]);
                assert!(
                    (c[0] - 0.4).abs() < 1e-6 && (c[2] - 0.6).abs() < 1e-6,
                    "{v}: {c:?}"
                );
                assert!(ind.iter().all(|x| x.abs() < 1e-6), "{v}: indirect {ind:?}");
            }
        }
    }

    #[test]
    fn reference_c_blur_does_not_cross_depth_steps_or_sky() {
        let (w, h) = (16, 8);
        let mut g = wall(w, h, 4.0);
        let l = &mut g.levels[0];
        for y in 0..h {
            for x in 0..w {
                let i = l.index(x, y);
                if x >= 8 {
                    l.nd[i][3] = 2.0; // a step of half the depth: far beyond 5%
                    l.color[i] = [1.0, 0.0, 0.0, 1.0];
                }
                if x == 0 {
                    l.nd[i] = [f32::NAN, f32::NAN, f32::NAN, f32::NAN];
                }
            }
        }
        let p = params(w, h);
        let v = CVariant {
            kernel: 9,
            mip: 0,
            edge_fix: false,
            ..CVariant::default()
        };
        let b = blur(&g, &v, &p).unwrap();
        for y in 0..h as usize {
            for x in 0..w as usize {
                let a = b[y * w as usize + x];
                assert!(a.nd.iter().chain(&a.color).all(|v| v.is_finite()));
                let want = match x {
                    0 => 0.0,
                    1..8 => 4.0,
                    _ => 2.0,
                };
                assert!((a.nd[3] - want).abs() < 1e-9, "({x},{y}): {}", a.nd[3]);
                if x >= 8 {
                    assert!((a.color[0] - 1.0).abs() < 1e-9 && a.color[2].abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn reference_c_average_reaches_across_creases_unless_a_normal_power_is_set() {
        // Texels 4.. face +x (a 90 degree crease with the camera-facing 0..4), one depth;
        // texel 2 faces away from texel 1 (n . n' = -0.8).
        let (w, h) = (8, 1);
        let mut g = wall(w, h, 4.0);
        let l = &mut g.levels[0];
        for x in 4..w as usize {
            l.nd[x] = [1.0, 0.0, 0.0, 4.0];
        }
        l.nd[2] = [0.0, 0.6, -0.8, 4.0];
        let v = CVariant {
            kernel: 3,
            mip: 0,
            edge_fix: false,
            ..CVariant::default()
        };
        let blurred = |power: f32| {
            let s = SsdoSettings {
                average_normal_power: power,
                ..SsdoSettings::default()
            };
            blur(&g, &v, &SsdoParams::new(&synthetic_frame(w, h), &s)).unwrap()
        };
        let depth_only = blurred(0.0);
        let n = depth_only[3].nd;
        assert!(
            n[0] > 0.2 && n[2] > 0.2,
            "power 0 did not cross the crease: {n:?}"
        );
        let n = depth_only[1].nd;
        assert!(n[1] > 0.05, "power 0 dropped the facing-away tap: {n:?}");
        let weighted = blurred(8.0);
        assert_eq!(weighted[3].nd[0], 0.0, "power 8 crossed a 90 degree crease");
        assert_eq!(
            weighted[1].nd,
            [0.0, 0.0, 1.0, 4.0],
            "power 8 kept a facing-away tap"
        );
    }

    #[test]
    fn reference_c_crease_is_occluded_and_nan_depth_is_sky() {
        let (w, h) = (48, 32);
        let mut g = synthetic(w, h, 7);
        let l = &mut g.levels[0];
        let nan = l.index(20, 20);
        l.nd[nan] = [f32::NAN; 4];
        let inf = l.index(21, 20);
        l.nd[inf][3] = f32::INFINITY;
        let g = g.with_reference_mips(2);
        let p = params(w, h);
        for v in CVariant::space() {
            let out = reference(&g, &p, &v).unwrap();
            assert!(
                out.color
                    .iter()
                    .chain(&out.indirect)
                    .all(|t| t.iter().all(|x| x.is_finite())),
                "{v}"
            );
            for i in [nan, inf] {
                let c = g.levels[0].color[i];
                assert_eq!(out.color[i], [c[0], c[1], c[2], 1.0], "{v}");
                assert_eq!(out.indirect[i], [0.0; 4], "{v}");
            }
            if v == CVariant::default() {
                let occluded = out.color.iter().filter(|c| c[3] < 0.99).count();
                assert!(occluded > 0, "{v}: no pixel is occluded");
            }
        }
    }

    #[test]
    fn reference_c_refuses_missing_or_misshapen_levels_and_bad_knobs() {
        let g = synthetic(8, 8, 1);
        let m1 = CVariant {
            mip: 1,
            ..CVariant::default()
        };
        let r = reference(&g, &params(8, 8), &m1).unwrap_err();
        assert_eq!(r.knob, "mip");
        let mut g = g.with_reference_mips(1);
        g.levels[1].nd.pop();
        let r = reference(&g, &params(8, 8), &m1).unwrap_err();
        assert_eq!(r.knob, "G-buffer level");
        let bad = CVariant { kernel: 4, ..m1 };
        assert_eq!(
            reference(&g, &params(8, 8), &bad).unwrap_err().knob,
            "kernel"
        );
    }

    /// The synthetic crease (`gbuffer::synthetic_crease`) with its reference mips, the uniforms
    /// of `settings` at the crease's radius, and the crease's row.
    fn crease(w: u32, h: u32, settings: SsdoSettings) -> (GBufferData, SsdoParams, u32) {
        let frame = synthetic_frame(w, h);
        let p = SsdoParams::new(
            &frame,
            &settings.with_scene_radius(crate::gbuffer::CREASE_RADIUS),
        );
        let (data, crease_row) = crate::gbuffer::synthetic_crease(w, h);
        (data.with_reference_mips(2), p, crease_row)
    }

    /// How far a profile across a crease is from the truth's shape (falling to one minimum,
    /// then rising): its total variation beyond the two monotonic sides', the depth of its
    /// bands counted twice. 0 for the truth.
    fn band_excess(profile: &[f64]) -> f64 {
        let tv: f64 = profile.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
        let low = profile.iter().cloned().fold(f64::INFINITY, f64::min);
        let ends = (profile[0] - low) + (profile[profile.len() - 1] - low);
        tv - ends
    }

    /// C's crease profile at 1280x720, down a column across a right-angled crease, against the
    /// truth's shape: visibility falling towards the crease and rising away from it on both
    /// faces, one local extremum (its minimum) and no band. Without `-chords` each of the
    /// three points a side crossing onto the floor seen from the wall adds a band (the
    /// per-pixel form: seven extrema, 5-13% of visibility deep); with them C's Low and
    /// Medium presets have the truth's one extremum (steps under 1e-4 counted as level).
    #[test]
    fn the_crease_profile_at_1280x720_has_the_truths_one_extremum() {
        let (w, h) = (1280, 720);
        let fitted = SsdoSettings::for_method(crate::Method::C);
        let mut forms = vec![(CVariant::default(), fitted, false)];
        for q in [crate::Quality::Low, crate::Quality::Medium] {
            let p = crate::preset(crate::Method::C, q, crate::DeviceKind::Cpu).unwrap();
            let crate::Variant::C(v) = p.variant else {
                panic!("a C preset")
            };
            assert!(
                v.chords,
                "{}: C's presets join their horizons' points",
                v.name()
            );
            forms.push((v, p.settings, true));
        }
        for (v, settings, smooth) in forms {
            let name = v.name();
            let (data, params, crease_row) = crease(w, h, settings);
            let out = reference(&data, &params, &v).unwrap();
            let profile = crate::gbuffer::crease_profile(&out, crease_row);
            // The profile darkens the crease at all (a flat 1 has no bands either).
            let lowest = profile.iter().cloned().fold(1.0, f64::min);
            assert!(
                lowest < 0.9,
                "{name}: the crease is not darkened ({lowest})"
            );
            let (turns, excess) = (
                crate::gbuffer::extrema(&profile, 1e-4),
                band_excess(&profile),
            );
            eprintln!("{name}: {turns} extrema, band excess {excess:.4}");
            if smooth {
                assert_eq!(turns, 1, "{name}: the crease bands (excess {excess:.4})");
            } else {
                // The measure sees the bands of the form without chords.
                assert!(
                    turns > 1 && excess > 0.1,
                    "{name}: no longer bands ({turns} extrema, excess {excess:.4})"
                );
            }
        }
    }
}
