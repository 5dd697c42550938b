// GTAO's shared helpers, appended to every pass (gtao.toml's `common`).

// Sky (and NaN, infinities, depths outside [f32 MIN_POSITIVE, 1e10]) lies this far away in the
// prefiltered depth: beyond any radius, so it never occludes.
const SKY_DEPTH = 1.0e7;

// Geometry has a finite depth in [f32 MIN_POSITIVE, 1e10]; tested on the bits, so a NaN or a
// flushed denormal is sky on every GPU.
fn is_geometry(depth: f32) -> bool {
    let b = bitcast<u32>(depth);
    return b >= 0x00800000u && b <= 0x501502f9u;
}

// Colour channels clamped to [0, 65504], NaN as 0 (bits again).
fn clean(c: vec3<f32>) -> vec3<f32> {
    let nan = (bitcast<vec3<u32>>(c) & vec3(0x7fffffffu)) > vec3(0x7f800000u);
    return select(clamp(c, vec3(0.0), vec3(65504.0)), vec3(0.0), nan);
}
