//! The stage a command runs the methods on: one scene at one size on one adapter, its
//! G-buffer rasterised, read back where the command needs the texels, and the ray-traced
//! truth of the same view where it judges against it. Every command builds its stages here,
//! so scene, rasterisation, read-back and truth are set up in one place.

use crate::failure::Failure;
use crate::judge::{Judgement, TruthBudget, TruthFrame, judge, truth_frame};
use ssdo_core::features::SceneFeatures;
use ssdo_core::gbuffer::GBufferData;
use ssdo_core::{FrameInfo, MethodOutput, SsdoParams, Variant};
use ssdo_scenes::{Scene, TruthCache};
use ssdo_wgpu::{ExternalPass, ExternalShader, FeaturesPass, GBuffer, GpuContext, methods};

/// One scene at one size, rasterised on one adapter, with what has been read or traced.
pub struct Stage<'a> {
    /// The adapter.
    pub ctx: &'a GpuContext,
    /// The scene, camera and light as the command set them.
    pub scene: Scene,
    /// Width and height.
    pub size: (u32, u32),
    /// The frame's camera and light, as the uniforms take them.
    pub frame: FrameInfo,
    /// The G-buffer on the GPU, which the methods' passes read.
    pub gbuffer: GBuffer,
    /// The G-buffer read back ([`Stage::read`]).
    pub data: Option<GBufferData>,
    /// The ray-traced truth of the same view ([`Stage::trace`]).
    pub truth: Option<TruthFrame>,
}

impl<'a> Stage<'a> {
    /// `scene` rasterised at `size` (nothing read back yet).
    pub fn new(ctx: &'a GpuContext, scene: Scene, size: (u32, u32)) -> Result<Self, Failure> {
        let frame = scene.frame(size.0, size.1);
        let gbuffer = ssdo_wgpu::rasterise(ctx, &scene.mesh_data(), &frame)?;
        Ok(Stage {
            ctx,
            scene,
            size,
            frame: frame.info,
            gbuffer,
            data: None,
            truth: None,
        })
    }

    /// `scene` rasterised at `size` and read back.
    pub fn read_back(ctx: &'a GpuContext, scene: Scene, size: (u32, u32)) -> Result<Self, Failure> {
        let mut s = Stage::new(ctx, scene, size)?;
        s.read()?;
        Ok(s)
    }

    /// Reads the G-buffer back (once).
    pub fn read(&mut self) -> Result<&GBufferData, Failure> {
        if self.data.is_none() {
            self.data = Some(self.gbuffer.read(self.ctx)?);
        }
        Ok(self.data())
    }

    /// Traces the truth of the view with radius `radius`, from `cache` where it is there
    /// (reads the G-buffer back first: it decides which pixels are compared).
    pub fn trace(
        &mut self,
        cache: &TruthCache,
        radius: f32,
        budget: TruthBudget,
    ) -> Result<&TruthFrame, Failure> {
        self.read()?;
        let truth = truth_frame(cache, &self.scene, self.size, radius, budget, self.data())?;
        Ok(self.truth.insert(truth))
    }

    /// The G-buffer as read back.
    pub fn data(&self) -> &GBufferData {
        self.data.as_ref().expect("the stage is read back")
    }

    /// The truth as traced.
    pub fn truth(&self) -> &TruthFrame {
        self.truth.as_ref().expect("the stage is traced")
    }

    /// The `none` output of this G-buffer judged against the truth.
    pub fn judge_none(&self) -> Result<Judgement, Failure> {
        Ok(judge(&none_output(self.data()), self.truth())?.0)
    }

    /// The frame's features, measured on the GPU.
    pub fn features(&self, params: &SsdoParams) -> Result<SceneFeatures, Failure> {
        Ok(FeaturesPass::new(self.ctx, self.gbuffer.views())?.measure(self.ctx, params)?)
    }

    /// One frame of `variant` (or of `none`), read back.
    pub fn run_method(
        &self,
        params: &SsdoParams,
        variant: Option<&Variant>,
    ) -> Result<MethodOutput, Failure> {
        let Some(v) = variant else {
            return Ok(none_output(self.data()));
        };
        let pass = methods::create(self.ctx, v, self.gbuffer.views())?;
        // A colour-free variant (`-nocolor`) reads the frame's mean colour.
        let params = if v.reads_mean_color() {
            SceneFeatures::of_gbuffer(self.data(), params).with_mean_color(params)
        } else {
            *params
        };
        Ok(ssdo_wgpu::run_frame(self.ctx, pass.as_ref(), &params)?)
    }

    /// One frame of an `--external` shader, read back.
    pub fn run_external(
        &self,
        params: &SsdoParams,
        shader: &ExternalShader,
    ) -> Result<MethodOutput, Failure> {
        let pass = ExternalPass::new(self.ctx, shader, self.gbuffer.views())?;
        Ok(ssdo_wgpu::run_frame(self.ctx, &pass, params)?)
    }
}

/// The `none` output: the G-buffer's colour, visibility 1, no bounce.
pub fn none_output(data: &GBufferData) -> MethodOutput {
    let l0 = &data.levels[0];
    MethodOutput {
        width: l0.width,
        height: l0.height,
        color: l0.color.iter().map(|c| [c[0], c[1], c[2], 1.0]).collect(),
        indirect: vec![[0.0; 4]; l0.color.len()],
    }
}
