//! `SatPass`: builds the summed-area table(s) of one or two textures with one SAT variant.
//! An engine creates it from its device and texture views and encodes it into its own
//! command encoder; the CLI and benchmarks use exactly this type.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::timer::Timer;
use crate::util::Pipeline;
use ssdo_codegen::render;
pub use ssdo_core::sat::Encoding;
use ssdo_core::sat::{ELEMENT_BYTES, FIXED_SCALE, SERIAL_COLUMN_GROUP};
use ssdo_core::uniforms::SatParams;
use ssdo_core::{
    ColumnPass, DeviceLimits, Precision, Region, SatLines, SatVariant, ScanAlgorithm, Storage,
    Variant,
};
use std::cell::Cell;

/// A compiled SAT variant bound to its inputs and output table.
pub struct SatPass {
    variant: SatVariant,
    width: u32,
    height: u32,
    /// The window of the inputs the next build covers (the whole input unless set).
    window: Cell<Region>,
    table: Table,
    rows: (Pipeline, wgpu::BindGroup),
    columns: (Pipeline, wgpu::BindGroup),
    params: wgpu::Buffer,
}

/// Where a pass's table lives (the variant's `storage` knob).
pub enum Table {
    /// One row-major plane per input, `vec4<f32>` or `vec4<u32>` per texel.
    Buffer(wgpu::Buffer),
    /// A 2D array texture, one layer per input; `mid` holds the row pass's output.
    Texture {
        /// The finished table.
        table: wgpu::Texture,
        /// Row sums, read by the column pass.
        mid: wgpu::Texture,
    },
}

/// Bytes of the table for a variant at a size (all layers).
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
pub fn check_size(
    v: &SatVariant,
    limits: &DeviceLimits,
    width: u32,
    height: u32,
) -> Result<(), GpuError> {
    crate::texture::check_dimensions(limits, width, height)?;
    if let Some(max) = v.max_line() {
        let longest = match v.columns {
            ColumnPass::Tree => width.max(height),
            ColumnPass::Serial => width,
        };
        if longest > max {
            return Err(GpuError::Size {
                what: "line length",
                value: format!("{longest} texels ({width}x{height})"),
                limit: format!(
                    "at most the tile's {max} for {} (a single-tile variant scans each line in one tile)",
                    v.name()
                ),
            });
        }
    }
    let bytes = table_bytes(v, width, height);
    if v.storage == Storage::Buffer && bytes > limits.max_storage_buffer_binding_size {
        return Err(GpuError::Size {
            what: "table size",
            value: format!(
                "{width}x{height}x{} planes x 16 B = {bytes} bytes",
                v.inputs.count()
            ),
            limit: format!(
                "at most {} bytes in one storage buffer binding (max_storage_buffer_binding_size of {}); use a `-tex` variant",
                limits.max_storage_buffer_binding_size, limits.source
            ),
        });
    }
    if bytes > limits.max_buffer_size {
        return Err(GpuError::Size {
            what: "table size",
            value: format!(
                "{width}x{height}x{} layers x 16 B = {bytes} bytes",
                v.inputs.count()
            ),
            limit: format!(
                "at most {} bytes, the largest readable buffer (max_buffer_size of {})",
                limits.max_buffer_size, limits.source
            ),
        });
    }
    let groups = dispatch(v, width, height);
    if let Some(&g) = groups
        .iter()
        .find(|&&g| g > limits.max_workgroups_per_dimension)
    {
        return Err(GpuError::Size {
            what: "workgroups per dispatch",
            value: g.to_string(),
            limit: format!(
                "at most {} (max_compute_workgroups_per_dimension)",
                limits.max_workgroups_per_dimension
            ),
        });
    }
    Ok(())
}

/// What a SAT-family pass reads.
pub(crate) enum Sources<'a> {
    /// The input textures (`src0`, `src1`): a row pass and the copy kernel.
    Inputs(&'a [&'a wgpu::TextureView]),
    /// The row pass's output (`mid`): a texture table's column pass.
    Mid(&'a wgpu::TextureView),
    /// Nothing besides its output, which it scans in place: a buffer table's column pass.
    InPlace,
}

