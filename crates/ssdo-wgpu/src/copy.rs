//! `CopyPass`: reads every input texel once and writes it once: the bandwidth floor a SAT is
//! measured against.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::sat::{Table, array_view, params, params_buffer, storage_array};
use crate::timer::Timer;
use ssdo_codegen::render_copy;
use ssdo_core::{InputSet, Storage};

/// The copy kernel bound to its inputs and an output buffer the size of a SAT table.
pub struct CopyPass {
    width: u32,
    height: u32,
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    _output: Table,
}

impl CopyPass {
    /// Compiles the copy kernel for `inputs.len()` textures of `width x height`.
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
            let params = params_buffer(ctx, &params(width, height));
            let layers = inputs.len() as u32;
            let (output, dst) = match storage {
                Storage::Buffer => {
                    let b = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("ssdo copy output"),
                        size: width as u64 * height as u64 * 16 * layers as u64,
                        usage: wgpu::BufferUsages::STORAGE,
                        mapped_at_creation: false,
                    });
                    (Table::Buffer(b), None)
                }
                Storage::Texture => {
                    let t = storage_array(
                        ctx,
                        "ssdo copy output",
                        wgpu::TextureFormat::Rgba32Float,
                        width,
                        height,
                        layers,
                    );
                    let v = array_view(&t);
                    let mid = storage_array(
                        ctx,
                        "ssdo copy unused",
                        wgpu::TextureFormat::Rgba32Float,
                        1,
                        1,
                        1,
                    );
                    (Table::Texture { table: t, mid }, Some(v))
                }
            };
            let dst_resource = match (&output, &dst) {
                (Table::Buffer(b), _) => b.as_entire_binding(),
                (_, Some(v)) => wgpu::BindingResource::TextureView(v),
                _ => unreachable!("texture outputs have a view"),
            };
            let shader = ctx
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("ssdo copy"),
                    source: wgpu::ShaderSource::Wgsl(module.wgsl.as_str().into()),
                });
            let pipeline = ctx
                .device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("ssdo copy"),
                    layout: None,
                    module: &shader,
                    entry_point: Some("main"),
                    compilation_options: Default::default(),
                    cache: None,
                });
            let mut entries = vec![
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: params.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: dst_resource,
                },
            ];
            for (i, view) in inputs.iter().enumerate() {
                entries.push(wgpu::BindGroupEntry {
                    binding: 2 + i as u32,
                    resource: wgpu::BindingResource::TextureView(view),
                });
            }
            let bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &pipeline.get_bind_group_layout(0),
                entries: &entries,
            });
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
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind, &[]);
        pass.dispatch_workgroups(self.width.div_ceil(64), self.height, 1);
    }
}
