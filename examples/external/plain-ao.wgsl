// plain-ao.wgsl: a plain horizon-free screen-space AO, for
//   ssdo bench --external examples/external/plain-ao.wgsl
//   ssdo compare --external examples/external/plain-ao.wgsl
// It samples a disc of screen positions around each pixel (the world radius projected at the
// pixel's depth, a golden-angle spiral turned per pixel by interleaved gradient noise) and
// counts the samples whose view-space point lies above the pixel's tangent plane (by more than
// depth_bias * radius) and within the radius, each weighted by the cosine of its direction to
// the normal (a point just above the plane hides little of a cosine-weighted sky):
// visibility = 1 - min(2 * sum(cos) / SAMPLES, 1). The 2: in a crease at most about half of
// the disc lies on the other face. No blur, no horizons. The bounce is as plain: the occluded
// share of the view sees the occluders' mean direct-lit colour instead of the sky. The final colour is composed as the methods compose it: direct light,
// minus the sky light the occlusion takes away, plus the bounce.
//
// The interface every external shader keeps (ssdo_wgpu::external), all in group 0:
//   binding 0  var<uniform> params: SsdoParams   the frame's uniforms (ssdo_core::SsdoParams)
//   binding 1  nd: texture_2d<f32>               full resolution; xyz = view-space unit normal
//                                                (facing the eye), w = linear depth (> 0); sky
//                                                is depth 0, or any depth not in
//                                                [1.1754944e-38, 1e10], NaN and inf included
//   binding 2  color: texture_2d<f32>            full resolution, direct-lit colour: albedo *
//                                                (sun * n.l / pi + sky), unoccluded (alpha 0
//                                                for sky)
//   binding 3  albedo: texture_2d<f32>
//   binding 4  out_color: texture_storage_2d<rgba16float, write>     rgb = final, a = visibility
//   binding 5  out_indirect: texture_storage_2d<rgba16float, write>  rgb = indirect bounce
// One @compute entry point (any name) with a constant workgroup size (wx, wy, 1), dispatched
// ceil(width / wx) x ceil(height / wy) x 1; it must write every pixel of both outputs.
// View space looks down -z; pixel (x, y) has its centre at (x + 0.5, y + 0.5);
// proj = (P[0][0], P[1][1], near, far) of a symmetric perspective.

// `SsdoParams` (binding 0) is not declared here: the loader appends it, generated from the
// Rust definition (`ssdo_core::SsdoParams`; `ssdo_wgpu::external::params_wgsl()` prints it).
// A shader may declare it itself; then it must match that definition exactly.

@group(0) @binding(0) var<uniform> params: SsdoParams;
@group(0) @binding(1) var nd: texture_2d<f32>;
@group(0) @binding(2) var color: texture_2d<f32>;
@group(0) @binding(3) var albedo: texture_2d<f32>;
@group(0) @binding(4) var out_color: texture_storage_2d<rgba16float, write>;
@group(0) @binding(5) var out_indirect: texture_storage_2d<rgba16float, write>;

const SAMPLES = 16u;
const GOLDEN_ANGLE = 2.3999632;
const TAU = 6.2831853;
// The disc never spans more than this many pixels (close to the camera the radius would
// cover the screen).
const MAX_RADIUS_PX = 96.0;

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

fn unit_or_facing(n: vec3<f32>) -> vec3<f32> {
    let finite = all((bitcast<vec3<u32>>(n) & vec3(0x7fffffffu)) < vec3(0x7f800000u));
    let m = max(abs(n.x), max(abs(n.y), abs(n.z)));
    if (!finite || m < 1e-30) {
        return vec3(0.0, 0.0, 1.0);
    }
    return normalize(n / m);
}

// View-space point seen through pixel coordinate `p` at linear depth `z`.
fn view_point(p: vec2<f32>, z: f32, size: vec2<f32>) -> vec3<f32> {
    let ndc = vec2(2.0 * p.x / size.x - 1.0, 1.0 - 2.0 * p.y / size.y);
    return vec3(ndc.x * z / params.proj.x, ndc.y * z / params.proj.y, -z);
}

// Interleaved gradient noise (Jimenez 2014): a fraction of a turn per pixel.
fn noise(p: vec2<f32>) -> f32 {
    return fract(52.9829189 * fract(dot(p, vec2(0.06711056, 0.00583715))));
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size_u = vec2(params.width, params.height);
    if (any(id.xy >= size_u)) {
        return;
    }
    let p = id.xy;
    let size = vec2<f32>(size_u);
    let here = textureLoad(nd, p, 0);
    let direct_lit = clean(textureLoad(color, p, 0).rgb);
    if (!is_geometry(here.w)) {
        textureStore(out_color, p, vec4(direct_lit, 1.0));
        textureStore(out_indirect, p, vec4(0.0));
        return;
    }
    let centre = vec2<f32>(p) + 0.5;
    let pos = view_point(centre, here.w, size);
    let n = unit_or_facing(here.xyz);
    let r = params.radius;
    // The radius in pixels at this depth.
    let r_px = min(r * params.proj.y * size.y * 0.5 / here.w, MAX_RADIUS_PX);
    let turn = TAU * noise(centre);
    var occluded = 0u;
    var cosines = 0.0;
    var occluder_color = vec3(0.0);
    for (var i = 0u; i < SAMPLES; i++) {
        let t = (f32(i) + 0.5) / f32(SAMPLES);
        let a = turn + f32(i) * GOLDEN_ANGLE;
        let q = centre + r_px * sqrt(t) * vec2(cos(a), sin(a));
        if (any(q < vec2(0.0)) || any(q >= size)) {
            continue;
        }
        let qi = vec2<u32>(q);
        let there = textureLoad(nd, qi, 0);
        if (!is_geometry(there.w)) {
            continue;
        }
        let v = view_point(vec2<f32>(qi) + 0.5, there.w, size) - pos;
        let d2 = dot(v, v);
        if (d2 < r * r && dot(n, v) > params.depth_bias * r) {
            occluded += 1u;
            cosines += dot(n, v) * inverseSqrt(d2);
            occluder_color += clean(textureLoad(color, qi, 0).rgb);
        }
    }
    let blocked = min(2.0 * cosines / f32(SAMPLES), 1.0);
    let visibility = 1.0 - blocked;
    // The G-buffer colour holds albedo * sky unoccluded: occlusion takes away its share and
    // the occluders' radiance comes back in its place.
    let a = textureLoad(albedo, p, 0).rgb;
    let bounce = a * blocked * occluder_color / f32(max(occluded, 1u));
    let indirect = bounce * params.indirect_strength;
    let final_color = direct_lit - a * params.sky_color.rgb * blocked + indirect;
    textureStore(out_color, p, vec4(max(final_color, vec3(0.0)), visibility));
    textureStore(out_indirect, p, vec4(indirect, 0.0));
}
