//! SSDO-B in f64: the reference its GPU passes are tested against.
//!
//! The algorithm, step by step as the shaders run it (`templates/ssdo_b_*.wgsl.tera`), at mip
//! `m` of size `mw x mh`:
//! 1. Prepare: the root layer's two table inputs, `(x, y, 0, depth)` (the view-space position
//!    of the texel's centre at its depth) and `(colour, 1)` for non-sky texels, zeros for sky
//!    (NaN and inf never reach a table; alpha of input 1 counts members: the paper's index SAT).
//! 2. Box: half size `h = min(max(floor(s + 1/2), 1), box_max_texels, max(mw, mh))` texels with
//!    `s = radius * pixels_per_unit(z, height) / 2^m` (round half up), clipped to the image.
//! 3. Split, `log2(layers)` times: a texel of layer `L` goes to `L`'s first child when its
//!    depth is below `L`'s box mean by more than `split_margin` radii
//!    ([`crate::SsdoSettings::split_margin`], fitted), else to the second
//!    child. Only first children get a table; a second child's sums are its parent's minus
//!    its first sibling's. Means divide by the layer's own count, not by the box area (the fix
//!    for the paper's "holes", where the zeros of non-members dragged averages down).
//! 4. Shade, one mip texel at a time: the texel's box (half size from the texel's own depth,
//!    or its first pixel's where the texel is sky) gives every final layer's box sums once,
//!    shared by the full-resolution pixels that map to the texel. Each layer's mean depth and
//!    the pixel's own depth (the paper's view ray), or the height of the layer's centroid above
//!    the pixel's tangent plane (`normal_frame = 1`, the default), give eq. 2's
//!    `psi(v)`; these blend by the layers' share of the box's members and only then become
//!    occlusion (`saturate(2 psi - 1)`), so a plane split into layers still fills half the
//!    box (blending per-layer occlusion instead, the paper's order, darkens tilted planes in
//!    bands), and a layer far in front (`psi = 0`) counts as empty space, not as an occluder
//!    (no halo). Eq. 7-9 run once with the root's average colour and the pixel's own normal
//!    (the tables hold positions, not normals).
//!    With `horizons` (the default), eq. 2 gives way to [`horizon_occlusion`]: the final
//!    layers' sums over the box's four halves ([`half_rects`]) give four horizons, and the
//!    bounce takes the rising layers' colours instead of the root's average. A centroid counts
//!    only as far as the full-resolution depth buffer where it projects lies near it
//!    ([`support`], `thickness`), and the normal there turns a blocker seen from behind to its
//!    far side (`far_side`).
//! 5. Blur (`blur > 0`, the default 9 taps): step 4 stops at each pixel's blocked share `o`
//!    and bounce colour `c_b` ([`Blocked`]); SSDO-A's geometry-aware blur
//!    ([`crate::shading::blur_pass_strided`], B's own sigmas, taps [`blur_stride`] pixels
//!    apart) averages `(o, o c_b)` along x, then y, and eq. 7-9 run on the averages at every
//!    geometry pixel, the bounce colour `sum(o c_b) / sum(o)` (the pixel's own colour where at
//!    most [`MIN_BLOCKED`] is blocked).
//!
//! Layers are nodes of a binary tree in heap order: the root is 0, the children of node `i`
//! are `2i + 1` (first) and `2i + 2` (second). Table 0 is the root's; table `t >= 1` is the
//! first child `2t - 1`'s (so tables `2^j .. 2^(j+1)` are built after split level `j`), and
//! the final layers are nodes `layers - 1 .. 2 layers - 1`.
//!
//! Bad G-buffer values follow `crate::gbuffer`'s rules (docs/bad-values.md): bad depth is sky
//! (never in a table), the pixel's normal is `unit_normal`, every colour read (the tables'
//! and the pixel's) is `clean_color`ed, and the outputs are clamped to f16's range
//! (`output::storable`).

use crate::chords::{Vertex, chord_rise};
use crate::error::Refusal;
use crate::gbuffer::{GBufferData, GBufferLevel, clean_color, is_sky, unit_normal};
use crate::image_pass::mip_size;
use crate::output::MethodOutput;
use crate::reference::sat::{Rect, SatF64};
use crate::sat::{Encoding, Precision};
use crate::settings::SsdoParams;
use crate::shading::{
    HORIZON_REACH, MIN_BLOCKED, OutputWriter, Raw, blur_pass_strided, dot, projection,
};
use crate::ssdo_b::BVariant;
use crate::statvo::{directional, occlusion_from_share, psi, seen_color, shade, volume_share};

/// Member counts are whole numbers; a layer whose box count is below one half is empty (the
/// half absorbs any rounding of f32 corner sums).
pub const MIN_COUNT: f64 = 0.5;

/// A layer of fewer members than this (texels of the tables' mip) in a half box sets a
/// proportionally lower horizon: the centroid of a texel or two is noise (f32 sums, a stray
/// pixel of an edge), and its weight must fade with its count, as eq. 2's blend by count does.
pub const HORIZON_MEMBERS: f64 = 4.0;

/// A layer centroid nearer to the pixel than this many radii rises in proportion to its
/// distance (`sin e = n . d / max(|d|, HORIZON_NEAR r)`): at mip 0 the pixel's own layer's
/// centroid lies on the pixel, where the tables' rounding alone would tilt it by any angle
/// (a plane far from the camera lost up to 18% of its visibility to it).
pub const HORIZON_NEAR: f64 = 0.1;

/// A layer centroid blocks in full only within `(1 - THICKNESS_RAMP) * thickness` radii of the
/// depth buffer where it projects (in front or behind), and not at all past `thickness` radii:
/// the blend is continuous in the sums. A centroid floating far in front of what the camera
/// sees there averages surfaces that lie apart (a rod and the wall behind it), and one far
/// behind it is hidden by something nearer: neither is a blocker the pixel sees.
pub const THICKNESS_RAMP: f64 = 0.5;

/// A `thickness` of at most this (in world units) lets no layer centroid block.
pub const MIN_THICKNESS: f64 = 1e-9;

/// The box sums of one layer: normal + depth (`nd`) and colour + member count (`color`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sums {
    /// Sum of normals (xyz) and depths (w).
    pub nd: [f64; 4],
    /// Sum of colours (rgb) and the member count (a).
    pub color: [f64; 4],
}

impl Sums {
    /// `self - other`, channel by channel.
    pub fn minus(&self, other: &Sums) -> Sums {
        Sums {
            nd: std::array::from_fn(|k| self.nd[k] - other.nd[k]),
            color: std::array::from_fn(|k| self.color[k] - other.color[k]),
        }
    }

    /// The members' mean view position (`x`, `y`, `-depth`) and mean colour; `None` with fewer
    /// than [`MIN_COUNT`] members.
    pub fn centroid(&self) -> Option<([f64; 3], [f64; 3])> {
        let m = self.color[3];
        (m >= MIN_COUNT).then(|| {
            (
                [self.nd[0] / m, self.nd[1] / m, -self.nd[3] / m],
                [0, 1, 2].map(|j| self.color[j] / m),
            )
        })
    }
}

