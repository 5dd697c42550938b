//! Every variant of the space against each limits preset, on a device lowered to that preset
//! (`GpuContext::with_limits`): where `Variant::check` accepts, every pipeline and bind group
//! of the variant is created without a wgpu validation error (the passes create them in error
//! scopes and return any error); where it refuses, the refusal names the knob, its value and
//! the limit. A preset beyond the adapter (desktop, on lavapipe) is refused by name, and the
//! variants only it accepts are not run here (counted and printed).
//!
//! One test per preset. Coverage: the whole space, every variant under every preset the
//! adapter hosts, none sampled; the space is cut into runs of [`CHUNK`] variants in its
//! order (`space::all`), each built in a child process of the test binary
//! (`harness::in_child`) on a device of its own, so the memory lavapipe keeps for every
//! pipeline it has compiled (it does not fall when the pipelines or the device are dropped)
//! goes back at each child's exit (16.1 GB in one process before; see [`CHUNK`]).

use crate::harness::{GpuTest, in_child, peak_rss_mib};
use ssdo_core::{DeviceLimits, Variant, space};
use ssdo_wgpu::{GBuffer, GpuContext, SatPass};

/// Variants per child process. A child's memory grows with the pipelines it compiles, most
/// for C's variants: runs of 250 peaked at 3.2 GB (C's, lavapipe, 2026-12-23; 1,000 at 7.9
/// GB), so 150 keeps each child near 2 GB, under the 4 GB this test is held to. Each child
/// prints its peak (`VmHWM`); the test prints it per run.
const CHUNK: usize = 150;

/// One test per preset (`limits::every_variant_..._preset::webgpu [llvmpipe]`).
pub fn tests() -> Vec<GpuTest> {
    ssdo_core::limits::PRESET_NAMES
        .iter()
        .map(|&name| {
            GpuTest::new(
                format!(
                    "every_variant_check_accepts_builds_on_a_device_lowered_to_its_preset::{name}"
                ),
                move |native: &GpuContext| preset(native, name),
            )
        })
        .collect()
}

/// The child's part: `PRESET START END` builds variants START..END of the space on a device
/// lowered to PRESET and prints `built B refused R`; any failure panics, naming each variant.
pub fn child(adapter: usize, arg: &str) {
    let parts: Vec<&str> = arg.split(' ').collect();
    let [name, start, end] = parts[..] else {
        panic!("limits child: `PRESET START END`, not {arg:?}")
    };
    let preset = DeviceLimits::preset(name).expect("listed preset");
    let (start, end): (usize, usize) = (start.parse().unwrap(), end.parse().unwrap());
    let mut ctx = GpuContext::nth(adapter, Some(&preset)).unwrap_or_else(|e| panic!("{e}"));
    // wgpu's own path: it validates every module against the pipeline layout built from
    // its declared bindings (a passed-through module is not looked at; shader_path.rs
    // checks that path).
    ctx.shaders = ssdo_wgpu::ShaderPath::Wgsl;
    let (built, refused) = run_preset(&ctx, &space::all()[start..end]);
    let peak = peak_rss_mib().unwrap_or(0.0);
    println!("built {built} refused {refused} peak_mib {peak:.0}");
}

/// Runs `variants` under one preset; returns (built, refused).
fn run_preset(ctx: &GpuContext, variants: &[Variant]) -> (usize, usize) {
    let (w, h) = (32, 24);
    let t = ssdo_core::reference::sat::random_texels(w, h, 1);
    let tex = ssdo_wgpu::texture::upload_rgba32f(ctx, "input", w, h, &t).expect("upload");
    let view = tex.create_view(&Default::default());
    let g = GBuffer::new(ctx, w, h).expect("G-buffer");
    let (mut built, mut refused) = (0, 0);
    let mut failures = Vec::new();
    for v in variants {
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

/// Every variant under `name`'s preset, a child per [`CHUNK`]; or, for a preset beyond this
/// adapter, its refusal by name.
fn preset(native: &GpuContext, name: &str) {
    let preset = DeviceLimits::preset(name).expect("listed preset");
    let all = space::all().len();
    let adapter = crate::harness::current_adapter();
    match GpuContext::nth(adapter, Some(&preset)) {
        Ok(ctx) => {
            let source = ctx.limits.source.clone();
            drop(ctx);
            let (mut built, mut refused, mut peak) = (0, 0, 0);
            for start in (0..all).step_by(CHUNK) {
                let end = (start + CHUNK).min(all);
                let out = in_child("limits", &format!("{name} {start} {end}"));
                let counts: Vec<usize> = out
                    .split_whitespace()
                    .filter_map(|w| w.parse().ok())
                    .collect();
                let [b, r, mib] = counts[..] else {
                    panic!("{name} {start}..{end}: the child printed {out:?}")
                };
                eprintln!(
                    "{source}, variants {start}..{end}: {b} built, {r} refused, child's peak RSS {mib} MiB"
                );
                assert_eq!(b + r, end - start, "{name} {start}..{end}");
                built += b;
                refused += r;
                peak = peak.max(mib);
            }
            eprintln!(
                "{source}: {built} built, {refused} refused; the children's peak RSS {peak} MiB"
            );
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
