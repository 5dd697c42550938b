//! The G-buffer raster pass against the CPU ray tracer of the same scenes: depth, normal and
//! albedo at pixel centres.

use crate::harness::GpuTest;
use ssdo_core::gbuffer::is_sky;
use ssdo_scenes::{BUILTIN_NAMES, GroundTruthParams, builtin, ground_truth};
use ssdo_tests::scene_gbuffer;
use ssdo_wgpu::GpuContext;

/// This module's GPU tests (`harness.rs`).
pub fn tests() -> Vec<GpuTest> {
    vec![crate::gpu_test!(
        raster_gbuffer_matches_the_ray_tracer_on_every_builtin_scene
    )]
}

/// Per built-in scene at 96x64: the rasteriser and the ray tracer must agree on coverage and,
/// where both see geometry, on depth (1e-3 relative), normal (dot > 0.999) and albedo (1/255
/// quantisation plus rounding: 0.004) at all but 3% of pixels, which is the share of pixels
/// on silhouettes and triangle edges, where the two legitimately pick different surfaces.
fn raster_gbuffer_matches_the_ray_tracer_on_every_builtin_scene(ctx: &GpuContext) {
    let (w, h) = (96, 64);
    for name in BUILTIN_NAMES {
        let (_, data, _) = scene_gbuffer(ctx, name, w, h);
        let scene = builtin(name).unwrap();
        let gt = ground_truth(
            &scene,
            w,
            h,
            &GroundTruthParams {
                samples: 0,
                ..Default::default()
            },
        );
        let l0 = &data.levels[0];
        let mut bad = 0;
        let mut hits = 0;
        for i in 0..(w * h) as usize {
            let t = l0.nd[i];
            let (r_sky, g_sky) = (is_sky(t[3]), !gt.depth[i].is_finite());
            if !g_sky {
                hits += 1;
            }
            let ok = match (r_sky, g_sky) {
                (true, true) => true,
                (false, false) => {
                    let dz = (t[3] - gt.depth[i]).abs() / gt.depth[i];
                    let n = gt.normal[i];
                    let dot = t[0] * n.x + t[1] * n.y + t[2] * n.z;
                    let a = gt.albedo[i];
                    let da = [a.x, a.y, a.z]
                        .iter()
                        .zip(&data.albedo[i][..3])
                        .map(|(x, y)| (x - y).abs())
                        .fold(0.0f32, f32::max);
                    dz < 1e-3 && dot > 0.999 && da < 0.004
                }
                _ => false,
            };
            if !ok {
                bad += 1;
            }
        }
        let frac = bad as f64 / (w * h) as f64;
        // Half the frame holds geometry, but for the floating scene, an island in the sky
        // by design (about a quarter).
        let need = if *name == "floating" { 5 } else { 2 };
        assert!(
            hits > (w * h) as usize / need,
            "{name}: only {hits} pixels hit geometry"
        );
        assert!(
            frac < 0.03,
            "{name}: {bad} of {} pixels disagree ({frac:.4})",
            w * h
        );
        assert!(l0.nd.iter().all(|t| t.iter().all(|v| v.is_finite())));
    }
}
