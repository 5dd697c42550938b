//! Small wgpu helpers every pass uses: pipelines from generated modules with bind groups by
//! binding name, uniform buffers, storage textures.

use crate::context::{GpuContext, ShaderPath};
use ssdo_codegen::{Bindings, Module, Resource, Sample, SpirvTarget, StorageFormat};

/// The wgpu bind group layout entries of a module's declared bindings, visible to `stages`.
pub fn layout_entries(
    bindings: &Bindings,
    stages: wgpu::ShaderStages,
) -> Vec<wgpu::BindGroupLayoutEntry> {
    let dimension = |array: bool| {
        if array {
            wgpu::TextureViewDimension::D2Array
        } else {
            wgpu::TextureViewDimension::D2
        }
    };
    bindings
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupLayoutEntry {
            binding: i as u32,
            visibility: stages,
            ty: match &b.resource {
                Resource::Uniform(_) => wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                Resource::Storage { write, .. } => wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only: !write },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                Resource::Texture { sample, array } => wgpu::BindingType::Texture {
                    sample_type: match sample {
                        Sample::Float => wgpu::TextureSampleType::Float { filterable: false },
                        Sample::Uint => wgpu::TextureSampleType::Uint,
                    },
                    view_dimension: dimension(*array),
                    multisampled: false,
                },
                Resource::StorageTexture { format, array } => wgpu::BindingType::StorageTexture {
                    access: wgpu::StorageTextureAccess::WriteOnly,
                    format: match format {
                        StorageFormat::Rgba32Float => wgpu::TextureFormat::Rgba32Float,
                        StorageFormat::Rgba16Float => wgpu::TextureFormat::Rgba16Float,
                        StorageFormat::Rgba32Uint => wgpu::TextureFormat::Rgba32Uint,
                    },
                    view_dimension: dimension(*array),
                },
            },
            count: None,
        })
        .collect()
}

/// A bind group layout of `bindings`, visible to `stages`.
pub fn bind_group_layout(
    ctx: &GpuContext,
    label: &str,
    bindings: &Bindings,
    stages: wgpu::ShaderStages,
) -> wgpu::BindGroupLayout {
    ctx.device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries: &layout_entries(bindings, stages),
        })
}

