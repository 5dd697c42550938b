//! SSDO-C on the GPU against its f64 reference (`ssdo_core::reference::c`), on synthetic
//! G-buffers drawn from the test's seed, for every kernel, mip level and edge-fix setting, at an even
//! and an odd size; with the averaging blur's normal weight on; with NaN and +inf depth
//! injected into level 0; after a resize; and C's presets over a synthetic crease at 1280x720,
//! whose visibility down a column must have the truth's one local extremum, as the reference's.
//!
//! Norm: `OutputError` over every channel of both outputs. Bounds (`ssdo_core::Bounds::C`,
//! each the measured level times a stated margin, `docs/tolerances.md`): no non-finite value,
//! a share of pixels off by more than the channel threshold beyond one f16 step of the value
//! (the outputs are rgba16float) in any channel, and an rms; what remains is the f16 rounding
//! of the outputs. Outliers are allowed because the method holds discontinuous decisions that
//! f32 and f64 can take differently at a pixel: StatVO's falloff (occlusion from up to 1 down
//! to 0 where mu crosses z - r) and the edge fix's threshold. Everything else (the aware weights, the bilinear depth lookup, eq. 7-9)
//! is continuous. A texel-addressing slip of 0.05 texel already puts 7% of pixels out.

use crate::harness::GpuTest;
use ssdo_core::gbuffer::{GBufferData, is_sky, synthetic};
use ssdo_core::reference::c::reference;
use ssdo_core::{
    CVariant, FrameInfo, MethodOutput, OutputError, SsdoParams, SsdoSettings, Variant,
};
use ssdo_tests::{check_method, synthetic_gbuffer, test_seed};
use ssdo_wgpu::ssdo_c::SsdoC;
use ssdo_wgpu::{GBuffer, GpuContext, GpuError, SsdoPass, run_frame};

/// This module's GPU tests (`harness.rs`).
pub fn tests() -> Vec<GpuTest> {
    vec![
        crate::gpu_test!(default_variant_matches_the_f64_reference),
        crate::gpu_test!(every_kernel_mip_and_edge_fix_matches_the_f64_reference),
        crate::gpu_test!(normal_weighted_average_matches_the_f64_reference),
        crate::gpu_test!(paper_shading_and_blended_frames_match_the_f64_reference),
        crate::gpu_test!(nan_and_infinite_depth_are_sky_and_never_reach_the_output),
        crate::gpu_test!(resize_rebinds_to_another_gbuffer),
        crate::gpu_test!(bad_variants_and_missing_mips_are_refused),
        crate::gpu_test!(every_builtin_scene_matches_the_reference),
        crate::gpu_test!(the_presets_crease_profile_has_one_extremum_as_its_f64_reference),
    ]
}

/// SSDO-C's bounds (`ssdo_core::Bounds::C`): the measured levels times a stated margin.
const BOUNDS: ssdo_core::Bounds = ssdo_core::Bounds::C;

/// The sizes every variant runs at: even, and odd (mips that drop a column and a row).
const SIZES: [(u32, u32); 2] = [(64, 48), (45, 31)];

/// The uniforms of a frame with the default settings.
fn params(frame: &FrameInfo) -> SsdoParams {
    SsdoParams::new(frame, &SsdoSettings::default())
}

/// The `gpu` rows of `tests/cases/ssdo_c.toml`: the default (mip 2) and the kernel
/// extremes at mips 0 and 1, with the edge fix off and on.
fn default_and_extremes() -> Vec<CVariant> {
    let rows = ssdo_core::cases::gpu(ssdo_core::cases::Family::C).expect("ssdo_c.toml");
    rows.into_iter()
        .filter_map(|c| match c.variant {
            Variant::C(v) => Some(v),
            _ => None,
        })
        .collect()
}

/// One frame of `pass` with `params`, read back.
fn run(ctx: &GpuContext, pass: &SsdoC, params: &SsdoParams) -> MethodOutput {
    run_frame(ctx, pass, params).expect("frame")
}