/// The two f64 tables of one layer.
pub struct Planes {
    /// Table of normal + depth.
    pub nd: SatF64,
    /// Table of colour + membership.
    pub color: SatF64,
    /// u32 mode: each plane's value of one step per channel (the tables then hold exact
    /// integer sums of steps, as the GPU's wrapping sums minus the encoded zeros do).
    step: Option<[[f64; 4]; 2]>,
}

impl Planes {
    /// Builds both tables of the texels `keep` selects (the others count as zero). With a u32
    /// `encoding`, each value is first quantised as the GPU's SAT does (so the reference sees
    /// the same 16-bit inputs) and summed as whole steps from the encoded zero.
    pub fn build(
        width: u32,
        height: u32,
        input: &RootInput,
        keep: impl Fn(usize) -> bool,
        encoding: Option<&[Encoding; 2]>,
    ) -> Self {
        let mask = |src: &[[f32; 4]], k: usize| -> Vec<[f32; 4]> {
            src.iter()
                .enumerate()
                .map(|(i, t)| match (keep(i), encoding) {
                    (false, _) => [0.0; 4],
                    (true, None) => *t,
                    (true, Some(e)) => std::array::from_fn(|c| {
                        e[k].quantise(t[c], c) as f32 - e[k].zero_point(c) as f32
                    }),
                })
                .collect()
        };
        Planes {
            nd: SatF64::build(width, height, &mask(&input.nd, 0), |v| v as f64),
            color: SatF64::build(width, height, &mask(&input.color, 1), |v| v as f64),
            step: encoding.map(|e| e.map(|e| std::array::from_fn(|c| e.step(c) as f64))),
        }
    }

    /// Box sums over `r`.
    pub fn sums(&self, r: Rect) -> Sums {
        let (mut nd, mut color) = (self.nd.box_sum(r), self.color.box_sum(r));
        if let Some([a, b]) = self.step {
            for c in 0..4 {
                nd[c] *= a[c];
                color[c] *= b[c];
            }
        }
        Sums { nd, color }
    }
}

/// The root layer's table inputs (step 1), row-major at the mip level.
pub struct RootInput {
    /// `(x, y, 0, depth)` of non-sky texels, zero for sky: the view-space position of the
    /// texel's centre at its depth (x, y) and the depth.
    pub nd: Vec<[f32; 4]>,
    /// `(colour, 1)` of non-sky texels, zero for sky.
    pub color: Vec<[f32; 4]>,
}

impl RootInput {
    /// Step 1 on level `mip` of a G-buffer whose level 0 is `l0`. A texel's position is the
    /// average view-space position of the geometry pixels of its `2^mip` block of `l0` (and its
    /// depth their average depth): the average of points on a plane lies on the plane, where a
    /// texel centre at the block's mean depth would not (depth is not linear in the screen), and
    /// a silhouette's partly covered texel keeps to the surface it covers.
    pub fn prepare(level: &GBufferLevel, params: &SsdoParams, mip: u32, l0: &GBufferLevel) -> Self {
        let sky = |i: usize| is_sky(level.nd[i][3]);
        let n = level.nd.len();
        let proj = projection(params);
        let side = 1u32 << mip;
        RootInput {
            nd: (0..n)
                .map(|i| {
                    if sky(i) {
                        return [0.0; 4];
                    }
                    let (tx, ty) = (i as u32 % level.width, i as u32 / level.width);
                    let (mut sum, mut count) = ([0.0f64; 3], 0u32);
                    for y in ty * side..((ty + 1) * side).min(l0.height) {
                        for x in tx * side..((tx + 1) * side).min(l0.width) {
                            let z = l0.nd[l0.index(x, y)][3];
                            if is_sky(z) {
                                continue;
                            }
                            let q = proj.pixel_position(x, y, z as f64, l0.width, l0.height);
                            sum = [sum[0] + q[0], sum[1] + q[1], sum[2] + z as f64];
                            count += 1;
                        }
                    }
                    let c = count.max(1) as f64;
                    [
                        (sum[0] / c) as f32,
                        (sum[1] / c) as f32,
                        0.0,
                        (sum[2] / c) as f32,
                    ]
                })
                .collect(),
            color: (0..n)
                .map(|i| {
                    let c = clean_color(level.color[i]);
                    if sky(i) {
                        [0.0; 4]
                    } else {
                        [c[0], c[1], c[2], 1.0]
                    }
                })
                .collect(),
        }
    }
}

/// Step 2: the box half size, in texels of mip `mip` (`mw x mh`), for depth `z`.
pub fn box_half(params: &SsdoParams, z: f64, mip: u32, mw: u32, mh: u32) -> u32 {
    let ppu = params.proj[1] as f64 * params.height as f64 * 0.5 / z;
    let s = params.radius as f64 * ppu / (1u32 << mip) as f64;
    (s + 0.5)
        .floor()
        .max(1.0)
        .min(params.box_max_texels as f64)
        .min(mw.max(mh) as f64) as u32
}

/// The box of half size `h` around texel `(x, y)`, clipped to `mw x mh`.
pub fn box_rect(x: u32, y: u32, h: u32, mw: u32, mh: u32) -> Rect {
    Rect {
        x0: x.saturating_sub(h),
        y0: y.saturating_sub(h),
        x1: (x + h).min(mw - 1),
        y1: (y + h).min(mh - 1),
    }
}

/// The adaptive layers of one frame (steps 1-3): every table, and each texel's final layer.
pub struct Layers {
    /// Width of the mip level.
    pub width: u32,
    /// Height of the mip level.
    pub height: u32,
    /// Number of final layers.
    pub layers: u32,
    /// Table `t` (see the module docs for which layer it sums).
    pub tables: Vec<Planes>,
    /// Final layer (heap node) of each texel, `None` for sky.
    pub node: Vec<Option<u32>>,
    /// The root inputs the tables were built from.
    pub input: RootInput,
    /// u32 mode: how the tables' inputs were quantised.
    pub encoding: Option<[Encoding; 2]>,
}

impl Layers {
    /// Steps 1-3 on G-buffer level `mip` with `layers` final layers (a power of two), with
    /// the tables quantised by `encoding` (u32 mode) or exact (f32 modes: `None`).
    pub fn build(
        level: &GBufferLevel,
        params: &SsdoParams,
        layers: u32,
        mip: u32,
        l0: &GBufferLevel,
        encoding: Option<[Encoding; 2]>,
    ) -> Self {
        let (mw, mh) = (level.width, level.height);
        let input = RootInput::prepare(level, params, mip, l0);
        let mut node: Vec<Option<u32>> = input
            .nd
            .iter()
            .map(|t| (!is_sky(t[3])).then_some(0))
            .collect();
        let mut layers_so_far = Layers {
            width: mw,
            height: mh,
            layers,
            tables: vec![Planes::build(mw, mh, &input, |_| true, encoding.as_ref())],
            node: Vec::new(),
            input,
            encoding,
        };
        let margin = params.split_margin as f64 * params.radius as f64;
        for level in 0..layers.trailing_zeros() {
            let next: Vec<Option<u32>> = (0..mh)
                .flat_map(|y| (0..mw).map(move |x| (x, y)))
                .map(|(x, y)| {
                    let i = (y * mw + x) as usize;
                    let h = node[i]?;
                    let z = layers_so_far.input.nd[i][3] as f64;
                    let r = box_rect(x, y, box_half(params, z, mip, mw, mh), mw, mh);
                    let s = layers_so_far.node_sums(h, r);
                    let mean = s.nd[3] / s.color[3].max(1.0);
                    Some(if z < mean - margin {
                        2 * h + 1
                    } else {
                        2 * h + 2
                    })
                })
                .collect();
            node = next;
            for t in (1u32 << level)..(2u32 << level) {
                let first = 2 * t - 1;
                let table = Planes::build(
                    mw,
                    mh,
                    &layers_so_far.input,
                    |i| node[i] == Some(first),
                    encoding.as_ref(),
                );
                layers_so_far.tables.push(table);
            }
        }
        layers_so_far.node = node;
        layers_so_far
    }

