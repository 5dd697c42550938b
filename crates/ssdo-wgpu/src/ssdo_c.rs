//! SSDO-C on the GPU: the pass an engine embeds. Three dispatches a frame: the aware blur of
//! G-buffer mip `m` along x (`blur_h`, textures to a buffer of normal+depth and colour) and
//! along y (`blur_v`, to a buffer of (c_avg, D) and one of mu), then StatVO shading at full
//! resolution (`shade`, a column of pixels per invocation, into two buffers that are copied into
//! [`Output`]; the copies are recorded and timed with the shading dispatch).

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::gbuffer::GBufferViews;
use crate::output::{Output, OutputStaging, timed};
use crate::pass::SsdoPass;
use crate::timer::Timer;
use crate::util::{bind_group, compute_pipeline, dispatch, uniform_buffer};
use ssdo_codegen::ssdo_c::{BLUR_RUN, PASS_WORKGROUPS, SHADE_ROWS};
use ssdo_core::image_pass::mip_size;
use ssdo_core::{CVariant, Refusal, Region, SsdoParams, Variant};
use std::cell::Cell;

/// Bytes of one texel of the x pass's output: normal+depth and colour, two `vec4<f32>`.
const AVG_BYTES: u64 = 48;
/// Bytes of one texel of the y pass's colour output: (c_avg, D), one `vec4<f32>`.
const COLOR_D_BYTES: u64 = 16;
/// Bytes of one texel of the y pass's depth output: mu, one `f32`.
const DEPTH_BYTES: u64 = 16;
/// SSDO-C compiled for one variant and bound to one G-buffer.
pub struct SsdoC {
    variant: CVariant,
    names: Vec<String>,
    params: wgpu::Buffer,
    pipelines: [wgpu::ComputePipeline; 3],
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
    binds: [wgpu::BindGroup; 3],
    output: Output,
    /// The shading pass's colour and indirect rows, copied into `output`.
    shaded: OutputStaging,
    _buffers: [wgpu::Buffer; 3],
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
            let pipelines = [0, 1, 2].map(|i| {
                let m = &modules[i];
                compute_pipeline(ctx, &format!("{name} {}", m.pass), &m.wgsl)
            });
            (params, pipelines)
        })?;
        let bound = bind(ctx, &variant, &params, &pipelines, gbuffer)?;
        let window = Cell::new(Region::full(bound.mip.0, bound.mip.1));
        let region = Cell::new((Region::full(bound.width, bound.height), [0.0; 3]));
        Ok(SsdoC {
            variant,
            names: modules.iter().map(|m| m.pass.to_string()).collect(),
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

    /// Records dispatch `index` alone (0 `blur_h`, 1 `blur_v`, 2 `shade` with its copies into
    /// the output; others record nothing), timed as the given timer pair.
    pub fn encode_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        index: u32,
        timer: Option<(&Timer, u32)>,
    ) {
        let b = &self.bound;
        let i = index as usize;
        let label = format!("ssdo-c {}", self.names.get(i).map_or("", String::as_str));
        let window = self.window.get();
        let (w, h) = (window.width(), window.height());
        let (region, sky) = self.region.get();
        // Invocations per pass: blur runs along x, runs along y (over the window), shading
        // columns (over the region; the rest of the output is cleared to the sky).
        let invocations = match index {
            0 => [w.div_ceil(BLUR_RUN), h],
            1 => [w, h.div_ceil(BLUR_RUN)],
            2 => [region.width(), region.height().div_ceil(SHADE_ROWS)],
            _ => return,
        };
        let wg = PASS_WORKGROUPS[i];
        let groups = [
            invocations[0].div_ceil(wg[0]),
            invocations[1].div_ceil(wg[1]),
        ];
        let (pipeline, bind) = (&self.pipelines[i], &b.binds[i]);
        if index < 2 {
            dispatch(encoder, &label, pipeline, bind, groups, timer);
            return;
        }
        timed(encoder, &label, timer, |encoder| {
            dispatch(encoder, &label, pipeline, bind, groups, None);
            b.shaded.encode_finish(encoder, &b.output, region, sky);
        });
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
    pipelines: &[wgpu::ComputePipeline; 3],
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
            let shaded = OutputStaging::new(ctx, g.width, g.height);
            let output = Output::new(ctx, g.width, g.height);
            let uniforms = params.as_entire_binding();
            use wgpu::BindingResource::TextureView as Tex;
            let binds = [
                bind_group(
                    ctx,
                    "ssdo-c blur_h",
                    &pipelines[0],
                    &[
                        uniforms.clone(),
                        Tex(&g.nd[m]),
                        Tex(&g.color[m]),
                        across.as_entire_binding(),
                    ],
                ),
                bind_group(
                    ctx,
                    "ssdo-c blur_v",
                    &pipelines[1],
                    &[
                        uniforms.clone(),
                        across.as_entire_binding(),
                        color_d.as_entire_binding(),
                        depth.as_entire_binding(),
                        Tex(&g.nd[m]),
                    ],
                ),
                bind_group(
                    ctx,
                    "ssdo-c shade",
                    &pipelines[2],
                    &[
                        uniforms,
                        Tex(&g.nd[0]),
                        Tex(&g.color[0]),
                        color_d.as_entire_binding(),
                        depth.as_entire_binding(),
                        shaded.color.as_entire_binding(),
                        shaded.indirect.as_entire_binding(),
                        Tex(&g.albedo),
                    ],
                ),
            ];
            Bound {
                width: g.width,
                height: g.height,
                mip: (mw, mh),
                binds,
                output,
                shaded,
                _buffers: [across, color_d, depth],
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
        self.names.clone()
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
