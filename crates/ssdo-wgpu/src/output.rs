//! The textures every method writes, and their readback.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::readback::read_rgba32f;
use crate::util::storage_texture;
use ssdo_core::MethodOutput;

/// Format of both outputs: f32, so GPU and f64 reference compare without a storage rounding.
pub const OUTPUT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// A method's output: `color` = final colour (rgb) and visibility (a); `indirect` = the
/// indirect bounce (rgb). Both full resolution, `rgba32float`, storage-writable.
pub struct Output {
    /// Final colour and visibility.
    pub color: wgpu::Texture,
    /// Indirect bounce.
    pub indirect: wgpu::Texture,
    /// View of `color`.
    pub color_view: wgpu::TextureView,
    /// View of `indirect`.
    pub indirect_view: wgpu::TextureView,
}

impl Output {
    /// Creates both textures.
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Self {
        let color = storage_texture(ctx, "ssdo output color", OUTPUT_FORMAT, width, height, 1);
        let indirect = storage_texture(ctx, "ssdo output indirect", OUTPUT_FORMAT, width, height, 1);
        Output {
            color_view: color.create_view(&Default::default()),
            indirect_view: indirect.create_view(&Default::default()),
            color,
            indirect,
        }
    }

    /// Reads both textures back.
    pub fn read(&self, ctx: &GpuContext) -> Result<MethodOutput, GpuError> {
        let size = self.color.size();
        Ok(MethodOutput {
            width: size.width,
            height: size.height,
            color: read_rgba32f(ctx, &self.color, 0, "method colour")?,
            indirect: read_rgba32f(ctx, &self.indirect, 0, "method indirect")?,
        })
    }
}
