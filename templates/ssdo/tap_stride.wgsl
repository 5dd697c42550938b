// The spacing of SSDO-C's blur taps, in texels of mip MIP, at depth z: the radius's size in
// texels over the kernel's half width in taps, in [1, MAX_STRIDE]
// (ssdo_core::reference_c::tap_stride). Needs ssdo/common.wgsl (params) and MIP.
{{ consts.MAX_STRIDE }}
{{ consts.HALF_KERNEL }}
fn tap_stride(z: f32) -> f32 {
    let texels = params.radius * params.proj.y * f32(params.height) / (2.0 * z * f32(1u << MIP));
    return clamp(texels / f32(max(HALF_KERNEL, 1)), 1.0, MAX_STRIDE);
}
