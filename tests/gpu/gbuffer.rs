//! The G-buffer's mip pass against its f64 reference, and what it does with NaN depth.

use crate::harness::GpuTest;
use ssdo_core::gbuffer::{GBufferData, downsample, is_sky};
use ssdo_tests::{synthetic_gbuffer, test_seed};
use ssdo_wgpu::GpuContext;

/// This module's GPU tests (`harness.rs`).
pub fn tests() -> Vec<GpuTest> {
    vec![
        crate::gpu_test!(mip_levels_match_the_f64_downsampling_of_the_level_above),
        crate::gpu_test!(nan_and_infinite_depth_become_sky_in_the_mips),
        crate::gpu_test!(upload_refuses_data_of_another_size_or_without_levels),
    ]
}

/// Largest difference between two levels' normal+depth and colour texels.
fn max_diff(a: &ssdo_core::gbuffer::GBufferLevel, b: &ssdo_core::gbuffer::GBufferLevel) -> f64 {
    let mut m = 0.0f64;
    for (x, y) in a.nd.iter().zip(&b.nd).chain(a.color.iter().zip(&b.color)) {
        for k in 0..4 {
            m = m.max((x[k] as f64 - y[k] as f64).abs());
        }
    }
    m
}

fn mip_levels_match_the_f64_downsampling_of_the_level_above(ctx: &GpuContext) {
    let seed = test_seed();
    for (w, h) in [(64, 48), (37, 23), (5, 3)] {
        let (g, back) = synthetic_gbuffer(ctx, w, h, seed);
        assert_eq!(back.levels.len() as u32, g.levels());
        for k in 1..back.levels.len() {
            let want = downsample(&back.levels[k - 1]);
            let got = &back.levels[k];
            assert_eq!((got.width, got.height), (want.width, want.height));
            // Colour is stored as f16: half an ulp at 2.0 is 2^-10.
            let d = max_diff(got, &want);
            assert!(
                d < 1e-3,
                "{w}x{h} level {k}: max abs difference {d} >= 1e-3"
            );
        }
    }
}

fn nan_and_infinite_depth_become_sky_in_the_mips(ctx: &GpuContext) {
    let mut data: GBufferData = ssdo_core::gbuffer::synthetic(32, 32, test_seed());
    let l0 = &mut data.levels[0];
    for y in 10..14 {
        for x in 10..14 {
            let i = l0.index(x, y);
            l0.nd[i] = [
                f32::NAN,
                f32::NAN,
                f32::NAN,
                if x % 2 == 0 { f32::NAN } else { f32::INFINITY },
            ];
        }
    }
    let g = ssdo_wgpu::GBuffer::new(ctx, 32, 32).unwrap();
    g.upload(ctx, &data).unwrap();
    let back = g.read(ctx).unwrap();
    let l1 = &back.levels[1];
    for y in 5..7 {
        for x in 5..7 {
            let t = l1.nd[l1.index(x, y)];
            assert!(is_sky(t[3]) && t == [0.0; 4], "texel ({x},{y}) = {t:?}");
        }
    }
    assert!(l1.nd.iter().all(|t| t.iter().all(|v| v.is_finite())));
}

fn upload_refuses_data_of_another_size_or_without_levels(ctx: &GpuContext) {
    let g = ssdo_wgpu::GBuffer::new(ctx, 16, 8).unwrap();
    let other = ssdo_core::gbuffer::synthetic(15, 8, test_seed());
    let e = g.upload(ctx, &other).unwrap_err().to_string();
    assert!(e.contains("15x8") && e.contains("16x8"), "{e}");
    let mut short = ssdo_core::gbuffer::synthetic(16, 8, 1);
    short.albedo.pop();
    let e = g.upload(ctx, &short).unwrap_err().to_string();
    assert!(
        e.contains("127 albedo texels") && e.contains("exactly 128"),
        "{e}"
    );
    let empty = GBufferData {
        albedo: vec![],
        levels: vec![],
    };
    assert!(
        g.upload(ctx, &empty)
            .unwrap_err()
            .to_string()
            .contains("at least level 0")
    );
}
