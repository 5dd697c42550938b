//! An [`ExternalShader`] compiled for a device and bound to a G-buffer: its passes in order,
//! its targets, its uniforms.

use super::{Bind, Dispatch, ExternalShader, Sampler, Target};
use crate::context::GpuContext;
use crate::error::GpuError;
use crate::gbuffer::{ALBEDO_FORMAT, COLOR_FORMAT, GBufferViews, ND_FORMAT};
use crate::output::{OUTPUT_FORMAT, Output};
use crate::pass::SsdoPass;
use crate::texture::check_dimensions;
use crate::timer::Timer;
use crate::util::{STORAGE_USAGE, level_view, texture_2d, uniform_buffer};
use ssdo_core::gbuffer::synthetic_frame;
use ssdo_core::{SsdoParams, SsdoSettings};
use std::cell::Cell;

/// The G-buffer inputs' formats, in [`super::manifest::INPUTS`] order.
const INPUT_FORMATS: [wgpu::TextureFormat; 3] = [ND_FORMAT, COLOR_FORMAT, ALBEDO_FORMAT];

/// An external method on a device: one pipeline per pass, bound to a G-buffer.
pub struct ExternalPass {
    name: String,
    shader: ExternalShader,
    params: wgpu::Buffer,
    settings: wgpu::Buffer,
    frame_index: Cell<u32>,
    compiled: Vec<Compiled>,
    linear: wgpu::Sampler,
    point: wgpu::Sampler,
    bound: Bound,
}

/// One pass's pipeline.
struct Compiled {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
}

/// What depends on the G-buffer: the targets, one bind group and grid per pass, the output.
struct Bound {
    /// Per target: the view of every level and one per level (the bind groups hold them too).
    _targets: Vec<(wgpu::TextureView, Vec<wgpu::TextureView>)>,
    passes: Vec<(wgpu::BindGroup, [u32; 3])>,
    output: Output,
}

/// The layout entry of binding `i`, holding `b`.
fn layout_entry(i: usize, b: Bind, targets: &[Target]) -> wgpu::BindGroupLayoutEntry {
    let texture = |format: wgpu::TextureFormat, filterable: bool| wgpu::BindingType::Texture {
        sample_type: match format {
            wgpu::TextureFormat::R32Uint => wgpu::TextureSampleType::Uint,
            _ => wgpu::TextureSampleType::Float { filterable },
        },
        view_dimension: wgpu::TextureViewDimension::D2,
        multisampled: false,
    };
    let storage = |format| wgpu::BindingType::StorageTexture {
        access: wgpu::StorageTextureAccess::WriteOnly,
        format,
        view_dimension: wgpu::TextureViewDimension::D2,
    };
    let uniform = wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Uniform,
        has_dynamic_offset: false,
        min_binding_size: None,
    };
    wgpu::BindGroupLayoutEntry {
        binding: i as u32,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: match b {
            Bind::Params | Bind::Settings => uniform,
            Bind::Input(k) => texture(INPUT_FORMATS[k], INPUT_FORMATS[k] != ND_FORMAT),
            Bind::ReadTarget(t) => {
                texture(targets[t].format.wgpu(), targets[t].format.filterable())
            }
            Bind::WriteTarget(t, _) => storage(targets[t].format.wgpu()),
            Bind::Output(_) => storage(OUTPUT_FORMAT),
            Bind::Sampler(Sampler::Linear) => {
                wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering)
            }
            Bind::Sampler(Sampler::Point) => {
                wgpu::BindingType::Sampler(wgpu::SamplerBindingType::NonFiltering)
            }
        },
        count: None,
    }
}

fn sampler(ctx: &GpuContext, filter: wgpu::FilterMode) -> wgpu::Sampler {
    ctx.device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("external clamp sampler"),
        address_mode_u: wgpu::AddressMode::ClampToEdge,
        address_mode_v: wgpu::AddressMode::ClampToEdge,
        address_mode_w: wgpu::AddressMode::ClampToEdge,
        mag_filter: filter,
        min_filter: filter,
        mipmap_filter: match filter {
            wgpu::FilterMode::Linear => wgpu::MipmapFilterMode::Linear,
            wgpu::FilterMode::Nearest => wgpu::MipmapFilterMode::Nearest,
        },
        ..Default::default()
    })
}

