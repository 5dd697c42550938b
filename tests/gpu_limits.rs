//! Every variant of the space against each limits preset, on a device lowered to that preset
//! (`GpuContext::with_limits`): where `Variant::check` accepts, every pipeline and bind group
//! of the variant is created without a wgpu validation error (the passes create them in error
//! scopes and return any error); where it refuses, the refusal names the knob, its value and
//! the limit. A preset beyond the adapter (desktop, on lavapipe) is refused by name, and the
//! variants only it accepts are not run here (counted and printed).

use ssdo_core::{DeviceLimits, Variant, space};
use ssdo_wgpu::{GBuffer, GpuContext, SatPass};

/// Runs every variant under one preset; returns (built, refused).
fn run_preset(ctx: &GpuContext) -> (usize, usize) {
    let (w, h) = (32, 24);
    let t = ssdo_core::reference::sat::random_texels(w, h, 1);
    let tex = ssdo_wgpu::texture::upload_rgba32f(ctx, "input", w, h, &t).expect("upload");
    let view = tex.create_view(&Default::default());
    let g = GBuffer::new(ctx, w, h).expect("G-buffer");
    let (mut built, mut refused) = (0, 0);
    let mut failures = Vec::new();
    for v in space::all() {
        match v.check(&ctx.limits) {
            Err(r) => {
                refused += 1;
                let text = r.to_string();
                if r.knob.is_empty() || r.limit.is_empty() || !text.contains(&r.value) {
                    failures.push(format!("{v}: refusal without knob, value or limit: {text}"));
                }
            }
            Ok(()) => {
                let result = match &v {
                    Variant::Sat(s) => {
                        let inputs: Vec<&wgpu::TextureView> =
                            (0..s.inputs.count()).map(|_| &view).collect();
                        SatPass::new(ctx, *s, &inputs, w, h).map(|_| ())
                    }
                    _ => ssdo_wgpu::methods::create(ctx, &v, g.views()).map(|_| ()),
                };
                match result {
                    Ok(()) => built += 1,
                    Err(e) => failures.push(format!("{v}: accepted by check, but {e}")),
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} under {}:\n{}",
        failures.len(),
        ctx.limits.source,
        failures.join("\n")
    );
    (built, refused)
}

#[test]
fn every_variant_check_accepts_builds_on_a_device_lowered_to_its_preset() {
    // The adapter itself must exist (and fail the test under SSDO_REQUIRE_ADAPTER otherwise).
    let Some(native) = ssdo_tests::gpu() else {
        return;
    };
    let all = space::all().len();
    for name in ssdo_core::limits::PRESET_NAMES {
        let preset = DeviceLimits::preset(name).expect("listed preset");
        match GpuContext::with_limits(None, &preset) {
            Ok(mut ctx) => {
                // wgpu's own path: it validates every module against the pipeline layout
                // built from its declared bindings (a passed-through module is not looked at;
                // gpu_shader_path.rs checks that path).
                ctx.shaders = ssdo_wgpu::ShaderPath::Wgsl;
                let (built, refused) = run_preset(&ctx);
                eprintln!("{}: {built} built, {refused} refused", ctx.limits.source);
                assert_eq!(built + refused, all);
                assert!(
                    built > 0 && refused > 0,
                    "{name}: {built} built, {refused} refused"
                );
            }
            Err(e) => {
                // Only a preset beyond this adapter may be refused, and the refusal says why.
                let text = e.to_string();
                assert!(text.contains("asks for more than it has"), "{name}: {text}");
                let only = space::all()
                    .iter()
                    .filter(|v| v.check(&preset).is_ok() && v.check(&native.limits).is_err())
                    .count();
                eprintln!(
                    "{name}: not hosted by {} ({text}); {only} variants only it accepts",
                    native.name()
                );
            }
        }
    }
}
