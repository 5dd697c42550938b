// GTAO pass 1 of 3: the depth prefilter (see gtao.toml and main.wgsl's header).
// Level 0 of `depth` is the G-buffer's linear depth, with sky (and NaN, infinities, depths
// outside [f32 MIN_POSITIVE, 1e10]) set far beyond any radius; levels 1 to 4 each average a
// 2x2 block of the level below, weighting each depth by how close it lies to the block's
// farthest one (within 0.75 of the effect radius): a silhouette's coarse texel keeps the
// background rather than a depth between the two, so coarse samples do not invent occluders
// in mid-air (XeGTAO's MIP filter does the same for the same reason).
//
// One invocation per 2x2 block of level 0 (dispatch { target = "depth", level = 1 }), an 8x8
// workgroup per 16x16 block: levels 2 to 4 are reduced through workgroup memory.
// Bindings (declared by the loader, after common.wgsl): params, settings, nd, depth_mip0 ..
// depth_mip4.

var<workgroup> tile: array<f32, 64>;

fn linear_depth(p: vec2<i32>) -> f32 {
    let size = vec2<i32>(textureDimensions(nd));
    let z = textureLoad(nd, clamp(p, vec2(0), size - 1), 0).w;
    return select(SKY_DEPTH, z, is_geometry(z));
}

// The 2x2 block's depth: the mean of the depths near its farthest one.
fn block_depth(d: vec4<f32>) -> f32 {
    let far = max(max(d.x, d.y), max(d.z, d.w));
    let reach = 0.75 * params.radius * settings.radius_multiplier;
    let w = clamp(vec4(1.0) - (vec4(far) - d) / reach, vec4(0.0), vec4(1.0));
    return dot(w, d) / (w.x + w.y + w.z + w.w);
}

fn store_at(level: u32, p: vec2<u32>, v: f32) {
    switch level {
        case 0u: {
            if (all(p < textureDimensions(depth_mip0))) { textureStore(depth_mip0, p, vec4(v)); }
        }
        case 1u: {
            if (all(p < textureDimensions(depth_mip1))) { textureStore(depth_mip1, p, vec4(v)); }
        }
        case 2u: {
            if (all(p < textureDimensions(depth_mip2))) { textureStore(depth_mip2, p, vec4(v)); }
        }
        case 3u: {
            if (all(p < textureDimensions(depth_mip3))) { textureStore(depth_mip3, p, vec4(v)); }
        }
        default: {
            if (all(p < textureDimensions(depth_mip4))) { textureStore(depth_mip4, p, vec4(v)); }
        }
    }
}

@compute @workgroup_size(8, 8, 1)
fn main(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(local_invocation_id) lid: vec3<u32>,
    @builtin(local_invocation_index) li: u32,
) {
    let base = vec2<i32>(gid.xy) * 2;
    let d = vec4(
        linear_depth(base),
        linear_depth(base + vec2(1, 0)),
        linear_depth(base + vec2(0, 1)),
        linear_depth(base + vec2(1, 1)),
    );
    let b = vec2<u32>(base);
    store_at(0u, b, d.x);
    store_at(0u, b + vec2(1u, 0u), d.y);
    store_at(0u, b + vec2(0u, 1u), d.z);
    store_at(0u, b + vec2(1u, 1u), d.w);
    let m1 = block_depth(d);
    store_at(1u, gid.xy, m1);
    tile[li] = m1;
    workgroupBarrier();
    // Level 2: every second invocation in x and y reduces its 2x2 of level 1.
    var m2 = 0.0;
    let even2 = all(lid.xy % 2u == vec2(0u));
    if (even2) {
        m2 = block_depth(vec4(tile[li], tile[li + 1u], tile[li + 8u], tile[li + 9u]));
        store_at(2u, gid.xy / 2u, m2);
    }
    workgroupBarrier();
    if (even2) {
        tile[li] = m2;
    }
    workgroupBarrier();
    var m3 = 0.0;
    let even4 = all(lid.xy % 4u == vec2(0u));
    if (even4) {
        m3 = block_depth(vec4(tile[li], tile[li + 2u], tile[li + 16u], tile[li + 18u]));
        store_at(3u, gid.xy / 4u, m3);
    }
    workgroupBarrier();
    if (even4) {
        tile[li] = m3;
    }
    workgroupBarrier();
    if (li == 0u) {
        let m4 = block_depth(vec4(tile[0], tile[4], tile[32], tile[36]));
        store_at(4u, gid.xy / 8u, m4);
    }
}