impl ExternalPass {
    /// Compiles every pass of `shader` for this device and binds them to `gbuffer`; the
    /// device's refusal (a workgroup beyond its limits, a feature it lacks, a target too
    /// small for its mips) is an error, not a panic. The uniforms hold a placeholder frame
    /// until [`SsdoPass::set_frame`] is called; the settings are `shader`'s values.
    pub fn new(
        ctx: &GpuContext,
        shader: &ExternalShader,
        gbuffer: &GBufferViews,
    ) -> Result<ExternalPass, GpuError> {
        check_views(ctx, gbuffer)?;
        let name = shader.name.clone();
        let placeholder = SsdoParams::new(
            &synthetic_frame(gbuffer.width, gbuffer.height),
            &SsdoSettings::default(),
        );
        let (params, settings, compiled, linear, point) =
            ctx.scoped(&format!("creating {name}"), || {
                let params = uniform_buffer(ctx, &format!("{name} params"), &placeholder);
                let bytes = shader.settings_bytes(0);
                let settings = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(&format!("{name} settings")),
                    size: bytes.len() as u64,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                ctx.queue.write_buffer(&settings, 0, &bytes);
                let compiled: Vec<Compiled> = shader
                    .passes
                    .iter()
                    .map(|p| {
                        let label = format!("{name} {}", p.name);
                        let entries: Vec<_> = p
                            .binds
                            .iter()
                            .enumerate()
                            .map(|(i, b)| layout_entry(i, *b, &shader.targets))
                            .collect();
                        let layout =
                            ctx.device
                                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                                    label: Some(&label),
                                    entries: &entries,
                                });
                        let pipeline_layout =
                            ctx.device
                                .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                                    label: Some(&label),
                                    bind_group_layouts: &[Some(&layout)],
                                    immediate_size: 0,
                                });
                        let module =
                            ctx.device
                                .create_shader_module(wgpu::ShaderModuleDescriptor {
                                    label: Some(&label),
                                    source: wgpu::ShaderSource::Wgsl(p.wgsl.as_str().into()),
                                });
                        let pipeline =
                            ctx.device
                                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                                    label: Some(&label),
                                    layout: Some(&pipeline_layout),
                                    module: &module,
                                    entry_point: Some(&p.entry),
                                    compilation_options: Default::default(),
                                    cache: None,
                                });
                        Compiled { layout, pipeline }
                    })
                    .collect();
                let linear = sampler(ctx, wgpu::FilterMode::Linear);
                let point = sampler(ctx, wgpu::FilterMode::Nearest);
                (params, settings, compiled, linear, point)
            })?;
        let mut pass = ExternalPass {
            name,
            shader: shader.clone(),
            params,
            settings,
            frame_index: Cell::new(0),
            compiled,
            linear,
            point,
            bound: Bound {
                _targets: Vec::new(),
                passes: Vec::new(),
                output: Output::new(ctx, 1, 1),
            },
        };
        pass.bound = pass.bind(ctx, gbuffer)?;
        Ok(pass)
    }

    /// The workgroups of pass `i` on a `width x height` frame.
    fn groups(&self, i: usize, width: u32, height: u32) -> [u32; 3] {
        let p = &self.shader.passes[i];
        let [wx, wy, _] = p.workgroup;
        let (w, h) = match &p.dispatch {
            Dispatch::Grid(g) => return *g,
            Dispatch::Frame => (width, height),
            Dispatch::Target(t, level) => {
                let (w, h) = self.shader.targets[*t].scale.of(width, height);
                (w.div_ceil(1 << level), h.div_ceil(1 << level))
            }
        };
        [w.div_ceil(wx), h.div_ceil(wy), 1]
    }

    /// The targets, the output and every pass's bind group for `g`, after checking each
    /// grid and each target fits the device and the frame.
    fn bind(&self, ctx: &GpuContext, g: &GBufferViews) -> Result<Bound, GpuError> {
        let max = ctx.device.limits().max_compute_workgroups_per_dimension;
        for (i, p) in self.shader.passes.iter().enumerate() {
            let groups = self.groups(i, g.width, g.height);
            if groups.iter().any(|&n| n > max) {
                return Err(GpuError::Size {
                    what: "external dispatch",
                    value: format!(
                        "pass `{}`: {}x{}x{} workgroups of {:?} for {}x{}",
                        p.name, groups[0], groups[1], groups[2], p.workgroup, g.width, g.height
                    ),
                    limit: format!(
                        "at most {max} per dimension (max_compute_workgroups_per_dimension)"
                    ),
                });
            }
        }
        for t in &self.shader.targets {
            let (w, h) = t.scale.of(g.width, g.height);
            let levels = 32 - w.max(h).leading_zeros();
            if t.mips > levels {
                return Err(GpuError::Size {
                    what: "external target mips",
                    value: format!(
                        "target `{}`: {} levels at {w}x{h} ({}x{} frame)",
                        t.name, t.mips, g.width, g.height
                    ),
                    limit: format!("at most {levels} levels at that size"),
                });
            }
        }
        let name = &self.name;
        ctx.scoped(
            &format!("binding {name} to a {}x{} G-buffer", g.width, g.height),
            || {
                let output = Output::new(ctx, g.width, g.height);
                let targets: Vec<(wgpu::TextureView, Vec<wgpu::TextureView>)> = self
                    .shader
                    .targets
                    .iter()
                    .map(|t| {
                        let (w, h) = t.scale.of(g.width, g.height);
                        let tex = texture_2d(
                            ctx,
                            &format!("{name} {}", t.name),
                            t.format.wgpu(),
                            [w, h, 1],
                            t.mips,
                            STORAGE_USAGE,
                        );
                        let levels = (0..t.mips).map(|k| level_view(&tex, k)).collect();
                        (tex.create_view(&Default::default()), levels)
                    })
                    .collect();
                let passes = self
                    .shader
                    .passes
                    .iter()
                    .enumerate()
                    .map(|(i, p)| {
                        use wgpu::BindingResource as R;
                        let entries: Vec<wgpu::BindGroupEntry<'_>> = p
                            .binds
                            .iter()
                            .enumerate()
                            .map(|(k, b)| wgpu::BindGroupEntry {
                                binding: k as u32,
                                resource: match *b {
                                    Bind::Params => self.params.as_entire_binding(),
                                    Bind::Settings => self.settings.as_entire_binding(),
                                    Bind::Input(0) => R::TextureView(&g.nd[0]),
                                    Bind::Input(1) => R::TextureView(&g.color[0]),
                                    Bind::Input(_) => R::TextureView(&g.albedo),
                                    Bind::ReadTarget(t) => R::TextureView(&targets[t].0),
                                    Bind::WriteTarget(t, m) => {
                                        R::TextureView(&targets[t].1[m as usize])
                                    }
                                    Bind::Output(0) => R::TextureView(&output.color_view),
                                    Bind::Output(_) => R::TextureView(&output.indirect_view),
                                    Bind::Sampler(Sampler::Linear) => R::Sampler(&self.linear),
                                    Bind::Sampler(Sampler::Point) => R::Sampler(&self.point),
                                },
                            })
                            .collect();
                        let bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                            label: Some(&format!("{name} {}", p.name)),
                            layout: &self.compiled[i].layout,
                            entries: &entries,
                        });
                        (bind, self.groups(i, g.width, g.height))
                    })
                    .collect();
                Bound {
                    _targets: targets,
                    passes,
                    output,
                }
            },
        )
    }
}

