//! A method pass that plans itself: each frame it measures the G-buffer's features (a small
//! reduction, read back), re-plans with hysteresis ([`Planner`]) and rebuilds its pass only
//! when the planned variant changes. The region and the mean colour follow every frame.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::features::FeaturesPass;
use crate::gbuffer::GBufferViews;
use crate::methods;
use crate::pass::SsdoPass;
use ssdo_core::plan::{Plan, Planner, Quality};
use ssdo_core::{SsdoParams, Variant};

/// A planned pass of one method.
pub struct PlannedPass {
    planner: Planner,
    features: FeaturesPass,
    pass: Box<dyn SsdoPass>,
    variant: Variant,
}

/// What [`PlannedPass::prepare`] decided for a frame.
#[derive(Debug, Clone)]
pub struct PlannedFrame {
    /// The frame's plan.
    pub plan: Plan,
    /// Whether the variant changed (the pass was rebuilt).
    pub switched: bool,
}

impl PlannedPass {
    /// Plans `full` (a B or C variant; others run as they are) on this device at `quality`.
    pub fn new(
        ctx: &GpuContext,
        full: Variant,
        quality: Quality,
        gbuffer: &GBufferViews,
    ) -> Result<Self, GpuError> {
        Ok(PlannedPass {
            planner: Planner::new(full, ctx.limits.clone(), quality),
            features: FeaturesPass::new(ctx, gbuffer)?,
            pass: methods::create(ctx, &full, gbuffer)?,
            variant: full,
        })
    }

    /// Measures this frame's features (the G-buffer must hold the frame), re-plans, rebuilds
    /// the pass if the variant changed and writes the planned uniforms. Encode
    /// [`PlannedPass::pass`] afterwards.
    pub fn prepare(
        &mut self,
        ctx: &GpuContext,
        gbuffer: &GBufferViews,
        params: &SsdoParams,
    ) -> Result<PlannedFrame, GpuError> {
        let features = self.features.measure(ctx, params)?;
        let (plan, switched) = self.planner.update(&features);
        let plan = plan.clone();
        if plan.planned != self.variant {
            self.pass = methods::create(ctx, &plan.planned, gbuffer)?;
            self.variant = plan.planned;
        }
        self.pass.set_frame(&ctx.queue, &plan.params(params));
        Ok(PlannedFrame { plan, switched })
    }

    /// The pass of the current plan.
    pub fn pass(&self) -> &dyn SsdoPass {
        self.pass.as_ref()
    }

    /// Variant changes so far.
    pub fn switches(&self) -> u64 {
        self.planner.switches()
    }
}
