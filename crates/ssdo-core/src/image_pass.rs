//! Constants shared by every per-pixel pass of the methods.

/// Workgroup of every per-pixel compute pass: 8x8 = 64 invocations, a multiple of every
/// subgroup size and within WebGPU's default limits (256 invocations), so no method pass
/// can be refused for its workgroup.
pub const IMAGE_WORKGROUP: [u32; 2] = [8, 8];

/// Texels per row of a method's final output buffers are padded to a multiple of this: 256
/// bytes (WebGPU's `bytes_per_row` alignment of buffer-to-texture copies) of 8-byte
/// `rgba16float` texels. Final passes write storage buffers and copy them into the output
/// textures: on lavapipe a storage-buffer store plus the copy costs about half a
/// `textureStore`.
pub const OUTPUT_ROW_TEXELS: u32 = 32;

/// Deepest G-buffer mip level a method may read (the paper reads 1; 2 halves it again).
pub const MAX_MIP: u32 = 2;

/// Workgroups that cover a `width x height` image with [`IMAGE_WORKGROUP`].
pub fn image_groups(width: u32, height: u32) -> [u32; 2] {
    [
        width.div_ceil(IMAGE_WORKGROUP[0]),
        height.div_ceil(IMAGE_WORKGROUP[1]),
    ]
}

/// Size of mip `level` of a `width x height` image (wgpu's rule: halve, floor, at least 1).
pub fn mip_size(width: u32, height: u32, level: u32) -> (u32, u32) {
    ((width >> level).max(1), (height >> level).max(1))
}

/// Workgroup of the passes that walk down columns (SSDO-C's vertical blur and shading): 64
/// along one row (WebGPU guarantees 256 along x), so a workgroup touches few image rows.
pub const ROW_WORKGROUP: [u32; 2] = [64, 1];

/// Refuses a device on which a `[x, y]` workgroup, named `what`, does not fit.
pub fn check_workgroup(
    limits: &crate::DeviceLimits,
    what: &'static str,
    [x, y]: [u32; 2],
) -> Result<(), crate::Refusal> {
    if x > limits.max_workgroup_size_x || x * y > limits.max_invocations_per_workgroup {
        return Err(crate::Refusal::new(
            what,
            format!("{x}x{y}"),
            format!(
                "at most {} along x and {} invocations (max_compute_workgroup_size_x and \
                 max_compute_invocations_per_workgroup of {})",
                limits.max_workgroup_size_x, limits.max_invocations_per_workgroup, limits.source
            ),
        ));
    }
    Ok(())
}

/// Refuses a device whose workgroup limits are below the 8x8 image workgroup.
pub fn check_image_workgroup(limits: &crate::DeviceLimits) -> Result<(), crate::Refusal> {
    check_workgroup(limits, "image workgroup", IMAGE_WORKGROUP)
}
