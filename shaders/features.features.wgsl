// Scene features: one record of TILE_WORDS u32 per TILE x TILE tile of the G-buffer, summed in
// workgroup atomics (ssdo_core::features::tile_records mirrors it): geometry pixels, depth
// discontinuities (a geometry pixel whose right or lower neighbour is geometry more than
// EDGE_STEP of its depth away), albedo saturation, albedo r, g, b and their squares in 1/255
// steps, direct colour r, g, b in 1/256 steps (clamped to COLOR_CLAMP), and the nearest and
// farthest depth as f32 bits, and the sky pixels whose colour is not params.sky_color (within
// SKY_COLOR_TOLERANCE of its largest channel). The host reads the records back (1/85 of the frame's bytes)
// and sums them. Each invocation adds a SPAN x SPAN block of its tile.
// What the G-buffer's bad values become (docs/bad-values.md), for every pass that reads it;
// mirrored by ssdo_core::gbuffer::{is_sky, unit_normal, clean_color}. The tests that must
// hold on any GPU look at the bits: a float comparison would see a flushed denormal as 0, and
// a compiler may assume no NaN.

// Geometry depth is in [MIN_DEPTH, MAX_DEPTH] = [f32 MIN_POSITIVE, 1e10]
// (ssdo_core::gbuffer::{MIN_DEPTH, MAX_DEPTH}), as bits: a positive f32's bits order as its
// value, and a negative's sign bit, an infinity's or a NaN's exponent put it above
// MAX_DEPTH's.
const MIN_DEPTH_BITS: u32 = 0x00800000u;
const MAX_DEPTH_BITS: u32 = 0x501502f9u;

// Sky: NaN, +-inf, negative, zero, denormal (below MIN_POSITIVE) or beyond MAX_DEPTH.
fn is_sky(depth: f32) -> bool {
    let b = bitcast<u32>(depth);
    return b < MIN_DEPTH_BITS || b > MAX_DEPTH_BITS;
}

// Normal of a geometry texel whose normal has no direction (zero, every component below
// MIN_POSITIVE, or a NaN or infinite component): facing the camera
// (ssdo_core::gbuffer::FALLBACK_NORMAL).
const FALLBACK_NORMAL = vec3(0.0, 0.0, 1.0);

// Every component finite (exponent bits not all set).
fn finite3(v: vec3<f32>) -> bool {
    return all((bitcast<vec3<u32>>(v) & vec3(0x7fffffffu)) < vec3(0x7f800000u));
}

// A texel's unit normal, or FALLBACK_NORMAL: divided by its largest component's magnitude
// first, so lengths from MIN_POSITIVE to f32's largest normalise without a square that
// underflows or overflows.
fn unit_normal(v: vec3<f32>) -> vec3<f32> {
    let m = max(abs(v.x), max(abs(v.y), abs(v.z)));
    if (!finite3(v) || m < 0x1p-126f) {
        return FALLBACK_NORMAL;
    }
    let s = v / m;
    return s * inverseSqrt(dot(s, s));
}

// Largest colour value: f16's largest finite (ssdo_core::gbuffer::COLOR_MAX).
const COLOR_MAX: f32 = 65504.0;

// A colour texel as the passes read it: each channel clamped to [0, COLOR_MAX] (+inf becomes
// COLOR_MAX, -inf 0), NaN (exponent all set, mantissa not 0) as 0.
fn clean_color(c: vec4<f32>) -> vec4<f32> {
    let nan = (bitcast<vec4<u32>>(c) & vec4(0x7fffffffu)) > vec4(0x7f800000u);
    return select(clamp(c, vec4(0.0), vec4(COLOR_MAX)), vec4(0.0), nan);
}

@group(0) @binding(0) var nd: texture_2d<f32>;
@group(0) @binding(1) var albedo: texture_2d<f32>;
@group(0) @binding(2) var color: texture_2d<f32>;
@group(0) @binding(3) var<storage, read_write> records: array<u32>;
@group(0) @binding(4) var<uniform> params: SsdoParams;
struct SsdoParams {
    width: u32,
    height: u32,
    _pad0: u32,
    _pad1: u32,
    region: vec4<u32>,
    mean_color: vec4<f32>,
    proj: vec4<f32>,
    light_dir: vec4<f32>,
    light_color: vec4<f32>,
    sky_color: vec4<f32>,
    radius: f32,
    depth_bias: f32,
    occlusion_strength: f32,
    indirect_strength: f32,
    directional_power: f32,
    box_max_texels: f32,
    blur_depth_sigma: f32,
    blur_normal_power: f32,
    edge_threshold: f32,
    average_normal_power: f32,
    brightness: f32,
    paper_shading: f32,
    normal_frame: f32,
    thickness: f32,
    far_side: f32,
    split_margin: f32,
    blur_reach: f32,
    _pad2: u32,
    _pad3: u32,
    _pad4: u32,
}


