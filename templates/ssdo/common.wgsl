// Shared by every method pass: the frame's uniforms and the pixel <-> view-space conversions.
// View space looks down -z; linear depth z > 0; pixel (x, y) has its centre at (x + 0.5, y + 0.5).
{{ params }}
{{ bindings }}
{% include "ssdo/sanitise.wgsl" %}
// The pixels that may hold geometry, (x0, y0, x1, y1) with x1, y1 exclusive: params.region, or
// the whole frame where its size is zero (ssdo_core::Region::of_params). Everything
// outside it is sky, which passes skip.
fn region() -> vec4<u32> {
    let full = vec4(0u, 0u, params.width, params.height);
    return select(params.region, full, params.region.z == 0u || params.region.w == 0u);
}

// View-space position seen through continuous pixel coordinate `p` at depth `z`, in an image of `size`.
fn view_position(p: vec2<f32>, z: f32, size: vec2<f32>) -> vec3<f32> {
    let ndc = vec2(2.0 * p.x / size.x - 1.0, 1.0 - 2.0 * p.y / size.y);
    return vec3(ndc.x * z / params.proj.x, ndc.y * z / params.proj.y, -z);
}

// 1 / pi.
const INV_PI: f32 = 0.31830988618;

// The light model's irradiance factor on a surface of unit (or zero) normal `n`, per channel:
// sky + E max(n . L, 0) / pi; a surface of albedo a there has direct colour a times it
// (ssdo_core::statvo::irradiance).
fn irradiance(n: vec3<f32>) -> vec3<f32> {
    return params.sky_color.rgb + params.light_color.rgb * max(dot(n, params.light_dir.xyz), 0.0) * INV_PI;
}

// Continuous pixel coordinate of a view-space point with -q.z > 0.
fn project(q: vec3<f32>, size: vec2<f32>) -> vec2<f32> {
    let z = -q.z;
    let ndc = vec2(params.proj.x * q.x / z, params.proj.y * q.y / z);
    return vec2((ndc.x + 1.0) * 0.5 * size.x, (1.0 - ndc.y) * 0.5 * size.y);
}
