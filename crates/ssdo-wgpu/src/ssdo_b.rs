//! SSDO-B on the GPU: the pass an engine embeds.
//!
//! Per frame, at mip `m` of the G-buffer: `prepare` writes the root layer's table inputs (at
//! mips >= 1 only colour + count: the G-buffer's sanitised mip is input 0 itself); a
//! [`SatPass`] builds the root table; each split level assigns every texel to a child layer
//! and writes the inputs of the texels that join a first child into that child's slot of a
//! masked array (zeroed by a copy first: storage-texture stores are far dearer than copies on
//! lavapipe), whose tables [`SatPass`]es build (a second child's sums are derived, never
//! built); `shade` derives every final layer's box sums from the tables and blends their
//! StatVO shading at full resolution. The algorithm and its constants are documented in
//! `ssdo_core::reference_b`, its f64 mirror.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::gbuffer::GBufferViews;
use crate::output::{Output, OutputStaging, timed};
use crate::pass::SsdoPass;
use crate::sat::{SatPass, Table, array_view};
use crate::texture::check_dimensions;
use crate::timer::Timer;
use crate::util::{
    bind_group, bind_group_at, compute_pipeline, dispatch, storage_texture, uniform_buffer,
};
use ssdo_codegen::ssdo_b::{SHADE_FIRST_TABLE, sat_binding, split_layout};
use ssdo_core::image_pass::{image_groups, mip_size};
use ssdo_core::{BVariant, Refusal, Region, SsdoParams};
use std::cell::Cell;

/// Format of the table inputs (root and masked): the SAT's f32 precision, no rounding.
const INPUT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Bytes of one input texel.
const INPUT_TEXEL_BYTES: u32 = 16;

/// SSDO-B compiled for one variant and bound to one G-buffer.
pub struct SsdoB {
    variant: BVariant,
    params: wgpu::Buffer,
    prepare: wgpu::ComputePipeline,
    splits: Vec<wgpu::ComputePipeline>,
    shade: wgpu::ComputePipeline,
    frame: Frame,
    /// The mip texels the tables cover this frame (`mip_region(0)`, set by `set_frame`).
    window: Cell<Region>,
    /// The sky colour the output outside the window's pixels is cleared to.
    sky: Cell<[f32; 3]>,
}

/// Everything that depends on the G-buffer's size.
struct Frame {
    mip_width: u32,
    mip_height: u32,
    /// Whether the masked slots hold colour layers (the odd ones) too.
    color: bool,
    /// The mip level the tables are built at.
    mip: u32,
    /// The first children's inputs, one slot (two layers) each; zeroed before every split.
    masked: Option<wgpu::Texture>,
    /// Zeros, one masked layer's worth (rows padded for copies); never written.
    zeros: Option<wgpu::Buffer>,
    /// One table per layer: the root's, then each split level's first children.
    sats: Vec<SatPass>,
    prepare: wgpu::BindGroup,
    splits: Vec<wgpu::BindGroup>,
    shade: wgpu::BindGroup,
    output: Output,
    /// The shade pass's padded rows, copied into `output`.
    staging: OutputStaging,
}

/// A view of one layer of an array texture, as the 2D texture a SAT pass reads.
fn layer_view(t: &wgpu::Texture, layer: u32) -> wgpu::TextureView {
    t.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::D2),
        base_array_layer: layer,
        array_layer_count: Some(1),
        ..Default::default()
    })
}

/// Bytes of one row of `width` input texels, padded as buffer-to-texture copies need.
fn padded_row(width: u32) -> u32 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    (width * INPUT_TEXEL_BYTES).div_ceil(align) * align
}

/// The masked inputs: two layers per first child of the last split level, which every level
/// reuses; copied into (zeroed) before each split.
fn masked_array(ctx: &GpuContext, width: u32, height: u32, layers: u32) -> wgpu::Texture {
    crate::util::texture_2d(
        ctx,
        "ssdo-b masked inputs",
        INPUT_FORMAT,
        [width, height, layers],
        1,
        crate::util::STORAGE_USAGE,
    )
}

/// The storage buffer of a SAT pass (every SSDO-B variant builds buffer tables).
fn table_buffer(s: &SatPass) -> Result<&wgpu::Buffer, GpuError> {
    match s.table() {
        Table::Buffer(b) => Ok(b),
        Table::Texture { .. } => Err(GpuError::Size {
            what: "SAT storage",
            value: "tex".into(),
            limit: "buf (SSDO-B reads tables as storage buffers)".into(),
        }),
    }
}

