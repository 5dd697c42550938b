//! Reading buffers back to the host.

use crate::context::GpuContext;
use crate::error::GpuError;

/// Copies `size` bytes of `buffer` into host memory, in its own submission.
pub fn read_bytes(ctx: &GpuContext, buffer: &wgpu::Buffer, size: u64, what: &'static str) -> Result<Vec<u8>, GpuError> {
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("ssdo readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
    ctx.queue.submit([encoder.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    staging.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    ctx.wait()?;
    rx.recv()
        .map_err(|e| GpuError::Readback { what, message: e.to_string() })?
        .map_err(|e| GpuError::Readback { what, message: e.to_string() })?;
    let bytes = staging
        .get_mapped_range(..)
        .map_err(|e| GpuError::Readback { what, message: e.to_string() })?
        .to_vec();
    staging.unmap();
    Ok(bytes)
}

/// Reads a buffer of plain values.
pub fn read<T: bytemuck::Pod>(ctx: &GpuContext, buffer: &wgpu::Buffer, count: usize, what: &'static str) -> Result<Vec<T>, GpuError> {
    let bytes = read_bytes(ctx, buffer, (count * size_of::<T>()) as u64, what)?;
    Ok(bytemuck::pod_collect_to_vec(&bytes))
}
