//! `--external` methods on the GPU: the example `examples/external/plain-ao.wgsl` through
//! `ssdo_wgpu::ExternalPass` on a hostile G-buffer (every output finite, visibility in [0, 1],
//! sky untouched) and on a built-in scene (creases darker than open surfaces), across a
//! resize; a two-pass manifest whose second pass reads the first's half-size target, held to
//! an f64 CPU computation of the same; GTAO's three passes; and a shader the device refuses
//! is an error, not a panic.

use crate::harness::GpuTest;
use ssdo_core::gbuffer::{GBufferData, hostile, is_sky, synthetic_frame};
use ssdo_core::{MethodOutput, SsdoParams, SsdoSettings};
use ssdo_tests::{scene_gbuffer, test_seed};
use ssdo_wgpu::{ExternalPass, ExternalShader, GBuffer, GpuContext, GpuError, SsdoPass};
use std::path::Path;

/// This module's GPU tests (`harness.rs`).
pub fn tests() -> Vec<GpuTest> {
    vec![
        crate::gpu_test!(plain_ao_is_finite_and_in_range_on_a_hostile_gbuffer_at_two_sizes),
        crate::gpu_test!(plain_ao_darkens_creases_and_leaves_open_surfaces_lit),
        crate::gpu_test!(a_workgroup_beyond_the_device_is_an_error_not_a_panic),
        crate::gpu_test!(a_two_pass_manifest_matches_its_cpu_computation_on_a_hostile_gbuffer),
        crate::gpu_test!(gtao_runs_its_three_passes_with_visibility_in_range_and_darker_creases),
    ]
}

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