    /// Box sums of heap node `h` over `r`: a first child's (or the root's) own table, a second
    /// child's parent minus its first sibling.
    pub fn node_sums(&self, h: u32, r: Rect) -> Sums {
        if h == 0 {
            self.tables[0].sums(r)
        } else if h % 2 == 1 {
            self.tables[h.div_ceil(2) as usize].sums(r)
        } else {
            self.node_sums(h / 2 - 1, r)
                .minus(&self.tables[(h / 2) as usize].sums(r))
        }
    }

    /// Box sums of every final layer over `r`, layer 0 first.
    pub fn leaf_sums(&self, r: Rect) -> Vec<Sums> {
        (self.layers - 1..2 * self.layers - 1)
            .map(|h| self.node_sums(h, r))
            .collect()
    }
}

/// One pixel's shading (step 4) from the root's box sums and its final layers': eq. 2's
/// `psi(v)` blended over the layers by member count before the half-space normalisation,
/// with `v` measured along the view ray (depth `z` against the layer's mean depth), along the
/// pixel's normal `n` at view position `p` (the height of the layer's centroid above the
/// tangent plane), or a blend (`normal_frame`); eq. 7's D from the pixel's normal, the root's
/// average colour. `None` when the box has no members.
#[allow(clippy::too_many_arguments)]
pub fn shade_layers(
    params: &SsdoParams,
    z: f64,
    p: [f64; 3],
    n: [f64; 3],
    c: [f64; 3],
    a: [f64; 3],
    root: &Sums,
    leaves: &[Sums],
) -> Option<crate::statvo::Shaded> {
    layered_blocked(params, z, p, n, root, leaves).map(|b| b.shade(params, n, c, a))
}

/// Largest spacing of the blur's taps, in pixels ([`blur_stride`]): a 9-tap blur then reaches
/// 16 pixels each way, and a thin feature still lies under a tap.
pub const MAX_BLUR_STRIDE: f32 = 4.0;

/// The spacing of the blur's taps (`taps` of them) around a pixel of depth `z`: the method
/// radius's size in pixels there times `blur_reach`, over the half width in taps, in
/// `[1, MAX_BLUR_STRIDE]`; in f32, as the shader computes it.
pub fn blur_stride(params: &SsdoParams, z: f32, taps: u32) -> f32 {
    let px = params.radius * params.proj[1] * params.height as f32 / (2.0 * z);
    let half = (taps / 2).max(1) as f32;
    (px * params.blur_reach / half).clamp(1.0, MAX_BLUR_STRIDE)
}

/// What a pixel's occlusion estimate hands the shading: the blocked share (before
/// `occlusion_strength`) and the colour the blocked directions bounce back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blocked {
    /// The blocked share.
    pub occ: f64,
    /// The bounce colour.
    pub color: [f64; 3],
}

impl Blocked {
    /// Eq. 7-9 or the light model (`statvo::shade`) for a pixel of normal `n`, direct colour
    /// `c` and albedo `a`.
    pub fn shade(
        &self,
        params: &SsdoParams,
        n: [f64; 3],
        c: [f64; 3],
        a: [f64; 3],
    ) -> crate::statvo::Shaded {
        let light = [0, 1, 2].map(|j| params.light_dir[j] as f64);
        let d = directional(n, light, params.directional_power as f64);
        shade(params, c, a, self.occ, d, self.color)
    }

    /// The blur's input: (blocked share, blocked share x bounce colour).
    pub fn raw(&self) -> Raw {
        [
            self.occ,
            self.occ * self.color[0],
            self.occ * self.color[1],
            self.occ * self.color[2],
        ]
    }

    /// A blurred raw value back: the bounce colour is the weighted colour over the blocked
    /// share, or `own` (the pixel's own colour) where the blur left at most [`MIN_BLOCKED`].
    pub fn from_raw(raw: Raw, own: [f64; 3]) -> Blocked {
        let occ = raw[0];
        let color = if occ > MIN_BLOCKED {
            [raw[1] / occ, raw[2] / occ, raw[3] / occ]
        } else {
            own
        };
        Blocked { occ, color }
    }
}

/// Eq. 2's layered occlusion of [`shade_layers`] and the root's average colour; `None` when
/// the box has no members.
pub fn layered_blocked(
    params: &SsdoParams,
    z: f64,
    p: [f64; 3],
    n: [f64; 3],
    root: &Sums,
    leaves: &[Sums],
) -> Option<Blocked> {
    let count = root.color[3];
    if count < MIN_COUNT {
        return None;
    }
    let r = params.radius as f64;
    let k = params.normal_frame as f64;
    let (mut share, mut total) = (0.0f64, 0.0f64);
    for s in leaves {
        let Some((centroid, _)) = s.centroid() else {
            continue;
        };
        let m = s.color[3];
        let height = dot(n, [0, 1, 2].map(|j| centroid[j] - p[j]));
        let v = volume_share(z, s.nd[3] / m, r) * (1.0 - k) + volume_share(0.0, -height, r) * k;
        share += m * psi(v);
        total += m;
    }
    let occ = if total > 0.0 {
        occlusion_from_share(share / total)
    } else {
        0.0
    };
    let c_avg = [0, 1, 2].map(|j| root.color[j] / count);
    Some(Blocked { occ, color: c_avg })
}

/// The four halves of a box (left, right, upper, lower), each sharing the centre column or
/// row `(x, y)` (clamped into the box).
pub fn half_rects(r: Rect, x: u32, y: u32) -> [Rect; 4] {
    let (x, y) = (x.clamp(r.x0, r.x1), y.clamp(r.y0, r.y1));
    [
        Rect { x1: x, ..r },
        Rect { x0: x, ..r },
        Rect { y1: y, ..r },
        Rect { y0: y, ..r },
    ]
}