impl SsdoB {
    /// Compiles `variant` for this device and binds it to `gbuffer`. Refuses variants the
    /// device cannot run and G-buffers without the variant's mip level.
    pub fn new(
        ctx: &GpuContext,
        variant: BVariant,
        gbuffer: &GBufferViews,
    ) -> Result<Self, GpuError> {
        let refused = |refusal: Refusal| ctx.refused(variant, refusal);
        variant.check(&ctx.limits).map_err(refused)?;
        let modules = ssdo_codegen::render(&ssdo_core::Variant::B(variant))?;
        let name = variant.name();
        let (params, prepare, splits, shade) = ctx.scoped(&format!("creating {name}"), || {
            let pipe = |i: usize| {
                let m = &modules[i];
                compute_pipeline(ctx, &format!("{name} {}", m.pass), &m.wgsl)
            };
            let last = modules.len() - 1;
            (
                uniform_buffer(ctx, "ssdo-b params", &SsdoParams::default()),
                pipe(0),
                (1..last).map(pipe).collect::<Vec<_>>(),
                pipe(last),
            )
        })?;
        let frame = Frame::new(ctx, &variant, &params, &prepare, &splits, &shade, gbuffer)?;
        let window = Cell::new(Region::full(frame.mip_width, frame.mip_height));
        Ok(SsdoB {
            variant,
            params,
            prepare,
            splits,
            shade,
            frame,
            window,
            sky: Cell::new([0.0; 3]),
        })
    }

    /// The variant.
    pub fn variant(&self) -> BVariant {
        self.variant
    }
}

