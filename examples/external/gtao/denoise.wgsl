// GTAO pass 3 of 3: the edge-aware spatial denoiser, then the final colour (see gtao.toml and
// main.wgsl's header). A 3x3 kernel: the centre at weight 1, each side neighbour at
// `denoise` times the edge weight both pixels agree on, each diagonal at `denoise` times 0.5
// of the mean over its two paths round the corner (so a depth step stops the blur from either
// side), as XeGTAO's one "sharp" denoise pass weighs its neighbours. The bounce's sender
// radiance is blurred with the same weights.
//
// The final colour is composed as the toolkit's methods compose it: the direct-lit colour,
// minus the sky light the occlusion takes away, plus the bounce (albedo times the occluded
// share times the senders' radiance, times params.indirect_strength).
// Bindings (declared by the loader, after common.wgsl): params, settings, ao, edges, nd, color,
// albedo, out_color, out_indirect.

fn edges_at(p: vec2<i32>) -> vec4<f32> {
    let size = vec2<i32>(textureDimensions(edges));
    if (any(p < vec2(0)) || any(p >= size)) {
        return vec4(0.0);
    }
    return textureLoad(edges, p, 0);
}

fn ao_at(p: vec2<i32>) -> vec4<f32> {
    let size = vec2<i32>(textureDimensions(ao));
    return textureLoad(ao, clamp(p, vec2(0), size - 1), 0);
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (any(gid.xy >= vec2(params.width, params.height))) {
        return;
    }
    let p = vec2<i32>(gid.xy);
    let direct = clean(textureLoad(color, p, 0).rgb);
    if (!is_geometry(textureLoad(nd, p, 0).w)) {
        textureStore(out_color, p, vec4(direct, 1.0));
        textureStore(out_indirect, p, vec4(0.0));
        return;
    }
    let e = edges_at(p);
    let l = edges_at(p + vec2(-1, 0));
    let r = edges_at(p + vec2(1, 0));
    let t = edges_at(p + vec2(0, -1));
    let b = edges_at(p + vec2(0, 1));
    // Side weights both pixels agree on (left: mine to the left, its own to the right).
    let side = vec4(e.x * l.y, e.y * r.x, e.z * t.w, e.w * b.z);
    // Diagonals: the mean of the two paths round the corner.
    let tl = 0.5 * (side.x * l.z + side.z * t.x);
    let tr = 0.5 * (side.y * r.z + side.z * t.y);
    let bl = 0.5 * (side.x * l.w + side.w * b.x);
    let br = 0.5 * (side.y * r.w + side.w * b.y);
    let k = settings.denoise;
    let ws = k * side;
    let wd = k * 0.5 * vec4(tl, tr, bl, br);
    var sum = ao_at(p);
    sum += ws.x * ao_at(p + vec2(-1, 0)) + ws.y * ao_at(p + vec2(1, 0));
    sum += ws.z * ao_at(p + vec2(0, -1)) + ws.w * ao_at(p + vec2(0, 1));
    sum += wd.x * ao_at(p + vec2(-1, -1)) + wd.y * ao_at(p + vec2(1, -1));
    sum += wd.z * ao_at(p + vec2(-1, 1)) + wd.w * ao_at(p + vec2(1, 1));
    let total = 1.0 + dot(ws, vec4(1.0)) + dot(wd, vec4(1.0));
    let v = sum / total;
    let visibility = clamp(v.a, 0.0, 1.0);
    let blocked = 1.0 - visibility;
    let a = textureLoad(albedo, p, 0).rgb;
    let indirect = select(
        vec3(0.0),
        a * blocked * v.rgb * params.indirect_strength,
        settings.bounce != 0,
    );
    let final_color = direct - a * params.sky_color.rgb * blocked + indirect;
    textureStore(out_color, p, vec4(max(final_color, vec3(0.0)), visibility));
    textureStore(out_indirect, p, vec4(indirect, 0.0));
}
