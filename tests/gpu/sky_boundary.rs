//! No artefacts of a method's own making along a geometry-to-sky boundary: a lone quad and a
//! lone sphere against the sky occlude nothing (a plane and a convex body see their whole
//! hemisphere), so the ray-traced truth is the G-buffer's colour with visibility 1 and no
//! bounce. Every method, with its shipped settings, must leave them so: no darkening and no
//! bright line at the silhouette, where a screen-space window straddles the sky.
//!
//! Norm: per pixel, the largest channel difference between the method's final colour and the
//! truth's (the G-buffer colour), and the visibility's distance from 1, over every geometry
//! pixel (silhouette pixels included), with the shipped and with the unfitted settings. Tolerance: 0.01 in colour (under 3 of 255 sRGB codes
//! at mid grey; the f16 outputs round by 5e-4) and 0.02 in visibility, at all pixels.

use crate::harness::GpuTest;
use glam::Vec3;
use ssdo_core::gbuffer::is_sky;
use ssdo_core::{Method, SsdoParams, SsdoSettings};
use ssdo_scenes::{Camera, DirectionalLight, Object, Scene};
use ssdo_wgpu::GpuContext;
use ssdo_wgpu::methods;

/// This module's GPU tests (`harness.rs`).
pub fn tests() -> Vec<GpuTest> {
    vec![crate::gpu_test!(
        a_quad_and_a_sphere_against_the_sky_stay_unoccluded
    )]
}

fn lone(name: &str, mesh: ssdo_scenes::Mesh, eye: Vec3) -> Scene {
    Scene {
        name: name.into(),
        objects: vec![Object {
            name: name.into(),
            mesh,
            albedo: Vec3::new(0.7, 0.5, 0.3),
        }],
        camera: Camera {
            eye,
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_radians: 50f32.to_radians(),
            near: 0.05,
            far: 50.0,
        },
        sun: DirectionalLight::new(Vec3::new(0.3, 0.8, 0.5), Vec3::splat(2.5)),
        sky: Vec3::new(0.3, 0.35, 0.45),
        radius: Some(0.5),
    }
}

fn a_quad_and_a_sphere_against_the_sky_stay_unoccluded(ctx: &GpuContext) {
    let scenes = [
        // A tilted quad seen at an angle: its depth changes across it, and its edge meets sky.
        lone(
            "quad",
            ssdo_scenes::shapes::quad(
                Vec3::new(-1.5, -0.3, -1.0),
                Vec3::new(3.0, 0.0, 0.0),
                Vec3::new(0.0, 0.6, 2.0),
            ),
            Vec3::new(0.3, 1.2, 2.0),
        ),
        lone(
            "sphere",
            ssdo_scenes::shapes::uv_sphere(Vec3::ZERO, 1.0, 64, 32),
            Vec3::new(0.0, 0.8, 3.2),
        ),
    ];
    let (w, h) = (128, 80);
    for scene in &scenes {
        let frame = scene.frame(w, h);
        let gbuffer = ssdo_wgpu::rasterise(ctx, &scene.mesh_data(), &frame).expect("raster");
        let data = gbuffer.read(ctx).expect("readback");
        let l0 = &data.levels[0];
        let geometry: Vec<usize> = (0..l0.nd.len()).filter(|&i| !is_sky(l0.nd[i][3])).collect();
        assert!(
            geometry.len() > 1000,
            "{}: only {} pixels",
            scene.name,
            geometry.len()
        );
        // The shipped settings, and the unfitted ones at full strength. (C once darkened a sky
        // silhouette to visibility 0.79: a mip texel there averages the depth of its covered
        // pixels but sits at its centre, off the plane; it now skips such texels.)
        let runs = [Method::A, Method::B, Method::C].into_iter().flat_map(|m| {
            [
                (m, SsdoSettings::for_method(m)),
                (m, SsdoSettings::default()),
            ]
        });
        for (m, settings) in runs {
            let v = methods::default_variant(ctx, m).unwrap();
            let settings = settings.with_scene_radius(scene.reach().0);
            let pass = methods::create(ctx, &v, gbuffer.views()).expect("pass");
            pass.set_frame(&ctx.queue, &SsdoParams::new(&frame.info, &settings));
            let mut enc = ctx.device.create_command_encoder(&Default::default());
            pass.encode(&mut enc, None);
            ctx.queue.submit([enc.finish()]);
            let out = pass.output().read(ctx).expect("readback");
            let (mut worst_color, mut worst_vis) = (0.0f32, 0.0f32);
            for &i in &geometry {
                let (got, want) = (out.color[i], l0.color[i]);
                for k in 0..3 {
                    worst_color = worst_color.max((got[k] - want[k]).abs());
                }
                worst_vis = worst_vis.max(1.0 - got[3]);
            }
            eprintln!(
                "{} {m}: largest colour difference {worst_color:.4}, visibility down to {:.4}",
                scene.name,
                1.0 - worst_vis
            );
            assert!(
                worst_color <= 0.01 && worst_vis <= 0.02,
                "{} {m}: colour off by {worst_color}, visibility {} (the truth: the G-buffer colour, visibility 1)",
                scene.name,
                1.0 - worst_vis
            );
        }
    }
}
