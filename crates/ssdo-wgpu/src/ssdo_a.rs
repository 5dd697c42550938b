//! SSDO-A on the GPU: the pass an engine embeds. One sampling dispatch (eq. 5 and 6), then,
//! with the blur on, a horizontal and a vertical geometry-aware blur; the last dispatch writes
//! the [`Output`].

use crate::blur::{BlurBuffers, TEXEL_BYTES as BLUR_TEXEL_BYTES};
use crate::context::GpuContext;
use crate::error::GpuError;
use crate::gbuffer::GBufferViews;
use crate::output::{Output, OutputStaging, timed};
use crate::pass::SsdoPass;
use crate::texture::check_dimensions;
use crate::timer::Timer;
use crate::util::{Pipeline, dispatch, uniform_buffer};
use ssdo_codegen::render;
use ssdo_core::gbuffer::synthetic_frame;
use ssdo_core::image_pass::image_groups;
use ssdo_core::{APass, AVariant, SsdoParams, SsdoSettings};

/// SSDO-A compiled for one variant and bound to a G-buffer.
pub struct SsdoA {
    variant: AVariant,
    params: wgpu::Buffer,
    /// `(pass, pipeline)` in dispatch order.
    pipelines: Vec<(APass, Pipeline)>,
    sized: Sized,
}

/// Everything that depends on the G-buffer's size and views.
struct Sized {
    width: u32,
    height: u32,
    output: Output,
    /// The final pass's padded rows, copied into `output`.
    staging: OutputStaging,
    /// One bind group per pipeline.
    binds: Vec<wgpu::BindGroup>,
}

impl SsdoA {
    /// Compiles `variant` for this device and binds it to `gbuffer`. Refuses variants and
    /// sizes the device cannot run before any shader reaches the driver. The uniforms hold a
    /// placeholder frame until [`SsdoPass::set_frame`] is called.
    pub fn new(
        ctx: &GpuContext,
        variant: AVariant,
        gbuffer: &GBufferViews,
    ) -> Result<Self, GpuError> {
        variant
            .check(&ctx.limits)
            .map_err(|refusal| ctx.refused(variant, refusal))?;
        check_views(ctx, gbuffer)?;
        let modules = render(&ssdo_core::Variant::A(variant))?;
        let name = variant.name();
        let placeholder = SsdoParams::new(
            &synthetic_frame(gbuffer.width, gbuffer.height),
            &SsdoSettings::default(),
        );
        let (params, pipelines) = ctx.scoped(&format!("creating {name}"), || {
            let params = uniform_buffer(ctx, &format!("{name} params"), &placeholder);
            let pipelines: Vec<_> = APass::of(&variant)
                .iter()
                .zip(&modules)
                .map(|(&pass, m)| (pass, Pipeline::new(ctx, &format!("{name} {}", m.pass), m)))
                .collect();
            (params, pipelines)
        })?;
        let sized = Sized::new(ctx, &name, &params, &pipelines, gbuffer)?;
        Ok(SsdoA {
            variant,
            params,
            pipelines,
            sized,
        })
    }

    /// The variant.
    pub fn variant(&self) -> AVariant {
        self.variant
    }
}

/// Refuses views without level 0 and sizes beyond the device's texture or buffer limits.
fn check_views(ctx: &GpuContext, g: &GBufferViews) -> Result<(), GpuError> {
    check_dimensions(&ctx.limits, g.width, g.height)?;
    if g.nd.is_empty() || g.color.is_empty() {
        return Err(GpuError::Size {
            what: "G-buffer levels",
            value: format!("{} nd, {} colour", g.nd.len(), g.color.len()),
            limit: "at least level 0 of each".into(),
        });
    }
    let bytes = (g.width as u64 * g.height as u64 * BLUR_TEXEL_BYTES)
        .max(OutputStaging::bytes(g.width, g.height));
    if bytes > ctx.limits.max_storage_buffer_binding_size {
        return Err(GpuError::Size {
            what: "blur intermediate or output rows",
            value: format!(
                "{}x{} x 16 B (rows padded) = {bytes} bytes",
                g.width, g.height
            ),
            limit: format!(
                "at most {} bytes in one storage buffer binding (max_storage_buffer_binding_size of {})",
                ctx.limits.max_storage_buffer_binding_size, ctx.limits.source
            ),
        });
    }
    Ok(())
}

impl Sized {
    fn new(
        ctx: &GpuContext,
        name: &str,
        params: &wgpu::Buffer,
        pipelines: &[(APass, Pipeline)],
        g: &GBufferViews,
    ) -> Result<Self, GpuError> {
        ctx.scoped(
            &format!("binding {name} to a {}x{} G-buffer", g.width, g.height),
            || {
                let output = Output::new(ctx, g.width, g.height);
                let staging = OutputStaging::new(ctx, g.width, g.height);
                // With the blur on, the sampled values go through its buffers.
                let between =
                    (pipelines.len() > 1).then(|| BlurBuffers::new(ctx, name, g.width, g.height));
                use wgpu::BindingResource::TextureView as T;
                let mut res = vec![
                    ("params", params.as_entire_binding()),
                    ("nd", T(&g.nd[0])),
                    ("color", T(&g.color[0])),
                    ("albedo", T(&g.albedo)),
                ];
                match &between {
                    Some(b) => res.push(("raw", b.input.as_entire_binding())),
                    None => res.extend([
                        ("out_color", staging.color.as_entire_binding()),
                        ("out_indirect", staging.indirect.as_entire_binding()),
                    ]),
                }
                let mut binds = vec![pipelines[0].1.bind(ctx, &res)];
                if let (Some(b), [_, (_, h), (_, v)]) = (&between, pipelines) {
                    binds.extend(b.bind(ctx, [h, v], params, g, &staging));
                }
                Sized {
                    width: g.width,
                    height: g.height,
                    output,
                    staging,
                    binds,
                }
            },
        )
    }
}

impl SsdoPass for SsdoA {
    fn variant_name(&self) -> String {
        self.variant.name()
    }

    fn pass_names(&self) -> Vec<String> {
        self.pipelines
            .iter()
            .map(|(p, _)| p.name().to_string())
            .collect()
    }

    fn set_frame(&self, queue: &wgpu::Queue, params: &SsdoParams) {
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(params));
    }

    fn encode_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        index: u32,
        timer: Option<(&Timer, u32)>,
    ) {
        let groups = image_groups(self.sized.width, self.sized.height);
        let Some(((pass, pipeline), bind)) = self
            .pipelines
            .get(index as usize)
            .zip(self.sized.binds.get(index as usize))
        else {
            return;
        };
        let label = format!("ssdo-a {}", pass.name());
        let pipeline = pipeline.raw();
        if index as usize + 1 < self.pipelines.len() {
            dispatch(encoder, &label, pipeline, bind, groups, timer);
            return;
        }
        // The final pass writes padded rows; the copy into the output belongs to it.
        timed(encoder, &label, timer, |encoder| {
            dispatch(encoder, &label, pipeline, bind, groups, None);
            self.sized.staging.encode_copy(encoder, &self.sized.output);
        });
    }

    fn output(&self) -> &Output {
        &self.sized.output
    }

    /// Keeps the pipelines and the uniforms; call `set_frame` with the new size's frame.
    fn resize(&mut self, ctx: &GpuContext, gbuffer: &GBufferViews) -> Result<(), GpuError> {
        check_views(ctx, gbuffer)?;
        self.sized = Sized::new(
            ctx,
            &self.variant.name(),
            &self.params,
            &self.pipelines,
            gbuffer,
        )?;
        Ok(())
    }
}
