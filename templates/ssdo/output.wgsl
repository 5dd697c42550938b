// A final pass's output: storage buffers `out_color` and `out_indirect` (declared by the pass,
// one `vec2<u32>` of four packed f16 per texel) with rows padded to OUTPUT_ROW_TEXELS texels, copied
// into the rgba16float output textures after the pass (on lavapipe a buffer store plus the
// copy costs about half a textureStore).
{{ consts.OUTPUT_ROW_TEXELS }}
// Largest finite f16: values beyond it are clamped, since pack2x16float leaves them undefined.
const F16_MAX: f32 = 65504.0;

fn pitch() -> u32 {
    return (params.width + OUTPUT_ROW_TEXELS - 1u) / OUTPUT_ROW_TEXELS * OUTPUT_ROW_TEXELS;
}

// Four channels as f16, clamped to the finite range, NaN as 0 (tested on the bits: clamp leaves
// NaN undefined); ssdo_core::output::storable.
fn pack_f16(v: vec4<f32>) -> vec2<u32> {
    let nan = (bitcast<vec4<u32>>(v) & vec4(0x7fffffffu)) > vec4(0x7f800000u);
    let c = select(clamp(v, vec4(-F16_MAX), vec4(F16_MAX)), vec4(0.0), nan);
    return vec2(pack2x16float(c.xy), pack2x16float(c.zw));
}

fn store_output(p: vec2<u32>, color: vec4<f32>, indirect: vec4<f32>) {
    let o = p.y * pitch() + p.x;
    out_color[o] = pack_f16(color);
    out_indirect[o] = pack_f16(indirect);
}
