//! Scene features: what a frame's G-buffer holds, measured per tile by a small GPU reduction
//! (`templates/features.wgsl.tera`, mirrored here in integer arithmetic) and summed on the
//! host. The planner (`crate::plan`) reads them to skip what a frame does not need.

use crate::gbuffer::{GBufferData, clean_color, is_sky};
use crate::region::Region;
use crate::settings::SsdoParams;
use serde::Serialize;

/// Pixels per side of a feature tile: small enough that the sky around an object is cut
/// close, large enough that the record per tile is 1/85 of the frame's bytes.
pub const TILE: u32 = 16;
/// u32 words of one tile's record.
pub const TILE_WORDS: usize = 13;
/// A geometry pixel whose right or lower neighbour is geometry more than this share of its
/// depth away is a depth discontinuity (the edge fix's default threshold, 10%). Steps to sky
/// do not count: sky enters no table, so an outline on sky needs no layer.
pub const EDGE_STEP: f32 = 0.1;
/// Albedo and saturation are counted in steps of 1/255 (8 bits, as albedo textures store).
pub const ALBEDO_STEPS: f32 = 255.0;
/// Direct colour is counted in steps of 1/256, clamped to [0, COLOR_CLAMP].
pub const COLOR_STEPS: f32 = 256.0;
/// Largest direct colour channel counted (brighter is counted as this).
pub const COLOR_CLAMP: f32 = 16.0;
/// Word of a tile record: geometry pixels.
pub const W_GEOMETRY: usize = 0;
/// Word: depth discontinuities.
pub const W_EDGES: usize = 1;
/// Word: summed albedo saturation, in 1/255 steps.
pub const W_SATURATION: usize = 2;
/// Words 3..6: summed albedo r, g, b, in 1/255 steps.
pub const W_ALBEDO: usize = 3;
/// Word: summed squares of the albedo steps over r, g and b.
pub const W_ALBEDO_SQ: usize = 6;
/// Words 7..10: summed direct colour r, g, b, in 1/256 steps.
pub const W_COLOR: usize = 7;
/// Word: smallest geometry depth (f32 bits; `u32::MAX` with no geometry).
pub const W_DEPTH_MIN: usize = 10;
/// Word: largest geometry depth (f32 bits; 0 with no geometry).
pub const W_DEPTH_MAX: usize = 11;
/// Word: sky pixels whose colour is not the frame's sky colour (`params.sky_color`, within
/// [`SKY_COLOR_TOLERANCE`]): an engine's sky texture, say.
pub const W_SKY_OFF: usize = 12;
/// Largest difference of a sky pixel's colour from `params.sky_color`, relative to the sky
/// colour's largest channel: 4 f16 steps (the G-buffer stores colour as f16).
pub const SKY_COLOR_TOLERANCE: f32 = 4.0 / 2048.0;

/// Tiles across and down a `width x height` frame.
pub fn tile_grid(width: u32, height: u32) -> (u32, u32) {
    (width.div_ceil(TILE), height.div_ceil(TILE))
}

/// A tile's record before any pixel is added.
pub fn empty_record() -> [u32; TILE_WORDS] {
    let mut r = [0; TILE_WORDS];
    r[W_DEPTH_MIN] = u32::MAX;
    r
}

/// The 8-bit step of an albedo channel (clamped to [0, 1]; NaN counts as 0), rounded half to
/// even as WGSL `round` does.
fn albedo_step(a: f32) -> u32 {
    (if a.is_nan() { 0.0 } else { a.clamp(0.0, 1.0) } * ALBEDO_STEPS).round_ties_even() as u32
}

/// HSV saturation of an albedo: (max - min) / max, 0 for black.
fn saturation(a: [f32; 3]) -> f32 {
    let a = a.map(|v| if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) });
    let hi = a[0].max(a[1]).max(a[2]);
    let lo = a[0].min(a[1]).min(a[2]);
    if hi > 0.0 { (hi - lo) / hi } else { 0.0 }
}

/// Whether geometry pixel depth `z` meets a discontinuity towards neighbour depth `n`
/// (geometry, not sky).
fn is_edge(z: f32, n: f32) -> bool {
    !is_sky(n) && (n - z).abs() > EDGE_STEP * z
}

