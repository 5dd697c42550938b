//! The interface every method pass offers an engine: create from a device, a variant and the
//! G-buffer's views; set the frame's uniforms; encode into the engine's own encoder; resize.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::gbuffer::GBufferViews;
use crate::output::Output;
use crate::timer::Timer;
use ssdo_core::{MethodOutput, SsdoParams};

/// One method's passes, compiled and bound.
pub trait SsdoPass {
    /// The variant's stable name.
    fn variant_name(&self) -> String;
    /// Names of the compute dispatches in the order `encode` records them (one timer pair each).
    fn pass_names(&self) -> Vec<String>;
    /// Writes the frame's uniforms (camera, lights, scalar settings).
    fn set_frame(&self, queue: &wgpu::Queue, params: &SsdoParams);
    /// Records dispatch `index` alone (`0..pass_names().len()`), timed as the given pair.
    fn encode_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        index: u32,
        timer: Option<(&Timer, u32)>,
    );
    /// Records every dispatch in order; with a timer, dispatch `i` is timed as pair `first + i`.
    fn encode(&self, encoder: &mut wgpu::CommandEncoder, timer: Option<(&Timer, u32)>) {
        for i in 0..self.pass_names().len() as u32 {
            self.encode_pass(encoder, i, timer.map(|(t, first)| (t, first + i)));
        }
    }
    /// The output textures.
    fn output(&self) -> &Output;
    /// Rebinds to a G-buffer of another size (recreates size-dependent resources); the
    /// uniforms are kept, so call `set_frame` with the new size's frame before encoding.
    fn resize(&mut self, ctx: &GpuContext, gbuffer: &GBufferViews) -> Result<(), GpuError>;
}

/// One frame of `pass` with `params`: the uniforms written, every dispatch submitted inside an
/// error scope, waited for, and the output read back.
pub fn run_frame(
    ctx: &GpuContext,
    pass: &dyn SsdoPass,
    params: &SsdoParams,
) -> Result<MethodOutput, GpuError> {
    pass.set_frame(&ctx.queue, params);
    ctx.scoped(&format!("running {}", pass.variant_name()), || {
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        pass.encode(&mut enc, None);
        ctx.queue.submit([enc.finish()]);
    })?;
    ctx.wait()?;
    pass.output().read(ctx)
}
