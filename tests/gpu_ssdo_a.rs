//! SSDO-A on the GPU against its f64 reference (`ssdo_core::reference_a`), on fresh synthetic
//! G-buffers, and what it does with NaN and infinite depth.
//!
//! Norm and tolerance: over every channel of both output textures, `rms <= RMS_MAX`, and at
//! most `OUTLIER_MAX` of the pixels may differ by more than `TOLERANCE` in any channel. The
//! outliers are real discontinuities, not drift: a sample's texel (`floor` of its projected
//! position) and its depth comparisons can flip between f32 and f64 when they sit on a
//! boundary, which moves that pixel's visibility by a whole sample weight (up to 2/N) and its
//! bounce by a whole sender; the blur then spreads such a flip over its taps.

use ssdo_core::gbuffer::{GBufferData, is_sky, synthetic, synthetic_frame};
use ssdo_core::reference_a::reference;
use ssdo_core::{
    AVariant, FrameInfo, MethodOutput, OutputError, Rotation, SsdoParams, SsdoSettings,
};
use ssdo_tests::{fresh_seed, gpu, synthetic_gbuffer};
use ssdo_wgpu::ssdo_a::SsdoA;
use ssdo_wgpu::{GBuffer, GpuContext, SsdoPass};

/// Per-channel tolerance the outlier count uses, beyond one f16 step of the value (the outputs'
/// storage rounding): f32 arithmetic on values of order 1 drifts by about 1e-6; 1e-3 is far above that and far below one sample's weight (>= 1/32 of 2/N).
const TOLERANCE: f64 = ssdo_core::Bounds::A.channel;
/// Largest RMS difference over all channels: outliers included, they stay a small share.
const RMS_MAX: f64 = ssdo_core::Bounds::A.rms;
/// Largest fraction of outlier pixels (measured: see the report printed by each check).
const OUTLIER_MAX: f64 = ssdo_core::Bounds::A.outliers;

/// Runs a pass once with `params` and reads its output back.
fn run(ctx: &GpuContext, pass: &SsdoA, params: &SsdoParams) -> MethodOutput {
    pass.set_frame(&ctx.queue, params);
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    pass.encode(&mut encoder, None);
    ctx.queue.submit([encoder.finish()]);
    ctx.wait().expect("GPU work finishes");
    pass.output().read(ctx).expect("output readback")
}

/// Asserts the comparison's bounds, with the label, the variant and the numbers in the message.
fn assert_close(e: &OutputError, what: &str) {
    assert_eq!(e.non_finite, 0, "{what}: {e:?}");
    assert!(
        e.rms <= RMS_MAX,
        "{what}: rms {} > {RMS_MAX} ({e:?})",
        e.rms
    );
    assert!(
        e.outlier_fraction <= OUTLIER_MAX,
        "{what}: outlier fraction {} > {OUTLIER_MAX} ({e:?})",
        e.outlier_fraction
    );
}

/// SSDO-A of `variant` on `gbuffer` (whose contents, read back, are `data`) against the f64
/// reference with the same uniforms; panics past the bounds, returns the GPU output.
fn check(
    ctx: &GpuContext,
    gbuffer: &GBuffer,
    data: &GBufferData,
    frame: &FrameInfo,
    variant: AVariant,
    label: &str,
) -> MethodOutput {
    let what = format!("{label} {variant} {}x{}", gbuffer.width, gbuffer.height);
    let params = SsdoParams::new(frame, &SsdoSettings::default());
    let pass = SsdoA::new(ctx, variant, gbuffer.views()).expect("SsdoA");
    assert_eq!(
        pass.pass_names().len() as u32,
        variant.dispatches(),
        "{what}"
    );
    let got = run(ctx, &pass, &params);
    let want = reference(&params, data, &variant);
    let e = OutputError::between(&got, &want, TOLERANCE);
    let geo = want
        .color
        .iter()
        .zip(&data.levels[0].nd)
        .filter(|(_, t)| !is_sky(t[3]));
    let (mut n, mut vis, mut occluded, mut bounce) = (0usize, 0.0f64, 0usize, 0.0f64);
    for (c, _) in geo {
        n += 1;
        vis += c[3] as f64;
        occluded += (c[3] < 0.99) as usize;
    }
    for i in &want.indirect {
        bounce += (i[0] + i[1] + i[2]) as f64;
    }
    eprintln!(
        "{what}: mean vis {:.3}, occluded {:.3}, mean bounce {:.4}; {e:?}",
        vis / n as f64,
        occluded as f64 / n as f64,
        bounce / want.indirect.len() as f64 / 3.0
    );
    assert_close(&e, &what);
    got
}

/// A fresh synthetic G-buffer and its frame.
fn synthetic_case(
    ctx: &GpuContext,
    w: u32,
    h: u32,
    seed: u64,
) -> (GBuffer, GBufferData, FrameInfo) {
    let (g, data) = synthetic_gbuffer(ctx, w, h, seed);
    (g, data, synthetic_frame(w, h))
}