/// Compares an output with the f64 reference on `data` and asserts the bounds.
fn compare(
    gpu: &MethodOutput,
    data: &GBufferData,
    params: &SsdoParams,
    v: CVariant,
    label: &str,
) -> OutputError {
    let cpu = reference(data, params, &v).expect("reference");
    let e = OutputError::between(gpu, &cpu, BOUNDS.channel);
    eprintln!("{label} {v}: {e:?}");
    ssdo_tests::record(&ssdo_core::Variant::C(v), gpu.width, gpu.height, &e);
    assert!(BOUNDS.hold(&e), "{label} {v}: {e:?}");
    e
}

/// Runs `variant` on `gbuffer` (whose read-back contents are `data`) for `frame` and checks it
/// against the f64 reference ([`ssdo_tests::check_method`]). Returns the error.
pub fn check(
    ctx: &GpuContext,
    gbuffer: &GBuffer,
    data: &GBufferData,
    frame: &FrameInfo,
    variant: CVariant,
    label: &str,
) -> OutputError {
    check_method(ctx, gbuffer, data, frame, &Variant::C(variant), label).2
}

fn default_variant_matches_the_f64_reference(ctx: &GpuContext) {
    let seed = test_seed();
    let (mut occluded, mut lit) = (0, 0);
    for (w, h) in SIZES {
        let (g, data) = synthetic_gbuffer(ctx, w, h, seed);
        let frame = ssdo_core::gbuffer::synthetic_frame(w, h);
        check(
            ctx,
            &g,
            &data,
            &frame,
            CVariant::default(),
            &format!("synthetic {w}x{h}"),
        );
        // The comparison is not between two trivial images: the scene shows both effects.
        let cpu = reference(&data, &params(&frame), &CVariant::default()).unwrap();
        occluded += cpu.color.iter().filter(|c| c[3] < 0.99).count();
        lit += cpu
            .indirect
            .iter()
            .filter(|c| c[0] + c[1] + c[2] > 1e-3)
            .count();
    }
    assert!(
        occluded > 0 && lit > 0,
        "{occluded} occluded and {lit} indirectly lit pixels"
    );
}

/// Every variant of the space (the case file holds the default and the extremes), at both
/// sizes: C's space is small enough to run whole.
fn every_kernel_mip_and_edge_fix_matches_the_f64_reference(ctx: &GpuContext) {
    let seed = test_seed();
    let scenes: Vec<_> = SIZES
        .iter()
        .map(|&(w, h)| {
            (
                synthetic_gbuffer(ctx, w, h, seed),
                ssdo_core::gbuffer::synthetic_frame(w, h),
            )
        })
        .collect();
    for v in CVariant::space() {
        for ((g, data), frame) in &scenes {
            check(ctx, g, data, frame, v, "synthetic");
        }
    }
}

/// The averaging blur with a normal weight (`average_normal_power` 8; the default 0 takes the
/// shader's other branch, which the tests above cover).
fn normal_weighted_average_matches_the_f64_reference(ctx: &GpuContext) {
    let seed = test_seed();
    for (w, h) in SIZES {
        let (g, data) = synthetic_gbuffer(ctx, w, h, seed);
        let frame = ssdo_core::gbuffer::synthetic_frame(w, h);
        let settings = SsdoSettings {
            average_normal_power: 8.0,
            ..SsdoSettings::default()
        };
        let p = SsdoParams::new(&frame, &settings);
        for v in [
            CVariant::default(),
            CVariant {
                kernel: 9,
                mip: 0,
                edge_fix: false,
                ..CVariant::default()
            },
        ] {
            let pass = SsdoC::new(ctx, v, g.views()).unwrap();
            let label = format!("normal power 8 {w}x{h}");
            compare(&run(ctx, &pass, &p), &data, &p, v, &label);
            // The weight reaches the output: power 0 differs somewhere.
            let zero = reference(&data, &params(&frame), &v).unwrap();
            let eight = reference(&data, &p, &v).unwrap();
            assert!(OutputError::between(&zero, &eight, BOUNDS.channel).outlier_fraction > 0.0);
        }
    }
}

