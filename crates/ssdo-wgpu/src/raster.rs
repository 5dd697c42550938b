//! The G-buffer raster pass: draws a scene's triangles into the G-buffer (normal + linear
//! depth, albedo, direct-lit colour), then builds the mips the methods read.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::gbuffer::{ALBEDO_FORMAT, COLOR_FORMAT, DEPTH_FORMAT, GBuffer, ND_FORMAT};
use crate::util::{bind_by_name, bind_group_layout, uniform_buffer};
use ssdo_codegen::render_gbuffer;
use ssdo_core::uniforms::RasterParams;
use ssdo_core::{MeshData, SceneFrame};
use wgpu::util::DeviceExt;

/// Bytes of one vertex: position, normal, albedo (3 x f32 each).
const VERTEX_BYTES: u64 = 36;

/// A scene's geometry on the GPU and the pipeline that rasterises it.
pub struct SceneRaster {
    pipeline: wgpu::RenderPipeline,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    params: wgpu::Buffer,
    bind: wgpu::BindGroup,
    sky: [f32; 3],
}

impl SceneRaster {
    /// Uploads merged triangles (with per-vertex albedo) and compiles the raster pipeline;
    /// `sky` is the colour the pass clears to (`SceneFrame::sky`).
    pub fn new(ctx: &GpuContext, mesh: &MeshData, sky: [f32; 3]) -> Result<Self, GpuError> {
        let module = render_gbuffer()?;
        let interleaved: Vec<f32> = (0..mesh.vertex_count())
            .flat_map(|i| {
                let (p, n, a) = (mesh.positions[i], mesh.normals[i], mesh.albedo[i]);
                [p[0], p[1], p[2], n[0], n[1], n[2], a[0], a[1], a[2]]
            })
            .collect();
        let bytes = interleaved.len() as u64 * 4;
        if bytes > ctx.limits.max_buffer_size {
            return Err(GpuError::Size {
                what: "vertex buffer",
                value: format!("{bytes} bytes"),
                limit: format!(
                    "at most {} bytes (max_buffer_size)",
                    ctx.limits.max_buffer_size
                ),
            });
        }
        ctx.scoped("creating the G-buffer raster pass", || {
            let shader = ctx
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("ssdo gbuffer raster"),
                    source: wgpu::ShaderSource::Wgsl(module.wgsl.as_str().into()),
                });
            let attributes =
                wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3];
            let target = |format| {
                Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })
            };
            let stages = wgpu::ShaderStages::VERTEX_FRAGMENT;
            let bind_layout =
                bind_group_layout(ctx, "ssdo gbuffer raster", &module.bindings, stages);
            let layout = ctx
                .device
                .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some("ssdo gbuffer raster"),
                    bind_group_layouts: &[Some(&bind_layout)],
                    immediate_size: 0,
                });
            let pipeline = ctx
                .device
                .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some("ssdo gbuffer raster"),
                    layout: Some(&layout),
                    vertex: wgpu::VertexState {
                        module: &shader,
                        entry_point: Some("vs_main"),
                        compilation_options: Default::default(),
                        buffers: &[Some(wgpu::VertexBufferLayout {
                            array_stride: VERTEX_BYTES,
                            step_mode: wgpu::VertexStepMode::Vertex,
                            attributes: &attributes,
                        })],
                    },
                    primitive: wgpu::PrimitiveState {
                        cull_mode: None,
                        ..Default::default()
                    },
                    depth_stencil: Some(wgpu::DepthStencilState {
                        format: DEPTH_FORMAT,
                        depth_write_enabled: Some(true),
                        depth_compare: Some(wgpu::CompareFunction::Less),
                        stencil: Default::default(),
                        bias: Default::default(),
                    }),
                    multisample: Default::default(),
                    fragment: Some(wgpu::FragmentState {
                        module: &shader,
                        entry_point: Some("fs_main"),
                        compilation_options: Default::default(),
                        targets: &[
                            target(ND_FORMAT),
                            target(ALBEDO_FORMAT),
                            target(COLOR_FORMAT),
                        ],
                    }),
                    multiview_mask: None,
                    cache: None,
                });
            let vertices = ctx
                .device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("ssdo scene vertices"),
                    contents: bytemuck::cast_slice(&interleaved),
                    usage: wgpu::BufferUsages::VERTEX,
                });
            let indices = ctx
                .device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("ssdo scene indices"),
                    contents: bytemuck::cast_slice(&mesh.indices),
                    usage: wgpu::BufferUsages::INDEX,
                });
            let params = uniform_buffer(ctx, "ssdo raster params", &RasterParams::default());
            let bind = bind_by_name(
                ctx,
                "ssdo raster",
                &bind_layout,
                &module.bindings,
                &[("frame", params.as_entire_binding())],
            );
            SceneRaster {
                pipeline,
                vertices,
                indices,
                index_count: mesh.indices.len() as u32,
                params,
                bind,
                sky,
            }
        })
    }

    /// Writes the frame's camera and lights.
    pub fn set_frame(&self, queue: &wgpu::Queue, frame: &SceneFrame) {
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&frame.raster));
    }

    /// Records the raster pass into level 0 of the G-buffer, then its mip pass.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, gbuffer: &GBuffer) {
        let view = |t: &wgpu::Texture| {
            t.create_view(&wgpu::TextureViewDescriptor {
                base_mip_level: 0,
                mip_level_count: Some(1),
                ..Default::default()
            })
        };
        let (nd, albedo, color, depth) = (
            view(&gbuffer.nd),
            view(&gbuffer.albedo),
            view(&gbuffer.color),
            view(&gbuffer.depth),
        );
        let [r, g, b] = self.sky.map(|v| v as f64);
        let attachment = |v, clear| {
            Some(wgpu::RenderPassColorAttachment {
                view: v,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear),
                    store: wgpu::StoreOp::Store,
                },
            })
        };
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("ssdo gbuffer raster"),
                color_attachments: &[
                    attachment(&nd, wgpu::Color::TRANSPARENT),
                    attachment(&albedo, wgpu::Color::BLACK),
                    // Alpha 0 for sky, 1 for geometry: the mips' alpha is then the share of
                    // their pixels that hold geometry (SSDO-C skips partial texels).
                    attachment(&color, wgpu::Color { r, g, b, a: 0.0 }),
                ],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind, &[]);
            pass.set_vertex_buffer(0, self.vertices.slice(..));
            pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..self.index_count, 0, 0..1);
        }
        gbuffer.encode_mips(encoder, None);
    }
}

/// Rasterises triangles under one frame's camera and lights into a new G-buffer of the
/// frame's size, with its mips, and waits (`ssdo_scenes::Scene::{mesh_data, frame}` build both
/// for a scene).
pub fn rasterise(
    ctx: &GpuContext,
    mesh: &MeshData,
    frame: &SceneFrame,
) -> Result<GBuffer, GpuError> {
    let gbuffer = GBuffer::new(ctx, frame.info.width, frame.info.height)?;
    let raster = SceneRaster::new(ctx, mesh, frame.sky())?;
    raster.set_frame(&ctx.queue, frame);
    ctx.scoped("rasterising the G-buffer", || {
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        raster.encode(&mut encoder, &gbuffer);
        ctx.queue.submit([encoder.finish()]);
    })?;
    ctx.wait()?;
    Ok(gbuffer)
}