const TILE: u32 = 16u;
const SPAN: u32 = 2u;
const WORDS: u32 = 13u;
const EDGE_STEP: f32 = 0.1f;
const ALBEDO_STEPS: f32 = 255.0f;
const COLOR_STEPS: f32 = 256.0f;
const COLOR_CLAMP: f32 = 16.0f;
const W_DEPTH_MIN: u32 = 10u;
const SKY_COLOR_TOLERANCE: f32 = 0.001953125f;

var<workgroup> acc: array<atomic<u32>, WORDS>;

// The 8-bit step of an albedo channel (clamped to [0, 1]; NaN counts as 0).
fn albedo_step(a: f32) -> u32 {
    let nan = (bitcast<u32>(a) & 0x7fffffffu) > 0x7f800000u;
    return u32(round(select(clamp(a, 0.0, 1.0), 0.0, nan) * ALBEDO_STEPS));
}

// HSV saturation of an albedo, 0 for black.
fn saturation(a: vec3<f32>) -> f32 {
    let nan = (bitcast<vec3<u32>>(a) & vec3(0x7fffffffu)) > vec3(0x7f800000u);
    let c = select(clamp(a, vec3(0.0), vec3(1.0)), vec3(0.0), nan);
    let hi = max(c.x, max(c.y, c.z));
    let lo = min(c.x, min(c.y, c.z));
    return select(0.0, (hi - lo) / hi, hi > 0.0);
}

fn is_edge(z: f32, n: f32) -> bool {
    return !is_sky(n) && abs(n - z) > EDGE_STEP * z;
}

@compute @workgroup_size(8, 8)
fn main(@builtin(workgroup_id) tile: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>, @builtin(num_workgroups) tiles: vec3<u32>) {
    let i = lid.y * 8u + lid.x;
    if i < WORDS {
        atomicStore(&acc[i], select(0u, 0xffffffffu, i == W_DEPTH_MIN));
    }
    workgroupBarrier();
    let size = textureDimensions(nd);
    var geometry = 0u;
    var edges = 0u;
    var sat = 0u;
    var a_sum = vec3(0u);
    var a_sq = 0u;
    var c_sum = vec3(0u);
    var z_min = 0xffffffffu;
    var z_max = 0u;
    var sky_off = 0u;
    let sky = params.sky_color.rgb;
    let sky_scale = max(max(max(sky.x, sky.y), sky.z), 1.17549435e-38);
    let base = tile.xy * TILE + lid.xy * SPAN;
    for (var dy = 0u; dy < SPAN; dy++) {
        for (var dx = 0u; dx < SPAN; dx++) {
            let p = base + vec2(dx, dy);
            if any(p >= size) {
                continue;
            }
            let z = textureLoad(nd, p, 0).w;
            if is_sky(z) {
                let d = abs(clean_color(textureLoad(color, p, 0)).rgb - sky);
                sky_off += u32(any(d > vec3(SKY_COLOR_TOLERANCE * sky_scale)));
                continue;
            }
            geometry += 1u;
            let right = select(z, textureLoad(nd, p + vec2(1u, 0u), 0).w, p.x + 1u < size.x);
            let down = select(z, textureLoad(nd, p + vec2(0u, 1u), 0).w, p.y + 1u < size.y);
            edges += u32(is_edge(z, right) || is_edge(z, down));
            let a = textureLoad(albedo, p, 0).rgb;
            sat += albedo_step(saturation(a));
            let s = vec3(albedo_step(a.x), albedo_step(a.y), albedo_step(a.z));
            a_sum += s;
            a_sq += dot(s, s);
            let c = clean_color(textureLoad(color, p, 0)).rgb;
            c_sum += vec3<u32>(round(min(c, vec3(COLOR_CLAMP)) * COLOR_STEPS));
            z_min = min(z_min, bitcast<u32>(z));
            z_max = max(z_max, bitcast<u32>(z));
        }
    }
    if sky_off > 0u {
        atomicAdd(&acc[12], sky_off);
    }
    if geometry > 0u {
        atomicAdd(&acc[0], geometry);
        atomicAdd(&acc[1], edges);
        atomicAdd(&acc[2], sat);
        atomicAdd(&acc[3], a_sum.x);
        atomicAdd(&acc[4], a_sum.y);
        atomicAdd(&acc[5], a_sum.z);
        atomicAdd(&acc[6], a_sq);
        atomicAdd(&acc[7], c_sum.x);
        atomicAdd(&acc[8], c_sum.y);
        atomicAdd(&acc[9], c_sum.z);
        atomicMin(&acc[10], z_min);
        atomicMax(&acc[11], z_max);
    }
    workgroupBarrier();
    if i < WORDS {
        records[(tile.y * tiles.x + tile.x) * WORDS + i] = atomicLoad(&acc[i]);
    }
}