#[test]
fn default_variant_matches_the_reference_and_occludes() {
    let Some(ctx) = gpu() else { return };
    let seed = fresh_seed();
    for (w, h) in [(64, 48), (45, 31)] {
        let (g, data, frame) = synthetic_case(&ctx, w, h, seed);
        check(&ctx, &g, &data, &frame, AVariant::default(), "synthetic");
        // The comparison is not vacuous: the scene is occluded and bounces somewhere.
        let params = SsdoParams::new(&frame, &SsdoSettings::default());
        let want = reference(&params, &data, &AVariant::default());
        let dark = want.color.iter().filter(|c| c[3] < 0.9).count();
        let lit = want
            .indirect
            .iter()
            .filter(|i| i[0] + i[1] + i[2] > 1e-3)
            .count();
        assert!(
            dark > 0 && lit > 0,
            "{w}x{h}: {dark} occluded, {lit} bounce pixels"
        );
    }
}

#[test]
fn every_rotation_blur_and_sample_count_matches_the_reference() {
    let Some(ctx) = gpu() else { return };
    let seed = fresh_seed();
    let variants = [
        (4, Rotation::None, 0),
        (32, Rotation::None, 9),
        (32, Rotation::Interleaved4, 0),
        (4, Rotation::Interleaved4, 9),
        (4, Rotation::Hash, 0),
        (32, Rotation::Hash, 9),
        (16, Rotation::Hash, 3),
    ];
    for (w, h) in [(64, 48), (45, 31)] {
        let (g, data, frame) = synthetic_case(&ctx, w, h, seed ^ w as u64);
        for (samples, rotation, blur) in variants {
            check(
                &ctx,
                &g,
                &data,
                &frame,
                AVariant {
                    samples,
                    rotation,
                    blur,
                },
                "synthetic",
            );
        }
    }
}

#[test]
fn nan_and_infinite_depth_are_sky_and_never_nan() {
    let Some(ctx) = gpu() else { return };
    let (w, h) = (45, 31);
    let mut data = synthetic(w, h, fresh_seed());
    let l0 = &mut data.levels[0];
    let mut bad = Vec::new();
    for y in 14..19 {
        for x in 20..25 {
            let i = l0.index(x, y);
            let d = if (x + y) % 2 == 0 {
                f32::NAN
            } else {
                f32::INFINITY
            };
            l0.nd[i] = [f32::NAN, f32::NAN, f32::NAN, d];
            bad.push(i);
        }
    }
    let g = GBuffer::new(&ctx, w, h).unwrap();
    g.upload(&ctx, &data).unwrap();
    let back = g.read(&ctx).unwrap();
    let frame = synthetic_frame(w, h);
    for variant in [
        AVariant::default(),
        AVariant {
            blur: 0,
            ..Default::default()
        },
        AVariant {
            samples: 32,
            rotation: Rotation::Hash,
            blur: 9,
        },
    ] {
        let out = check(&ctx, &g, &back, &frame, variant, "nan+inf");
        for i in 0..out.color.len() {
            assert!(
                out.color[i]
                    .iter()
                    .chain(&out.indirect[i])
                    .all(|v| v.is_finite()),
                "{variant} pixel {i}"
            );
        }
        for &i in &bad {
            assert!(is_sky(back.levels[0].nd[i][3]));
            let c = back.levels[0].color[i];
            assert_eq!(out.color[i], [c[0], c[1], c[2], 1.0], "{variant} pixel {i}");
            assert_eq!(out.indirect[i], [0.0; 4], "{variant} pixel {i}");
        }
    }
}

#[test]
fn resize_rebinds_to_a_g_buffer_of_another_size() {
    let Some(ctx) = gpu() else { return };
    let seed = fresh_seed();
    let (small, _, _) = synthetic_case(&ctx, 45, 31, seed);
    let (g, data, frame) = synthetic_case(&ctx, 64, 48, seed);
    let variant = AVariant::default();
    let mut pass = SsdoA::new(&ctx, variant, small.views()).unwrap();
    pass.resize(&ctx, g.views()).unwrap();
    let params = SsdoParams::new(&frame, &SsdoSettings::default());
    let got = run(&ctx, &pass, &params);
    assert_eq!((got.width, got.height), (64, 48));
    let e = OutputError::between(&got, &reference(&params, &data, &variant), TOLERANCE);
    assert_close(&e, "resized");
}

/// Every built-in scene, rasterised at 96x64, under the same bounds as the synthetic inputs;
/// the scenes must also show occlusion and a bounce somewhere (the cornell walls bleed).
#[test]
fn every_builtin_scene_matches_the_reference() {
    let Some(ctx) = gpu() else { return };
    for name in ssdo_scenes::BUILTIN_NAMES {
        let (g, data, frame) = ssdo_tests::scene_gbuffer(&ctx, name, 96, 64);
        let out = check(&ctx, &g, &data, &frame, AVariant::default(), name);
        assert!(
            out.color.iter().any(|c| c[3] < 0.9),
            "{name}: nothing occluded"
        );
        assert!(
            out.indirect.iter().any(|c| c[0] + c[1] + c[2] > 1e-3),
            "{name}: no bounce"
        );
    }
}