/// A bind group of `layout` whose entries are `resources`, each placed at the binding that
/// `bindings` declares under its name. A name `bindings` does not declare is a bug of the
/// caller (a debug assertion); a declared binding left out fails as a wgpu validation error
/// inside the caller's error scope.
pub fn bind_by_name(
    ctx: &GpuContext,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    bindings: &Bindings,
    resources: &[(&str, wgpu::BindingResource<'_>)],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry<'_>> = resources
        .iter()
        .filter_map(|(name, r)| {
            let binding = bindings.index(name);
            debug_assert!(binding.is_some(), "{label}: no binding named `{name}`");
            binding.map(|binding| wgpu::BindGroupEntry {
                binding,
                resource: r.clone(),
            })
        })
        .collect();
    debug_assert_eq!(
        entries.len(),
        bindings.len(),
        "{label}: {} resources for {} bindings",
        entries.len(),
        bindings.len()
    );
    ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

/// A compute pipeline built from a generated module, with the bind group layout of the
/// bindings the module declares: resources are bound by their WGSL names.
pub struct Pipeline {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    bindings: Bindings,
    label: String,
    spirv: Option<Vec<u32>>,
}

/// The shader module of a generated module on `ctx`'s [`ShaderPath`]: the validated SPIR-V
/// (`ssdo_codegen::check::spirv_for` at the module's baseline target, what `cargo xtask
/// validate` runs spirv-val on) passed through, or the WGSL. Returns the SPIR-V it passed.
pub fn shader_module(
    ctx: &GpuContext,
    label: &str,
    module: &Module,
) -> (wgpu::ShaderModule, Option<Vec<u32>>) {
    let spirv = match ctx.shaders {
        ShaderPath::ValidatedSpirv => {
            let target = SpirvTarget::baseline(module.subgroups);
            // A module naga cannot write (never one of the validated space) goes the WGSL way,
            // where wgpu reports what is wrong with it.
            ssdo_codegen::check::spirv_for(module, target).ok()
        }
        ShaderPath::Wgsl => None,
    };
    let shader = match &spirv {
        // SAFETY: the words are naga's SPIR-V of a module naga validated, for a target the
        // device runs (Vulkan 1.0, or 1.1 with subgroups), and spirv-val accepts them (`cargo
        // xtask validate`); the pipeline layout is the module's own declared bindings.
        Some(words) => unsafe {
            ctx.device
                .create_shader_module_passthrough(wgpu::ShaderModuleDescriptorPassthrough {
                    label: Some(label),
                    entry_points: vec![wgpu::PassthroughShaderEntryPoint {
                        name: module.entry.into(),
                        workgroup_size: (0, 0, 0),
                    }]
                    .into(),
                    spirv: Some(words.as_slice().into()),
                    ..Default::default()
                })
        },
        None => ctx
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(module.wgsl.as_str().into()),
            }),
    };
    (shader, spirv)
}

impl Pipeline {
    /// Compiles `module` (entry `main`) with an explicit layout of its bindings.
    pub fn new(ctx: &GpuContext, label: &str, module: &Module) -> Self {
        let layout = bind_group_layout(ctx, label, &module.bindings, wgpu::ShaderStages::COMPUTE);
        let pipeline_layout = ctx
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
        let (shader, spirv) = shader_module(ctx, label, module);
        let pipeline = ctx
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout: Some(&pipeline_layout),
                module: &shader,
                entry_point: Some(module.entry),
                compilation_options: Default::default(),
                cache: None,
            });
        Pipeline {
            pipeline,
            layout,
            bindings: module.bindings.clone(),
            label: label.into(),
            spirv,
        }
    }

    /// The SPIR-V handed to the device, where it was passed through ([`ShaderPath`]).
    pub fn spirv(&self) -> Option<&[u32]> {
        self.spirv.as_deref()
    }

    /// The wgpu pipeline.
    pub fn raw(&self) -> &wgpu::ComputePipeline {
        &self.pipeline
    }

    /// A bind group of `resources` by binding name (see [`bind_by_name`]).
    pub fn bind(
        &self,
        ctx: &GpuContext,
        resources: &[(&str, wgpu::BindingResource<'_>)],
    ) -> wgpu::BindGroup {
        bind_by_name(ctx, &self.label, &self.layout, &self.bindings, resources)
    }
}

/// A uniform buffer holding `value`, writable later with `queue.write_buffer`.
pub fn uniform_buffer<T: bytemuck::Pod>(ctx: &GpuContext, label: &str, value: &T) -> wgpu::Buffer {
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size_of::<T>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    ctx.queue
        .write_buffer(&buffer, 0, bytemuck::bytes_of(value));
    buffer
}

/// The usages of a texture that shaders write as storage, read as textures, and that copies
/// read and write.
pub const STORAGE_USAGE: wgpu::TextureUsages = wgpu::TextureUsages::STORAGE_BINDING
    .union(wgpu::TextureUsages::TEXTURE_BINDING)
    .union(wgpu::TextureUsages::COPY_SRC)
    .union(wgpu::TextureUsages::COPY_DST);

/// A 2D (array) texture of `layers` layers and `mips` levels: every texture the toolkit makes.
pub fn texture_2d(
    ctx: &GpuContext,
    label: &str,
    format: wgpu::TextureFormat,
    [width, height, layers]: [u32; 3],
    mips: u32,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: layers,
        },
        mip_level_count: mips,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// A 2D texture with `mips` levels that shaders write as storage and read as textures.
pub fn storage_texture(
    ctx: &GpuContext,
    label: &str,
    format: wgpu::TextureFormat,
    width: u32,
    height: u32,
    mips: u32,
) -> wgpu::Texture {
    texture_2d(ctx, label, format, [width, height, 1], mips, STORAGE_USAGE)
}

/// A view of one mip level of a 2D texture.
pub fn level_view(texture: &wgpu::Texture, level: u32) -> wgpu::TextureView {
    texture.create_view(&wgpu::TextureViewDescriptor {
        base_mip_level: level,
        mip_level_count: Some(1),
        ..Default::default()
    })
}

/// Records one compute pass of one dispatch, timed as the given timer pair.
pub fn dispatch(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    pipeline: &wgpu::ComputePipeline,
    bind: &wgpu::BindGroup,
    groups: [u32; 2],
    timer: Option<(&crate::Timer, u32)>,
) {
    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some(label),
        timestamp_writes: timer.map(|(t, pair)| t.writes(pair)),
    });
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind, &[]);
    pass.dispatch_workgroups(groups[0], groups[1], 1);
}
