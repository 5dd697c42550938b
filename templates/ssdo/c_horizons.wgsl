// {% if steps_named %}CVariant::steps (-steps{{ steps }}){% else %}ssdo_core::reference_c::HORIZON_STEPS{% endif %}.
{{ consts.HORIZON_STEPS }}
// ssdo_core::reference_b::HORIZON_REACH.
{{ consts.HORIZON_REACH }}
// ssdo_core::reference_b::MIN_BLOCKED.
{{ consts.MIN_BLOCKED }}
{% if chords %}// ssdo_core::reference_c::MIN_NORMAL_LENGTH.
{{ consts.MIN_NORMAL_LENGTH }}
{% endif %}{% if diagonals %}// ssdo_core::reference_c::DIAGONAL.
{{ consts.DIAGONAL }}
{% endif %}
// One point of a horizon at continuous full-resolution position `s`, seen from view position
// `q` with normal `n`: `rise` = the bilinear sum of its texels' elevations (texels outside the
// blurred window, of sky, only partly covered or, with the edge fix, straddling a silhouette
// skipped), `weight` = the sum of w e^2 and
// `color` = the sum of w e^2 c, c the texel's colour, or a blend (params.far_side) towards its
// far side where it faces away from the pixel (ssdo_core::reference_c::horizon_point).
struct Point {
    rise: f32,
    weight: f32,
    color: vec3<f32>,
{% if chords %}    // The sum of w (the kept share), of w d (the centroids from the pixel), of w n_t and of
    // w c (the colours as they show to the pixel).
    share: f32,
    at: vec3<f32>,
    normal: vec3<f32>,
    tint: vec3<f32>,
{% endif %}}
// The elevation of a point at `d` (length `len`) from the pixel above its tangent plane (normal
// `n`), faded from full at one radius `r` to none at HORIZON_REACH radii; 0 at the pixel.
fn elevation(d: vec3<f32>, len: f32, n: vec3<f32>, r: f32) -> f32 {
    if (len <= 0.0) {
        return 0.0;
    }
    let fade = clamp((HORIZON_REACH * r - len) / ((HORIZON_REACH - 1.0) * r), 0.0, 1.0);
    return max(dot(n, d) / len, 0.0) * fade;
}

fn horizon_point(s: vec2<f32>, q: vec3<f32>, n: vec3<f32>, window: vec4<i32>, size: vec2<i32>) -> Point {
    let r = params.radius;
    // Far outside the mip every texel is skipped anyway; the clamp keeps the indices small.
    let m = clamp(s / f32(1u << MIP) - 0.5, vec2(-2.0), vec2<f32>(size) + 1.0);
{% if point %}    // `-point`: the one texel the point falls in, at full weight.
    let base = floor(m + 0.5);
    let f = vec2(0.0);
{% else %}    let base = floor(m);
    let f = m - base;
{% endif %}    var pt = Point(0.0, 0.0, vec3(0.0){% if chords %}, 0.0, vec3(0.0), vec3(0.0), vec3(0.0){% endif %});
    for (var k = 0; k < {% if point %}1{% else %}4{% endif %}; k++) {
        let o = vec2(k & 1, k >> 1u);
        let texel = vec2<i32>(base) + o;
        if (all(texel >= window.xy) && all(texel < window.zw)) {
            let i = texel.y * size.x + texel.x;
            let b = blurred_depth[i];
            let d = vec3(b.xy, -b.z) - q;
            let len = length(d);
            var keep = !is_sky(b.z) && b.w >= FULL_COVERAGE && len > 0.0;
{% if edge_fix %}            // Edge fix: a texel whose blurred depth disagrees with the full-resolution depth
            // at its centre pixel straddles a silhouette, and its centroid floats between the
            // surfaces: the point's elevation and position move to the centre pixel's own
            // surface, ramped in by edge_keep (ssdo_core::reference_c::centre_pixel).
            let centre = min((vec2<u32>(texel) << vec2(MIP)) + vec2((1u << MIP) / 2u), vec2(params.width, params.height) - 1u);
            let zc = textureLoad(nd0, centre, 0).w;
            keep = keep && !is_sky(zc);
            let share = edge_keep(abs(zc - b.z) / zc);
{% endif %}            if (keep) {
                var e = elevation(d, len, n, r);
{% if chords %}                var at = d;
{% endif %}{% if edge_fix %}                if (share < 1.0) {
                    let full = vec2<f32>(f32(params.width), f32(params.height));
                    let dc = view_position(vec2<f32>(centre) + 0.5, zc, full) - q;
                    e = mix(elevation(dc, length(dc), n, r), e, share);
{% if chords %}                    at = mix(dc, d, share);
{% endif %}                }
{% endif %}                let wxy = select(1.0 - f, f, o == vec2(1));
                let w = wxy.x * wxy.y;
                pt.rise += w * e;
                pt.weight += w * e * e;
{% if color %}                let c = blurred_color[i].rgb;
{% else %}                let c = params.mean_color.rgb;
{% endif %}{% if chords %}                // A texel facing away from the pixel shows it the blocker's far side.
                let seen = seen_color(c, blurred_normal[i].xyz, d, len);
                pt.color += w * e * e * seen;
                pt.share += w;
                pt.at += w * at;
                pt.normal += w * blurred_normal[i].xyz;
                pt.tint += w * seen;
{% else %}                // A texel facing away from the pixel shows it the blocker's far side.
                pt.color += w * e * e * seen_color(c, blurred_normal[i].xyz, d, len);
{% endif %}            }
        }
    }
    return pt;
}

