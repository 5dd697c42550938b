// GTAO pass 2 of 3: the main pass, written from Jimenez et al. 2016 (ground-truth ambient
// occlusion: horizon search per slice, the projected normal's cosine-weighted arc integral)
// and the public description of XeGTAO's implementation of it, for the ssdo toolkit's
// external-method interface (gtao.toml; the loader declares the bindings: params, settings,
// depth, nd, color, ao, edges, point_clamp).
//
// Per pixel: `slices` screen directions (turned per pixel by interleaved gradient noise and
// per frame by the golden ratio), and along each, `steps` samples a side, crowded towards the
// centre (t^distribution), each read from the depth mip that matches its distance. A sample's
// horizon cosine counts in full within (1 - falloff) of the radius and fades to the tangent
// plane's at the radius. The two horizons are clamped to the hemisphere about the projected
// normal, and the arc integral of the cosine between them, scaled by the projected normal's
// length, is the slice's visibility; the pixel's is their mean, raised to `power`, at least
// 0.03. One slice's integral is 1 on an open plane only where the plane faces the eye: on a
// slanted one it swings with the slice's angle, and only the mean over many slices (or
// frames) is 1. With few slices and no temporal filter the result is noisy there, and the
// clamp at 1 leaves a haze (GTAO's own behaviour at its Low and Medium presets).
//
// Departures from XeGTAO, each on purpose:
// - Normals come from the G-buffer (as Bevy's SSAO uses its normal prepass), not from depth.
// - The radius is the toolkit's world radius (params.radius) times radius_multiplier.
// - Sample offsets are snapped to whole pixels, as XeGTAO snaps them.
// - No thin-occluder compensation, no bent normals, no Hilbert-curve noise (interleaved
//   gradient noise with a per-frame R2-like offset instead), no half-float packing.
// - One diffuse bounce (optional, `bounce`): the paper's SSDO estimate in its simplest form.
//   Each sample that lies inside the effect radius and above the tangent plane sends its
//   direct-lit colour, weighted by its falloff weight and the receiver's cosine; their mean is
//   the radiance the occluded share of the hemisphere sees instead of the sky. GTAO itself has
//   no bounce (the paper's multi-bounce fit is a colour curve, not light from neighbours).
// - The final colour is composed as the toolkit's methods compose it (denoise.wgsl).
// `ao` gets rgb = the mean sender radiance, a = visibility; `edges` the depth-edge weights the
// denoiser reads.

const PI = 3.14159265;
const HALF_PI = 1.5707963;
// The nearest step lies at least this many pixels out (closer, it samples the pixel itself).
const MIN_STEP_PX = 1.3;

fn unit_or_facing(n: vec3<f32>) -> vec3<f32> {
    let finite = all((bitcast<vec3<u32>>(n) & vec3(0x7fffffffu)) < vec3(0x7f800000u));
    let m = max(abs(n.x), max(abs(n.y), abs(n.z)));
    if (!finite || m < 1e-30) {
        return vec3(0.0, 0.0, 1.0);
    }
    return normalize(n / m);
}

fn frame_size() -> vec2<f32> {
    return vec2(f32(params.width), f32(params.height));
}

// View-space point through pixel coordinate `p` (centres at +0.5) at linear depth `z`.
fn view_point(p: vec2<f32>, z: f32) -> vec3<f32> {
    let size = frame_size();
    let ndc = vec2(2.0 * p.x / size.x - 1.0, 1.0 - 2.0 * p.y / size.y);
    return vec3(ndc.x * z / params.proj.x, ndc.y * z / params.proj.y, -z);
}

// Two noise values in [0, 1): slice turn and step jitter.
fn noise(p: vec2<f32>) -> vec2<f32> {
    let a = fract(52.9829189 * fract(dot(p, vec2(0.06711056, 0.00583715))));
    let b = fract(52.9829189 * fract(dot(p.yx + 17.0, vec2(0.06711056, 0.00583715))));
    let f = f32(settings.frame_index % 64u);
    return fract(vec2(a, b) + f * vec2(0.6180340, 0.7548777));
}

fn depth_at(p: vec2<i32>) -> f32 {
    let size = vec2<i32>(textureDimensions(depth, 0));
    return textureLoad(depth, clamp(p, vec2(0), size - 1), 0).r;
}

