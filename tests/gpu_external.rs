//! `--external` shaders on the GPU: the example `examples/external/plain-ao.wgsl` through
//! `ssdo_wgpu::ExternalPass` on a hostile G-buffer (every output finite, visibility in [0, 1],
//! sky untouched) and on a built-in scene (creases darker than open surfaces), across a
//! resize; and a shader the device refuses is an error, not a panic.

use ssdo_core::gbuffer::{GBufferData, hostile, is_sky, synthetic_frame};
use ssdo_core::{MethodOutput, SsdoParams, SsdoSettings};
use ssdo_tests::{gpu, scene_gbuffer, test_seed};
use ssdo_wgpu::{ExternalPass, ExternalShader, GBuffer, GpuContext, GpuError, SsdoPass};
use std::path::Path;

fn plain_ao() -> ExternalShader {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/external/plain-ao.wgsl");
    ExternalShader::load(&path).expect("the example loads")
}

fn run(ctx: &GpuContext, pass: &ExternalPass, params: &SsdoParams) -> MethodOutput {
    pass.set_frame(&ctx.queue, params);
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    pass.encode(&mut enc, None);
    ctx.queue.submit([enc.finish()]);
    ctx.wait().unwrap();
    pass.output().read(ctx).unwrap()
}

fn upload(ctx: &GpuContext, data: &GBufferData) -> (GBuffer, GBufferData) {
    let l0 = &data.levels[0];
    let g = GBuffer::new(ctx, l0.width, l0.height).unwrap();
    g.upload(ctx, data).unwrap();
    let back = g.read(ctx).unwrap();
    (g, back)
}

#[test]
fn plain_ao_is_finite_and_in_range_on_a_hostile_gbuffer_at_two_sizes() {
    let Some(ctx) = gpu() else { return };
    let shader = plain_ao();
    let seed = test_seed();
    let (g, _) = upload(&ctx, &hostile(64, 48, seed));
    let mut pass = ExternalPass::new(&ctx, &shader, g.views()).unwrap();
    assert_eq!(pass.variant_name(), "external:plain-ao");
    assert_eq!(pass.pass_names(), ["external"]);
    // The second size is odd and not a multiple of the 8x8 workgroup: every pixel is written.
    for (w, h) in [(64, 48), (45, 31)] {
        let (g, data) = upload(&ctx, &hostile(w, h, seed));
        pass.resize(&ctx, g.views()).unwrap();
        let params = SsdoParams::new(&synthetic_frame(w, h), &SsdoSettings::default());
        let out = run(&ctx, &pass, &params);
        assert_eq!((out.width, out.height), (w, h));
        let l0 = &data.levels[0];
        for (i, (c, ind)) in out.color.iter().zip(&out.indirect).enumerate() {
            assert!(
                c.iter().chain(ind).all(|v| v.is_finite()),
                "{w}x{h} texel {i}: {c:?} {ind:?}"
            );
            assert!(
                (0.0..=1.0).contains(&c[3]),
                "{w}x{h} texel {i}: visibility {}",
                c[3]
            );
            if is_sky(l0.nd[i][3]) {
                assert_eq!(c[3], 1.0, "{w}x{h} sky texel {i}");
                assert_eq!(ind[..3], [0.0; 3], "{w}x{h} sky texel {i}");
            }
        }
    }
}

#[test]
fn plain_ao_darkens_creases_and_leaves_open_surfaces_lit() {
    let Some(ctx) = gpu() else { return };
    let (w, h) = (96, 64);
    let (g, data, frame) = scene_gbuffer(&ctx, "cornell", w, h);
    let pass = ExternalPass::new(&ctx, &plain_ao(), g.views()).unwrap();
    let settings = SsdoSettings::default().with_scene_radius(0.6);
    let out = run(&ctx, &pass, &SsdoParams::new(&frame, &settings));
    let nd = &data.levels[0].nd;
    let mut vis: Vec<f32> = (0..nd.len())
        .filter(|&i| !is_sky(nd[i][3]))
        .map(|i| out.color[i][3])
        .collect();
    vis.sort_by(f32::total_cmp);
    let at = |q: f64| vis[((vis.len() - 1) as f64 * q) as usize];
    // Most of the room is open wall and floor, which a plane never occludes; its corners and
    // the boxes' feet are dark (on llvmpipe: median 1, 5th percentile 0.78, 1st 0.53).
    assert!(at(0.5) > 0.99, "median visibility {}", at(0.5));
    assert!(at(0.05) < 0.9, "5th percentile {}", at(0.05));
    assert!(at(0.01) < 0.7, "1st percentile {}", at(0.01));
}

#[test]
fn a_workgroup_beyond_the_device_is_an_error_not_a_panic() {
    let Some(ctx) = gpu() else { return };
    let text = std::fs::read_to_string(plain_ao().path)
        .unwrap()
        .replace("@workgroup_size(8, 8, 1)", "@workgroup_size(1024, 1024, 1)");
    let path = std::env::temp_dir().join(format!("ssdo-huge-wg-{}.wgsl", std::process::id()));
    std::fs::write(&path, text).unwrap();
    let loaded = ExternalShader::load(&path);
    let _ = std::fs::remove_file(&path);
    let shader = loaded.expect("naga and spirv-val know no device limits");
    assert_eq!(shader.workgroup, [1024, 1024, 1]);
    let (g, _) = upload(&ctx, &hostile(16, 16, 1));
    match ExternalPass::new(&ctx, &shader, g.views()) {
        Err(GpuError::Wgpu { doing, message }) => {
            assert!(
                doing.contains("external:ssdo-huge-wg"),
                "{doing}: {message}"
            )
        }
        Err(e) => panic!("expected the device's refusal, got {e}"),
        Ok(_) => panic!("a 1024x1024 workgroup was accepted"),
    }
}
