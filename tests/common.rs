//! Shared helpers of the integration tests.

use ssdo_wgpu::GpuContext;

/// Environment variable that makes GPU tests fail instead of skipping without an adapter
/// (`cargo xtask test` and CI set it; the GPU harness, `tests/gpu/harness.rs`, reads it).
pub const REQUIRE: &str = "SSDO_REQUIRE_ADAPTER";

thread_local! {
    static TEST_NAME: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// Names the test running on this thread, for [`test_seed`] (the GPU harness calls it with
/// the test's function name, the name libtest gave its thread).
pub fn set_test_name(name: &str) {
    TEST_NAME.with(|n| *n.borrow_mut() = Some(name.to_string()));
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

/// The test's seed: fixed per test (a hash of the test's name: the one [`set_test_name`]
/// gave, else its thread's, which libtest names after the test), so a run is repeatable; printed, so a failure names it. `SSDO_TEST_SEED=N`
/// replays seed N in every test; `SSDO_TEST_SEED=random` draws one from the clock (a soak run).
pub fn test_seed() -> u64 {
    let s = match std::env::var("SSDO_TEST_SEED").ok().as_deref() {
        Some("random") => std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or(1),
        Some(n) => n
            .parse()
            .unwrap_or_else(|_| panic!("SSDO_TEST_SEED={n}: a u64 or `random`")),
        None => {
            // FNV-1a of the test's name: stable across runs and platforms.
            let name = TEST_NAME
                .with(|n| n.borrow().clone())
                .unwrap_or_else(|| std::thread::current().name().unwrap_or("main").to_string());
            name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
                (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
            })
        }
    };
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

/// With `SSDO_TEST_ERRORS=FILE`, appends one line per comparison (variant, size, rms, largest
/// difference, outlier fraction) to FILE: the measured levels `ssdo_core::Bounds` is set from
/// (`docs/tolerances.md`).
pub fn record(variant: &ssdo_core::Variant, w: u32, h: u32, e: &ssdo_core::OutputError) {
    use std::io::Write as _;
    let Some(path) = std::env::var_os("SSDO_TEST_ERRORS") else {
        return;
    };
    let line = format!(
        "{} {w}x{h} rms={:e} max_abs={:e} outliers={:e}\n",
        variant.name(),
        e.rms,
        e.max_abs,
        e.outlier_fraction
    );
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path);
    if let Ok(mut f) = file {
        let _ = f.write_all(line.as_bytes());
    }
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
    let want = ssdo_core::reference::run(variant, data, params)
        .expect("a method variant")
        .unwrap_or_else(|e| panic!("{what}: reference refused: {e}"));
    let e = ssdo_core::OutputError::between(&got, &want, bounds.channel);
    eprintln!("{what}: {e:?}");
    record(variant, gbuffer.width, gbuffer.height, &e);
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