/// The rectangles whose layer centroids compete for each of the four horizons (left, right,
/// upper, lower) of the box `r` of half size `h` around texel `(x, y)`: the halves
/// ([`half_rects`]) at one band; with `bands` > 1, each half beyond the centre column or row
/// cut along its direction into bands, band `i` from `1 + i h / bands` to `(i + 1) h / bands`
/// texels out (integer division; a band of no texels, or one the box's clipping empties, is
/// left out) and [`band_reach`] texels to either side of the centre row or column: a band as
/// wide as the box held the floor beside the pixel, whose centroid pulled the horizon down
/// (training FLIP 0.820 of none's against 0.786 at `l1-m2-...-bands2`, `docs/history/runs.md`).
pub fn band_rects(r: Rect, x: u32, y: u32, h: u32, bands: u32) -> [Vec<Rect>; 4] {
    if bands <= 1 {
        return half_rects(r, x, y).map(|h| vec![h]);
    }
    let (x, y) = (x.clamp(r.x0, r.x1) as i64, y.clamp(r.y0, r.y1) as i64);
    let w = band_reach(h) as i64;
    // The rectangle [x0, x1] x [y0, y1] clipped to the box; None where that leaves nothing.
    let clip = |x0: i64, x1: i64, y0: i64, y1: i64| {
        let (x0, x1) = (x0.max(r.x0 as i64), x1.min(r.x1 as i64));
        let (y0, y1) = (y0.max(r.y0 as i64), y1.min(r.y1 as i64));
        (x0 <= x1 && y0 <= y1).then_some(Rect {
            x0: x0 as u32,
            y0: y0 as u32,
            x1: x1 as u32,
            y1: y1 as u32,
        })
    };
    let mut out: [Vec<Rect>; 4] = Default::default();
    for i in 0..bands {
        let (a, e) = ((1 + i * h / bands) as i64, ((i + 1) * h / bands) as i64);
        let sides = [
            clip(x - e, x - a, y - w, y + w),
            clip(x + a, x + e, y - w, y + w),
            clip(x - w, x + w, y - e, y - a),
            clip(x - w, x + w, y + a, y + e),
        ];
        for (list, band) in out.iter_mut().zip(sides) {
            list.extend(band);
        }
    }
    out
}

/// Half the width of a band across its direction, in texels, for a box of half size `h`:
/// `max(h / 2, 1)`.
pub fn band_reach(h: u32) -> u32 {
    (h / 2).max(1)
}

/// The full-resolution G-buffer where the four-horizon shade pass reads it: the depth and
/// normal of the pixel a layer centroid projects to.
pub struct Surface<'a> {
    /// Level 0 of the G-buffer.
    pub level: &'a GBufferLevel,
    /// The frame's projection.
    pub proj: crate::Projection,
}

impl Surface<'_> {
    /// Depth and unit normal of the pixel that view-space point `q` projects to (clamped into
    /// the image); `None` where that pixel is sky or `q` is not in front of the camera.
    pub fn at(&self, q: [f64; 3]) -> Option<(f64, [f64; 3])> {
        let (w, h) = (self.level.width, self.level.height);
        let s = self.proj.project(q, w, h)?;
        let x = s[0].floor().clamp(0.0, (w - 1) as f64) as u32;
        let y = s[1].floor().clamp(0.0, (h - 1) as f64) as u32;
        let nd = self.level.nd[self.level.index(x, y)];
        if is_sky(nd[3]) {
            return None;
        }
        let n = unit_normal([nd[0], nd[1], nd[2]]);
        Some((nd[3] as f64, n))
    }
}

/// How much a layer centroid at depth `zc` blocks where the depth buffer under it is `zb`:
/// 1 within `(1 - THICKNESS_RAMP) t`, 0 past `t = thickness * r` ([`THICKNESS_RAMP`]).
pub fn support(zc: f64, zb: f64, t: f64) -> f64 {
    if t <= MIN_THICKNESS {
        return 0.0;
    }
    ((t - (zb - zc).abs()) / (THICKNESS_RAMP * t)).clamp(0.0, 1.0)
}

/// The four-horizon occlusion of the pixel at view position `p` with normal `n`, from the
/// final layers' sums over each half of its box. Each layer centroid at `d` from the pixel
/// rises `e = max(n . d / max(|d|, HORIZON_NEAR r), 0) * fade * support` above the tangent
/// plane (`fade` 1 within one radius, 0 at [`HORIZON_REACH`]; `support` whether the depth
/// buffer has a surface near the centroid, [`support`], with that surface's normal `n_t`);
/// per half, the highest `e` is the horizon `sin` and the half's colour is its layers' colours
/// weighted by `e^2`, each as `n_t` shows it to the pixel ([`seen_color`]: towards its far side
/// where `n_t` faces away, as SSDO-C's texels). The blocked share
/// is the mean of the four horizons' `sin^2` (the cosine-weighted share of directions below a
/// horizon), the bounce colour the halves' colours weighted by it (`c_avg` where nothing
/// blocks). Maxima and weights, not a choice of one layer, so the result is continuous in the
/// sums (but for the depth buffer's pixel steps under a moving centroid). With `chords` (the
/// band count, `BVariant::chords`) each layer's centroids, band by band from the pixel out, are
/// a polyline whose rise where it leaves the radius ([`crate::chords::chord_rise`]) competes
/// for the horizon too, weighted as a centroid with its far end's colour (`vertex`).
pub fn horizon_occlusion(
    params: &SsdoParams,
    surface: &Surface,
    p: [f64; 3],
    n: [f64; 3],
    c_avg: [f64; 3],
    halves: &[Vec<Sums>; 4],
    chords: Option<u32>,
) -> (f64, [f64; 3]) {
    let r = params.radius as f64;
    let t = params.thickness as f64 * r;
    let (mut blocked, mut color) = (0.0, [0.0f64; 3]);
    for leaves in halves {
        let (mut best, mut weight, mut c) = (0.0f64, 0.0f64, [0.0f64; 3]);
        for s in leaves {
            let Some((q, mean)) = s.centroid() else {
                continue;
            };
            let d = [0, 1, 2].map(|j| q[j] - p[j]);
            let len = dot(d, d).sqrt();
            // Only a centroid within reach and above the tangent plane can rise (the shader
            // reads the depth buffer under each centroid once per mip texel, and skips the
            // others here).
            if len <= 0.0 || len >= HORIZON_REACH * r || dot(n, d) <= 0.0 {
                continue;
            }
            let Some((zb, nt)) = surface.at(q) else {
                continue;
            };
            let fade = ((HORIZON_REACH * r - len) / ((HORIZON_REACH - 1.0) * r)).clamp(0.0, 1.0);
            let e = (dot(n, d) / len.max(HORIZON_NEAR * r)).max(0.0)
                * fade
                * kept_share(s, -q[2], zb, t);
            best = best.max(e);
            weight += e * e;
            let cl = seen_color(params, mean, nt, d, len);
            for (c, &x) in c.iter_mut().zip(&cl) {
                *c += e * e * x;
            }
        }
        // `-chords`: each layer's centroids, band by band, are a polyline from the pixel; a
        // chord that rises weighs in as a centroid does, with its far end's colour.
        if let Some(bands) = chords {
            let per = leaves.len() / bands as usize;
            for l in 0..per {
                let mut a = Vertex::pixel(n);
                for j in 0..bands as usize {
                    let b = vertex(params, surface, p, t, &leaves[j * per + l]);
                    let rise = chord_rise(&a, &b, n, r);
                    if rise > 0.0 {
                        best = best.max(rise);
                        weight += rise * rise;
                        for (c, &x) in c.iter_mut().zip(&b.color) {
                            *c += rise * rise * x;
                        }
                    }
                    a = b;
                }
            }
        }
        if weight > 0.0 {
            blocked += best * best;
            for (sum, &x) in color.iter_mut().zip(&c) {
                *sum += best * best * x / weight;
            }
        }
    }
    let c = if blocked > MIN_BLOCKED {
        color.map(|x| x / blocked)
    } else {
        c_avg
    };
    (blocked / 4.0, c)
}

