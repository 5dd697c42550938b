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
    let size = texture.size();
    let (w, h, layers) = (
        size.width as usize,
        size.height as usize,
        size.depth_or_array_layers as usize,
    );
    let row = w * 16;
    let padded = row.div_ceil(256) * 256;
    let staged = read_staged(ctx, (padded * h * layers) as u64, what, |enc, staging| {
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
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