{% if chords %}{% include "ssdo/chords.wgsl" %}
// A point's polyline vertex: its kept centroid from the pixel, its normal (unit or zero), its
// kept share and its colour as it shows to the pixel (ssdo_core::reference_c::vertex).
fn vertex(pt: Point) -> Vertex {
    if (pt.share <= 0.0) {
        return Vertex(vec3(0.0), vec3(0.0), 0.0, vec3(0.0));
    }
    let len = length(pt.normal);
    let normal = select(vec3(0.0), pt.normal / len, len > MIN_NORMAL_LENGTH);
    return Vertex(pt.at / pt.share, normal, pt.share, pt.tint / pt.share);
}

{% endif %}// The four horizons of pixel `p` at view position `q`, normal `n`
// (ssdo_core::reference_c::horizon_occlusion): along each screen axis, HORIZON_STEPS points
// out to the radius; per axis the highest point's elevation is the horizon{% if chords %} (or the rise
// of the polyline from the pixel through the points where it leaves the radius, if higher){% endif %}. rgb = the bounce
// colour (c_avg where nothing blocks), w = the blocked share, the mean sin^2.
fn horizon_occlusion(p: vec2<u32>, q: vec3<f32>, n: vec3<f32>, c_avg: vec3<f32>) -> vec4<f32> {
    let r_px = params.radius * params.proj.y * f32(params.height) / (2.0 * -q.z);
    let window = vec4<i32>(mip_region(1u));
    let size = vec2<i32>(mip_size());
    var blocked = 0.0;
    var color = vec3(0.0);
    for (var a = 0u; a < 4u; a++) {
        // Left, right, up, down.
        let sign = f32(a & 1u) * 2.0 - 1.0;
{% if diagonals %}        var dir = select(vec2(0.0, sign), vec2(sign, 0.0), a < 2u);
        // `-diag`: the odd squares of a checkerboard of texels search along the diagonals
        // (ssdo_core::reference_c::turned).
        if ((((p.x >> MIP) + (p.y >> MIP)) & 1u) == 1u) {
            dir = vec2(dir.x - dir.y, dir.x + dir.y) * DIAGONAL;
        }
{% else %}        let dir = select(vec2(0.0, sign), vec2(sign, 0.0), a < 2u);
{% endif %}        var best = 0.0;
        var weight = 0.0;
        var c = vec3(0.0);
{% if chords %}        // The polyline starts at the pixel.
        var prev = Vertex(vec3(0.0), n, 1.0, vec3(0.0));
{% endif %}        for (var k = 1u; k <= HORIZON_STEPS; k++) {
            let s = vec2<f32>(p) + 0.5 + dir * (f32(k) / f32(HORIZON_STEPS) * r_px);
            let pt = horizon_point(s, q, n, window, size);
            best = max(best, pt.rise);
{% if chords %}            // A chord that rises weighs in as a point does, with its far end's colour.
            let b = vertex(pt);
            let rise = chord_rise(prev, b, n);
            best = max(best, rise);
            weight += rise * rise;
            c += rise * rise * b.color;
            prev = b;
{% endif %}            weight += pt.weight;
            c += pt.color;
        }
        if (weight > 0.0) {
            blocked += best * best;
            color += best * best * c / weight;
        }
    }
    return vec4(select(c_avg, color / blocked, blocked > MIN_BLOCKED), blocked * 0.25);
}
