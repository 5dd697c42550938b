// StatVO shading shared by SSDO-B and SSDO-C (eq. 2, 7, 8, 9); mirrored in f64 by
// ssdo_core::statvo. Needs ssdo/common.wgsl (params) first.

// Eq. 2 with the depth box [z - r, z + r] around the pixel: v = (z_B - mu) / (z_B - z_T).
// psi keeps v in [0, 1], clamps negative v (mean behind the box) to 0 and drops linearly to 0
// over one more box depth beyond 1 (a foreground object past the box fades out instead of
// cutting off); a flat surface has v = 1/2, so occlusion = saturate(2 psi - 1).
fn statvo(z: f32, mu: f32, r: f32) -> f32 {
    return occlusion_from_share(psi(volume_share(z, mu, r)));
}

// v of eq. 2: the share of the depth box [z - r, z + r] below the mean depth mu.
fn volume_share(z: f32, mu: f32, r: f32) -> f32 {
    return (z + r - mu) / (2.0 * r);
}

// psi of eq. 2 (see statvo).
fn psi(v: f32) -> f32 {
    return select(max(2.0 - v, 0.0), max(v, 0.0), v <= 1.0);
}

// Occlusion from a volume share: a half-space (flat surface) fills 1/2 of the box.
fn occlusion_from_share(v: f32) -> f32 {
    return clamp(2.0 * v - 1.0, 0.0, 1.0);
}

// Eq. 7: D = saturate((1 - max(n_avg . L, 0))^p).
fn directional(n_avg: vec3<f32>, light: vec3<f32>, p: f32) -> f32 {
    return clamp(pow(1.0 - max(dot(n_avg, light), 0.0), p), 0.0, 1.0);
}

// rho of eq. 9: the hue of saturate(c_x - c_avg) turned by 180 degrees in HSV, which for
// non-negative rgb is max + min - x per channel (value and saturation kept).
fn hue_flip(c: vec3<f32>) -> vec3<f32> {
    let hi = max(c.x, max(c.y, c.z));
    let lo = min(c.x, min(c.y, c.z));
    return vec3(hi + lo) - c;
}

// How far past edge-on a blocker's normal turns before its far side counts fully
// (ssdo_core::statvo::FAR_SIDE_RAMP).
{{ consts.FAR_SIDE_RAMP }}
// Smallest irradiance factor a colour is divided by (ssdo_core::statvo::MIN_IRRADIANCE).
{{ consts.MIN_IRRADIANCE }}

// The colour of a face of normal `n_to` on the surface whose face of normal `n_c` has direct
// colour `c`: c's albedo, c / (sky + E max(n_c . L, 0) / pi), under the sky and the sun at
// `n_to` (ssdo_core::statvo::relit).
fn relit(c: vec3<f32>, n_c: vec3<f32>, n_to: vec3<f32>) -> vec3<f32> {
    return c * irradiance(n_to) / max(irradiance(n_c), vec3(MIN_IRRADIANCE));
}

// Below this length the side direction of hidden_side is undefined
// (ssdo_core::statvo::MIN_SIDE).
{{ consts.MIN_SIDE }}

// What a pixel sees of a blocker of colour `c` and normal `nt` facing away from it (f = nt . dh
// > 0, dh the unit offset to it): its back face (-nt) and the side face turned to the pixel,
// weighted by the areas they show it, f and sqrt(1 - f^2) (ssdo_core::statvo::hidden_side).
fn hidden_side(c: vec3<f32>, nt: vec3<f32>, dh: vec3<f32>) -> vec3<f32> {
    let f = dot(nt, dh);
    let w = dh - f * nt;
    let wl = length(w);
    let back = relit(c, nt, -nt);
    let side = relit(c, nt, -w / max(wl, MIN_SIDE));
    return (f * back + wl * side) / max(f + wl, MIN_SIDE);
}

// The colour a blocker of direct colour `c` and normal `nt` shows a pixel it lies at offset `d`
// (length `len` > 0) from: c where it faces the pixel, blended towards hidden_side where it
// faces away (ssdo_core::statvo::seen_color).
fn seen_color(c: vec3<f32>, nt: vec3<f32>, d: vec3<f32>, len: f32) -> vec3<f32> {
    let k = params.far_side * clamp(dot(nt, d) / (len * FAR_SIDE_RAMP), 0.0, 1.0);
    return select(c, mix(c, hidden_side(c, nt, d / len), k), k > 0.0);
}

struct Shaded {
    color: vec3<f32>,
    visibility: f32,
    indirect: vec3<f32>,
}

// Eq. 7-9, or the light model, for one pixel: `c` its direct-lit colour, `a` its albedo,
// `occ` = statvo(), `d` = directional(), `c_avg` the average colour around it.
// Visibility V = 1 - saturate(k occ) (k = params.occlusion_strength): StatVO's, before any
// light weighting. The light model (params.paper_shading = 0), as SSDO-A composes: the
// G-buffer colour holds a * sky unoccluded, so occlusion removes a * sky * (1 - V); the
// occluded share (1 - V) of the hemisphere radiates the neighbourhood's colour c_avg back,
// I = strength * a * (1 - V) * c_avg.
// The paper (paper_shading = 1): eq. 8's weight w = saturate(A D (1 - V)) (A =
// params.brightness) blends c towards c V t, where t = L_c / |L_c| * sqrt(3) is the light's
// tint scaled so white light does not darken by itself; eq. 9's
// I = strength * rho(saturate(c - c_avg)) * c_avg * L_c / pi * (1 - D) * V, with L_c / pi the
// light's radiance scale in the G-buffer's convention (direct = albedo E / pi).
fn shade(c: vec3<f32>, a: vec3<f32>, occ: f32, d: f32, c_avg: vec3<f32>) -> Shaded {
    let v = 1.0 - clamp(params.occlusion_strength * occ, 0.0, 1.0);
    var direct = c - a * params.sky_color.rgb * (1.0 - v);
    var indirect = params.indirect_strength * a * (1.0 - v) * c_avg;
    // A uniform branch: the paper's terms cost nothing when they weigh nothing (the default).
    if (params.paper_shading > 0.0) {
        let lc = params.light_color.xyz;
{% if white %}        // A white sun (the variant's `white` knob): the tint is 1.
        let tint = vec3(1.0);
{% else %}        let len = length(lc);
        let tint = select(vec3(1.0), lc / len * 1.7320508, len > 0.0);
{% endif %}
        let w = clamp(params.brightness * d * (1.0 - v), 0.0, 1.0);
        let paper_direct = mix(c, c * v * tint, w);
        let bleed = hue_flip(clamp(c - c_avg, vec3(0.0), vec3(1.0)));
        let paper_indirect = params.indirect_strength * bleed * c_avg * (lc * INV_PI) * (1.0 - d) * v;
        direct = mix(direct, paper_direct, params.paper_shading);
        indirect = mix(indirect, paper_indirect, params.paper_shading);
    }
    var out: Shaded;
    out.indirect = indirect;
    out.color = direct + indirect;
    out.visibility = v;
    return out;
}
