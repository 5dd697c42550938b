// G-buffer mip pass: level k+1 of normal+depth and colour from level k. Depth and normal
// average over the 2x2 block's non-sky texels (the normal renormalised); an all-sky block
// is sky (zero). Colour averages all four texels.
// Sky is depth <= 0 or not finite (NaN fails both comparisons; +inf fails the second).
fn is_sky(depth: f32) -> bool {
    return !(depth > 0.0 && depth <= 0x1.fffffep+127f);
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
        c += textureLoad(src_color, p, 0);
        let t = textureLoad(src_nd, p, 0);
        if (!is_sky(t.w)) {
            n += t;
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
