//! SSDO-C on the GPU: the pass an engine embeds. Three dispatches a frame (four with
//! `-coarse`): the aware blur of G-buffer mip `m` along x (`blur_h`, textures to a buffer of
//! normal+depth and colour) and along y (`blur_v`, to a buffer of (c_avg, D) and one of mu),
//! with `-coarse` the four horizons of every mip texel (`horizons`), then StatVO shading at full
//! resolution (`shade`, a column of pixels per invocation, into two buffers that are copied into
//! [`Output`]; the copies are recorded and timed with the shading dispatch).

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::gbuffer::GBufferViews;
use crate::output::{Output, OutputStaging, timed};
use crate::pass::SsdoPass;
use crate::timer::Timer;
use crate::util::{Pipeline, dispatch, uniform_buffer};
use ssdo_codegen::ssdo_c::{BLUR_RUN, SHADE_ROWS, workgroup};
use ssdo_core::image_pass::mip_size;
use ssdo_core::{CPass, CVariant, Refusal, Region, SsdoParams, Variant};
use std::cell::Cell;

/// Bytes of one texel of the x pass's output: normal+depth and colour, two `vec4<f32>`.
const AVG_BYTES: u64 = 48;
/// Bytes of one texel of the y pass's colour output: (c_avg, D), one `vec4<f32>`.
const COLOR_D_BYTES: u64 = 16;
/// Bytes of one texel of the y pass's depth output: mu, one `f32`.
const DEPTH_BYTES: u64 = 16;
/// Bytes per texel of the blurred normals (horizons variants).
const NORMAL_BYTES: u64 = 16;
/// Bytes per texel of the coarse horizons (`-coarse` variants): one `vec4<f32>`.
const HORIZONS_BYTES: u64 = 16;
/// SSDO-C compiled for one variant and bound to one G-buffer.
pub struct SsdoC {
    variant: CVariant,
    params: wgpu::Buffer,
    /// One pipeline per pass of [`CPass::of`] the variant, in that order.
    pipelines: Vec<Pipeline>,
    bound: Bound,
    /// The mip texels the blurs cover this frame (`mip_region(1)`, set by `set_frame`).
    window: Cell<Region>,
    /// The pixels the shading covers this frame (`region()`), and the sky colour the rest
    /// of the output is cleared to.
    region: Cell<(Region, [f32; 3])>,
}

/// Everything that depends on the G-buffer's size.
struct Bound {
    width: u32,
    height: u32,
    mip: (u32, u32),
    /// One bind group per pass of [`CPass::of`] the variant, in that order.
    binds: Vec<wgpu::BindGroup>,
    output: Output,
    /// The shading pass's colour and indirect rows, copied into `output`.
    shaded: OutputStaging,
    _buffers: [wgpu::Buffer; 5],
}

impl SsdoC {
    /// Compiles `variant` for this device and binds it to `gbuffer`. Refuses a variant the
    /// device cannot run, or a G-buffer without mip `variant.mip`, before any shader is built.
    pub fn new(
        ctx: &GpuContext,
        variant: CVariant,
        gbuffer: &GBufferViews,
    ) -> Result<Self, GpuError> {
        let refused = |refusal: Refusal| ctx.refused(variant, refusal);
        variant.check(&ctx.limits).map_err(refused)?;
        check_gbuffer(ctx, &variant, gbuffer)?;
        let modules = ssdo_codegen::render(&Variant::C(variant))?;
        let name = variant.name();
        let (params, pipelines) = ctx.scoped(&format!("creating {name}"), || {
            let params = uniform_buffer(ctx, "ssdo-c params", &SsdoParams::default());
            let pipelines: Vec<Pipeline> = CPass::of(&variant)
                .iter()
                .zip(&modules)
                .map(|(pass, m)| {
                    debug_assert_eq!(m.pass, pass.name());
                    Pipeline::new(ctx, &format!("{name} {}", m.pass), m)
                })
                .collect();
            (params, pipelines)
        })?;
        let bound = bind(ctx, &variant, &params, &pipelines, gbuffer)?;
        let window = Cell::new(Region::full(bound.mip.0, bound.mip.1));
        let region = Cell::new((Region::full(bound.width, bound.height), [0.0; 3]));
        Ok(SsdoC {
            variant,
            params,
            pipelines,
            bound,
            window,
            region,
        })
    }

    /// The variant.
    pub fn variant(&self) -> CVariant {
        self.variant
    }

