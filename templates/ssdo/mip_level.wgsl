// The G-buffer mip level a pass reads, and its size (wgpu's rule: halve, floor, at least 1).
{{ consts.MIP }}

fn mip_size() -> vec2<u32> {
    return max(vec2(params.width, params.height) >> vec2(MIP), vec2(1u));
}

// The mip texels under region(), grown by `margin` texels and clipped to the mip:
// (x0, y0, x1, y1), x1 and y1 exclusive (ssdo_core::Region::at_mip).
fn mip_region(margin: u32) -> vec4<u32> {
    let r = region();
    let lo = r.xy >> vec2(MIP);
    let hi = (r.zw + vec2((1u << MIP) - 1u)) >> vec2(MIP);
    return vec4(lo - min(lo, vec2(margin)), min(hi + vec2(margin), mip_size()));
}
