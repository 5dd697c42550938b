//! The textures every method writes, and their readback.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::readback::read_rgba16f;
use crate::timer::Timer;
use ssdo_core::image_pass::OUTPUT_ROW_TEXELS;
use ssdo_core::{MethodOutput, Region};

/// Format of both outputs: f16, an engine's usual HDR colour format. Against f32 it halves the
/// output stores and copies (C's shading dispatch, copies included, measured about 5% faster
/// on lavapipe); comparisons with the f64 references allow one f16 step
/// ([`ssdo_core::output::f16_step`]).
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
    /// A region outside which both textures hold the sky clear of the colour given (bits),
    /// as the last recorded frame left them: a frame whose region contains it needs no clear.
    /// Recorded frames are assumed submitted, in order.
    sky_outside: std::cell::Cell<Option<(Region, [u32; 3])>>,
}

impl Output {
    /// Creates both textures.
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Self {
        // Render-attachment too: a region's passes clear the rest of the frame with a load op.
        let usage = crate::util::STORAGE_USAGE | wgpu::TextureUsages::RENDER_ATTACHMENT;
        let texture = |label| {
            crate::util::texture_2d(ctx, label, OUTPUT_FORMAT, [width, height, 1], 1, usage)
        };
        let color = texture("ssdo output color");
        let indirect = texture("ssdo output indirect");
        Output {
            color_view: color.create_view(&Default::default()),
            indirect_view: indirect.create_view(&Default::default()),
            color,
            indirect,
            sky_outside: std::cell::Cell::new(None),
        }
    }

    /// Records clears of both textures: colour to the sky colour `sky` with visibility 1,
    /// indirect to 0 (what every sky pixel gets; the passes of a region clear the frame and
    /// then copy the region's rows over it).
    pub fn encode_sky_clear(&self, encoder: &mut wgpu::CommandEncoder, sky: [f32; 3]) {
        let [r, g, b] = sky.map(|v| v as f64);
        for (view, clear) in [
            (&self.color_view, wgpu::Color { r, g, b, a: 1.0 }),
            (&self.indirect_view, wgpu::Color::TRANSPARENT),
        ] {
            encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("ssdo output sky clear"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(clear),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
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
        let size = output.color.size();
        self.encode_copy_rect(encoder, output, Region::full(size.width, size.height));
    }

    /// Records the copies of the pixels of `rect` (clipped to the output) into the output
    /// textures.
    pub fn encode_copy_rect(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        output: &Output,
        rect: Region,
    ) {
        let size = output.color.size();
        let (x1, y1) = (rect.x1.min(size.width), rect.y1.min(size.height));
        if rect.x0 >= x1 || rect.y0 >= y1 {
            return;
        }
        let row = output_row_bytes(size.width);
        for (buffer, texture) in [
            (&self.color, &output.color),
            (&self.indirect, &output.indirect),
        ] {
            encoder.copy_buffer_to_texture(
                wgpu::TexelCopyBufferInfo {
                    buffer,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: rect.y0 as u64 * row + rect.x0 as u64 * OUTPUT_BYTES as u64,
                        bytes_per_row: Some(row as u32),
                        rows_per_image: Some(y1 - rect.y0),
                    },
                },
                wgpu::TexelCopyTextureInfo {
                    texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: rect.x0,
                        y: rect.y0,
                        z: 0,
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::Extent3d {
                    width: x1 - rect.x0,
                    height: y1 - rect.y0,
                    depth_or_array_layers: 1,
                },
            );
        }
    }

    /// Records what a final pass over the pixels of `rect` needs after its dispatch: the
    /// whole frame's copy when `rect` is the frame, else a sky clear of the output (colour
    /// `sky`; skipped when the last frame's region lies inside `rect` and had the same sky)
    /// and the copy of `rect` over it.
    pub fn encode_finish(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        output: &Output,
        rect: Region,
        sky: [f32; 3],
    ) {
        let size = output.color.size();
        if rect == Region::full(size.width, size.height) {
            output.sky_outside.set(None);
            return self.encode_copy(encoder, output);
        }
        // Outside the last frame's region the output already holds this sky: a region that
        // contains it leaves nothing to clear (a still camera clears once).
        let bits = sky.map(f32::to_bits);
        let kept = output.sky_outside.get().is_some_and(|(r, b)| {
            b == bits && rect.x0 <= r.x0 && rect.y0 <= r.y0 && rect.x1 >= r.x1 && rect.y1 >= r.y1
        });
        if !kept {
            output.encode_sky_clear(encoder, sky);
        }
        output.sky_outside.set(Some((rect, bits)));
        self.encode_copy_rect(encoder, output, rect);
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