// Edge weights to the left, right, top and bottom neighbour: 1 on one smooth surface, 0
// across a depth step (the step measured after removing the surface's own slope, relative
// to the depth: XeGTAO's rule of thumb of about 1% of the depth).
fn edge_weights(p: vec2<i32>, z: f32) -> vec4<f32> {
    let lrtb = vec4(
        depth_at(p + vec2(-1, 0)),
        depth_at(p + vec2(1, 0)),
        depth_at(p + vec2(0, -1)),
        depth_at(p + vec2(0, 1)),
    ) - vec4(z);
    let slope = vec2(lrtb.y - lrtb.x, lrtb.w - lrtb.z) * 0.5;
    let flat_ = lrtb + vec4(slope.x, -slope.x, slope.y, -slope.y);
    let step = min(abs(lrtb), abs(flat_));
    return clamp(vec4(1.25) - step / (0.011 * z), vec4(0.0), vec4(1.0));
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (any(gid.xy >= vec2(params.width, params.height))) {
        return;
    }
    let p = vec2<i32>(gid.xy);
    let here = textureLoad(nd, p, 0);
    if (!is_geometry(here.w)) {
        textureStore(ao, p, vec4(0.0, 0.0, 0.0, 1.0));
        textureStore(edges, p, vec4(1.0));
        return;
    }
    let size = frame_size();
    let centre = vec2<f32>(p) + 0.5;
    let z = here.w;
    let pos = view_point(centre, z);
    let view_vec = normalize(-pos);
    let n = unit_or_facing(here.xyz);
    let radius = params.radius * settings.radius_multiplier;
    let falloff_range = max(settings.falloff * radius, 1e-6);
    let radius_px = radius * params.proj.y * size.y * 0.5 / z;
    let min_t = MIN_STEP_PX / max(radius_px, 1e-6);
    let jitter = noise(centre);
    let slices = max(settings.slices, 1);
    let steps = max(settings.steps, 1);
    var visibility = 0.0;
    var sent = vec3(0.0);
    var sent_weight = 0.0;
    for (var s = 0; s < slices; s++) {
        let phi = (f32(s) + jitter.x) * PI / f32(slices);
        // The slice's screen direction (y down) and the same direction in view space (y up).
        let omega = vec2(cos(phi), -sin(phi));
        let dir = vec3(omega.x, -omega.y, 0.0);
        let ortho = dir - dot(dir, view_vec) * view_vec;
        let axis = normalize(cross(ortho, view_vec));
        let proj_n = n - axis * dot(n, axis);
        let proj_len = max(length(proj_n), 1e-6);
        let sign_n = select(-1.0, 1.0, dot(ortho, proj_n) >= 0.0);
        let cos_n = clamp(dot(proj_n, view_vec) / proj_len, -1.0, 1.0);
        let angle_n = sign_n * acos(cos_n);
        // Side 0 lies along +omega, side 1 along -omega; each starts at the tangent plane.
        let low = vec2(cos(angle_n + HALF_PI), cos(angle_n - HALF_PI));
        var horizon = low;
        for (var j = 0; j < steps; j++) {
            let t = pow((f32(j) + jitter.y) / f32(steps), settings.distribution) + min_t;
            // Snapped to whole pixels, so a sample's position is its depth texel's centre (at
            // level 0) and a plane does not occlude itself.
            let offset = round(t * radius_px * omega);
            let mip = clamp(log2(length(offset)) - settings.mip_offset, 0.0, 4.0);
            for (var side = 0; side < 2; side++) {
                let q = centre + select(offset, -offset, side == 1);
                let sz = textureSampleLevel(depth, point_clamp, q / size, mip).r;
                let delta = view_point(q, sz) - pos;
                let dist = max(length(delta), 1e-6);
                let h = delta / dist;
                let weight = clamp((radius - dist) / falloff_range, 0.0, 1.0);
                let c = mix(low[side], dot(h, view_vec), weight);
                horizon[side] = max(horizon[side], c);
                let cosine = dot(n, h);
                let inside = all(q >= vec2(0.0)) && all(q < size);
                if (settings.bounce != 0 && inside && weight > 0.0 && cosine > 0.0) {
                    let w = weight * cosine;
                    sent += w * clean(textureLoad(color, vec2<i32>(q), 0).rgb);
                    sent_weight += w;
                }
            }
        }
        // The horizon angles about the view vector, clamped to the normal's hemisphere.
        var h0 = -acos(clamp(horizon.y, -1.0, 1.0));
        var h1 = acos(clamp(horizon.x, -1.0, 1.0));
        h0 = angle_n + max(h0 - angle_n, -HALF_PI);
        h1 = angle_n + min(h1 - angle_n, HALF_PI);
        let sin_n = sin(angle_n);
        let arc0 = (cos_n + 2.0 * h0 * sin_n - cos(2.0 * h0 - angle_n)) * 0.25;
        let arc1 = (cos_n + 2.0 * h1 * sin_n - cos(2.0 * h1 - angle_n)) * 0.25;
        visibility += proj_len * (arc0 + arc1);
    }
    visibility = clamp(visibility / f32(slices), 0.0, 1.0);
    visibility = max(pow(visibility, settings.power), 0.03);
    let radiance = select(vec3(0.0), sent / sent_weight, sent_weight > 0.0);
    textureStore(ao, p, vec4(radiance, visibility));
    textureStore(edges, p, edge_weights(p, depth_at(p)));
}