/// How much of a layer centroid at depth `z` counts as a horizon point: the support of the
/// depth buffer's `zb` under it ([`support`], thickness `t`) times its member count over
/// [`HORIZON_MEMBERS`], at most 1.
fn kept_share(s: &Sums, z: f64, zb: f64, t: f64) -> f64 {
    support(z, zb, t) * (s.color[3] / HORIZON_MEMBERS).min(1.0)
}

/// A layer centroid's polyline vertex (`BVariant::chords`), from the pixel at `p`: its position,
/// the normal of the depth buffer under it, its share ([`kept_share`]) and its colour
/// as it shows to the pixel; nothing (share 0) without members, behind the camera or over sky.
fn vertex(params: &SsdoParams, surface: &Surface, p: [f64; 3], t: f64, s: &Sums) -> Vertex {
    let Some((q, mean)) = s.centroid().filter(|(q, _)| -q[2] > 0.0) else {
        return Vertex::default();
    };
    let Some((zb, nt)) = surface.at(q) else {
        return Vertex::default();
    };
    let d = [0, 1, 2].map(|j| q[j] - p[j]);
    let len = dot(d, d).sqrt();
    Vertex {
        at: d,
        normal: nt,
        share: kept_share(s, -q[2], zb, t),
        color: seen_color(params, mean, nt, d, len),
    }
}

/// One pixel's shading with the four-horizon occlusion ([`horizon_occlusion`]) in place of
/// eq. 2's; `None` when the box has no members.
#[allow(clippy::too_many_arguments)]
pub fn shade_horizons(
    params: &SsdoParams,
    surface: &Surface,
    p: [f64; 3],
    n: [f64; 3],
    c: [f64; 3],
    a: [f64; 3],
    root: &Sums,
    halves: &[Vec<Sums>; 4],
    chords: Option<u32>,
) -> Option<crate::statvo::Shaded> {
    horizons_blocked(params, surface, p, n, root, halves, chords).map(|b| b.shade(params, n, c, a))
}

/// The four-horizon occlusion of [`shade_horizons`] and its bounce colour; `None` when the
/// box has no members.
pub fn horizons_blocked(
    params: &SsdoParams,
    surface: &Surface,
    p: [f64; 3],
    n: [f64; 3],
    root: &Sums,
    halves: &[Vec<Sums>; 4],
    chords: Option<u32>,
) -> Option<Blocked> {
    let count = root.color[3];
    if count < MIN_COUNT {
        return None;
    }
    let c_avg = [0, 1, 2].map(|j| root.color[j] / count);
    let (occ, color) = horizon_occlusion(params, surface, p, n, c_avg, halves, chords);
    Some(Blocked { occ, color })
}

/// The root's sums as a variant without colour tables sees them (`v.color` off): the frame's
/// mean colour (`params.mean_color`) times the member count; as they are otherwise.
fn without_colour(v: &BVariant, params: &SsdoParams, root: Sums) -> Sums {
    if v.color {
        return root;
    }
    let m = root.color[3];
    let mut s = root;
    for j in 0..3 {
        s.color[j] = params.mean_color[j] as f64 * m;
    }
    s
}

