//! The A/B geometry-aware blur on the GPU, declared once: its two buffers between the passes
//! and the bind groups of its two passes (`ssdo_codegen::blur` renders their modules; the f64
//! reference is `ssdo_core::shading::blur_pass_strided`). The pass before it writes
//! [`BlurBuffers::input`]; along x reads it into the rows, along y reads the rows and writes
//! the output's padded rows.

use crate::context::GpuContext;
use crate::gbuffer::GBufferViews;
use crate::output::OutputStaging;
use crate::util::Pipeline;

/// Bytes of one texel of the blur's intermediates: a `vec4<f32>`.
pub const TEXEL_BYTES: u64 = 16;

/// The buffers between the blur's passes: what the method's pass before it wrote, and its
/// rows blurred along x.
pub struct BlurBuffers {
    /// The blur's input, written by the method's pass before it (its `raw` binding).
    pub input: wgpu::Buffer,
    rows: wgpu::Buffer,
}

impl BlurBuffers {
    /// Both buffers for a `width x height` frame, labelled `{label} input` and `{label} rows`.
    pub fn new(ctx: &GpuContext, label: &str, width: u32, height: u32) -> Self {
        let buffer = |what: &str| {
            ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&format!("{label} {what}")),
                size: width as u64 * height as u64 * TEXEL_BYTES,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            })
        };
        BlurBuffers {
            input: buffer("input"),
            rows: buffer("rows"),
        }
    }

    /// The bind groups of the blur along x (`h`) and along y (`v`, which shades the output).
    pub fn bind(
        &self,
        ctx: &GpuContext,
        [h, v]: [&Pipeline; 2],
        params: &wgpu::Buffer,
        g: &GBufferViews,
        staging: &OutputStaging,
    ) -> [wgpu::BindGroup; 2] {
        use wgpu::BindingResource::TextureView as T;
        [
            h.bind(
                ctx,
                &[
                    ("params", params.as_entire_binding()),
                    ("nd", T(&g.nd[0])),
                    ("src", self.input.as_entire_binding()),
                    ("dst", self.rows.as_entire_binding()),
                ],
            ),
            v.bind(
                ctx,
                &[
                    ("params", params.as_entire_binding()),
                    ("nd", T(&g.nd[0])),
                    ("src", self.rows.as_entire_binding()),
                    ("color", T(&g.color[0])),
                    ("albedo", T(&g.albedo)),
                    ("out_color", staging.color.as_entire_binding()),
                    ("out_indirect", staging.indirect.as_entire_binding()),
                ],
            ),
        ]
    }
}