impl Frame {
    fn new(
        ctx: &GpuContext,
        v: &BVariant,
        params: &wgpu::Buffer,
        prepare: &wgpu::ComputePipeline,
        splits: &[wgpu::ComputePipeline],
        shade: &wgpu::ComputePipeline,
        g: &GBufferViews,
    ) -> Result<Self, GpuError> {
        let m = v.mip as usize;
        if g.nd.len() <= m || g.color.len() <= m {
            return Err(GpuError::Size {
                what: "G-buffer mip levels",
                value: g.nd.len().min(g.color.len()).to_string(),
                limit: format!("at least {} for {} (it reads mip {m})", m + 1, v.name()),
            });
        }
        check_dimensions(&ctx.limits, g.width, g.height)?;
        let (mw, mh) = mip_size(g.width, g.height, v.mip);
        let levels = v.levels();
        let (root_color, root_nd, masked, ids, zeros) =
            ctx.scoped("creating SSDO-B inputs", || {
                let input = |label| storage_texture(ctx, label, INPUT_FORMAT, mw, mh, 1);
                let root_color = input("ssdo-b root colour");
                // View-space x, y and depth of the mip's texels, sky zeroed.
                let root_nd = input("ssdo-b root position+depth");
                let masked = (levels > 0).then(|| masked_array(ctx, mw, mh, v.layers));
                let ids = (levels >= 2).then(|| {
                    ctx.device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("ssdo-b layer ids"),
                        size: mw as u64 * mh as u64 * 4,
                        usage: wgpu::BufferUsages::STORAGE,
                        mapped_at_creation: false,
                    })
                });
                let zeros = (levels > 0).then(|| {
                    ctx.device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("ssdo-b zeros"),
                        size: padded_row(mw) as u64 * mh as u64,
                        usage: wgpu::BufferUsages::COPY_SRC,
                        mapped_at_creation: false,
                    })
                });
                (root_color, root_nd, masked, ids, zeros)
            })?;
        let root_color_view = root_color.create_view(&Default::default());
        let root_nd_view = root_nd.create_view(&Default::default());
        // Without colour tables the tables scan position + count + depth alone.
        let root_inputs: Vec<&wgpu::TextureView> = if v.color {
            vec![&root_nd_view, &root_color_view]
        } else {
            vec![&root_nd_view]
        };
        let mut sats = vec![SatPass::new(ctx, v.sat, &root_inputs, mw, mh)?];
        // Split level j fills masked slots 0..2^j; each slot's table is a pass of its own
        // (tables 2^j + slot), and later levels overwrite the slots after they are summed.
        if let Some(masked) = &masked {
            let slots: Vec<[wgpu::TextureView; 2]> = (0..v.layers / 2)
                .map(|n| [layer_view(masked, 2 * n), layer_view(masked, 2 * n + 1)])
                .collect();
            for level in 0..levels {
                for [a, b] in &slots[..1 << level] {
                    let inputs: &[&wgpu::TextureView] = if v.color { &[a, b] } else { &[a] };
                    sats.push(SatPass::new(ctx, v.sat, inputs, mw, mh)?);
                }
            }
        }
        let buffers = sats
            .iter()
            .map(table_buffer)
            .collect::<Result<Vec<_>, _>>()?;
        // Every table shares one encoding (set per frame): the consumers read the root's.
        let encoding = sats[0].params_buffer();
        let (prepare, splits, shade, output, staging) = ctx.scoped("binding SSDO-B", || {
            use wgpu::BindingResource::TextureView as Tex;
            // Bindings 2 and 3 (the G-buffer's colour, the root colour) only with colour tables.
            let res: Vec<(u32, wgpu::BindingResource)> = [
                (0, params.as_entire_binding()),
                (1, Tex(&g.nd[m])),
                (2, Tex(&g.color[m])),
                (3, Tex(&root_color_view)),
                (4, Tex(&root_nd_view)),
                (5, Tex(&g.nd[0])),
            ]
            .into_iter()
            .filter(|(b, _)| v.color || !matches!(b, 2 | 3))
            .collect();
            let prepare = bind_group_at(ctx, "ssdo-b prepare", prepare, &res);
            let masked_array = masked.as_ref().map(array_view);
            // Splits exist only with the masked array (at least two layers).
            let splits: Vec<wgpu::BindGroup> = splits
                .iter()
                .zip(std::iter::repeat_n(masked_array.as_ref(), splits.len()).flatten())
                .enumerate()
                .map(|(level, (pipeline, masked_array))| {
                    let layout = split_layout(v, level as u32);
                    let mut res = vec![
                        params.as_entire_binding(),
                        wgpu::BindingResource::TextureView(&root_nd_view),
                        wgpu::BindingResource::TextureView(&root_color_view),
                        wgpu::BindingResource::TextureView(masked_array),
                    ];
                    res.extend(layout.ids.and(ids.as_ref()).map(|b| b.as_entire_binding()));
                    res.extend(
                        buffers[..layout.tables as usize]
                            .iter()
                            .map(|b| b.as_entire_binding()),
                    );
                    debug_assert_eq!(
                        res.len() as u32,
                        sat_binding(layout.first_table, layout.tables)
                    );
                    res.push(encoding.as_entire_binding());
                    // Binding 2 (the root colour) only with colour tables.
                    let res: Vec<(u32, wgpu::BindingResource)> = res
                        .into_iter()
                        .enumerate()
                        .map(|(i, r)| (i as u32, r))
                        .filter(|(b, _)| v.color || *b != 2)
                        .collect();
                    bind_group_at(ctx, "ssdo-b split", pipeline, &res)
                })
                .collect();
            let output = Output::new(ctx, g.width, g.height);
            let staging = OutputStaging::new(ctx, g.width, g.height);
            let mut res = vec![
                params.as_entire_binding(),
                wgpu::BindingResource::TextureView(&g.nd[0]),
                wgpu::BindingResource::TextureView(&g.color[0]),
                staging.color.as_entire_binding(),
                staging.indirect.as_entire_binding(),
                wgpu::BindingResource::TextureView(&root_nd_view),
                wgpu::BindingResource::TextureView(&g.albedo),
            ];
            debug_assert_eq!(res.len() as u32, SHADE_FIRST_TABLE);
            res.extend(buffers.iter().map(|b| b.as_entire_binding()));
            res.push(encoding.as_entire_binding());
            let shade = bind_group(ctx, "ssdo-b shade", shade, &res);
            (prepare, splits, shade, output, staging)
        })?;
        Ok(Frame {
            mip_width: mw,
            mip_height: mh,
            color: v.color,
            mip: v.mip,
            masked,
            zeros,
            sats,
            prepare,
            splits,
            shade,
            output,
            staging,
        })
    }

    /// The pixels the shade pass writes for a window of mip texels: their blocks, the last
    /// texel of a row or column taking the pixels past `2^mip * size`.
    fn window_pixels(&self, w: Region) -> Region {
        let size = self.output.color.size();
        let m = self.mip;
        let edge = |t: u32, n: u32, full: u32| if t >= n { full } else { (t << m).min(full) };
        Region {
            x0: (w.x0 << m).min(size.width),
            y0: (w.y0 << m).min(size.height),
            x1: edge(w.x1, self.mip_width, size.width),
            y1: edge(w.y1, self.mip_height, size.height),
        }
    }

    /// Zeroes the `window` of the first `layers` layers of the masked array (a split writes
    /// members only; the tables read the window alone).
    fn zero_slots(&self, encoder: &mut wgpu::CommandEncoder, layers: u32, window: Region) {
        let (Some(masked), Some(zeros)) = (&self.masked, &self.zeros) else {
            return;
        };
        // Without colour tables only the even (position + depth) layers are read.
        let step = if self.color { 1 } else { 2 };
        for layer in (0..layers).step_by(step) {
            encoder.copy_buffer_to_texture(
                wgpu::TexelCopyBufferInfo {
                    buffer: zeros,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(padded_row(self.mip_width)),
                        rows_per_image: Some(self.mip_height),
                    },
                },
                wgpu::TexelCopyTextureInfo {
                    texture: masked,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: window.x0,
                        y: window.y0,
                        z: layer,
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::Extent3d {
                    width: window.width(),
                    height: window.height(),
                    depth_or_array_layers: 1,
                },
            );
        }
    }
}

