//! The textures every method writes, and their readback.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::readback::read_rgba16f;
use crate::timer::Timer;
use crate::util::storage_texture;
use ssdo_core::MethodOutput;
use ssdo_core::image_pass::OUTPUT_ROW_TEXELS;

/// Format of both outputs: f16, an engine's usual HDR colour format. Against f32 it halves the
/// output stores and copies (C's shading dispatch, copies included, measured about 5% faster
/// on lavapipe); comparisons with the f64 references allow one f16 step
/// ([`ssdo_core::output::F16_STEP`]).
pub const OUTPUT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// A method's output: `color` = final colour (rgb) and visibility (a); `indirect` = the
/// indirect bounce (rgb). Both full resolution, `rgba16float`, storage-writable.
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
        let indirect =
            storage_texture(ctx, "ssdo output indirect", OUTPUT_FORMAT, width, height, 1);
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
            color: read_rgba16f(ctx, &self.color, 0, "method colour")?,
            indirect: read_rgba16f(ctx, &self.indirect, 0, "method indirect")?,
        })
    }
}

/// Bytes of one output texel.
const OUTPUT_BYTES: u32 = 8;
// The padded rows meet the copy's `bytes_per_row` alignment.
const _: () =
    assert!((OUTPUT_ROW_TEXELS * OUTPUT_BYTES).is_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT));

/// Bytes per row of a final pass's output buffers: `width` texels padded for the copy.
pub fn output_row_bytes(width: u32) -> u64 {
    width.div_ceil(OUTPUT_ROW_TEXELS) as u64 * (OUTPUT_ROW_TEXELS * OUTPUT_BYTES) as u64
}

/// What a final pass writes before the copy into [`Output`]: colour and indirect as storage
/// buffers with rows padded to [`OUTPUT_ROW_TEXELS`] (`pitch()` in the templates).
pub struct OutputStaging {
    /// Final colour and visibility rows.
    pub color: wgpu::Buffer,
    /// Indirect rows.
    pub indirect: wgpu::Buffer,
}

impl OutputStaging {
    /// Buffers for a `width x height` output.
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Self {
        let buffer = |label: &str| {
            ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: output_row_bytes(width) * height as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        };
        OutputStaging {
            color: buffer("ssdo output color rows"),
            indirect: buffer("ssdo output indirect rows"),
        }
    }

    /// Bytes of one buffer: what must fit one storage binding.
    pub fn bytes(width: u32, height: u32) -> u64 {
        output_row_bytes(width) * height as u64
    }

    /// Records the copies into the output textures.
    pub fn encode_copy(&self, encoder: &mut wgpu::CommandEncoder, output: &Output) {
        for (buffer, texture) in [
            (&self.color, &output.color),
            (&self.indirect, &output.indirect),
        ] {
            let size = texture.size();
            encoder.copy_buffer_to_texture(
                wgpu::TexelCopyBufferInfo {
                    buffer,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(output_row_bytes(size.width) as u32),
                        rows_per_image: Some(size.height),
                    },
                },
                texture.as_image_copy(),
                size,
            );
        }
    }
}

/// Records `record` between two empty compute passes that write the timer pair's begin and
/// end timestamps, so that the pair also covers copies `record` makes.
pub fn timed(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    timer: Option<(&Timer, u32)>,
    record: impl FnOnce(&mut wgpu::CommandEncoder),
) {
    let mark = |encoder: &mut wgpu::CommandEncoder, begin: bool| {
        if let Some((t, pair)) = timer {
            let mut w = t.writes(pair);
            if begin {
                w.end_of_pass_write_index = None;
            } else {
                w.beginning_of_pass_write_index = None;
            }
            encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(label),
                timestamp_writes: Some(w),
            });
        }
    };
    mark(encoder, true);
    record(encoder);
    mark(encoder, false);
}