/// Whether sky pixel colour `c` differs from the sky colour `sky`.
fn sky_off(c: [f32; 4], sky: [f32; 4]) -> bool {
    let c = clean_color(c);
    let scale = sky[0].max(sky[1]).max(sky[2]).max(f32::MIN_POSITIVE);
    (0..3).any(|k| (c[k] - sky[k]).abs() > SKY_COLOR_TOLERANCE * scale)
}

/// Every tile's record of a read-back G-buffer, as the GPU pass computes it (integers, so
/// the two agree but for f32 rounding at a step's boundary), for a frame of sky colour
/// `params.sky_color`.
pub fn tile_records(data: &GBufferData, params: &SsdoParams) -> Vec<[u32; TILE_WORDS]> {
    let l = &data.levels[0];
    let (tx, ty) = tile_grid(l.width, l.height);
    let mut out = vec![empty_record(); (tx * ty) as usize];
    for y in 0..l.height {
        for x in 0..l.width {
            let i = l.index(x, y);
            let z = l.nd[i][3];
            let r = &mut out[((y / TILE) * tx + x / TILE) as usize];
            if is_sky(z) {
                r[W_SKY_OFF] += sky_off(l.color[i], params.sky_color) as u32;
                continue;
            }
            r[W_GEOMETRY] += 1;
            let right = if x + 1 < l.width { l.nd[i + 1][3] } else { z };
            let down = if y + 1 < l.height {
                l.nd[l.index(x, y + 1)][3]
            } else {
                z
            };
            r[W_EDGES] += (is_edge(z, right) || is_edge(z, down)) as u32;
            let a = data.albedo[i];
            r[W_SATURATION] += albedo_step(saturation([a[0], a[1], a[2]]));
            for k in 0..3 {
                let s = albedo_step(a[k]);
                r[W_ALBEDO + k] += s;
                r[W_ALBEDO_SQ] += s * s;
            }
            let c = clean_color(l.color[i]);
            for k in 0..3 {
                r[W_COLOR + k] += (c[k].min(COLOR_CLAMP) * COLOR_STEPS).round_ties_even() as u32;
            }
            r[W_DEPTH_MIN] = r[W_DEPTH_MIN].min(z.to_bits());
            r[W_DEPTH_MAX] = r[W_DEPTH_MAX].max(z.to_bits());
        }
    }
    out
}

/// What a frame holds, as the planner reads it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneFeatures {
    /// Frame width in pixels.
    pub width: u32,
    /// Frame height in pixels.
    pub height: u32,
    /// Tiles across.
    pub tiles_x: u32,
    /// Tiles down.
    pub tiles_y: u32,
    /// Tiles that hold any geometry.
    pub geometry_tiles: u32,
    /// Share of the frame's pixels that are sky.
    pub sky_share: f64,
    /// The bounding rectangle of the tiles with geometry (clipped to the frame); `None` for
    /// an all-sky frame.
    pub geometry_region: Option<Region>,
    /// Share of the frame inside `geometry_region`.
    pub region_share: f64,
    /// Depth discontinuities between geometry (pixels at a step) over the square root of the
    /// geometry pixels: the steps' length in units of the geometry's linear size, the same at
    /// every resolution. 0 for one smooth object on sky.
    pub depth_steps: f64,
    /// Mean HSV saturation of the geometry's albedo.
    pub albedo_saturation: f64,
    /// Mean over r, g, b of the albedo's variance across the geometry.
    pub albedo_variance: f64,
    /// Mean albedo of the geometry.
    pub albedo_mean: [f64; 3],
    /// Mean direct colour of the geometry.
    pub mean_color: [f64; 3],
    /// Nearest and farthest geometry depth.
    pub depth_range: Option<[f64; 2]>,
    /// The sun's colour (from the frame's uniforms).
    pub light_color: [f64; 3],
    /// Whether the sun is white: its channels agree within 0.1% of the largest.
    pub light_white: bool,
    /// Whether every sky pixel has the frame's sky colour (so that the passes may clear
    /// what lies outside the geometry's region to it).
    pub sky_uniform: bool,
    /// The frame's indirect strength (0: indirect off).
    pub indirect_strength: f64,
    /// Geometry pixels per tile, row by row (not written to JSON).
    #[serde(skip)]
    pub tile_geometry: Vec<u32>,
}

