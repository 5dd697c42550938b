//! The planner's skips on the GPU.
//!
//! - A region (`sky_tiles`) leaves the picture as it is: B and C over the geometry's window
//!   of the floating scene against the same variants over the whole frame, also from a pass
//!   that shaded a close-up filling the frame just before (its texels outside the region must
//!   never be read). Norm: the largest
//!   per-channel difference over both outputs. Bound: 0 for B's u32 tables and for C (the same
//!   arithmetic on the same texels; the rest is cleared to the sky colour the full pass copies),
//!   one f16 step of the value for B's f32-offset tables (their corner sums start elsewhere).
//! - The planned variants (no colour tables or colour blur, a white sun, single-tile SAT
//!   scans) against their f64 references, by each method's GPU-test bounds
//!   (`ssdo_core::Bounds`), on a synthetic G-buffer drawn from the test's seed.
//! - Along a scripted camera path of 120 frames (an orbit with a dolly in and out, the sun
//!   turning from white to warm half way), the planned pass changes variant at least once (the
//!   sun's) and at most 5 times, never on two frames in a row; every frame's region holds all
//!   its geometry.

use crate::harness::GpuTest;
use ssdo_core::features::SceneFeatures;
use ssdo_core::gbuffer::{is_sky, synthetic_frame};
use ssdo_core::plan::{Quality, plan};
use ssdo_core::{
    BVariant, Bounds, CVariant, ColumnPass, MethodOutput, OutputError, Precision, SatVariant,
    ScanAlgorithm, SsdoParams, SsdoSettings, Variant,
};
use ssdo_tests::{synthetic_gbuffer, test_seed};
use ssdo_wgpu::{FeaturesPass, GpuContext, PlannedPass, SceneRaster, methods, run_frame};

/// This module's GPU tests (`harness.rs`).
pub fn tests() -> Vec<GpuTest> {
    vec![
        crate::gpu_test!(a_region_leaves_the_picture_as_it_is),
        crate::gpu_test!(planned_variants_match_their_f64_references),
        crate::gpu_test!(a_camera_path_switches_variants_a_handful_of_times),
    ]
}

fn run(ctx: &GpuContext, g: &ssdo_wgpu::GBuffer, v: &Variant, p: &SsdoParams) -> MethodOutput {
    let pass = methods::create(ctx, v, g.views()).expect("pass");
    run_frame(ctx, pass.as_ref(), p).expect("frame")
}

/// Largest difference beyond `steps` f16 steps of the value, over every channel.
fn worst(a: &MethodOutput, b: &MethodOutput, steps: f64) -> f64 {
    // With `steps` > 0 also 1e-6 absolute (f32 rounding near zero, below f16's steps there).
    let step = |v: f64| steps * (ssdo_core::output::f16_step(v) + 1e-6);
    a.color
        .iter()
        .zip(&b.color)
        .chain(a.indirect.iter().zip(&b.indirect))
        .flat_map(|(x, y)| (0..4).map(move |k| (x[k] as f64, y[k] as f64)))
        .map(|(x, y)| ((x - y).abs() - step(x.max(y))).max(0.0))
        .fold(0.0, f64::max)
}