/// The bind group every SAT-family shader uses, by binding name: `params`, the output (`dst`
/// for a texture, `table` for a buffer) and its [`Sources`].
pub(crate) fn bind_group(
    ctx: &GpuContext,
    pipeline: &Pipeline,
    params: &wgpu::Buffer,
    dst: wgpu::BindingResource<'_>,
    texture_output: bool,
    sources: Sources<'_>,
) -> wgpu::BindGroup {
    use wgpu::BindingResource::TextureView as Tex;
    let mut resources = vec![
        ("params", params.as_entire_binding()),
        (if texture_output { "dst" } else { "table" }, dst),
    ];
    match sources {
        Sources::Inputs(views) => resources.extend(
            ["src0", "src1"]
                .into_iter()
                .zip(views.iter().map(|v| Tex(v))),
        ),
        Sources::Mid(view) => resources.push(("mid", Tex(view))),
        Sources::InPlace => {}
    }
    pipeline.bind(ctx, &resources)
}

/// The uniform block for a size in a precision mode, with the default encoding: f32-offset
/// subtracts `DEFAULT_OFFSET`, u32 quantises inputs in [0, 1] as they are.
pub fn params(precision: Precision, width: u32, height: u32) -> SatParams {
    with_encoding(
        SatParams {
            width,
            height,
            fixed_scale: FIXED_SCALE,
            ..Default::default()
        },
        [Encoding::default_for(precision); 2],
    )
}

/// `p` with the encodings of inputs 0 and 1.
fn with_encoding(mut p: SatParams, e: [Encoding; 2]) -> SatParams {
    p.offset0 = e[0].offset;
    p.offset1 = e[1].offset;
    p.scale0 = e[0].scale;
    p.scale1 = e[1].scale;
    p
}

/// The table's texel format for a precision mode.
pub fn table_format(p: Precision) -> wgpu::TextureFormat {
    match p {
        Precision::FixedU32 => wgpu::TextureFormat::Rgba32Uint,
        _ => wgpu::TextureFormat::Rgba32Float,
    }
}

/// A `width x height` 2D array texture with `layers` layers that shaders write as storage.
pub fn storage_array(
    ctx: &GpuContext,
    label: &str,
    format: wgpu::TextureFormat,
    width: u32,
    height: u32,
    layers: u32,
) -> wgpu::Texture {
    crate::util::texture_2d(
        ctx,
        label,
        format,
        [width, height, layers],
        1,
        crate::util::STORAGE_USAGE,
    )
}

/// A view of every layer of an array texture.
pub fn array_view(t: &wgpu::Texture) -> wgpu::TextureView {
    t.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        ..Default::default()
    })
}