fn plain_ao_is_finite_and_in_range_on_a_hostile_gbuffer_at_two_sizes(ctx: &GpuContext) {
    let shader = plain_ao();
    let seed = test_seed();
    let (g, _) = upload(ctx, &hostile(64, 48, seed));
    let mut pass = ExternalPass::new(ctx, &shader, g.views()).unwrap();
    assert_eq!(pass.variant_name(), "external:plain-ao");
    assert_eq!(pass.pass_names(), ["external"]);
    // The second size is odd and not a multiple of the 8x8 workgroup: every pixel is written.
    for (w, h) in [(64, 48), (45, 31)] {
        let (g, data) = upload(ctx, &hostile(w, h, seed));
        pass.resize(ctx, g.views()).unwrap();
        let params = SsdoParams::new(&synthetic_frame(w, h), &SsdoSettings::default());
        let out = run(ctx, &pass, &params);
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

fn plain_ao_darkens_creases_and_leaves_open_surfaces_lit(ctx: &GpuContext) {
    let (w, h) = (96, 64);
    let (g, data, frame) = scene_gbuffer(ctx, "cornell", w, h);
    let pass = ExternalPass::new(ctx, &plain_ao(), g.views()).unwrap();
    let settings = SsdoSettings::default().with_scene_radius(0.6);
    let out = run(ctx, &pass, &SsdoParams::new(&frame, &settings));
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

fn a_workgroup_beyond_the_device_is_an_error_not_a_panic(ctx: &GpuContext) {
    let text = std::fs::read_to_string(plain_ao().path)
        .unwrap()
        .replace("@workgroup_size(8, 8, 1)", "@workgroup_size(1024, 1024, 1)");
    let path = std::env::temp_dir().join(format!("ssdo-huge-wg-{}.wgsl", std::process::id()));
    std::fs::write(&path, text).unwrap();
    let loaded = ExternalShader::load(&path);
    let _ = std::fs::remove_file(&path);
    let shader = loaded.expect("naga and spirv-val know no device limits");
    assert_eq!(shader.passes[0].workgroup, [1024, 1024, 1]);
    let (g, _) = upload(ctx, &hostile(16, 16, 1));
    match ExternalPass::new(ctx, &shader, g.views()) {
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

/// A two-pass manifest: `down` writes the half-size target `half` (the mean depth of each
/// 2x2 block, clamped at the frame's edge, sky as 0), `up` reads it back at full size with
/// the settings `gain` (f32) and `taps` (i32) and the frame index.
const TWO_PASS: &str = r#"
[settings]
gain = { default = 0.5, range = [0.0, 4.0] }
taps = { default = 1, range = [1, 8], integer = true }
[targets]
half = { format = "r32float", size = "half" }
[[pass]]
file = "down.wgsl"
dispatch = "half"
reads = ["nd"]
writes = ["half"]
[[pass]]
file = "up.wgsl"
dispatch = "frame"
reads = ["half"]
writes = ["out_color", "out_indirect"]
"#;

const DOWN: &str = "
fn depth(p: vec2<i32>) -> f32 {
    let size = vec2<i32>(textureDimensions(nd));
    let z = textureLoad(nd, clamp(p, vec2(0), size - 1), 0).w;
    let b = bitcast<u32>(z);
    return select(0.0, z, b >= 0x00800000u && b <= 0x501502f9u);
}
@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if (any(id.xy >= textureDimensions(half))) { return; }
    let p = vec2<i32>(id.xy) * 2;
    let m = 0.25 * (depth(p) + depth(p + vec2(1, 0)) + depth(p + vec2(0, 1)) + depth(p + vec2(1, 1)));
    textureStore(half, id.xy, vec4(m));
}
";

const UP: &str = "
@compute @workgroup_size(4, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if (any(id.xy >= vec2(params.width, params.height))) { return; }
    let h = min(textureLoad(half, id.xy / 2u, 0).r, 60000.0);
    textureStore(out_color, id.xy, vec4(h, settings.gain * h, f32(settings.taps), 1.0));
    textureStore(out_indirect, id.xy, vec4(f32(settings.frame_index), 0.0, 0.0, 0.0));
}
";

/// Writes the two-pass manifest and its passes into a fresh folder and loads it.
fn two_pass() -> ExternalShader {
    let dir = std::env::temp_dir().join(format!("ssdo-two-pass-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, text) in [("two.toml", TWO_PASS), ("down.wgsl", DOWN), ("up.wgsl", UP)] {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let loaded = ExternalShader::load(&dir.join("two.toml"));
    let _ = std::fs::remove_dir_all(&dir);
    loaded.expect("the two-pass manifest loads")
}

/// f16's spacing at `v` (outputs are rgba16float): half a step is the rounding error.
fn f16_step(v: f64) -> f64 {
    let e = v.abs().max(6.1e-5).log2().floor();
    2f64.powf(e - 10.0)
}

fn a_two_pass_manifest_matches_its_cpu_computation_on_a_hostile_gbuffer(ctx: &GpuContext) {
    let mut shader = two_pass();
    assert_eq!(shader.name, "external:two");
    assert_eq!(shader.passes.len(), 2);
    shader.set("gain", 1.75).unwrap();
    shader.set("taps", 3.0).unwrap();
    assert!(shader.set("taps", 9.0).is_err(), "outside [1, 8]");
    let seed = test_seed();
    // Odd sizes: the half target is 23x16 and 14x7, and the last block is clamped.
    for (w, h) in [(45, 31), (27, 13)] {
        let (g, data) = upload(ctx, &hostile(w, h, seed));
        let pass = ExternalPass::new(ctx, &shader, g.views()).unwrap();
        assert_eq!(pass.pass_names(), ["down", "up"]);
        let params = SsdoParams::new(&synthetic_frame(w, h), &SsdoSettings::default());
        // The second frame: the frame index counts set_frame calls from 0.
        pass.set_frame(&ctx.queue, &params);
        let out = run(ctx, &pass, &params);
        let l0 = &data.levels[0];
        let depth = |x: i64, y: i64| {
            let i = l0.index(
                x.clamp(0, w as i64 - 1) as u32,
                y.clamp(0, h as i64 - 1) as u32,
            );
            let z = l0.nd[i][3];
            if is_sky(z) { 0.0 } else { z as f64 }
        };
        let mut worst = 0.0f64;
        for y in 0..h {
            for x in 0..w {
                let (bx, by) = ((x / 2 * 2) as i64, (y / 2 * 2) as i64);
                let mean = 0.25
                    * (depth(bx, by)
                        + depth(bx + 1, by)
                        + depth(bx, by + 1)
                        + depth(bx + 1, by + 1));
                let want = [mean.min(60000.0), 1.75 * mean.min(60000.0), 3.0, 1.0];
                let i = (y * w + x) as usize;
                for (c, (&got, &want)) in out.color[i].iter().zip(&want).enumerate() {
                    let err = (got as f64 - want).abs();
                    assert!(
                        err <= f16_step(want),
                        "{w}x{h} ({x}, {y}) channel {c}: GPU {got}, CPU {want}"
                    );
                    worst = worst.max(err / f16_step(want));
                }
                assert_eq!(out.indirect[i][0], 1.0, "{w}x{h} ({x}, {y}): frame index");
            }
        }
        eprintln!("{w}x{h}: worst error {worst:.2} f16 steps");
    }
}

fn gtao_runs_its_three_passes_with_visibility_in_range_and_darker_creases(ctx: &GpuContext) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/external/gtao/gtao.toml");
    let shader = ExternalShader::load(&path).expect("the GTAO example loads");
    assert_eq!(shader.name, "external:gtao");
    let (w, h) = (96, 64);
    let (g, data, frame) = scene_gbuffer(ctx, "cornell", w, h);
    let mut medians = Vec::new();
    for q in ssdo_core::Quality::ALL {
        let s = shader.at_quality(q).expect("GTAO has every preset");
        let pass = ExternalPass::new(ctx, &s, g.views()).unwrap();
        assert_eq!(pass.pass_names(), ["prefilter", "main", "denoise"]);
        let settings = SsdoSettings::default().with_scene_radius(0.6);
        let out = run(ctx, &pass, &SsdoParams::new(&frame, &settings));
        let nd = &data.levels[0].nd;
        let mut vis: Vec<f32> = (0..nd.len())
            .filter(|&i| !is_sky(nd[i][3]))
            .map(|i| out.color[i][3])
            .collect();
        assert!(
            out.color
                .iter()
                .chain(&out.indirect)
                .flatten()
                .all(|v| v.is_finite()),
            "{q}: every output finite"
        );
        vis.sort_by(f32::total_cmp);
        let at = |p: f64| vis[((vis.len() - 1) as f64 * p) as usize];
        assert!(
            at(0.0) >= 0.03 - 1e-3 && at(1.0) <= 1.0,
            "{q}: visibility in [0.03, 1]"
        );
        // Open walls stay mostly lit and the room's creases are dark (on llvmpipe: medians
        // 0.74, 0.93, 0.95, 0.95 from Low to Ultra; 2nd percentiles 0.50-0.60).
        assert!(at(0.5) > 0.65, "{q}: median visibility {}", at(0.5));
        assert!(
            at(0.02) < at(0.5) - 0.15,
            "{q}: 2nd percentile {}",
            at(0.02)
        );
        medians.push(at(0.5));
    }
    // One slice's visibility swings with its angle on a slanted plane (the per-slice integral
    // is not 1 there; only the mean over slices is), and the clamp at 1 keeps the swing's
    // low side: more slices light the open surfaces.
    assert!(
        medians[2] > medians[0] + 0.1,
        "High's median {} against Low's {}",
        medians[2],
        medians[0]
    );
}
