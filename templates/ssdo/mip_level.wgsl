// The G-buffer mip level a pass reads, and its size (wgpu's rule: halve, floor, at least 1).
const MIP: u32 = {{ mip }}u;

fn mip_size() -> vec2<u32> {
    return max(vec2(params.width, params.height) >> vec2(MIP), vec2(1u));
}