    /// Records dispatch `index` of [`CPass::of`] the variant alone (`shade` with its copies
    /// into the output; an index past the last records nothing), timed as the given timer pair.
    pub fn encode_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        index: u32,
        timer: Option<(&Timer, u32)>,
    ) {
        if CPass::of(&self.variant).get(index as usize).is_some() {
            self.record(encoder, index as usize, timer);
        }
    }

    /// Records pass `i` of [`CPass::of`] the variant, timed as the given timer pair.
    fn record(&self, encoder: &mut wgpu::CommandEncoder, i: usize, timer: Option<(&Timer, u32)>) {
        let b = &self.bound;
        let pass = CPass::of(&self.variant)[i];
        let label = format!("ssdo-c {}", pass.name());
        let window = self.window.get();
        let (w, h) = (window.width(), window.height());
        let (region, sky) = self.region.get();
        // Invocations per pass: blur runs along x, runs along y (over the window), shading
        // columns (over the region; the rest of the output is cleared to the sky).
        let invocations = match pass {
            CPass::BlurH => [w.div_ceil(BLUR_RUN), h],
            CPass::BlurV => [w, h.div_ceil(BLUR_RUN)],
            CPass::Horizons => [w, h],
            CPass::Shade => [region.width(), region.height().div_ceil(SHADE_ROWS)],
        };
        let wg = workgroup(pass);
        let groups = [
            invocations[0].div_ceil(wg[0]),
            invocations[1].div_ceil(wg[1]),
        ];
        let (pipeline, bind) = (self.pipelines[i].raw(), &b.binds[i]);
        match pass {
            CPass::BlurH | CPass::BlurV | CPass::Horizons => {
                dispatch(encoder, &label, pipeline, bind, groups, timer)
            }
            CPass::Shade => timed(encoder, &label, timer, |encoder| {
                dispatch(encoder, &label, pipeline, bind, groups, None);
                b.shaded.encode_finish(encoder, &b.output, region, sky);
            }),
        }
    }
}

/// Checks that the G-buffer has the variant's mip level and that the largest buffers (the x
/// pass's and the shading pass's outputs) fit one storage binding.
fn check_gbuffer(ctx: &GpuContext, v: &CVariant, g: &GBufferViews) -> Result<(), GpuError> {
    let levels = g.nd.len().min(g.color.len());
    if v.mip as usize >= levels {
        return Err(ctx.refused(
            v,
            Refusal::new(
                "mip",
                v.mip,
                format!(
                    "below the {levels} levels of the {}x{} G-buffer",
                    g.width, g.height
                ),
            ),
        ));
    }
    let (mw, mh) = mip_size(g.width, g.height, v.mip);
    let limit = ctx
        .limits
        .max_storage_buffer_binding_size
        .min(ctx.limits.max_buffer_size);
    let blurred = mw as u64 * mh as u64 * AVG_BYTES;
    let shaded = OutputStaging::bytes(g.width, g.height);
    for (what, bytes, value, hint) in [
        (
            "SSDO-C blurred buffer",
            blurred,
            format!("{mw}x{mh} texels x {AVG_BYTES} B = {blurred} bytes"),
            "; use a deeper mip",
        ),
        (
            "SSDO-C shaded rows",
            shaded,
            format!(
                "{}x{} texels (rows padded) = {shaded} bytes",
                g.width, g.height
            ),
            "",
        ),
    ] {
        if bytes > limit {
            return Err(GpuError::Size {
                what,
                value,
                limit: format!(
                    "at most {limit} bytes (max_storage_buffer_binding_size of {}){hint}",
                    ctx.limits.source
                ),
            });
        }
    }
    Ok(())
}