/// Channels of a white light agree within this share of the largest.
pub const WHITE_TOLERANCE: f64 = 1e-3;

impl SceneFeatures {
    /// Sums tile records of a `params.width x params.height` frame into features.
    pub fn from_records(records: &[[u32; TILE_WORDS]], params: &SsdoParams) -> Self {
        let (width, height) = (params.width, params.height);
        let (tiles_x, tiles_y) = tile_grid(width, height);
        let mut sum = [0f64; TILE_WORDS];
        let (mut dmin, mut dmax) = (u32::MAX, 0u32);
        let mut bbox: Option<(u32, u32, u32, u32)> = None;
        let mut geometry_tiles = 0;
        for (t, r) in records.iter().enumerate() {
            for k in 0..W_DEPTH_MIN {
                sum[k] += r[k] as f64;
            }
            if r[W_GEOMETRY] == 0 {
                continue;
            }
            geometry_tiles += 1;
            dmin = dmin.min(r[W_DEPTH_MIN]);
            dmax = dmax.max(r[W_DEPTH_MAX]);
            let (x, y) = (t as u32 % tiles_x, t as u32 / tiles_x);
            bbox = Some(match bbox {
                None => (x, y, x, y),
                Some((a, b, c, d)) => (a.min(x), b.min(y), c.max(x), d.max(y)),
            });
        }
        let geometry = sum[W_GEOMETRY];
        let pixels = (width as f64 * height as f64).max(1.0);
        let per = |v: f64| if geometry > 0.0 { v / geometry } else { 0.0 };
        let albedo_mean = [0, 1, 2].map(|k| per(sum[W_ALBEDO + k]) / ALBEDO_STEPS as f64);
        let mean_sq = per(sum[W_ALBEDO_SQ]) / (ALBEDO_STEPS as f64).powi(2) / 3.0;
        let mean_of_sq = albedo_mean.iter().map(|m| m * m).sum::<f64>() / 3.0;
        let geometry_region = bbox.map(|(a, b, c, d)| Region {
            x0: a * TILE,
            y0: b * TILE,
            x1: ((c + 1) * TILE).min(width),
            y1: ((d + 1) * TILE).min(height),
        });
        let light_color = [0, 1, 2].map(|k| params.light_color[k] as f64);
        let hi = light_color.iter().cloned().fold(0.0, f64::max);
        let lo = light_color.iter().cloned().fold(f64::INFINITY, f64::min);
        SceneFeatures {
            width,
            height,
            tiles_x,
            tiles_y,
            geometry_tiles,
            sky_share: 1.0 - geometry / pixels,
            region_share: geometry_region.map_or(0.0, |r| r.area() as f64 / pixels),
            geometry_region,
            depth_steps: if geometry > 0.0 {
                sum[W_EDGES] / geometry.sqrt()
            } else {
                0.0
            },
            albedo_saturation: per(sum[W_SATURATION]) / ALBEDO_STEPS as f64,
            albedo_variance: (mean_sq - mean_of_sq).max(0.0),
            albedo_mean,
            mean_color: [0, 1, 2].map(|k| per(sum[W_COLOR + k]) / COLOR_STEPS as f64),
            depth_range: (geometry > 0.0)
                .then(|| [f32::from_bits(dmin) as f64, f32::from_bits(dmax) as f64]),
            light_color,
            light_white: hi <= 0.0 || (hi - lo) <= WHITE_TOLERANCE * hi,
            sky_uniform: records.iter().all(|r| r[W_SKY_OFF] == 0),
            indirect_strength: params.indirect_strength as f64,
            tile_geometry: records.iter().map(|r| r[W_GEOMETRY]).collect(),
        }
    }

    /// `params` with this frame's mean colour (what the colour-free variants read).
    pub fn with_mean_color(&self, params: &SsdoParams) -> SsdoParams {
        let m = self.mean_color;
        SsdoParams {
            mean_color: [m[0] as f32, m[1] as f32, m[2] as f32, 0.0],
            ..*params
        }
    }

