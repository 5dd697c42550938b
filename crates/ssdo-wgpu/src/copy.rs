//! `CopyPass`: reads every input texel once and writes it once: the bandwidth floor a SAT is
//! measured against.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::sat::{Sources, array_view, bind_group, params, params_buffer, storage_array};
use crate::timer::Timer;
use crate::util::Pipeline;
use ssdo_codegen::render_copy;
use ssdo_core::{InputSet, Storage};

/// The copy kernel's output, kept alive with the pass.
enum Output {
    Buffer(wgpu::Buffer),
    Texture(wgpu::TextureView),
}

/// The copy kernel bound to its inputs and an output of the same kind and size as a SAT table.
pub struct CopyPass {
    width: u32,
    height: u32,
    pipeline: Pipeline,
    bind: wgpu::BindGroup,
    _output: Output,
}

impl CopyPass {
    /// Compiles the copy kernel for `inputs.len()` (1 or 2) textures of `width x height`,
    /// writing to a buffer or an array texture as `storage` says.
    pub fn new(
        ctx: &GpuContext,
        inputs: &[&wgpu::TextureView],
        storage: Storage,
        width: u32,
        height: u32,
    ) -> Result<Self, GpuError> {
        let set = if inputs.len() == 2 {
            InputSet::Two
        } else {
            InputSet::One
        };
        let module = render_copy(set, storage)?;
        ctx.scoped("creating the copy kernel", || {
            let params = params_buffer(ctx, &params(ssdo_core::Precision::F32, width, height));
            let layers = inputs.len() as u32;
            let output = match storage {
                Storage::Buffer => {
                    Output::Buffer(ctx.device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("ssdo copy output"),
                        size: width as u64 * height as u64 * 16 * layers as u64,
                        usage: wgpu::BufferUsages::STORAGE,
                        mapped_at_creation: false,
                    }))
                }
                Storage::Texture => {
                    let format = wgpu::TextureFormat::Rgba32Float;
                    let t = storage_array(ctx, "ssdo copy output", format, width, height, layers);
                    Output::Texture(array_view(&t))
                }
            };
            let dst = match &output {
                Output::Buffer(b) => b.as_entire_binding(),
                Output::Texture(v) => wgpu::BindingResource::TextureView(v),
            };
            let pipeline = Pipeline::new(ctx, "ssdo copy", &module);
            let texture = storage == Storage::Texture;
            let bind = bind_group(
                ctx,
                &pipeline,
                &params,
                dst,
                texture,
                Sources::Inputs(inputs),
            );
            CopyPass {
                width,
                height,
                pipeline,
                bind,
                _output: output,
            }
        })
    }

    /// Encodes the copy, timed as pass `pair` when a timer is given.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, timer: Option<(&Timer, u32)>) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("ssdo copy"),
            timestamp_writes: timer.map(|(t, pair)| t.writes(pair)),
        });
        pass.set_pipeline(self.pipeline.raw());
        pass.set_bind_group(0, &self.bind, &[]);
        pass.dispatch_workgroups(self.width.div_ceil(64), self.height, 1);
    }
}
