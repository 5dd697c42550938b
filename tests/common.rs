//! Shared helpers of the integration tests.

use ssdo_wgpu::GpuContext;

/// Environment variable that makes GPU tests fail instead of skipping without an adapter
/// (`cargo xtask test` and CI set it).
pub const REQUIRE: &str = "SSDO_REQUIRE_ADAPTER";

/// The first adapter; `None` (test skipped, with a note) when there is none and
/// `SSDO_REQUIRE_ADAPTER` is unset; a panic when it is set.
pub fn gpu() -> Option<GpuContext> {
    match GpuContext::new(None) {
        Ok(ctx) => Some(ctx),
        Err(e) if std::env::var_os(REQUIRE).is_some() => panic!("{REQUIRE} is set but: {e}"),
        Err(e) => {
            eprintln!("skipping GPU test (set {REQUIRE}=1 to fail instead): {e}");
            None
        }
    }
}

/// A synthetic G-buffer drawn fresh from `seed`, uploaded, with its mips built on the GPU,
/// and what the GPU holds read back (the input of every f64 reference).
pub fn synthetic_gbuffer(
    ctx: &GpuContext,
    width: u32,
    height: u32,
    seed: u64,
) -> (ssdo_wgpu::GBuffer, ssdo_core::gbuffer::GBufferData) {
    let data = ssdo_core::gbuffer::synthetic(width, height, seed);
    let g = ssdo_wgpu::GBuffer::new(ctx, width, height).expect("G-buffer");
    g.upload(ctx, &data).expect("upload");
    let back = g.read(ctx).expect("readback");
    (g, back)
}

/// A seed that differs from run to run (printed so a failure can be replayed with
/// `SSDO_TEST_SEED`).
pub fn fresh_seed() -> u64 {
    if let Some(s) = std::env::var("SSDO_TEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        return s;
    }
    let s = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(1);
    eprintln!("seed {s} (replay with SSDO_TEST_SEED={s})");
    s
}

/// A built-in scene rasterised at a size, with its mips, what the GPU holds read back, and
/// the frame the methods need.
pub fn scene_gbuffer(
    ctx: &GpuContext,
    name: &str,
    width: u32,
    height: u32,
) -> (
    ssdo_wgpu::GBuffer,
    ssdo_core::gbuffer::GBufferData,
    ssdo_core::FrameInfo,
) {
    let scene = ssdo_scenes::builtin(name).expect("built-in scene");
    let (g, frame) = ssdo_wgpu::render_scene(ctx, &scene, width, height).expect("raster");
    let back = g.read(ctx).expect("readback");
    (g, back, frame.info)
}