/// One compute dispatch of a frame.
#[derive(Debug, Clone, Copy)]
enum Step {
    /// The root inputs.
    Prepare,
    /// Pass 0 (rows) or 1 (columns) of table `t`.
    Table(usize, u32),
    /// Split level `j`.
    Split(usize),
    /// The full-resolution shading.
    Shade,
}

impl SsdoB {
    /// Every dispatch of a frame, in order: prepare, the root table, then per split level the
    /// split and its first children's tables, then shade.
    fn steps(&self) -> Vec<Step> {
        let table = |t: usize| [Step::Table(t, 0), Step::Table(t, 1)];
        let mut steps = vec![Step::Prepare];
        steps.extend(table(0));
        for level in 0..self.variant.levels() as usize {
            steps.push(Step::Split(level));
            for t in (1 << level)..(2 << level) {
                steps.extend(table(t));
            }
        }
        steps.push(Step::Shade);
        steps
    }

    fn record(&self, encoder: &mut wgpu::CommandEncoder, step: Step, timer: Option<(&Timer, u32)>) {
        let f = &self.frame;
        let window = self.window.get();
        let window_groups = image_groups(window.width(), window.height());
        match step {
            Step::Prepare => dispatch(
                encoder,
                "ssdo-b prepare",
                &self.prepare,
                &f.prepare,
                window_groups,
                timer,
            ),
            Step::Table(t, pass) => f.sats[t].encode_pass(encoder, pass, timer),
            Step::Split(j) => {
                f.zero_slots(encoder, 2 << j, window);
                dispatch(
                    encoder,
                    "ssdo-b split",
                    &self.splits[j],
                    &f.splits[j],
                    window_groups,
                    timer,
                )
            }
            // The shade pass writes padded rows; the copy into the output (and the sky clear
            // around a window) belongs to it.
            Step::Shade => timed(encoder, "ssdo-b shade", timer, |encoder| {
                dispatch(
                    encoder,
                    "ssdo-b shade",
                    &self.shade,
                    &f.shade,
                    window_groups,
                    None,
                );
                let rect = f.window_pixels(window);
                f.staging
                    .encode_finish(encoder, &f.output, rect, self.sky.get());
            }),
        }
    }

    /// Records dispatch `index` of [`SsdoPass::pass_names`] alone (per-pass timing), timed as
    /// the given pair; an index past the last records nothing.
    pub fn encode_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        index: u32,
        timer: Option<(&Timer, u32)>,
    ) {
        if let Some(&step) = self.steps().get(index as usize) {
            self.record(encoder, step, timer);
        }
    }
}

impl SsdoPass for SsdoB {
    fn encode_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        index: u32,
        timer: Option<(&Timer, u32)>,
    ) {
        SsdoB::encode_pass(self, encoder, index, timer)
    }

    fn variant_name(&self) -> String {
        self.variant.name()
    }

    fn pass_names(&self) -> Vec<String> {
        self.steps()
            .into_iter()
            .map(|step| match step {
                Step::Prepare => "prepare".to_string(),
                Step::Table(t, 0) => format!("table{t} rows"),
                Step::Table(t, _) => format!("table{t} columns"),
                Step::Split(j) => format!("split{j}"),
                Step::Shade => "shade".into(),
            })
            .collect()
    }

    fn set_frame(&self, queue: &wgpu::Queue, params: &SsdoParams) {
        let p = Region::normalise(&self.variant.frame_params(params));
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
        let encoding = self.variant.table_encoding(&p);
        let window = Region::of_params(&p).at_mip(p.width, p.height, self.variant.mip, 0);
        self.window.set(window);
        self.sky
            .set([p.sky_color[0], p.sky_color[1], p.sky_color[2]]);
        for sat in &self.frame.sats {
            sat.set_window(queue, encoding, window);
        }
    }

    fn encode(&self, encoder: &mut wgpu::CommandEncoder, timer: Option<(&Timer, u32)>) {
        for (i, step) in self.steps().into_iter().enumerate() {
            self.record(encoder, step, timer.map(|(t, first)| (t, first + i as u32)));
        }
    }

    fn output(&self) -> &Output {
        &self.frame.output
    }

    fn resize(&mut self, ctx: &GpuContext, gbuffer: &GBufferViews) -> Result<(), GpuError> {
        self.frame = Frame::new(
            ctx,
            &self.variant,
            &self.params,
            &self.prepare,
            &self.splits,
            &self.shade,
            gbuffer,
        )?;
        self.window
            .set(Region::full(self.frame.mip_width, self.frame.mip_height));
        Ok(())
    }
}