/// Refuses views without level 0 and sizes beyond the device's texture limit.
fn check_views(ctx: &GpuContext, g: &GBufferViews) -> Result<(), GpuError> {
    check_dimensions(&ctx.limits, g.width, g.height)?;
    if g.nd.is_empty() || g.color.is_empty() {
        return Err(GpuError::Size {
            what: "G-buffer levels",
            value: format!("{} nd, {} colour", g.nd.len(), g.color.len()),
            limit: "at least level 0 of each".into(),
        });
    }
    Ok(())
}

impl SsdoPass for ExternalPass {
    fn variant_name(&self) -> String {
        self.name.clone()
    }

    fn pass_names(&self) -> Vec<String> {
        self.shader.passes.iter().map(|p| p.name.clone()).collect()
    }

    /// Writes the frame's uniforms and the settings block with the next frame index (0 first).
    fn set_frame(&self, queue: &wgpu::Queue, params: &SsdoParams) {
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(params));
        let index = self.frame_index.get();
        queue.write_buffer(&self.settings, 0, &self.shader.settings_bytes(index));
        self.frame_index.set(index.wrapping_add(1));
    }

    fn encode_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        index: u32,
        timer: Option<(&Timer, u32)>,
    ) {
        let i = index as usize;
        let (Some((bind, groups)), Some(c)) = (self.bound.passes.get(i), self.compiled.get(i))
        else {
            return;
        };
        let label = format!("{} {}", self.name, self.shader.passes[i].name);
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(&label),
            timestamp_writes: timer.map(|(t, pair)| t.writes(pair)),
        });
        pass.set_pipeline(&c.pipeline);
        pass.set_bind_group(0, bind, &[]);
        pass.dispatch_workgroups(groups[0], groups[1], groups[2]);
    }

    fn output(&self) -> &Output {
        &self.bound.output
    }

    /// Keeps the pipelines and the uniforms; call `set_frame` with the new size's frame.
    fn resize(&mut self, ctx: &GpuContext, gbuffer: &GBufferViews) -> Result<(), GpuError> {
        check_views(ctx, gbuffer)?;
        self.bound = self.bind(ctx, gbuffer)?;
        Ok(())
    }
}
