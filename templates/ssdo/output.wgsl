// A final pass's output: storage buffers `out_color` and `out_indirect` (declared by the pass)
// with rows padded to ROW_TEXELS texels, copied into the output textures after the pass (on
// lavapipe a buffer store plus the copy costs about half a textureStore).
const ROW_TEXELS: u32 = {{ row_texels }}u;

fn pitch() -> u32 {
    return (params.width + ROW_TEXELS - 1u) / ROW_TEXELS * ROW_TEXELS;
}

fn store_output(p: vec2<u32>, color: vec4<f32>, indirect: vec4<f32>) {
    let o = p.y * pitch() + p.x;
    out_color[o] = color;
    out_indirect[o] = indirect;
}