/// Creates the size-dependent resources: the blurred and shaded buffers, the output, the bind
/// groups.
fn bind(
    ctx: &GpuContext,
    v: &CVariant,
    params: &wgpu::Buffer,
    pipelines: &[Pipeline],
    g: &GBufferViews,
) -> Result<Bound, GpuError> {
    let m = v.mip as usize;
    let (mw, mh) = mip_size(g.width, g.height, v.mip);
    ctx.scoped(
        &format!(
            "binding {} to a {}x{} G-buffer",
            v.name(),
            g.width,
            g.height
        ),
        || {
            let buffer = |label, size: u64| {
                ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size,
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                })
            };
            let texels = mw as u64 * mh as u64;
            let across = buffer("ssdo-c blur x", texels * AVG_BYTES);
            let color_d = buffer("ssdo-c blurred colour and D", texels * COLOR_D_BYTES);
            let depth = buffer("ssdo-c blurred depth", texels * DEPTH_BYTES);
            // The average normals (horizons variants only; a 4-byte stub otherwise).
            let normal = buffer(
                "ssdo-c blurred normal",
                if v.horizons { texels * NORMAL_BYTES } else { 4 },
            );
            // Each texel's horizons (coarse variants only; a 4-byte stub otherwise).
            let horizons = buffer(
                "ssdo-c coarse horizons",
                if v.coarse { texels * HORIZONS_BYTES } else { 4 },
            );
            let shaded = OutputStaging::new(ctx, g.width, g.height);
            let output = Output::new(ctx, g.width, g.height);
            use wgpu::BindingResource::TextureView as Tex;
            let passes = CPass::of(v);
            let binds = passes.iter().zip(pipelines).map(|(&pass, pipeline)| {
                let mut res = vec![("params", params.as_entire_binding())];
                match pass {
                    CPass::BlurH => res.extend([
                        ("src_nd", Tex(&g.nd[m])),
                        ("src_color", Tex(&g.color[m])),
                        ("dst", across.as_entire_binding()),
                    ]),
                    CPass::BlurV => res.extend([
                        ("src", across.as_entire_binding()),
                        ("dst_color", color_d.as_entire_binding()),
                        ("dst_depth", depth.as_entire_binding()),
                        ("stride_nd", Tex(&g.nd[m])),
                    ]),
                    CPass::Horizons => res.extend([
                        ("nd0", Tex(&g.nd[0])),
                        ("blurred_color", color_d.as_entire_binding()),
                        ("blurred_depth", depth.as_entire_binding()),
                        ("blurred_normal", normal.as_entire_binding()),
                        ("mip_horizons", horizons.as_entire_binding()),
                    ]),
                    CPass::Shade => res.extend([
                        ("nd0", Tex(&g.nd[0])),
                        ("color0", Tex(&g.color[0])),
                        ("blurred_color", color_d.as_entire_binding()),
                        ("blurred_depth", depth.as_entire_binding()),
                        ("out_color", shaded.color.as_entire_binding()),
                        ("out_indirect", shaded.indirect.as_entire_binding()),
                        ("albedo0", Tex(&g.albedo)),
                    ]),
                }
                match pass {
                    CPass::BlurV if v.horizons => {
                        res.push(("dst_normal", normal.as_entire_binding()))
                    }
                    CPass::Shade if v.coarse => {
                        res.push(("mip_horizons", horizons.as_entire_binding()))
                    }
                    CPass::Shade if v.horizons => {
                        res.push(("blurred_normal", normal.as_entire_binding()))
                    }
                    _ => {}
                }
                pipeline.bind(ctx, &res)
            });
            let binds = binds.collect();
            Bound {
                width: g.width,
                height: g.height,
                mip: (mw, mh),
                binds,
                output,
                shaded,
                _buffers: [across, color_d, depth, normal, horizons],
            }
        },
    )
}

impl SsdoPass for SsdoC {
    fn encode_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        index: u32,
        timer: Option<(&Timer, u32)>,
    ) {
        SsdoC::encode_pass(self, encoder, index, timer)
    }

    fn variant_name(&self) -> String {
        self.variant.name()
    }

    fn pass_names(&self) -> Vec<String> {
        CPass::of(&self.variant)
            .iter()
            .map(|p| p.name().to_string())
            .collect()
    }

    fn set_frame(&self, queue: &wgpu::Queue, params: &SsdoParams) {
        let p = Region::normalise(params);
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
        let region = Region::of_params(&p);
        self.window
            .set(region.at_mip(p.width, p.height, self.variant.mip, 1));
        let sky = [p.sky_color[0], p.sky_color[1], p.sky_color[2]];
        self.region.set((region, sky));
    }

    fn output(&self) -> &Output {
        &self.bound.output
    }

    fn resize(&mut self, ctx: &GpuContext, gbuffer: &GBufferViews) -> Result<(), GpuError> {
        check_gbuffer(ctx, &self.variant, gbuffer)?;
        self.bound = bind(ctx, &self.variant, &self.params, &self.pipelines, gbuffer)?;
        self.window
            .set(Region::full(self.bound.mip.0, self.bound.mip.1));
        self.region
            .set((Region::full(self.bound.width, self.bound.height), [0.0; 3]));
        Ok(())
    }
}