/// The other branches of the shading: the paper's eq. 8-9 blended in (`paper_shading`), eq. 2
/// along both frames (`normal_frame` between 0 and 1), with the fitted settings' kind of
/// values elsewhere; each reaches the output.
fn paper_shading_and_blended_frames_match_the_f64_reference(ctx: &GpuContext) {
    let seed = test_seed();
    let (w, h) = SIZES[0];
    let (g, data) = synthetic_gbuffer(ctx, w, h, seed);
    let frame = ssdo_core::gbuffer::synthetic_frame(w, h);
    let v = CVariant::default();
    let pass = SsdoC::new(ctx, v, g.views()).unwrap();
    let base = SsdoSettings::default();
    for (paper, frame_k) in [(1.0, 1.0), (0.5, 0.5), (0.0, 0.0)] {
        let settings = SsdoSettings {
            paper_shading: paper,
            normal_frame: frame_k,
            occlusion_strength: 2.0,
            radius_scale: 1.5,
            ..base
        };
        let p = SsdoParams::new(&frame, &settings);
        let label = format!("paper {paper} frame {frame_k} {w}x{h}");
        compare(&run(ctx, &pass, &p), &data, &p, v, &label);
        let default = reference(&data, &params(&frame), &v).unwrap();
        let this = reference(&data, &p, &v).unwrap();
        assert!(
            OutputError::between(&default, &this, BOUNDS.channel).outlier_fraction > 0.0,
            "{label}: no different from the defaults"
        );
    }
}

fn nan_and_infinite_depth_are_sky_and_never_reach_the_output(ctx: &GpuContext) {
    let (w, h) = (45, 31);
    let mut data = synthetic(w, h, test_seed());
    let l0 = &mut data.levels[0];
    let mut bad = Vec::new();
    for y in 12..17 {
        for x in 20..26 {
            let i = l0.index(x, y);
            let depth = if (x + y) % 2 == 0 {
                f32::NAN
            } else {
                f32::INFINITY
            };
            l0.nd[i] = [f32::NAN, f32::NAN, f32::NAN, depth];
            bad.push(i);
        }
    }
    let g = GBuffer::new(ctx, w, h).unwrap();
    g.upload(ctx, &data).unwrap();
    let back = g.read(ctx).unwrap();
    assert!(bad.iter().all(|&i| is_sky(back.levels[0].nd[i][3])));
    let frame = ssdo_core::gbuffer::synthetic_frame(w, h);
    let p = params(&frame);
    for v in default_and_extremes() {
        let pass = SsdoC::new(ctx, v, g.views()).unwrap();
        let out = run(ctx, &pass, &p);
        compare(&out, &back, &p, v, "injected NaN/inf");
        for &i in &bad {
            let c = back.levels[0].color[i];
            assert_eq!(
                out.color[i],
                [c[0], c[1], c[2], 1.0],
                "{v}: pixel {i} is not sky"
            );
            assert_eq!(
                out.indirect[i], [0.0; 4],
                "{v}: pixel {i} has indirect light"
            );
        }
    }
}

fn resize_rebinds_to_another_gbuffer(ctx: &GpuContext) {
    let seed = test_seed();
    let v = CVariant {
        kernel: 7,
        ..CVariant::default()
    };
    let (g0, _) = synthetic_gbuffer(ctx, SIZES[0].0, SIZES[0].1, seed);
    let mut pass = SsdoC::new(ctx, v, g0.views()).unwrap();
    let (w, h) = SIZES[1];
    let (g1, data) = synthetic_gbuffer(ctx, w, h, seed ^ 1);
    pass.resize(ctx, g1.views()).unwrap();
    let p = params(&ssdo_core::gbuffer::synthetic_frame(w, h));
    let out = run(ctx, &pass, &p);
    assert_eq!((out.width, out.height), (w, h));
    compare(&out, &data, &p, v, "after resize");
}

fn bad_variants_and_missing_mips_are_refused(ctx: &GpuContext) {
    let (g, _) = synthetic_gbuffer(ctx, 16, 16, 1);
    let bad = CVariant {
        kernel: 4,
        ..CVariant::default()
    };
    match SsdoC::new(ctx, bad, g.views()) {
        Err(GpuError::Refused { refusal, .. }) => assert_eq!(refusal.knob, "kernel"),
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("kernel 4 was accepted"),
    }
    // A 3x3 G-buffer has levels 0 and 1 only.
    let (tiny, _) = synthetic_gbuffer(ctx, 3, 3, 1);
    let deep = CVariant {
        mip: 2,
        ..CVariant::default()
    };
    match SsdoC::new(ctx, deep, tiny.views()) {
        Err(GpuError::Refused { refusal, .. }) => assert_eq!(refusal.knob, "mip"),
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("mip 2 of a 3x3 G-buffer was accepted"),
    }
    let mut pass = SsdoC::new(ctx, CVariant { mip: 1, ..deep }, tiny.views()).unwrap();
    let mut pass2 = SsdoC::new(ctx, deep, g.views()).unwrap();
    assert!(pass2.resize(ctx, tiny.views()).is_err());
    assert!(pass.resize(ctx, g.views()).is_ok());
}

