// G-buffer mip pass: level k+1 of normal+depth and colour from level k. Depth and normal
// average over the 2x2 block's non-sky texels, each normal a unit normal first (the sum
// renormalised, or zero where it cancels); an all-sky block is sky (zero). Colour averages all
// four texels, each clean_color()ed, so no bad value of level k reaches level k+1
// (ssdo_core::gbuffer::downsample).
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

@group(0) @binding(0) var src_nd: texture_2d<f32>;
@group(0) @binding(1) var src_color: texture_2d<f32>;
@group(0) @binding(2) var dst_nd: texture_storage_2d<rgba32float, write>;
@group(0) @binding(3) var dst_color: texture_storage_2d<rgba16float, write>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(dst_nd);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let last = textureDimensions(src_nd) - vec2(1u);
    var n = vec4(0.0);
    var c = vec4(0.0);
    var valid = 0u;
    for (var k = 0u; k < 4u; k++) {
        let p = min(id.xy * 2u + vec2(k & 1u, k >> 1u), last);
        c += clean_color(textureLoad(src_color, p, 0));
        let t = textureLoad(src_nd, p, 0);
        if (!is_sky(t.w)) {
            n += vec4(unit_normal(t.xyz), t.w);
            valid += 1u;
        }
    }
    var nd = vec4(0.0);
    if (valid > 0u) {
        let len = length(n.xyz);
        nd = vec4(select(vec3(0.0), n.xyz / len, len > 1e-12), n.w / f32(valid));
    }
    textureStore(dst_nd, id.xy, nd);
    textureStore(dst_color, id.xy, c * 0.25);
}