fn a_region_leaves_the_picture_as_it_is(ctx: &GpuContext) {
    let (w, h) = (128, 72);
    let scene = ssdo_scenes::builtin("floating").unwrap();
    let raster = SceneRaster::new(ctx, &scene.mesh_data(), scene.sky.to_array()).unwrap();
    let g = ssdo_wgpu::GBuffer::new(ctx, w, h).unwrap();
    let draw = |scene: &ssdo_scenes::Scene| {
        let sf = scene.frame(w, h);
        raster.set_frame(&ctx.queue, &sf);
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        raster.encode(&mut enc, &g);
        ctx.queue.submit([enc.finish()]);
        sf.info
    };
    // A close-up first, whose geometry fills the frame: a pass that ran it holds real
    // texels outside the next frame's region, which a region must never read.
    let main_camera = scene.camera;
    let close = draw(&scene_with(&scene, close_eye(&main_camera)));
    let frame = draw(&scene);
    let full = SsdoParams::new(&frame, &SsdoSettings::default());
    let f = FeaturesPass::new(ctx, g.views())
        .unwrap()
        .measure(ctx, &full)
        .unwrap();
    let region = f.geometry_region.expect("geometry");
    assert!(f.region_share < 0.6, "{f:?}");
    let mut cut = full;
    cut.region = region.to_uniform();
    // Offset-f32 tables round differently from another table origin; in eq. 2's form that
    // stays within one f16 step. (The four horizons' half boxes of a few members amplify it to
    // about 2.5 steps; the default's exact u32 tables are held to no difference at all.)
    let f32off = BVariant {
        sat: SatVariant {
            precision: Precision::F32Offset,
            ..BVariant::default().sat
        },
        ..BVariant::default().paper()
    };
    for (v, steps) in [
        (Variant::B(BVariant::default()), 0.0),
        (Variant::B(f32off), 1.0),
        (Variant::C(CVariant::default()), 0.0),
        (
            Variant::C(CVariant {
                mip: 0,
                ..CVariant::default()
            }),
            0.0,
        ),
    ] {
        let a = run(ctx, &g, &v, &full);
        let b = run(ctx, &g, &v, &cut);
        // A pass that shaded the close-up over the whole frame, then the cut frame twice
        // (the second skips the clear: the region is unchanged).
        let pass = methods::create(ctx, &v, g.views()).unwrap();
        draw(&scene_with(&scene, close_eye(&main_camera)));
        run_frame(
            ctx,
            pass.as_ref(),
            &SsdoParams::new(&close, &SsdoSettings::default()),
        )
        .unwrap();
        draw(&scene);
        run_frame(ctx, pass.as_ref(), &cut).unwrap();
        let again = run_frame(ctx, pass.as_ref(), &cut).unwrap();
        let d = worst(&a, &b, steps).max(worst(&a, &again, steps));
        eprintln!("{v}: region {region:?}, worst difference {d:e}");
        assert!(d <= 0.0, "{v}: the region changed the output by {d}");
        // Not vacuous: the frame is shaded and has occlusion inside the region.
        assert!(a.color.iter().any(|c| c[3] < 0.99), "{v}: no occlusion");
    }
}

/// The close-up's eye: the main camera's at 35% of its distance.
fn close_eye(c: &ssdo_scenes::Camera) -> glam::Vec3 {
    c.target + (c.eye - c.target) * 0.35
}

/// `scene` seen from `eye`.
fn scene_with(scene: &ssdo_scenes::Scene, eye: glam::Vec3) -> ssdo_scenes::Scene {
    let mut s = scene.clone();
    s.camera.eye = eye;
    s
}

/// Checks `v` against its f64 reference on `data` with `p`.
fn check_reference(
    ctx: &GpuContext,
    g: &ssdo_wgpu::GBuffer,
    data: &ssdo_core::gbuffer::GBufferData,
    p: &SsdoParams,
    v: Variant,
) {
    let got = run(ctx, g, &v, p);
    let want = ssdo_core::reference::run(&v, data, p)
        .expect("a reference")
        .expect("runs");
    let bounds = Bounds::for_variant(&v).expect("bounds");
    let e = OutputError::between(&got, &want, bounds.channel);
    eprintln!("{v}: {e:?}");
    ssdo_tests::record(&v, got.width, got.height, &e);
    assert!(bounds.hold(&e), "{v}: {e:?} outside {bounds:?}");
}

fn planned_variants_match_their_f64_references(ctx: &GpuContext) {
    let seed = test_seed();
    let (w, h) = (64, 48);
    let (g, data) = synthetic_gbuffer(ctx, w, h, seed);
    let mut p = SsdoParams::new(&synthetic_frame(w, h), &SsdoSettings::default());
    // A white sun, the paper's shading (where the tint is used) and a mean colour drawn
    // from the frame.
    p.light_color = [2.5, 2.5, 2.5, 0.0];
    p.paper_shading = 0.5;
    let f = SceneFeatures::of_gbuffer(&data, &p);
    let m = f.mean_color;
    p.mean_color = [m[0] as f32, m[1] as f32, m[2] as f32, 0.0];
    assert!(p.mean_color[0] > 0.0);
    let b = BVariant::default();
    let tree = SatVariant {
        tile: 64,
        per_invocation: 2,
        scan: ScanAlgorithm::Blelloch,
        columns: ColumnPass::Tree,
        single_tile: true,
        ..b.sat
    };
    for v in [
        Variant::B(BVariant {
            color: false,
            sat: SatVariant {
                inputs: ssdo_core::InputSet::One,
                ..b.sat
            },
            ..b
        }),
        Variant::B(BVariant { white: true, ..b }),
        Variant::B(BVariant {
            layers: 2,
            sat: tree,
            ..b
        }),
        Variant::C(CVariant {
            color: false,
            ..CVariant::default()
        }),
        Variant::C(CVariant {
            white: true,
            ..CVariant::default()
        }),
    ] {
        check_reference(ctx, &g, &data, &p, v);
    }
    // A single-tile variant is refused for lines longer than its tile.
    let long = BVariant {
        mip: 0,
        sat: tree,
        ..b
    };
    let (wide, _) = synthetic_gbuffer(ctx, 80, 48, seed);
    let e = methods::create(ctx, &Variant::B(long), wide.views())
        .err()
        .expect("80-texel rows do not fit a 64-element tile")
        .to_string();
    assert!(e.contains("line length"), "{e}");
}

