//! SSDO-B on the GPU against its f64 reference (`ssdo_core::reference::b`), which builds its
//! own f64 tables from the read-back G-buffer and makes its own layer decisions. The variants
//! of `tests/cases/ssdo_b.toml` (every layer count, mip and table precision) run in
//! `cases.rs` under the same bounds; here: bad depth, resizing, the built-in scenes and
//! the largest boxes.
//!
//! Norm: `OutputError` over every channel of both outputs (colour, visibility, indirect).
//! Tolerances: `ssdo_core::Bounds::B` (a share of pixels with any channel off by more than a
//! threshold, and an RMS; each the measured level times a stated margin, `docs/tolerances.md`).
//! The outlier allowance exists because the method makes discontinuous decisions that f32
//! and f64 can take differently near their thresholds: the box half size rounds to whole
//! texels, a texel joins a first child only below its layer's mean by the split margin, and
//! a layer with no members drops out of the blend; one flip changes a pixel's box or layer,
//! and so its shading, by up to about 0.1.

use crate::harness::GpuTest;
use ssdo_core::gbuffer::{GBufferData, is_sky, synthetic_frame};
use ssdo_core::reference::b::reference;
use ssdo_core::{BVariant, FrameInfo, OutputError, Precision, SsdoParams, SsdoSettings, Variant};
use ssdo_tests::{check_method, synthetic_gbuffer, test_seed};
use ssdo_wgpu::ssdo_b::SsdoB;
use ssdo_wgpu::{GBuffer, GpuContext, SsdoPass, run_frame};

/// This module's GPU tests (`harness.rs`).
pub fn tests() -> Vec<GpuTest> {
    vec![
        crate::gpu_test!(nan_and_infinite_depth_are_sky_and_never_nan),
        crate::gpu_test!(pass_names_match_the_dispatch_count_and_resize_rebinds),
        crate::gpu_test!(every_builtin_scene_matches_the_reference),
        crate::gpu_test!(u32_tables_hold_the_largest_boxes_near_the_far_plane),
        crate::gpu_test!(a_blur_with_spread_taps_matches_the_reference),
    ]
}

/// SSDO-B's bounds (`ssdo_core::Bounds::B`, or `B_F32` for plain-f32 tables, whose box means
/// carry the table's cancellation error, which grows with the image: REFERENCES, SAT
/// precision). Each is the measured level times a stated margin (`ssdo_core::Bounds`).
fn bounds(v: &BVariant) -> ssdo_core::Bounds {
    ssdo_core::Bounds::for_variant(&Variant::B(*v)).expect("a method variant")
}

/// Runs `variant` on `gbuffer`, compares with the reference on `data` (what the GPU holds,
/// read back; [`ssdo_tests::check_method`]) and returns the GPU output. The comparison is not
/// vacuous: the frame has occlusion somewhere (a crease, a contact).
fn check(
    ctx: &GpuContext,
    gbuffer: &GBuffer,
    data: &GBufferData,
    frame: &FrameInfo,
    variant: BVariant,
    label: &str,
) -> ssdo_core::MethodOutput {
    let (got, want, _) = check_method(ctx, gbuffer, data, frame, &Variant::B(variant), label);
    let occluded = want.color.iter().filter(|c| c[3] < 0.999).count();
    assert!(occluded > 0, "{label}: no occlusion in the reference");
    got
}

fn nan_and_infinite_depth_are_sky_and_never_nan(ctx: &GpuContext) {
    let (w, h) = (45, 31);
    let mut data = ssdo_core::gbuffer::synthetic(w, h, test_seed());
    let l0 = &mut data.levels[0];
    let mut bad = Vec::new();
    for y in 12..20 {
        for x in 10..30 {
            if (x + y) % 3 == 0 {
                let i = l0.index(x, y);
                let z = if x % 2 == 0 { f32::NAN } else { f32::INFINITY };
                l0.nd[i] = [f32::NAN, f32::NAN, f32::NAN, z];
                bad.push(i);
            }
        }
    }
    let g = GBuffer::new(ctx, w, h).unwrap();
    g.upload(ctx, &data).unwrap();
    let back = g.read(ctx).unwrap();
    assert!(bad.iter().all(|&i| is_sky(back.levels[0].nd[i][3])));
    let frame = synthetic_frame(w, h);
    for mip in [0, 1] {
        let v = BVariant {
            mip,
            ..Default::default()
        };
        let got = check(ctx, &g, &back, &frame, v, "nan");
        for &i in &bad {
            let c = back.levels[0].color[i];
            assert_eq!(got.color[i], [c[0], c[1], c[2], 1.0], "pixel {i}");
            assert_eq!(got.indirect[i], [0.0; 4], "pixel {i}");
        }
    }
}

