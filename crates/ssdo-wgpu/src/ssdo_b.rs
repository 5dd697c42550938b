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
//! `ssdo_core::reference::b`, its f64 mirror.

use crate::blur::{BlurBuffers, TEXEL_BYTES as BLUR_TEXEL_BYTES};
use crate::context::GpuContext;
use crate::error::GpuError;
use crate::gbuffer::GBufferViews;
use crate::output::{Output, OutputStaging, timed};
use crate::pass::SsdoPass;
use crate::sat::{SatPass, Table, array_view};
use crate::texture::check_dimensions;
use crate::timer::Timer;
use crate::util::{Pipeline, dispatch, storage_texture, uniform_buffer};
use ssdo_codegen::ssdo_b::{split_layout, table_name};
use ssdo_core::image_pass::{image_groups, mip_size};
use ssdo_core::{BPass, BVariant, Refusal, Region, SatLines, SsdoParams};
use std::cell::Cell;

/// Format of the table inputs (root and masked): the SAT's f32 precision, no rounding.
const INPUT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Bytes of one input texel.
const INPUT_TEXEL_BYTES: u32 = 16;

/// SSDO-B compiled for one variant and bound to one G-buffer.
pub struct SsdoB {
    variant: BVariant,
    params: wgpu::Buffer,
    prepare: Pipeline,
    splits: Vec<Pipeline>,
    shade: Pipeline,
    /// The blur's two passes (along x, then along y shading the output), when on.
    blur: Vec<Pipeline>,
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
    /// The blur passes' bind groups (empty without the blur).
    blur: Vec<wgpu::BindGroup>,
    output: Output,
    /// The final pass's padded rows, copied into `output`.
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
        let (params, prepare, splits, shade, blur) =
            ctx.scoped(&format!("creating {name}"), || {
                let mut prepare = None;
                let mut splits = Vec::new();
                let mut shade = None;
                let mut blur = Vec::new();
                for (pass, m) in BPass::of(&variant).into_iter().zip(&modules) {
                    let p = Pipeline::new(ctx, &format!("{name} {}", m.pass), m);
                    match pass {
                        BPass::Prepare => prepare = Some(p),
                        BPass::Split(_) => splits.push(p),
                        BPass::Shade => shade = Some(p),
                        BPass::BlurH | BPass::BlurV => blur.push(p),
                    }
                }
                (
                    uniform_buffer(ctx, "ssdo-b params", &SsdoParams::default()),
                    prepare,
                    splits,
                    shade,
                    blur,
                )
            })?;
        // render() returns one module per pass of BPass::of, prepare first and shade last.
        let missing = || GpuError::Size {
            what: "SSDO-B modules",
            value: modules.len().to_string(),
            limit: format!("one per pass of {name}"),
        };
        let (prepare, shade) = (prepare.ok_or_else(missing)?, shade.ok_or_else(missing)?);
        let pipelines = Pipelines {
            prepare: &prepare,
            splits: &splits,
            shade: &shade,
            blur: &blur,
        };
        let frame = Frame::new(ctx, &variant, &params, pipelines, gbuffer)?;
        let window = Cell::new(Region::full(frame.mip_width, frame.mip_height));
        Ok(SsdoB {
            variant,
            params,
            prepare,
            splits,
            shade,
            blur,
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

/// The pipelines a frame binds.
#[derive(Clone, Copy)]
struct Pipelines<'a> {
    prepare: &'a Pipeline,
    splits: &'a [Pipeline],
    shade: &'a Pipeline,
    blur: &'a [Pipeline],
}

impl Frame {
    fn new(
        ctx: &GpuContext,
        v: &BVariant,
        params: &wgpu::Buffer,
        pipelines: Pipelines,
        g: &GBufferViews,
    ) -> Result<Self, GpuError> {
        let Pipelines {
            prepare,
            splits,
            shade,
            blur,
        } = pipelines;
        let m = v.mip as usize;
        if g.nd.len() <= m || g.color.len() <= m {
            return Err(GpuError::Size {
                what: "G-buffer mip levels",
                value: g.nd.len().min(g.color.len()).to_string(),
                limit: format!("at least {} for {} (it reads mip {m})", m + 1, v.name()),
            });
        }
        check_dimensions(&ctx.limits, g.width, g.height)?;
        let raw_bytes = g.width as u64 * g.height as u64 * BLUR_TEXEL_BYTES;
        if v.blur > 0 && raw_bytes > ctx.limits.max_storage_buffer_binding_size {
            return Err(GpuError::Size {
                what: "blur intermediate",
                value: format!("{}x{} x 16 B = {raw_bytes} bytes", g.width, g.height),
                limit: format!(
                    "at most {} bytes in one storage buffer binding (max_storage_buffer_binding_size of {}); pick a variant without -blur",
                    ctx.limits.max_storage_buffer_binding_size, ctx.limits.source
                ),
            });
        }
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
        let (prepare, splits, shade, blur, output, staging) =
            ctx.scoped("binding SSDO-B", || {
                use wgpu::BindingResource::TextureView as Tex;
                let params_buffer = params;
                let params = ("params", params.as_entire_binding());
                let tables = |n: u32| {
                    let names = (0..n).map(table_name);
                    let mut res: Vec<(String, wgpu::BindingResource)> = names
                        .zip(&buffers)
                        .map(|(name, b)| (name, b.as_entire_binding()))
                        .collect();
                    res.push(("sat".into(), encoding.as_entire_binding()));
                    res
                };
                // The G-buffer's colour and the root colour only with colour tables.
                let mut res = vec![
                    params.clone(),
                    ("nd", Tex(&g.nd[m])),
                    ("root_nd", Tex(&root_nd_view)),
                    ("nd0", Tex(&g.nd[0])),
                ];
                if v.color {
                    res.extend([
                        ("color", Tex(&g.color[m])),
                        ("root_color", Tex(&root_color_view)),
                    ]);
                }
                let prepare = prepare.bind(ctx, &res);
                let masked_array = masked.as_ref().map(array_view);
                // Splits exist only with the masked array (at least two layers).
                let splits: Vec<wgpu::BindGroup> = splits
                    .iter()
                    .zip(std::iter::repeat_n(masked_array.as_ref(), splits.len()).flatten())
                    .enumerate()
                    .map(|(level, (pipeline, masked_array))| {
                        let layout = split_layout(v, level as u32);
                        let mut res = vec![
                            params.clone(),
                            ("root_nd", Tex(&root_nd_view)),
                            ("masked", Tex(masked_array)),
                        ];
                        if v.color {
                            res.push(("root_color", Tex(&root_color_view)));
                        }
                        if let (true, Some(ids)) = (layout.ids, &ids) {
                            res.push(("ids", ids.as_entire_binding()));
                        }
                        let tables = tables(layout.tables);
                        res.extend(tables.iter().map(|(n, r)| (n.as_str(), r.clone())));
                        pipeline.bind(ctx, &res)
                    })
                    .collect();
                let output = Output::new(ctx, g.width, g.height);
                let staging = OutputStaging::new(ctx, g.width, g.height);
                let outputs = [
                    ("out_color", staging.color.as_entire_binding()),
                    ("out_indirect", staging.indirect.as_entire_binding()),
                ];
                // With the blur: the shaded (blocked share, weighted colour) goes through its
                // buffers.
                let between = (v.blur > 0)
                    .then(|| BlurBuffers::new(ctx, "ssdo-b blocked", g.width, g.height));
                let mut res = vec![
                    params.clone(),
                    ("nd0", Tex(&g.nd[0])),
                    ("nd_mip", Tex(&root_nd_view)),
                ];
                match &between {
                    Some(b) => res.push(("raw", b.input.as_entire_binding())),
                    None => {
                        res.extend([("color0", Tex(&g.color[0])), ("albedo0", Tex(&g.albedo))]);
                        res.extend(outputs.clone());
                    }
                }
                let tables = tables(v.tables());
                res.extend(tables.iter().map(|(n, r)| (n.as_str(), r.clone())));
                let shade = shade.bind(ctx, &res);
                let blur: Vec<wgpu::BindGroup> = match (&between, blur) {
                    (Some(b), [h, v]) => b.bind(ctx, [h, v], params_buffer, g, &staging).into(),
                    _ => Vec::new(),
                };
                (prepare, splits, shade, blur, output, staging)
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
            blur,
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
    /// One pass of table `t`.
    Table(usize, SatLines),
    /// Split level `j`.
    Split(usize),
    /// The full-resolution shading.
    Shade,
    /// Blur pass `k` (0: along x; 1: along y, shading the output).
    Blur(usize),
}

impl SsdoB {
    /// Every dispatch of a frame, in order: prepare, the root table, then per split level the
    /// split and its first children's tables, then shade.
    fn steps(&self) -> Vec<Step> {
        let table = |t: usize| SatLines::ALL.map(|pass| Step::Table(t, pass));
        let mut steps = vec![Step::Prepare];
        steps.extend(table(0));
        for level in 0..self.variant.levels() as usize {
            steps.push(Step::Split(level));
            for t in (1 << level)..(2 << level) {
                steps.extend(table(t));
            }
        }
        steps.push(Step::Shade);
        steps.extend((0..self.blur.len()).map(Step::Blur));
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
                self.prepare.raw(),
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
                    self.splits[j].raw(),
                    &f.splits[j],
                    window_groups,
                    timer,
                )
            }
            // With the blur, shade writes the blur's input, and the blur runs over the whole
            // image (every pixel outside the window is sky).
            Step::Shade if !self.blur.is_empty() => dispatch(
                encoder,
                "ssdo-b shade",
                self.shade.raw(),
                &f.shade,
                window_groups,
                timer,
            ),
            Step::Blur(k) => {
                let groups =
                    image_groups(f.output.color.size().width, f.output.color.size().height);
                let (Some(pipeline), Some(bind)) = (self.blur.get(k), f.blur.get(k)) else {
                    return;
                };
                if k + 1 < self.blur.len() {
                    dispatch(
                        encoder,
                        "ssdo-b blur_h",
                        pipeline.raw(),
                        bind,
                        groups,
                        timer,
                    );
                    return;
                }
                // The last pass writes padded rows; the copy into the output belongs to it.
                timed(encoder, "ssdo-b blur_v", timer, |encoder| {
                    dispatch(encoder, "ssdo-b blur_v", pipeline.raw(), bind, groups, None);
                    f.staging.encode_copy(encoder, &f.output);
                });
            }
            // The shade pass writes padded rows; the copy into the output (and the sky clear
            // around a window) belongs to it.
            Step::Shade => timed(encoder, "ssdo-b shade", timer, |encoder| {
                dispatch(
                    encoder,
                    "ssdo-b shade",
                    self.shade.raw(),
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
                Step::Prepare => BPass::Prepare.name().to_string(),
                Step::Table(t, pass) => format!("table{t} {}", pass.name()),
                Step::Split(j) => BPass::Split(j as u32).name().to_string(),
                Step::Shade => BPass::Shade.name().to_string(),
                Step::Blur(0) => BPass::BlurH.name().to_string(),
                Step::Blur(_) => BPass::BlurV.name().to_string(),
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
        let pipelines = Pipelines {
            prepare: &self.prepare,
            splits: &self.splits,
            shade: &self.shade,
            blur: &self.blur,
        };
        self.frame = Frame::new(ctx, &self.variant, &self.params, pipelines, gbuffer)?;
        self.window
            .set(Region::full(self.frame.mip_width, self.frame.mip_height));
        Ok(())
    }
}
