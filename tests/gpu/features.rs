//! The scene-features reduction on the GPU against its CPU mirror
//! (`ssdo_core::features::tile_records`), on a synthetic G-buffer drawn from the test's seed (with
//! NaN, +inf and negative depths injected) and on built-in scenes.
//!
//! Norm: per tile and word. Bounds: geometry counts and depth bounds exactly equal (both
//! decide sky on the bits and compare depth bits); albedo sums exactly equal (rgba8unorm
//! albedo is a whole number of steps); the rest (discontinuities, saturation, colour) within
//! one step per 100 geometry pixels of the tile plus one, the room f32 rounding at a step's
//! boundary needs. Measured: every word equal on lavapipe.

use crate::harness::GpuTest;
use ssdo_core::features::{
    SceneFeatures, TILE_WORDS, W_ALBEDO, W_ALBEDO_SQ, W_DEPTH_MAX, W_DEPTH_MIN, W_GEOMETRY,
    W_SKY_OFF, tile_records,
};
use ssdo_core::gbuffer::GBufferData;
use ssdo_core::{SsdoParams, SsdoSettings};
use ssdo_tests::{scene_gbuffer, test_seed};
use ssdo_wgpu::{FeaturesPass, GBuffer, GpuContext};

/// This module's GPU tests (`harness.rs`).
pub fn tests() -> Vec<GpuTest> {
    vec![
        crate::gpu_test!(records_match_the_cpu_mirror_on_a_fresh_gbuffer_with_bad_depths),
        crate::gpu_test!(records_match_the_cpu_mirror_on_builtin_scenes),
    ]
}

fn check(ctx: &GpuContext, g: &GBuffer, data: &GBufferData, p: &SsdoParams, label: &str) {
    let pass = FeaturesPass::new(ctx, g.views()).expect("features pass");
    let gpu = pass.measure(ctx, p).expect("features");
    let want = tile_records(data, p);
    let cpu = SceneFeatures::from_records(&want, p);
    assert_eq!(
        gpu.tile_geometry, cpu.tile_geometry,
        "{label}: geometry per tile"
    );
    assert_eq!(gpu.depth_range, cpu.depth_range, "{label}: depth range");
    assert_eq!(gpu.geometry_region, cpu.geometry_region, "{label}: region");
    let again = pass.measure(ctx, p).expect("features");
    assert_eq!(again, gpu, "{label}: the reduction is deterministic");
    let words = pass.records(ctx).expect("records");
    assert_eq!(words.len(), want.len());
    for (t, (g, c)) in words.iter().zip(&want).enumerate() {
        for k in 0..TILE_WORDS {
            let exact = k == W_GEOMETRY
                || k == W_SKY_OFF
                || k == W_DEPTH_MIN
                || k == W_DEPTH_MAX
                || (W_ALBEDO..=W_ALBEDO_SQ).contains(&k);
            let room = if exact { 0 } else { 1 + c[W_GEOMETRY] / 100 };
            assert!(
                g[k].abs_diff(c[k]) <= room,
                "{label}: tile {t} word {k}: GPU {} CPU {} (room {room})",
                g[k],
                c[k]
            );
        }
    }
    eprintln!(
        "{label}: sky {:.3}, edges {:.4}, saturation {:.3}",
        gpu.sky_share, gpu.depth_steps, gpu.albedo_saturation
    );
}

fn records_match_the_cpu_mirror_on_a_fresh_gbuffer_with_bad_depths(ctx: &GpuContext) {
    let seed = test_seed();
    let (w, h) = (77, 45);
    let mut data = ssdo_core::gbuffer::synthetic(w, h, seed);
    let l = &mut data.levels[0];
    for (i, bad) in [f32::NAN, f32::INFINITY, -1.0, 0.0].into_iter().enumerate() {
        let at = (i * 613 + 101) % l.nd.len();
        l.nd[at][3] = bad;
    }
    let g = GBuffer::new(ctx, w, h).expect("G-buffer");
    g.upload(ctx, &data).expect("upload");
    let back = g.read(ctx).expect("readback");
    let frame = ssdo_core::gbuffer::synthetic_frame(w, h);
    let p = SsdoParams::new(&frame, &SsdoSettings::default());
    check(ctx, &g, &back, &p, "synthetic");
}

fn records_match_the_cpu_mirror_on_builtin_scenes(ctx: &GpuContext) {
    for name in ["cornell", "colonnade", "floating"] {
        let (g, data, frame) = scene_gbuffer(ctx, name, 96, 64);
        let p = SsdoParams::new(&frame, &SsdoSettings::default());
        check(ctx, &g, &data, &p, name);
        let f = SceneFeatures::of_gbuffer(&data, &p);
        assert!(
            f.sky_uniform,
            "{name}: the raster pass clears the sky to its colour"
        );
    }
}
