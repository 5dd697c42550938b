//! `SatPass`: builds the summed-area table(s) of one or two textures with one SAT variant.
//! An engine creates it from its device and texture views and encodes it into its own
//! command encoder; the CLI and benchmarks use exactly this type.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::timer::Timer;
use ssdo_codegen::render;
use ssdo_core::sat::{DEFAULT_OFFSET, ELEMENT_BYTES, FIXED_SCALE, SERIAL_COLUMN_GROUP};
use ssdo_core::uniforms::SatParams;
use ssdo_core::{ColumnPass, DeviceLimits, SatVariant, ScanAlgorithm, Variant};

/// A compiled SAT variant bound to its inputs and output table.
pub struct SatPass {
    variant: SatVariant,
    width: u32,
    height: u32,
    table: wgpu::Buffer,
    rows: (wgpu::ComputePipeline, wgpu::BindGroup),
    columns: (wgpu::ComputePipeline, wgpu::BindGroup),
}

/// Bytes of the table for a variant at a size (all planes).
pub fn table_bytes(v: &SatVariant, width: u32, height: u32) -> u64 {
    width as u64 * height as u64 * ELEMENT_BYTES as u64 * v.inputs.count() as u64
}

/// Workgroups of the row and column dispatches.
pub fn dispatch(v: &SatVariant, width: u32, height: u32) -> [u32; 2] {
    let rows = match v.scan {
        ScanAlgorithm::Serial => height.div_ceil(v.workgroup_size()),
        _ => height,
    };
    let columns = match v.columns {
        ColumnPass::Tree => width,
        ColumnPass::Serial => width.div_ceil(SERIAL_COLUMN_GROUP),
    };
    [rows, columns]
}

/// Checks sizes against the device before anything is created.
pub fn check_size(v: &SatVariant, limits: &DeviceLimits, width: u32, height: u32) -> Result<(), GpuError> {
    let max = limits.max_texture_dimension_2d;
    for (what, n) in [("width", width), ("height", height)] {
        if n == 0 || n > max {
            return Err(GpuError::Size {
                what,
                value: n.to_string(),
                limit: format!("1..={max} (max_texture_dimension_2d of {})", limits.source),
            });
        }
    }
    let bytes = table_bytes(v, width, height);
    let max_bytes = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
    if bytes > max_bytes {
        return Err(GpuError::Size {
            what: "table size",
            value: format!("{width}x{height}x{} planes x 16 B = {bytes} bytes", v.inputs.count()),
            limit: format!("at most {max_bytes} bytes (max_storage_buffer_binding_size of {})", limits.source),
        });
    }
    let groups = dispatch(v, width, height);
    if let Some(&g) = groups.iter().find(|&&g| g > limits.max_workgroups_per_dimension) {
        return Err(GpuError::Size {
            what: "workgroups per dispatch",
            value: g.to_string(),
            limit: format!("at most {} (max_compute_workgroups_per_dimension)", limits.max_workgroups_per_dimension),
        });
    }
    Ok(())
}

fn pipeline(ctx: &GpuContext, label: &str, wgsl: &str) -> wgpu::ComputePipeline {
    let module = ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(wgsl.into()),
    });
    ctx.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// The uniform block for a size, with the default offset and fixed-point scale.
pub fn params(width: u32, height: u32) -> SatParams {
    SatParams {
        width,
        height,
        plane: width * height,
        offset: [DEFAULT_OFFSET; 4],
        fixed_scale: FIXED_SCALE,
        ..Default::default()
    }
}

/// A uniform buffer holding `p`.
pub fn params_buffer(ctx: &GpuContext, p: &SatParams) -> wgpu::Buffer {
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("ssdo sat params"),
        size: size_of::<SatParams>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    ctx.queue.write_buffer(&buffer, 0, bytemuck::bytes_of(p));
    buffer
}

impl SatPass {
    /// Compiles `variant` for this device and binds it to `inputs` (one view per input, each
    /// `width x height`, any float format) and a new table buffer. Refuses variants and sizes
    /// the device cannot run, before any shader reaches the driver.
    pub fn new(
        ctx: &GpuContext,
        variant: SatVariant,
        inputs: &[&wgpu::TextureView],
        width: u32,
        height: u32,
    ) -> Result<Self, GpuError> {
        variant.check(&ctx.limits).map_err(|refusal| GpuError::Refused {
            variant: variant.name(),
            adapter: ctx.name().into(),
            refusal,
        })?;
        check_size(&variant, &ctx.limits, width, height)?;
        if inputs.len() != variant.inputs.count() as usize {
            return Err(GpuError::Size {
                what: "input textures",
                value: inputs.len().to_string(),
                limit: format!("exactly {} for {}", variant.inputs.count(), variant.name()),
            });
        }
        let modules = render(&Variant::Sat(variant))?;
        let name = variant.name();
        ctx.scoped(&format!("creating {name}"), || {
            let params = params_buffer(ctx, &params(width, height));
            let table = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("ssdo sat table"),
                size: table_bytes(&variant, width, height),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let bind = |p: &wgpu::ComputePipeline, with_inputs: bool| {
                let mut entries = vec![
                    wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: table.as_entire_binding() },
                ];
                if with_inputs {
                    for (i, view) in inputs.iter().enumerate() {
                        entries.push(wgpu::BindGroupEntry {
                            binding: 2 + i as u32,
                            resource: wgpu::BindingResource::TextureView(view),
                        });
                    }
                }
                ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: None,
                    layout: &p.get_bind_group_layout(0),
                    entries: &entries,
                })
            };
            let rows_p = pipeline(ctx, &format!("{name} rows"), &modules[0].wgsl);
            let cols_p = pipeline(ctx, &format!("{name} columns"), &modules[1].wgsl);
            let rows = (rows_p.clone(), bind(&rows_p, true));
            let columns = (cols_p.clone(), bind(&cols_p, false));
            SatPass { variant, width, height, table, rows, columns }
        })
    }

    /// The variant.
    pub fn variant(&self) -> SatVariant {
        self.variant
    }

    /// The table: `inputs` planes of `width * height` vec4 (f32, or u32 in the fixed-point
    /// mode), row-major, each entry the inclusive sum from the origin.
    pub fn table(&self) -> &wgpu::Buffer {
        &self.table
    }

    /// Compute dispatches per build.
    pub fn dispatches(&self) -> u32 {
        2
    }

    /// Encodes the row and column passes; with a timer, pass `first` times the rows and
    /// `first + 1` the columns.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, timer: Option<(&Timer, u32)>) {
        let [row_groups, column_groups] = dispatch(&self.variant, self.width, self.height);
        let passes = [("ssdo sat rows", &self.rows, row_groups), ("ssdo sat columns", &self.columns, column_groups)];
        for (i, (label, (pipeline, bind), groups)) in passes.into_iter().enumerate() {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(label),
                timestamp_writes: timer.map(|(t, first)| t.writes(first + i as u32)),
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, bind, &[]);
            pass.dispatch_workgroups(groups, 1, 1);
        }
    }
}
