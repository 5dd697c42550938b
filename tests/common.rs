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
    let frame = scene.frame(width, height);
    let g = ssdo_wgpu::rasterise(ctx, &scene.mesh_data(), &frame).expect("raster");
    let back = g.read(ctx).expect("readback");
    (g, back, frame.info)
}

/// Runs one frame of a method variant on `gbuffer` (whose read-back contents are `data`) with
/// the default settings for `frame`, and holds it to its f64 reference under the variant's
/// [`ssdo_core::Bounds`] (a tolerance struct: per-channel outlier threshold, RMS, outlier
/// share): no non-finite value, every bound met, the numbers in the panic message. The one
/// runner every method's GPU test uses. Returns the GPU output, the reference and the error.
pub fn check_method(
    ctx: &GpuContext,
    gbuffer: &ssdo_wgpu::GBuffer,
    data: &ssdo_core::gbuffer::GBufferData,
    frame: &ssdo_core::FrameInfo,
    variant: &ssdo_core::Variant,
    label: &str,
) -> (
    ssdo_core::MethodOutput,
    ssdo_core::MethodOutput,
    ssdo_core::OutputError,
) {
    let params = ssdo_core::SsdoParams::new(frame, &ssdo_core::SsdoSettings::default());
    check_method_with(ctx, gbuffer, data, &params, variant, label)
}

/// [`check_method`] with the frame's uniforms given.
pub fn check_method_with(
    ctx: &GpuContext,
    gbuffer: &ssdo_wgpu::GBuffer,
    data: &ssdo_core::gbuffer::GBufferData,
    params: &ssdo_core::SsdoParams,
    variant: &ssdo_core::Variant,
    label: &str,
) -> (
    ssdo_core::MethodOutput,
    ssdo_core::MethodOutput,
    ssdo_core::OutputError,
) {
    let what = format!("{label} {variant} {}x{}", gbuffer.width, gbuffer.height);
    let bounds = ssdo_core::Bounds::for_variant(variant)
        .unwrap_or_else(|| panic!("{what}: not a method variant"));
    let pass = ssdo_wgpu::methods::create(ctx, variant, gbuffer.views())
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    let got =
        ssdo_wgpu::run_frame(ctx, pass.as_ref(), params).unwrap_or_else(|e| panic!("{what}: {e}"));
    let want = ssdo_core::references::run(variant, data, params)
        .expect("a method variant")
        .unwrap_or_else(|e| panic!("{what}: reference refused: {e}"));
    let e = ssdo_core::OutputError::between(&got, &want, bounds.channel);
    eprintln!("{what}: {e:?}");
    let gpu_finite = got
        .color
        .iter()
        .chain(&got.indirect)
        .all(|t| t.iter().all(|x| x.is_finite()));
    assert!(
        gpu_finite && e.non_finite == 0,
        "{what}: non-finite output ({e:?})"
    );
    assert!(
        e.rms <= bounds.rms,
        "{what}: rms {} > {} ({e:?})",
        e.rms,
        bounds.rms
    );
    assert!(
        e.outlier_fraction <= bounds.outliers,
        "{what}: outlier fraction {} > {} ({e:?})",
        e.outlier_fraction,
        bounds.outliers
    );
    (got, want, e)
}
