//! SSDO-A on the GPU against its f64 reference (`ssdo_core::reference::a`), on fresh synthetic
//! G-buffers and the built-in scenes, and what it does with NaN and infinite depth. The
//! variants of `tests/cases/ssdo_a.toml` run in `cases.rs` under the same bounds.
//!
//! Norm and tolerance (`bounds`): over every channel of both output textures, `rms <=
//! bounds.rms`, and at most `bounds.outliers` of the pixels may differ by more than
//! `bounds.channel` in any channel. The
//! outliers are real discontinuities, not drift: a sample's texel (`floor` of its projected
//! position) and its depth comparisons can flip between f32 and f64 when they sit on a
//! boundary, which moves that pixel's visibility by a whole sample weight (up to 2/N) and its
//! bounce by a whole sender; the blur then spreads such a flip over its taps.

use crate::harness::GpuTest;
use ssdo_core::gbuffer::{GBufferData, is_sky, synthetic, synthetic_frame};
use ssdo_core::reference::a::reference;
use ssdo_core::{
    AVariant, FrameInfo, MethodOutput, OutputError, Rotation, SsdoParams, SsdoSettings, Variant,
};
use ssdo_tests::{check_method, synthetic_gbuffer, test_seed};
use ssdo_wgpu::ssdo_a::SsdoA;
use ssdo_wgpu::{GBuffer, GpuContext, SsdoPass, run_frame};

/// This module's GPU tests (`harness.rs`).
pub fn tests() -> Vec<GpuTest> {
    vec![
        crate::gpu_test!(default_variant_matches_the_reference_and_occludes),
        crate::gpu_test!(nan_and_infinite_depth_are_sky_and_never_nan),
        crate::gpu_test!(resize_rebinds_to_a_g_buffer_of_another_size),
        crate::gpu_test!(every_builtin_scene_matches_the_reference),
    ]
}

/// SSDO-A's bounds (`ssdo_core::Bounds::for_variant`: `A`, or `A_MARCHED` for marched
/// directions): the per-channel outlier threshold beyond one f16 step of the value (f32
/// arithmetic on values of order 1 drifts by about 1e-6; 1e-3 is far above that and far below
/// one sample's weight, >= 1/32 of 2/N), the RMS over all channels (outliers included, they
/// stay a small share) and the share of outlier pixels.
fn bounds(v: AVariant) -> ssdo_core::Bounds {
    ssdo_core::Bounds::for_variant(&Variant::A(v)).expect("a method variant")
}

/// SSDO-A of `variant` on `gbuffer` (whose contents, read back, are `data`) against the f64
/// reference with the same uniforms ([`ssdo_tests::check_method`]); panics past the bounds,
/// returns the GPU output. Prints the reference's mean visibility, occluded share and bounce.
fn check(
    ctx: &GpuContext,
    gbuffer: &GBuffer,
    data: &GBufferData,
    frame: &FrameInfo,
    variant: AVariant,
    label: &str,
) -> MethodOutput {
    let (got, want, _) = check_method(ctx, gbuffer, data, frame, &Variant::A(variant), label);
    let geo = want
        .color
        .iter()
        .zip(&data.levels[0].nd)
        .filter(|(_, t)| !is_sky(t[3]));
    let (mut n, mut vis, mut occluded) = (0usize, 0.0f64, 0usize);
    for (c, _) in geo {
        n += 1;
        vis += c[3] as f64;
        occluded += (c[3] < 0.99) as usize;
    }
    let bounce: f64 = want
        .indirect
        .iter()
        .map(|i| (i[0] + i[1] + i[2]) as f64)
        .sum();
    eprintln!(
        "{label} {variant}: mean vis {:.3}, occluded {:.3}, mean bounce {:.4}",
        vis / n.max(1) as f64,
        occluded as f64 / n.max(1) as f64,
        bounce / want.indirect.len() as f64 / 3.0
    );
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

fn default_variant_matches_the_reference_and_occludes(ctx: &GpuContext) {
    let seed = test_seed();
    for (w, h) in [(64, 48), (45, 31)] {
        let (g, data, frame) = synthetic_case(ctx, w, h, seed);
        check(ctx, &g, &data, &frame, AVariant::default(), "synthetic");
        // The comparison is not vacuous: the scene is occluded and bounces somewhere.
        let params = SsdoParams::new(&frame, &SsdoSettings::default());
        let want = reference(&data, &params, &AVariant::default()).unwrap();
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

fn nan_and_infinite_depth_are_sky_and_never_nan(ctx: &GpuContext) {
    let (w, h) = (45, 31);
    let mut data = synthetic(w, h, test_seed());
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
    let g = GBuffer::new(ctx, w, h).unwrap();
    g.upload(ctx, &data).unwrap();
    let back = g.read(ctx).unwrap();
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
            march: 0,
        },
    ] {
        let out = check(ctx, &g, &back, &frame, variant, "nan+inf");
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

fn resize_rebinds_to_a_g_buffer_of_another_size(ctx: &GpuContext) {
    let seed = test_seed();
    let (small, _, _) = synthetic_case(ctx, 45, 31, seed);
    let (g, data, frame) = synthetic_case(ctx, 64, 48, seed);
    let variant = AVariant::default();
    let mut pass = SsdoA::new(ctx, variant, small.views()).unwrap();
    assert_eq!(pass.pass_names().len() as u32, variant.dispatches());
    pass.resize(ctx, g.views()).unwrap();
    let params = SsdoParams::new(&frame, &SsdoSettings::default());
    let got = run_frame(ctx, &pass, &params).unwrap();
    assert_eq!((got.width, got.height), (64, 48));
    let want = reference(&data, &params, &variant).unwrap();
    let e = OutputError::between(&got, &want, bounds(variant).channel);
    ssdo_tests::record(&Variant::A(variant), 64, 48, &e);
    assert!(bounds(variant).hold(&e), "resized: {e:?}");
}

/// Every built-in scene, rasterised at 96x64, under the same bounds as the synthetic inputs;
/// the scenes must also show occlusion and a bounce somewhere (the cornell walls bleed).
fn every_builtin_scene_matches_the_reference(ctx: &GpuContext) {
    for name in ssdo_scenes::BUILTIN_NAMES {
        let (g, data, frame) = ssdo_tests::scene_gbuffer(ctx, name, 96, 64);
        let out = check(ctx, &g, &data, &frame, AVariant::default(), name);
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