    /// The features of a read-back G-buffer, computed on the CPU.
    pub fn of_gbuffer(data: &GBufferData, params: &SsdoParams) -> Self {
        SceneFeatures::from_records(&tile_records(data, params), params)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gbuffer::synthetic_frame;

    #[test]
    fn records_count_geometry_edges_and_colour_of_a_fresh_frame() {
        let frame = synthetic_frame(40, 24);
        let data = crate::gbuffer::synthetic(40, 24, 7);
        let p = SsdoParams::new(&frame, &crate::SsdoSettings::default());
        let f = SceneFeatures::of_gbuffer(&data, &p);
        let l = &data.levels[0];
        let geometry = l.nd.iter().filter(|t| !is_sky(t[3])).count() as f64;
        assert!((f.sky_share - (1.0 - geometry / (40.0 * 24.0))).abs() < 1e-12);
        assert_eq!((f.tiles_x, f.tiles_y), (3, 2));
        assert_eq!(f.tile_geometry.iter().sum::<u32>() as f64, geometry);
        // Means against a direct f64 pass over the same pixels.
        let mut mean = [0.0; 3];
        for (i, t) in l.nd.iter().enumerate() {
            if !is_sky(t[3]) {
                for (m, a) in mean.iter_mut().zip(data.albedo[i]) {
                    *m += a.clamp(0.0, 1.0) as f64 / geometry;
                }
            }
        }
        for (got, want) in f.albedo_mean.iter().zip(mean) {
            assert!((got - want).abs() < 0.5 / 255.0, "{f:?}");
        }
        assert!(f.depth_steps > 0.0 && f.depth_steps <= geometry.sqrt());
        let [lo, hi] = f.depth_range.unwrap();
        assert!(lo > 0.0 && hi >= lo);
    }

    #[test]
    fn an_object_on_sky_gives_its_tiles_and_a_white_light_is_seen() {
        let frame = synthetic_frame(64, 48);
        let mut data = crate::gbuffer::synthetic(64, 48, 3);
        let l = &mut data.levels[0];
        // Sky everywhere but a 10x6 block at (20, 18).
        for y in 0..48 {
            for x in 0..64 {
                if !((20..30).contains(&x) && (18..24).contains(&y)) {
                    let i = l.index(x, y);
                    l.nd[i][3] = f32::INFINITY;
                }
            }
        }
        let mut p = SsdoParams::new(&frame, &crate::SsdoSettings::default());
        p.light_color = [2.0, 2.0, 2.0, 0.0];
        let f = SceneFeatures::of_gbuffer(&data, &p);
        assert_eq!(
            f.geometry_region,
            Some(Region {
                x0: 16,
                y0: 16,
                x1: 32,
                y1: 32
            })
        );
        assert_eq!(f.geometry_tiles, 1);
        assert!(f.light_white);
        // The synthetic sky pixels hold random colours: not the frame's sky colour.
        assert!(!f.sky_uniform);
        let mut uniform = data.clone();
        let l = &mut uniform.levels[0];
        for i in 0..l.nd.len() {
            if is_sky(l.nd[i][3]) {
                l.color[i] = p.sky_color;
            }
        }
        assert!(SceneFeatures::of_gbuffer(&uniform, &p).sky_uniform);
        p.light_color = [2.0, 1.9, 1.8, 0.0];
        assert!(!SceneFeatures::of_gbuffer(&data, &p).light_white);
        // The block's outline meets sky only: no depth step between geometry... unless the
        // random depths inside it step by more than 10%, which the synthetic frame's do.
        let l = &data.levels[0];
        let mut steps = 0;
        for y in 18..24 {
            for x in 20..30 {
                let z = l.nd[l.index(x, y)][3];
                let right = (x + 1 < 30).then(|| l.nd[l.index(x + 1, y)][3]);
                let down = (y + 1 < 24).then(|| l.nd[l.index(x, y + 1)][3]);
                steps += [right, down]
                    .into_iter()
                    .flatten()
                    .any(|n| (n - z).abs() > EDGE_STEP * z) as u32;
            }
        }
        assert!(
            (f.depth_steps * 60f64.sqrt() - steps as f64).abs() < 1e-9,
            "{f:?}"
        );
    }
}
