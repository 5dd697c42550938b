//! Input textures: upload of RGBA f32 texels.

use crate::context::GpuContext;
use crate::error::GpuError;
use ssdo_core::DeviceLimits;

/// Checks an image size against zero and the device's texture limit.
pub fn check_dimensions(limits: &DeviceLimits, width: u32, height: u32) -> Result<(), GpuError> {
    let max = limits.max_texture_dimension_2d;
    for (what, v) in [("width", width), ("height", height)] {
        if v == 0 || v > max {
            return Err(GpuError::Size {
                what,
                value: v.to_string(),
                limit: format!("1..={max} (max_texture_dimension_2d of {})", limits.source),
            });
        }
    }
    Ok(())
}

/// Uploads row-major RGBA texels as an `rgba32float` texture that shaders can load.
pub fn upload_rgba32f(
    ctx: &GpuContext,
    label: &str,
    width: u32,
    height: u32,
    texels: &[[f32; 4]],
) -> Result<wgpu::Texture, GpuError> {
    assert_eq!(
        texels.len(),
        width as usize * height as usize,
        "texel count must be width * height"
    );
    upload_rgba32f_strips(ctx, label, width, height, |y0, strip| {
        let start = y0 as usize * width as usize;
        strip.copy_from_slice(&texels[start..start + strip.len()]);
    })
}

/// Bytes of one upload strip: large inputs are written a strip at a time, and the queue is
/// flushed every few strips, so that staging memory stays bounded at any size.
const STRIP_BYTES: usize = 64 << 20;

/// Uploads a `width x height` `rgba32float` texture whose rows `fill(y0, strip)` writes, a
/// strip of whole rows at a time (row-major, `strip.len() / width` rows from `y0`): an input
/// of any size the device allows, without the whole image in host memory.
pub fn upload_rgba32f_strips(
    ctx: &GpuContext,
    label: &str,
    width: u32,
    height: u32,
    mut fill: impl FnMut(u32, &mut [[f32; 4]]),
) -> Result<wgpu::Texture, GpuError> {
    check_dimensions(&ctx.limits, width, height)?;
    let texture = ctx.scoped("creating an input texture", || {
        crate::util::texture_2d(
            ctx,
            label,
            wgpu::TextureFormat::Rgba32Float,
            [width, height, 1],
            1,
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        )
    })?;
    let rows = ((STRIP_BYTES / (width as usize * 16)).max(1) as u32).min(height);
    let mut strip = vec![[0.0f32; 4]; rows as usize * width as usize];
    let mut y0 = 0;
    let mut pending = 0usize;
    while y0 < height {
        let n = rows.min(height - y0);
        let texels = &mut strip[..n as usize * width as usize];
        fill(y0, texels);
        // In an error scope, as the texture's creation: a bad write is an error, not a panic.
        ctx.scoped("uploading an input texture", || {
            ctx.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d { x: 0, y: y0, z: 0 },
                    aspect: wgpu::TextureAspect::All,
                },
                bytemuck::cast_slice(texels),
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(width * 16),
                    rows_per_image: Some(n),
                },
                wgpu::Extent3d {
                    width,
                    height: n,
                    depth_or_array_layers: 1,
                },
            )
        })?;
        pending += texels.len() * 16;
        if pending >= 4 * STRIP_BYTES {
            ctx.queue.submit([]);
            ctx.wait()?;
            pending = 0;
        }
        y0 += n;
    }
    ctx.queue.submit([]);
    ctx.wait()?;
    Ok(texture)
}