/// Every built-in scene, rasterised at 96x64, for the variants of `default_and_extremes`,
/// under the same bounds as the synthetic inputs; the scenes must also show some occlusion,
/// and the rows with `-chords` must differ from their form without (so the chords were
/// compared where they act: on the scenes' floors below walls).
fn every_builtin_scene_matches_the_reference(ctx: &GpuContext) {
    let mut chorded = 0;
    for name in ssdo_scenes::BUILTIN_NAMES {
        let (g, data, frame) = ssdo_tests::scene_gbuffer(ctx, name, 96, 64);
        for v in default_and_extremes() {
            check(ctx, &g, &data, &frame, v, name);
            if v.chords {
                let with = reference(&data, &params(&frame), &v).unwrap();
                let without = CVariant { chords: false, ..v };
                let without = reference(&data, &params(&frame), &without).unwrap();
                chorded += with
                    .color
                    .iter()
                    .zip(&without.color)
                    .filter(|(a, b)| (a[3] - b[3]).abs() > 0.01)
                    .count();
            }
            if v == CVariant::default() {
                let pass = SsdoC::new(ctx, v, g.views()).expect("SSDO-C pass");
                let out = run(ctx, &pass, &params(&frame));
                assert!(
                    out.color.iter().any(|c| c[3] < 0.99),
                    "{name}: nothing occluded"
                );
            }
        }
    }
    eprintln!("pixels whose visibility the chords move by more than 0.01: {chorded}");
    assert!(chorded > 100, "the chords changed {chorded} pixels");
}

/// C's Low and Medium presets over the synthetic crease at 1280x720
/// (`gbuffer::synthetic_crease`, a floor meeting a wall), within the bounds of their f64
/// reference: the GPU's visibility down the middle column has one local extremum, the truth's
/// (its minimum), as the reference's has; steps under two f16 steps (the output's rounding)
/// count as level. Without chords the same column has seven (`reference::c`'s crease test).
fn the_presets_crease_profile_has_one_extremum_as_its_f64_reference(ctx: &GpuContext) {
    use ssdo_core::gbuffer::{
        CREASE_RADIUS, crease_profile, extrema, synthetic_crease, synthetic_frame,
    };
    let (w, h) = (1280, 720);
    let (data, crease_row) = synthetic_crease(w, h);
    let g = GBuffer::new(ctx, w, h).expect("G-buffer");
    g.upload(ctx, &data).expect("upload");
    let back = g.read(ctx).expect("readback");
    let frame = synthetic_frame(w, h);
    for q in [ssdo_core::Quality::Low, ssdo_core::Quality::Medium] {
        let p = ssdo_core::preset(ssdo_core::Method::C, q, ctx.kind()).expect("C's preset");
        let params = SsdoParams::new(&frame, &p.settings.with_scene_radius(CREASE_RADIUS));
        let (gpu, cpu, _) =
            ssdo_tests::check_method_with(ctx, &g, &back, &params, &p.variant, "crease");
        let (gpu, cpu) = (
            crease_profile(&gpu, crease_row),
            crease_profile(&cpu, crease_row),
        );
        let lowest = gpu.iter().cloned().fold(1.0, f64::min);
        assert!(
            lowest < 0.9,
            "{}: the crease is not darkened ({lowest})",
            p.variant
        );
        let turns = (extrema(&gpu, 1e-3), extrema(&cpu, 1e-3));
        eprintln!("{} crease: {turns:?} extrema (GPU, f64)", p.variant);
        assert_eq!(turns, (1, 1), "{}: the crease bands", p.variant);
    }
}