/// A uniform buffer holding `p`.
pub fn params_buffer(ctx: &GpuContext, p: &SatParams) -> wgpu::Buffer {
    crate::util::uniform_buffer(ctx, "ssdo sat params", p)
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
        variant
            .check(&ctx.limits)
            .map_err(|refusal| ctx.refused(variant, refusal))?;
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
            let params = params_buffer(ctx, &params(variant.precision, width, height));
            let format = table_format(variant.precision);
            let layers = variant.inputs.count();
            let table = match variant.storage {
                Storage::Buffer => {
                    Table::Buffer(ctx.device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("ssdo sat table"),
                        size: table_bytes(&variant, width, height),
                        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                        mapped_at_creation: false,
                    }))
                }
                Storage::Texture => Table::Texture {
                    table: storage_array(ctx, "ssdo sat table", format, width, height, layers),
                    mid: storage_array(ctx, "ssdo sat rows", format, width, height, layers),
                },
            };
            let views = match &table {
                Table::Buffer(_) => None,
                Table::Texture { table, mid } => Some((array_view(table), array_view(mid))),
            };
            let bind = |p: &Pipeline, pass: SatLines| {
                let dst = match (&table, &views) {
                    (Table::Buffer(b), _) => b.as_entire_binding(),
                    (_, Some((t, m))) => wgpu::BindingResource::TextureView(match pass {
                        SatLines::Rows => m,
                        SatLines::Columns => t,
                    }),
                    _ => unreachable!("texture tables have views"),
                };
                let sources = match (&views, pass) {
                    (_, SatLines::Rows) => Sources::Inputs(inputs),
                    (Some((_, m)), SatLines::Columns) => Sources::Mid(m),
                    (None, SatLines::Columns) => Sources::InPlace,
                };
                bind_group(ctx, p, &params, dst, views.is_some(), sources)
            };
            let [rows, columns] = [SatLines::Rows, SatLines::Columns].map(|pass| {
                let module = &modules[pass as usize];
                let p = Pipeline::new(ctx, &format!("{name} {}", module.pass), module);
                let b = bind(&p, pass);
                (p, b)
            });
            SatPass {
                variant,
                width,
                height,
                window: Cell::new(Region::full(width, height)),
                table,
                rows,
                columns,
                params,
            }
        })
    }

    /// Sets how each input's texels enter the table (see [`Encoding`]), from the next
    /// submission on: a consumer whose values are not in [0, 1] (view-space positions, HDR
    /// colour) maps them there for the u32 mode.
    pub fn set_encoding(&self, queue: &wgpu::Queue, encoding: [Encoding; 2]) {
        self.set_window(queue, encoding, Region::full(self.width, self.height));
    }

    /// Sets the encoding and the window of the inputs the table covers, from the next
    /// submission on: table texel (x, y) sums the window's texels from its corner (clipped to
    /// the inputs, at least one texel), in a `window.width() x window.height()` plane
    /// (`SatParams`' width, height and origin). Builds over a window cost its share of texels.
    pub fn set_window(&self, queue: &wgpu::Queue, encoding: [Encoding; 2], window: Region) {
        let x0 = window.x0.min(self.width - 1);
        let y0 = window.y0.min(self.height - 1);
        let w = Region {
            x0,
            y0,
            x1: window.x1.clamp(x0 + 1, self.width),
            y1: window.y1.clamp(y0 + 1, self.height),
        };
        self.window.set(w);
        let mut p = with_encoding(
            params(self.variant.precision, w.width(), w.height()),
            encoding,
        );
        p.origin_x = w.x0;
        p.origin_y = w.y0;
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
    }

    /// The uniform buffer the table was built with (`SatParams`): a consumer that decodes the
    /// table binds it, so it undoes exactly the encoding that made the table.
    pub fn params_buffer(&self) -> &wgpu::Buffer {
        &self.params
    }

    /// Frees the table's memory now (the pass cannot be encoded afterwards): the largest
    /// tables need it back before the next one is made.
    pub fn destroy(&self) {
        match &self.table {
            Table::Buffer(b) => b.destroy(),
            Table::Texture { table, mid } => {
                table.destroy();
                mid.destroy();
            }
        }
    }

    /// The variant.
    pub fn variant(&self) -> SatVariant {
        self.variant
    }

    /// The table: per input a `width x height` plane (buffer) or layer (texture) of vec4 f32
    /// (u32 in the fixed-point mode), each texel the inclusive sum from the origin.
    pub fn table(&self) -> &Table {
        &self.table
    }

    /// Compute dispatches per build.
    pub fn dispatches(&self) -> u32 {
        2
    }

    /// Encodes the row and column passes; with a timer, pass `first` times the rows and
    /// `first + 1` the columns.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, timer: Option<(&Timer, u32)>) {
        for (i, pass) in (0..).zip(SatLines::ALL) {
            self.encode_pass(encoder, pass, timer.map(|(t, first)| (t, first + i)));
        }
    }

    /// Encodes one pass, timed as the given timer pair.
    pub fn encode_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pass: SatLines,
        timer: Option<(&Timer, u32)>,
    ) {
        let w = self.window.get();
        let [rows, columns] = dispatch(&self.variant, w.width(), w.height());
        let (label, groups, (pipeline, bind)) = match pass {
            SatLines::Rows => ("ssdo sat rows", rows, &self.rows),
            SatLines::Columns => ("ssdo sat columns", columns, &self.columns),
        };
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(label),
            timestamp_writes: timer.map(|(t, pair)| t.writes(pair)),
        });
        pass.set_pipeline(pipeline.raw());
        pass.set_bind_group(0, bind, &[]);
        pass.dispatch_workgroups(groups, 1, 1);
    }
}
