//! Reading buffers and textures back to the host.

use crate::context::GpuContext;
use crate::error::GpuError;

/// Records `copy` into staging memory of `size` bytes, submits it on its own, waits, and
/// returns the mapped bytes.
fn read_staged(
    ctx: &GpuContext,
    size: u64,
    what: &'static str,
    copy: impl FnOnce(&mut wgpu::CommandEncoder, &wgpu::Buffer),
) -> Result<Vec<u8>, GpuError> {
    let fail = |message: String| GpuError::Readback { what, message };
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("ssdo readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    copy(&mut encoder, &staging);
    ctx.queue.submit([encoder.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    staging.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    ctx.wait()?;
    rx.recv()
        .map_err(|e| fail(e.to_string()))?
        .map_err(|e| fail(e.to_string()))?;
    let bytes = staging
        .get_mapped_range(..)
        .map_err(|e| fail(e.to_string()))?
        .to_vec();
    staging.unmap();
    Ok(bytes)
}

/// Copies `size` bytes of `buffer` into host memory, in its own submission.
pub fn read_bytes(
    ctx: &GpuContext,
    buffer: &wgpu::Buffer,
    size: u64,
    what: &'static str,
) -> Result<Vec<u8>, GpuError> {
    read_staged(ctx, size, what, |enc, staging| {
        enc.copy_buffer_to_buffer(buffer, 0, staging, 0, size)
    })
}

/// Reads a buffer of plain values.
pub fn read<T: bytemuck::Pod>(
    ctx: &GpuContext,
    buffer: &wgpu::Buffer,
    count: usize,
    what: &'static str,
) -> Result<Vec<T>, GpuError> {
    let bytes = read_bytes(ctx, buffer, (count * size_of::<T>()) as u64, what)?;
    Ok(bytemuck::pod_collect_to_vec(&bytes))
}

/// Reads every layer of a 2D (array) texture with 16-byte texels into tightly packed,
/// row-major bytes, layer after layer (rows are padded to 256 bytes on the GPU side only).
pub fn read_texture_16b(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    what: &'static str,
) -> Result<Vec<u8>, GpuError> {
    read_texture_level(ctx, texture, 0, 16, what)
}

/// Reads mip `level` of every layer of a 2D (array) texture with `texel_bytes`-byte texels
/// into tightly packed, row-major bytes, layer after layer.
pub fn read_texture_level(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    level: u32,
    texel_bytes: usize,
    what: &'static str,
) -> Result<Vec<u8>, GpuError> {
    let size = texture.size().mip_level_size(level, texture.dimension());
    let (w, h, layers) = (
        size.width as usize,
        size.height as usize,
        size.depth_or_array_layers as usize,
    );
    let row = w * texel_bytes;
    let padded = row.div_ceil(256) * 256;
    let staged = read_staged(ctx, (padded * h * layers) as u64, what, |enc, staging| {
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: level,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: staging,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded as u32),
                    rows_per_image: Some(h as u32),
                },
            },
            size,
        )
    })?;
    Ok(staged
        .chunks(padded)
        .flat_map(|r| &r[..row])
        .copied()
        .collect())
}

/// Reads mip `level` of an `rgba32float` texture as texels.
pub fn read_rgba32f(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    level: u32,
    what: &'static str,
) -> Result<Vec<[f32; 4]>, GpuError> {
    Ok(bytemuck::pod_collect_to_vec(&read_texture_level(
        ctx, texture, level, 16, what,
    )?))
}

/// Reads mip `level` of an `rgba16float` texture as f32 texels.
pub fn read_rgba16f(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    level: u32,
    what: &'static str,
) -> Result<Vec<[f32; 4]>, GpuError> {
    let bytes = read_texture_level(ctx, texture, level, 8, what)?;
    let halves: Vec<u16> = bytemuck::pod_collect_to_vec(&bytes);
    Ok(halves
        .chunks_exact(4)
        .map(|c| [0, 1, 2, 3].map(|k| half::f16::from_bits(c[k]).to_f32()))
        .collect())
}

/// Reads an `rgba8unorm` texture as f32 texels in [0, 1].
pub fn read_rgba8(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    what: &'static str,
) -> Result<Vec<[f32; 4]>, GpuError> {
    let bytes = read_texture_level(ctx, texture, 0, 4, what)?;
    Ok(bytes
        .chunks_exact(4)
        .map(|c| [0, 1, 2, 3].map(|k| c[k] as f32 / 255.0))
        .collect())
}

/// Reads single 16-byte texels of layer `layer` of a 2D (array) texture: one copy per texel,
/// so a query of a few corners of a 16384x16384 table moves kilobytes, not gigabytes. Raw
/// bits, one `[u32; 4]` per coordinate, in order.
pub fn read_texels_16b(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    layer: u32,
    coords: &[(u32, u32)],
    what: &'static str,
) -> Result<Vec<[u32; 4]>, GpuError> {
    if coords.is_empty() {
        return Ok(Vec::new());
    }
    // Texel copies into a buffer start at 256-byte aligned offsets.
    const STRIDE: u64 = 256;
    let staged = read_staged(ctx, coords.len() as u64 * STRIDE, what, |enc, staging| {
        for (i, &(x, y)) in coords.iter().enumerate() {
            enc.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d { x, y, z: layer },
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: staging,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: i as u64 * STRIDE,
                        bytes_per_row: Some(STRIDE as u32),
                        rows_per_image: Some(1),
                    },
                },
                wgpu::Extent3d {
                    width: 1,
                    height: 1,
                    depth_or_array_layers: 1,
                },
            );
        }
    })?;
    Ok(staged
        .chunks_exact(STRIDE as usize)
        .map(|c| bytemuck::pod_read_unaligned::<[u32; 4]>(&c[..16]))
        .collect())
}