fn pass_names_match_the_dispatch_count_and_resize_rebinds(ctx: &GpuContext) {
    let seed = test_seed();
    let (g, _) = synthetic_gbuffer(ctx, 32, 24, seed);
    for layers in [1, 2, 4, 8] {
        let v = BVariant {
            layers,
            ..Default::default()
        };
        let pass = SsdoB::new(ctx, v, g.views()).unwrap();
        assert_eq!(
            pass.pass_names().len() as u32,
            v.dispatches(),
            "{}",
            v.name()
        );
    }
    let mut pass = SsdoB::new(ctx, BVariant::default(), g.views()).unwrap();
    let (g2, data2) = synthetic_gbuffer(ctx, 45, 31, seed);
    pass.resize(ctx, g2.views()).unwrap();
    assert_eq!(pass.output().color.size().width, 45);
    // The resized pass computes what a fresh one does.
    let params = SsdoParams::new(&synthetic_frame(45, 31), &SsdoSettings::default());
    let got = run_frame(ctx, &pass, &params).unwrap();
    let want = reference(&data2, &params, &BVariant::default()).unwrap();
    let b = bounds(&BVariant::default());
    let e = OutputError::between(&got, &want, b.channel);
    ssdo_tests::record(&Variant::B(BVariant::default()), 45, 31, &e);
    assert!(b.hold(&e), "{e:?}");
    // A G-buffer without the variant's mip level is refused, not a panic.
    let tiny = GBuffer::new(ctx, 1, 1).unwrap();
    assert!(
        SsdoB::new(
            ctx,
            BVariant {
                mip: 2,
                ..Default::default()
            },
            tiny.views()
        )
        .is_err()
    );
}

/// Every built-in scene, rasterised at 96x64 (real creases, contacts and the colonnade's
/// discontinuities), with 1, 4 and 8 layers, under the same bounds as the synthetic inputs.
fn every_builtin_scene_matches_the_reference(ctx: &GpuContext) {
    for name in ssdo_scenes::BUILTIN_NAMES {
        let (g, data, frame) = ssdo_tests::scene_gbuffer(ctx, name, 96, 64);
        for layers in [1, 4, 8] {
            check(
                ctx,
                &g,
                &data,
                &frame,
                BVariant {
                    layers,
                    ..BVariant::default()
                },
                name,
            );
        }
    }
}

fn u32_tables_hold_the_largest_boxes_near_the_far_plane(ctx: &GpuContext) {
    // The u32 decode's unsigned channels (depth, colour, member count) reach 65535 n steps for
    // a box of n texels: past i32's range for the largest boxes (half size 127) of texels near
    // the far plane, where depth's steps are largest.
    let seed = test_seed();
    let (w, h) = (256, 192);
    let (g, data) = synthetic_gbuffer(ctx, w, h, seed);
    let zmax = data.levels[0]
        .nd
        .iter()
        .map(|t| t[3])
        .filter(|&z| !is_sky(z))
        .fold(0.0f32, f32::max);
    let mut frame = synthetic_frame(w, h);
    frame.projection = ssdo_core::Projection::perspective(
        60f32.to_radians(),
        w as f32 / h as f32,
        0.1,
        zmax * 1.01,
    );
    let settings = SsdoSettings {
        radius: 20.0,
        box_max_texels: 127.0,
        ..SsdoSettings::default()
    };
    let params = SsdoParams::new(&frame, &settings);
    let v = BVariant {
        mip: 0,
        ..BVariant::default()
    };
    assert_eq!(v.sat.precision, Precision::FixedU32);
    // The boxes are as large as the u32 mode allows, and hold more than 2^31 / 65535 texels.
    let p = v.frame_params(&params);
    let half = ssdo_core::reference::b::box_half(&p, zmax as f64 * 0.5, 0, w, h);
    assert_eq!(half, ssdo_core::ssdo_b::U32_MAX_BOX_HALF);
    let (g_out, _, e) =
        ssdo_tests::check_method_with(ctx, &g, &data, &params, &Variant::B(v), "far-plane boxes");
    assert_eq!((g_out.width, g_out.height), (w, h), "{e:?}");
}

/// The blur with its taps spread by `blur_reach` (several pixels apart near the camera, one
/// far away) against the reference, on synthetic input and on the slats scene, blurred and
/// through eq. 2's layered form; the spacing must exceed one pixel somewhere, or the test would
/// only repeat the default's.
fn a_blur_with_spread_taps_matches_the_reference(ctx: &GpuContext) {
    let settings = SsdoSettings {
        blur_reach: 1.5,
        ..SsdoSettings::default()
    };
    let (w, h) = (64, 48);
    let (g, data) = synthetic_gbuffer(ctx, w, h, test_seed());
    let frame = synthetic_frame(w, h);
    let (sg, sdata, sframe) = ssdo_tests::scene_gbuffer(ctx, "slats", 96, 64);
    for (g, data, frame, label) in [
        (&g, &data, &frame, "synthetic"),
        (&sg, &sdata, &sframe, "slats"),
    ] {
        let params = SsdoParams::new(frame, &settings);
        for v in [
            BVariant::default(),
            BVariant {
                horizons: false,
                blur: 5,
                ..BVariant::default()
            },
        ] {
            let spread = data.levels[0]
                .nd
                .iter()
                .filter(|nd| !is_sky(nd[3]))
                .filter(|nd| ssdo_core::reference::b::blur_stride(&params, nd[3], v.blur) > 1.5)
                .count();
            assert!(
                spread > 0,
                "{label} {}: every tap one pixel apart",
                v.name()
            );
            ssdo_tests::check_method_with(ctx, g, data, &params, &Variant::B(v), label);
        }
    }
}
