//! The scene-features pass: one small record per 16x16 tile of the G-buffer, summed in
//! workgroup atomics, read back (1/85 of the frame's bytes) and summed into
//! [`SceneFeatures`] on the host. The planner reads them.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::gbuffer::GBufferViews;
use crate::timer::Timer;
use crate::util::{Pipeline, dispatch};
use ssdo_core::SsdoParams;
use ssdo_core::features::{SceneFeatures, TILE_WORDS, tile_grid};

/// The reduction, compiled and bound to one G-buffer.
pub struct FeaturesPass {
    pipeline: Pipeline,
    bind: wgpu::BindGroup,
    records: wgpu::Buffer,
    params: wgpu::Buffer,
    tiles: (u32, u32),
}

impl FeaturesPass {
    /// Compiles the pass and binds it to `gbuffer`'s level 0 and albedo.
    pub fn new(ctx: &GpuContext, gbuffer: &GBufferViews) -> Result<Self, GpuError> {
        let module = ssdo_codegen::render_features()?;
        let tiles = tile_grid(gbuffer.width, gbuffer.height);
        ctx.scoped("creating the features pass", || {
            let pipeline = Pipeline::new(ctx, "ssdo features", &module);
            let records = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("ssdo feature records"),
                size: Self::bytes(tiles),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let params =
                crate::util::uniform_buffer(ctx, "ssdo features params", &SsdoParams::default());
            use wgpu::BindingResource::TextureView as Tex;
            let bind = pipeline.bind(
                ctx,
                &[
                    ("nd", Tex(&gbuffer.nd[0])),
                    ("albedo", Tex(&gbuffer.albedo)),
                    ("color", Tex(&gbuffer.color[0])),
                    ("records", records.as_entire_binding()),
                    ("params", params.as_entire_binding()),
                ],
            );
            FeaturesPass {
                pipeline,
                bind,
                records,
                params,
                tiles,
            }
        })
    }

    fn bytes(tiles: (u32, u32)) -> u64 {
        tiles.0 as u64 * tiles.1 as u64 * TILE_WORDS as u64 * 4
    }

    /// Writes the frame's uniforms (the sky colour the sky pixels are checked against).
    pub fn set_frame(&self, queue: &wgpu::Queue, params: &SsdoParams) {
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(params));
    }

    /// Records the reduction (one workgroup per tile), timed as the given pair.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, timer: Option<(&Timer, u32)>) {
        let groups = [self.tiles.0, self.tiles.1];
        dispatch(
            encoder,
            "ssdo features",
            self.pipeline.raw(),
            &self.bind,
            groups,
            timer,
        );
    }

    /// Reads the records of the last encoded reduction back and sums them for the frame of
    /// `params` (its size must be the G-buffer's).
    pub fn read(&self, ctx: &GpuContext, params: &SsdoParams) -> Result<SceneFeatures, GpuError> {
        Ok(SceneFeatures::from_records(&self.records(ctx)?, params))
    }

    /// The last encoded reduction's records, tile by tile, row by row.
    pub fn records(&self, ctx: &GpuContext) -> Result<Vec<[u32; TILE_WORDS]>, GpuError> {
        let words = (self.tiles.0 * self.tiles.1) as usize * TILE_WORDS;
        let raw: Vec<u32> = crate::readback::read(ctx, &self.records, words, "feature records")?;
        Ok(raw
            .chunks_exact(TILE_WORDS)
            .map(|c| <[u32; TILE_WORDS]>::try_from(c).expect("chunks of TILE_WORDS"))
            .collect())
    }

    /// Runs the reduction for the frame of `params` on its own submission and returns the
    /// features.
    pub fn measure(
        &self,
        ctx: &GpuContext,
        params: &SsdoParams,
    ) -> Result<SceneFeatures, GpuError> {
        self.set_frame(&ctx.queue, params);
        ctx.scoped("measuring scene features", || {
            let mut enc = ctx.device.create_command_encoder(&Default::default());
            self.encode(&mut enc, None);
            ctx.queue.submit([enc.finish()]);
        })?;
        self.read(ctx, params)
    }
}
