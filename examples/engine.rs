//! An engine-style integration: the engine owns the wgpu device and the frame loop; the
//! toolkit contributes a G-buffer raster pass and one SSDO method pass, both recorded into
//! the engine's own command encoder each frame. Halfway through, the window "resizes".
//!
//! Run: `cargo run -p ssdo-examples --example engine -- [VARIANT]` (default: SSDO-C's). The
//! example uses `ssdo-wgpu` without its `generate` feature, as an engine would: built on its
//! own (`-p ssdo-examples`), only the shipped variants run, from modules compiled in.

use ssdo_core::{CVariant, SsdoParams, SsdoSettings, Variant};
use ssdo_wgpu::{GBuffer, GpuContext, SceneRaster, methods};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // 1. The engine's own device, created with the adapter's own limits.
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = pollster::block_on(instance.request_adapter(&Default::default()))?;
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("engine"),
        required_limits: adapter.limits(),
        ..Default::default()
    }))?;
    let ctx = GpuContext::from_device(adapter, device, queue);
    println!("adapter: {}", ctx.name());

    // 2. The variant: any method's name, or SSDO-C's default.
    let variant = match std::env::args().nth(1) {
        Some(name) => Variant::parse(&name)?,
        None => Variant::C(CVariant::default()),
    };

    // 3. Scene geometry and the toolkit's passes, created once.
    let mut scene = ssdo_scenes::builtin("contact")?;
    let raster = SceneRaster::new(&ctx, &scene.mesh_data(), scene.sky.to_array())?;
    let (mut width, mut height) = (640, 360);
    let mut gbuffer = GBuffer::new(&ctx, width, height)?;
    let mut pass = methods::create(&ctx, &variant, gbuffer.views())?;
    // The variant's method's defaults, at the scene's own radius.
    let method = methods::method_of(&variant).unwrap_or(ssdo_core::Method::None);
    let settings = SsdoSettings::for_method(method).with_scene_radius(scene.reach().0);
    let centre = scene.camera.target;
    let offset = scene.camera.eye - centre;

    for frame_index in 0..8 {
        if frame_index == 4 {
            // The window resized: new G-buffer, the method pass rebinds to it.
            (width, height) = (800, 450);
            gbuffer = GBuffer::new(&ctx, width, height)?;
            pass.resize(&ctx, gbuffer.views())?;
        }
        // Per frame: orbit the camera, write uniforms, record everything into one encoder.
        let angle = frame_index as f32 * 0.15;
        scene.camera.eye = centre + glam::Quat::from_rotation_y(angle) * offset;
        let frame = scene.frame(width, height);
        raster.set_frame(&ctx.queue, &frame);
        pass.set_frame(&ctx.queue, &SsdoParams::new(&frame.info, &settings));
        let start = Instant::now();
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        raster.encode(&mut encoder, &gbuffer);
        pass.encode(&mut encoder, None);
        // ... the engine would composite `pass.output().color` here ...
        ctx.queue.submit([encoder.finish()]);
        ctx.wait()?;
        println!(
            "frame {frame_index}: {width}x{height}, {} dispatches, {:.2} ms (wall clock, G-buffer included)",
            pass.pass_names().len(),
            start.elapsed().as_secs_f64() * 1e3
        );
    }
    let out = pass.output().read(&ctx)?;
    let mean_visibility =
        out.color.iter().map(|c| c[3] as f64).sum::<f64>() / out.color.len() as f64;
    println!(
        "{}: mean visibility {mean_visibility:.3} over the last frame",
        pass.variant_name()
    );
    Ok(())
}