fn a_camera_path_switches_variants_a_handful_of_times(ctx: &GpuContext) {
    let (w, h) = (96, 54);
    let mut scene = ssdo_scenes::builtin("floating").unwrap();
    let target = scene.camera.target;
    let raster = SceneRaster::new(ctx, &scene.mesh_data(), scene.sky.to_array()).unwrap();
    let gbuffer = ssdo_wgpu::GBuffer::new(ctx, w, h).unwrap();
    let limits = ctx.limits.clone();
    let mut passes: Vec<PlannedPass> = [
        Variant::B(BVariant::default()),
        Variant::C(CVariant::default()),
    ]
    .into_iter()
    .map(|v| PlannedPass::new(ctx, v, Quality::Balanced, gbuffer.views()).unwrap())
    .collect();
    let mut switch_frames: Vec<Vec<usize>> = vec![Vec::new(); passes.len()];
    let mut naive_changes = vec![0; passes.len()];
    let mut last_naive: Vec<Option<String>> = vec![None; passes.len()];
    for frame in 0..120 {
        // Orbit half way round while dollying in from 1.6x to 0.7x the distance and back.
        let t = frame as f32 / 119.0;
        let angle = std::f32::consts::PI * t;
        let dist = 3.4 * (1.6 - 0.9 * (std::f32::consts::PI * t).sin());
        scene.camera.eye =
            target + glam::Vec3::new(angle.sin() * dist, 0.4 + 0.6 * t, angle.cos() * dist);
        // Sunset half way: the white-light variant must go at once.
        if frame == 60 {
            scene.sun.color = glam::Vec3::new(2.6, 2.2, 1.6);
        }
        let sf = scene.frame(w, h);
        raster.set_frame(&ctx.queue, &sf);
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        raster.encode(&mut enc, &gbuffer);
        ctx.queue.submit([enc.finish()]);
        let params = SsdoParams::new(&sf.info, &SsdoSettings::default());
        let data = gbuffer.read(ctx).unwrap();
        for (k, pass) in passes.iter_mut().enumerate() {
            let planned = pass.prepare(ctx, gbuffer.views(), &params).unwrap();
            if planned.switched {
                switch_frames[k].push(frame);
            }
            // The region holds every geometry pixel of this frame.
            if let Some(r) = planned.plan.region {
                let l = &data.levels[0];
                for y in 0..h {
                    for x in 0..w {
                        if !is_sky(l.nd[l.index(x, y)][3]) {
                            assert!(
                                (r.x0..r.x1).contains(&x) && (r.y0..r.y1).contains(&y),
                                "frame {frame}: geometry at ({x}, {y}) outside {r:?}"
                            );
                        }
                    }
                }
            }
            let naive = plan(
                &Variant::parse(&planned.plan.full).unwrap(),
                &planned.plan.features,
                &limits,
                Quality::Balanced,
            );
            if last_naive[k].as_ref().is_some_and(|v| *v != naive.variant) {
                naive_changes[k] += 1;
            }
            last_naive[k] = Some(naive.variant);
            // The planned pass runs and writes finite output.
            let out = run_frame(ctx, pass.pass(), &planned.plan.params(&params)).unwrap();
            assert!(out.color.iter().all(|c| c.iter().all(|v| v.is_finite())));
        }
    }
    for (k, frames) in switch_frames.iter().enumerate() {
        eprintln!(
            "method {k}: switches at frames {frames:?} (replanning from scratch: {} changes)",
            naive_changes[k]
        );
        assert!(
            (1..=5).contains(&frames.len()) && frames.contains(&60),
            "method {k}: {frames:?}"
        );
        assert!(
            frames.windows(2).all(|p| p[1] > p[0] + 1),
            "method {k}: switches on consecutive frames {frames:?}"
        );
        assert_eq!(frames.len() as u64, passes[k].switches());
    }
}
