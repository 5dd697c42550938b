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