/// SSDO-B on a G-buffer (all levels, as read back from the GPU) with the frame's uniforms.
/// Refuses variants that break the space's rules and G-buffers without level `v.mip`.
pub fn reference(
    data: &GBufferData,
    params: &SsdoParams,
    v: &BVariant,
) -> Result<MethodOutput, Refusal> {
    v.check_structure()?;
    let params = &v.frame_params(params);
    let Some(level) = data.levels.get(v.mip as usize) else {
        return Err(Refusal::new(
            "mip",
            v.mip,
            format!("a level the G-buffer has (it has {})", data.levels.len()),
        ));
    };
    let l0 = &data.levels[0];
    let (w, h) = (l0.width, l0.height);
    let (mw, mh) = mip_size(w, h, v.mip);
    if (level.width, level.height) != (mw, mh) {
        return Err(Refusal::new(
            "mip level size",
            format!("{}x{}", level.width, level.height),
            format!("{mw}x{mh}, mip {} of {w}x{h}", v.mip),
        ));
    }
    let encoding = (v.sat.precision == Precision::FixedU32).then(|| v.table_encoding(params));
    let layers = Layers::build(level, params, v.layers, v.mip, l0, encoding);
    let surface = Surface {
        level: l0,
        proj: projection(params),
    };
    // Each geometry pixel's blocked share and bounce colour (None: sky, or a box without
    // members).
    let mut blocked: Vec<Option<Blocked>> = Vec::with_capacity(l0.nd.len());
    for y in 0..h {
        for x in 0..w {
            let i = l0.index(x, y);
            let z = l0.nd[i][3];
            if is_sky(z) {
                blocked.push(None);
                continue;
            }
            let z = z as f64;
            // The box belongs to the mip texel: sized by its depth, or by the depth of its
            // first pixel where the texel is sky (the extra row/column of odd sizes).
            let (tx, ty) = ((x >> v.mip).min(mw - 1), (y >> v.mip).min(mh - 1));
            let zq = level.nd[(ty * mw + tx) as usize][3];
            let z_box = if is_sky(zq) {
                l0.nd[l0.index(tx << v.mip, ty << v.mip)][3]
            } else {
                zq
            };
            if is_sky(z_box) {
                blocked.push(None);
                continue;
            }
            let half = box_half(params, z_box as f64, v.mip, mw, mh);
            let r = box_rect(tx, ty, half, mw, mh);
            let nd = l0.nd[i];
            let p = projection(params).pixel_position(x, y, z, w, h);
            let n = unit_normal([nd[0], nd[1], nd[2]]);
            let root = without_colour(v, params, layers.node_sums(0, r));
            blocked.push(if v.horizons {
                // Each direction's candidates: every band's final layers, band by band.
                let halves = band_rects(r, tx, ty, half, v.bands).map(|bands| {
                    bands
                        .into_iter()
                        .flat_map(|b| layers.leaf_sums(b))
                        .map(|s| without_colour(v, params, s))
                        .collect::<Vec<_>>()
                });
                let chords = v.chords.then_some(v.bands);
                horizons_blocked(params, &surface, p, n, &root, &halves, chords)
            } else {
                layered_blocked(params, z, p, n, &root, &layers.leaf_sums(r))
            });
        }
    }
    let own = |i: usize| {
        let c = clean_color(l0.color[i]);
        [c[0] as f64, c[1] as f64, c[2] as f64]
    };
    // With the blur, every geometry pixel is shaded from its blurred (blocked share, weighted
    // colour): a box without members counts as nothing blocked.
    if v.blur > 0 {
        let raw: Vec<Raw> = blocked
            .iter()
            .map(|b| b.map_or([0.0; 4], |b| b.raw()))
            .collect();
        let stride = |z: f32| blur_stride(params, z, v.blur);
        let rows = blur_pass_strided(params, l0, &raw, v.blur, true, stride);
        let blurred = blur_pass_strided(params, l0, &rows, v.blur, false, stride);
        for (i, b) in blocked.iter_mut().enumerate() {
            if !is_sky(l0.nd[i][3]) {
                *b = Some(Blocked::from_raw(blurred[i], own(i)));
            }
        }
    }
    let mut out = OutputWriter::new(w, h);
    for (i, b) in blocked.iter().enumerate() {
        let c = clean_color(l0.color[i]);
        let shaded = b.map(|b| {
            let al = data.albedo[i];
            let a = [al[0] as f64, al[1] as f64, al[2] as f64];
            let n = unit_normal([l0.nd[i][0], l0.nd[i][1], l0.nd[i][2]]);
            b.shade(params, n, own(i), a)
        });
        match shaded {
            Some(s) => out.shaded(s.color, s.visibility, s.indirect),
            None => out.sky(c),
        }
    }
    Ok(out.finish())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gbuffer::{synthetic, synthetic_frame};
    use crate::reference::sat::random_rects;
    use crate::settings::SsdoSettings;
    use crate::statvo::far_side;

    fn params(w: u32, h: u32) -> SsdoParams {
        SsdoParams::new(&synthetic_frame(w, h), &SsdoSettings::default())
    }

    #[test]
    fn the_blur_averages_each_pixels_neighbourhood_and_round_trips_its_raw_values() {
        let b = Blocked {
            occ: 0.3,
            color: [0.2, 0.5, 0.7],
        };
        let back = Blocked::from_raw(b.raw(), [1.0; 3]);
        assert!((back.occ - 0.3).abs() < 1e-12);
        assert!(
            back.color
                .iter()
                .zip(b.color)
                .all(|(x, y)| (x - y).abs() < 1e-12)
        );
        // Nothing blocked: the pixel's own colour, so eq. 9's bleed is zero.
        let none = Blocked::from_raw([0.0; 4], [0.4, 0.1, 0.9]);
        assert_eq!(none.color, [0.4, 0.1, 0.9]);
        // A blurred pixel's visibility lies within the range of the unblurred visibilities of
        // the (2 half + 1)^2 pixels its two passes reach, and the blur changes the image.
        let (w, h) = (48, 36);
        let data = synthetic(w, h, 23).with_reference_mips(1);
        let p = params(w, h);
        let v = BVariant::default();
        assert!(v.blur > 0);
        let blurred = reference(&data, &p, &v).unwrap();
        let plain = reference(&data, &p, &v.unblurred()).unwrap();
        let half = (v.blur / 2) as i64;
        let mut changed = 0;
        for y in 0..h as i64 {
            for x in 0..w as i64 {
                let i = (y * w as i64 + x) as usize;
                if is_sky(data.levels[0].nd[i][3]) {
                    assert_eq!(blurred.color[i], plain.color[i], "sky pixel {x},{y}");
                    continue;
                }
                let (mut lo, mut hi) = (f32::MAX, f32::MIN);
                for qy in (y - half).max(0)..=(y + half).min(h as i64 - 1) {
                    for qx in (x - half).max(0)..=(x + half).min(w as i64 - 1) {
                        let q = (qy * w as i64 + qx) as usize;
                        if !is_sky(data.levels[0].nd[q][3]) {
                            lo = lo.min(plain.color[q][3]);
                            hi = hi.max(plain.color[q][3]);
                        }
                    }
                }
                let got = blurred.color[i][3];
                assert!(
                    got >= lo - 1e-5 && got <= hi + 1e-5,
                    "{x},{y}: {got} outside [{lo}, {hi}]"
                );
                if (got - plain.color[i][3]).abs() > 1e-3 {
                    changed += 1;
                }
            }
        }
        assert!(
            changed > (w * h / 10) as usize,
            "the blur changed only {changed} pixels"
        );
    }

    #[test]
    fn hostile_input_gives_finite_output_and_bad_depth_is_sky() {
        for (w, h, seed) in [(64, 48, 1), (45, 31, 2)] {
            let data = crate::gbuffer::hostile(w, h, seed).with_reference_mips(2);
            for settings in [
                SsdoSettings::default(),
                SsdoSettings {
                    paper_shading: 1.0,
                    ..SsdoSettings::default()
                },
            ] {
                let p = SsdoParams::new(&synthetic_frame(w, h), &settings);
                for (layers, mip) in [(4, 1), (1, 1), (8, 0), (2, 2)] {
                    let v = BVariant {
                        layers,
                        mip,
                        ..Default::default()
                    };
                    let out = reference(&data, &p, &v).unwrap();
                    let what = format!("{w}x{h} {}", v.name());
                    crate::gbuffer::assert_hostile_output(&out, &data, &what);
                }
            }
        }
    }

    #[test]
    fn derived_sums_equal_directly_built_tables() {
        let (w, h) = (41, 29);
        let data = synthetic(w, h, 17).with_reference_mips(1);
        for mip in [0, 1] {
            let level = &data.levels[mip as usize];
            let (mw, mh) = (level.width, level.height);
            let layers = Layers::build(level, &params(w, h), 8, mip, &data.levels[0], None);
            let rects = random_rects(mw, mh, 200, 5, u64::MAX);
            // Every node of the tree: a texel belongs to node n when its final layer descends from n.
            for n in 0..15u32 {
                let under = |mut leaf: u32| loop {
                    if leaf == n {
                        return true;
                    }
                    if leaf == 0 {
                        return false;
                    }
                    leaf = (leaf - 1) / 2;
                };
                let direct = Planes::build(
                    mw,
                    mh,
                    &layers.input,
                    |i| layers.node[i].is_some_and(under),
                    None,
                );
                for &r in &rects {
                    let (a, b) = (layers.node_sums(n, r), direct.sums(r));
                    for k in 0..4 {
                        assert!((a.nd[k] - b.nd[k]).abs() < 1e-9, "node {n} {r:?} nd[{k}]");
                        assert!(
                            (a.color[k] - b.color[k]).abs() < 1e-9,
                            "node {n} {r:?} color[{k}]"
                        );
                    }
                }
            }
            // The layers split the G-buffer: some texels went to first children, some did not.
            let leaves: std::collections::HashSet<u32> =
                layers.node.iter().flatten().copied().collect();
            assert!(
                leaves.len() >= 2 && leaves.iter().all(|&l| (7..15).contains(&l)),
                "{leaves:?}"
            );
        }
    }

    #[test]
    fn a_step_splits_into_near_and_far_layers_and_a_plane_stays_whole() {
        let (w, h) = (40, 20);
        let p = params(w, h);
        let level = GBufferLevel {
            width: w,
            height: h,
            nd: (0..w * h)
                .map(|i| [0.0, 0.0, 1.0, if i % w < 20 { 2.0 } else { 2.5 }])
                .collect(),
            color: vec![[0.5, 0.5, 0.5, 1.0]; (w * h) as usize],
        };
        let layers = Layers::build(&level, &p, 2, 0, &level, None);
        for y in 0..h {
            for x in 0..w {
                let half = box_half(&p, level.nd[(y * w + x) as usize][3] as f64, 0, w, h);
                let near_edge = x < 20 && x + half >= 20;
                let want = if near_edge { 1 } else { 2 };
                assert_eq!(
                    layers.node[(y * w + x) as usize],
                    Some(want),
                    "texel ({x},{y})"
                );
            }
        }
    }

    #[test]
    fn the_split_margin_keeps_a_receding_plane_whole_and_still_cuts_a_step() {
        let (w, h) = (40, 20);
        let level = |depth: &dyn Fn(u32) -> f32| GBufferLevel {
            width: w,
            height: h,
            nd: (0..w * h).map(|i| [0.0, 0.0, 1.0, depth(i % w)]).collect(),
            color: vec![[0.5, 0.5, 0.5, 1.0]; (w * h) as usize],
        };
        // Depth rising 5 cm per texel: a box clipped by the image's edge has its mean behind
        // the texel, by far more than 1% of the radius but far less than the radius.
        let ramp = level(&|x| 2.0 + 0.05 * x as f32);
        // A step of 5 radii at x = 20.
        let step = level(&|x| if x < 20 { 2.0 } else { 5.0 });
        let split = |level: &GBufferLevel, margin: f32| {
            let settings = SsdoSettings {
                split_margin: margin,
                ..SsdoSettings::default()
            };
            let p = SsdoParams::new(&synthetic_frame(w, h), &settings);
            Layers::build(level, &p, 2, 0, level, None).node
        };
        let firsts = |node: &[Option<u32>]| node.iter().filter(|&&n| n == Some(1)).count();
        assert!(firsts(&split(&ramp, 0.01)) > 0, "1% scatters the ramp");
        assert_eq!(firsts(&split(&ramp, 1.0)), 0, "a radius keeps it whole");
        // The step's near texels beside it still go to the first child, its far ones never.
        let node = split(&step, 1.0);
        for y in 0..h {
            let row = |x: u32| node[(y * w + x) as usize];
            assert_eq!(row(19), Some(1), "row {y}");
            assert!((20..w).all(|x| row(x) == Some(2)), "row {y}");
        }
    }

    #[test]
    fn a_fronto_parallel_plane_is_unoccluded() {
        let (w, h) = (24, 16);
        let mut data = synthetic(w, h, 3);
        let l0 = &mut data.levels[0];
        for t in &mut l0.nd {
            *t = [0.0, 0.0, 1.0, 4.0];
        }
        let data = data.with_reference_mips(2);
        for layers in [1, 2, 4, 8] {
            let v = BVariant {
                layers,
                ..Default::default()
            };
            let out = reference(&data, &params(w, h), &v).unwrap();
            assert!(
                out.color.iter().all(|c| (c[3] - 1.0).abs() < 1e-6),
                "layers {layers}"
            );
        }
    }

    #[test]
    fn a_tilted_plane_never_occludes_itself_along_the_normal() {
        let (w, h) = (96, 64);
        let data = crate::gbuffer::tilted_plane(w, h, 20.0);
        let darkest = |frame: f32| {
            let s = SsdoSettings {
                normal_frame: frame,
                ..SsdoSettings::default()
            };
            let p = SsdoParams::new(&synthetic_frame(w, h), &s);
            let out = reference(&data, &p, &BVariant::default().paper()).unwrap();
            out.color.iter().map(|c| c[3]).fold(1.0f32, f32::min)
        };
        let (along_normal, along_view) = (darkest(1.0), darkest(0.0));
        // The four horizons measure elevation above the tangent plane: a plane has none.
        let out = reference(&data, &params(w, h), &BVariant::default()).unwrap();
        let horizons = out.color.iter().map(|c| c[3]).fold(1.0f32, f32::min);
        assert!(horizons > 0.999, "horizons: visibility down to {horizons}");
        assert!(
            along_normal > 0.999,
            "normal frame: visibility down to {along_normal}"
        );
        assert!(
            along_view < 0.99,
            "view frame: visibility down to {along_view}"
        );
    }

    proptest::proptest! {
        /// Every band lies in its box, beside the centre row or column and within
        /// `band_reach` of it across; a direction's bands are disjoint and together cover every
        /// texel of the box from 1 to `h` out along it within that reach; one band is the half.
        #[test]
        fn bands_tile_each_half_beyond_the_centre(
            (mw, mh) in (1u32..40, 1u32..40),
            (fx, fy) in (0.0f64..1.0, 0.0f64..1.0),
            h in 1u32..20,
            bands in 1u32..4,
        ) {
            let (x, y) = ((fx * mw as f64) as u32, (fy * mh as f64) as u32);
            let r = box_rect(x, y, h, mw, mh);
            let dirs = band_rects(r, x, y, h, bands);
            if bands == 1 {
                proptest::prop_assert_eq!(dirs.clone(), half_rects(r, x, y).map(|h| vec![h]));
                return Ok(());
            }
            let w = band_reach(h) as i64;
            proptest::prop_assert_eq!(w, (h as i64 / 2).max(1));
            // Texel (tx, ty)'s distance out along direction k (left, right, upper, lower)
            // and across it.
            let offset = |k: usize, tx: u32, ty: u32| {
                let (dx, dy) = (tx as i64 - x as i64, ty as i64 - y as i64);
                let (along, across) = if k < 2 { (dx, dy) } else { (dy, dx) };
                (if k.is_multiple_of(2) { -along } else { along }, across.abs())
            };
            for (k, list) in dirs.iter().enumerate() {
                let mut seen = std::collections::HashSet::new();
                for b in list {
                    proptest::prop_assert!(b.x0 <= b.x1 && b.y0 <= b.y1);
                    proptest::prop_assert!(
                        b.x0 >= r.x0 && b.x1 <= r.x1 && b.y0 >= r.y0 && b.y1 <= r.y1
                    );
                    for ty in b.y0..=b.y1 {
                        for tx in b.x0..=b.x1 {
                            let (out, across) = offset(k, tx, ty);
                            proptest::prop_assert!(out >= 1 && out <= h as i64 && across <= w);
                            proptest::prop_assert!(seen.insert((tx, ty)), "bands overlap at {tx},{ty}");
                        }
                    }
                }
                // Every texel of the box 1..=h out within the reach is in one band.
                for ty in r.y0..=r.y1 {
                    for tx in r.x0..=r.x1 {
                        let (out, across) = offset(k, tx, ty);
                        if out >= 1 && across <= w {
                            proptest::prop_assert!(seen.contains(&(tx, ty)), "{tx},{ty} in no band");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn horizons_darken_beside_a_wall_and_bounce_the_walls_own_colour() {
        // Left: a grey floor facing the camera at depth 4; right: a red wall 0.3 nearer,
        // facing left. Beside the wall the horizon towards it rises; the bounce is the wall's
        // layer's colour alone (pure red), where eq. 2's box mean mixes in the grey floor.
        let (w, h) = (64, 32);
        let data = crate::gbuffer::floor_beside_wall(w, h);
        let data = data.with_reference_mips(2);
        let p = params(w, h);
        let at = (h / 2 * w + w / 2 - 2) as usize;
        let far = (h / 2 * w + 1) as usize;
        let horizons = reference(&data, &p, &BVariant::default()).unwrap();
        let paper = reference(&data, &p, &BVariant::default().paper()).unwrap();
        let (c, i) = (horizons.color[at], horizons.indirect[at]);
        assert!(c[3] < 0.95 && horizons.color[far][3] > c[3], "{c:?}");
        assert!(i[0] > 0.0 && i[1] == 0.0 && i[2] == 0.0, "{i:?}");
        assert!(paper.indirect[at][1] > 0.0, "{:?}", paper.indirect[at]);
    }

    /// One layer of 10 texels in the left half whose centroid lies half a radius to the right
    /// of a pixel at depth 2 facing +x (so it rises at 90 degrees), with a depth buffer of
    /// normal `nt` at depth `zb` everywhere: `(blocked share, bounce colour)`.
    fn one_blocker(thickness: f32, far_side: f32, zb: f32, nt: [f32; 3]) -> (f64, [f64; 3]) {
        let (w, h) = (32, 16);
        let s = SsdoSettings {
            thickness,
            far_side,
            ..SsdoSettings::default()
        };
        let p = SsdoParams::new(&synthetic_frame(w, h), &s);
        let level = GBufferLevel {
            width: w,
            height: h,
            nd: vec![[nt[0], nt[1], nt[2], zb]; (w * h) as usize],
            color: vec![[0.5, 0.5, 0.5, 1.0]; (w * h) as usize],
        };
        let surface = Surface {
            level: &level,
            proj: projection(&p),
        };
        let r = p.radius as f64;
        let (m, q) = (10.0, [0.5 * r, 0.0, -2.0]);
        let layer = Sums {
            nd: [q[0] * m, q[1] * m, 0.0, -q[2] * m],
            color: [0.6 * m, 0.3 * m, 0.1 * m, m],
        };
        let halves = [vec![layer], Vec::new(), Vec::new(), Vec::new()];
        horizon_occlusion(
            &p,
            &surface,
            [0.0, 0.0, -2.0],
            [1.0, 0.0, 0.0],
            [0.0; 3],
            &halves,
            None,
        )
    }

    #[test]
    fn a_centroid_blocks_only_near_the_depth_buffer_under_it() {
        let r = params(32, 16).radius as f64;
        // On the surface the camera sees there: the full horizon, a quarter of the hemisphere.
        let (on, _) = one_blocker(0.5, 0.0, 2.0, [0.0, 0.0, 1.0]);
        assert!((on - 0.25).abs() < 1e-9, "{on}");
        // Floating 2 r in front of the depth buffer (a rod's and a wall's texels averaged) or
        // hidden 2 r behind it: no blocker at all.
        for zb in [2.0 + 2.0 * r, 2.0 - 2.0 * r] {
            let (off, c) = one_blocker(0.5, 0.0, zb as f32, [0.0, 0.0, 1.0]);
            assert_eq!((off, c), (0.0, [0.0; 3]), "depth buffer at {zb}");
        }
        // 0.375 r away with a thickness of 0.5 r: half way down the ramp, half the horizon's
        // sine, a quarter of its share.
        let (half, _) = one_blocker(0.5, 0.0, (2.0 + 0.375 * r) as f32, [0.0, 0.0, 1.0]);
        assert!((half - 0.25 * 0.25).abs() < 1e-6, "{half}");
        // No thickness: nothing blocks (and no division by zero).
        assert_eq!(one_blocker(0.0, 0.0, 2.0, [0.0, 0.0, 1.0]).0, 0.0);
    }

    #[test]
    fn a_blocker_facing_away_bounces_its_far_side() {
        let p = params(32, 16);
        let own = [0.6, 0.3, 0.1];
        // Facing the pixel (-x): its own colour, whatever far_side is.
        let (_, c) = one_blocker(0.5, 1.0, 2.0, [-1.0, 0.0, 0.0]);
        assert!((0..3).all(|k| (c[k] - own[k]).abs() < 1e-9), "{c:?}");
        // Facing away (+x): the far side, or half way to it.
        let far = far_side(&p, own, [1.0, 0.0, 0.0]);
        assert!((0..3).any(|k| (far[k] - own[k]).abs() > 1e-3), "{far:?}");
        for k_far in [1.0, 0.5] {
            let (_, c) = one_blocker(0.5, k_far as f32, 2.0, [1.0, 0.0, 0.0]);
            let want = [0, 1, 2].map(|k| own[k] + (far[k] - own[k]) * k_far);
            assert!(
                (0..3).all(|k| (c[k] - want[k]).abs() < 1e-6),
                "{k_far}: {c:?} {want:?}"
            );
        }
    }

    #[test]
    fn nan_and_inf_depth_are_sky_and_creases_are_occluded() {
        let (w, h) = (33, 21);
        let mut data = synthetic(w, h, 9);
        let l0 = &mut data.levels[0];
        let bad: Vec<usize> = (0..l0.nd.len()).filter(|i| i % 7 == 3).collect();
        for (j, &i) in bad.iter().enumerate() {
            l0.nd[i] = [
                f32::NAN,
                f32::NAN,
                f32::NAN,
                if j % 2 == 0 { f32::NAN } else { f32::INFINITY },
            ];
        }
        let data = data.with_reference_mips(2);
        for mip in [0, 1, 2] {
            let v = BVariant {
                mip,
                ..Default::default()
            };
            let out = reference(&data, &params(w, h), &v).unwrap();
            assert!(
                out.color
                    .iter()
                    .chain(&out.indirect)
                    .all(|t| t.iter().all(|v| v.is_finite()))
            );
            for &i in &bad {
                let c = data.levels[0].color[i];
                assert_eq!(out.color[i], [c[0], c[1], c[2], 1.0]);
                assert_eq!(out.indirect[i], [0.0; 4]);
            }
        }
        // A synthetic scene has creases: some pixels lose visibility.
        let clean = synthetic(w, h, 9).with_reference_mips(2);
        let out = reference(&clean, &params(w, h), &BVariant::default()).unwrap();
        assert!(out.color.iter().any(|c| c[3] < 0.95));
    }

    #[test]
    fn missing_levels_and_bad_variants_are_refused() {
        let data = synthetic(16, 8, 1);
        let v = BVariant {
            mip: 1,
            ..Default::default()
        };
        assert_eq!(
            reference(&data, &params(16, 8), &v).unwrap_err().knob,
            "mip"
        );
        let v = BVariant {
            layers: 3,
            mip: 0,
            ..Default::default()
        };
        assert_eq!(
            reference(&data, &params(16, 8), &v).unwrap_err().knob,
            "layers"
        );
    }
}
