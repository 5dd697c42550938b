//! Every variant of the space against each limits preset, on a device lowered to that preset
//! (`GpuContext::with_limits`): where `Variant::check` accepts, every pipeline and bind group
//! of the variant is created without a wgpu validation error (the passes create them in error
//! scopes and return any error); where it refuses, the refusal names the knob, its value and
//! the limit. A preset beyond the adapter (desktop, on lavapipe) is refused by name, and the
//! variants only it accepts are not run here (counted and printed).
//!
//! One test per preset. Coverage rule: every variant's refusal (or acceptance) is checked
//! under every preset, none sampled; every variant a preset the adapter hosts accepts is
//! built exactly once, under the narrowest preset that accepts it (the first in
//! `PRESET_NAMES`, which runs narrowest first: webgpu, lavapipe, desktop). The test checks
//! what this rests on, for every variant: a preset that accepts it is followed in that order
//! only by presets that accept it too, each of which offers at least every limit and feature
//! the narrower one does, so a build on the narrowest device stands for the wider ones (wgpu
//! validates a pipeline against the device's limits, which only grow). Each hosted preset
//! builds at least one variant and refuses at least one. On lavapipe: webgpu builds what
//! WebGPU's limits allow, lavapipe what only its own allow (was: everything again).
//!
//! The variants a preset builds are cut into runs of [`CHUNK`] in the space's order
//! (`space::all`), each built in a child process of the test binary (`harness::in_child`) on
//! a device of its own, so the memory lavapipe keeps for every pipeline it has compiled (it
//! does not fall when the pipelines or the device are dropped) goes back at each child's exit
//! (16.1 GB in one process before; see [`CHUNK`]).

use crate::harness::{GpuTest, in_child, peak_rss_mib};
use ssdo_core::{DeviceLimits, Variant, space};
use ssdo_wgpu::{GBuffer, GpuContext, SatPass};

/// Variants per child process. A child's memory grows with the pipelines it compiles, most
/// for C's variants: runs of 250 peaked at 3.2 GB (C's, lavapipe, 2026-12-23; 1,000 at 7.9
/// GB), so 150 keeps each child near 2 GB, under the 4 GB this test is held to. Each child
/// prints its peak (`VmHWM`); the test prints it per run.
const CHUNK: usize = 150;

/// Every preset, in `PRESET_NAMES` order (narrowest first).
fn presets() -> Vec<DeviceLimits> {
    ssdo_core::limits::PRESET_NAMES
        .iter()
        .map(|n| DeviceLimits::preset(n).expect("listed preset"))
        .collect()
}

/// The variants built under preset `name`, in the space's order: those it is the narrowest
/// preset to accept (the first in `PRESET_NAMES` whose `check` passes).
fn built_under(name: &str) -> Vec<Variant> {
    let presets = presets();
    space::all()
        .into_iter()
        .filter(|v| {
            presets
                .iter()
                .position(|p| v.check(p).is_ok())
                .is_some_and(|i| ssdo_core::limits::PRESET_NAMES[i] == name)
        })
        .collect()
}

/// Under `preset`: every refusal names its knob, value and limit, and every variant it
/// accepts each wider preset (later in `PRESET_NAMES`) accepts too, which is what building a
/// variant under its narrowest preset only rests on. Returns (accepted, refused); no GPU.
fn check_everywhere(name: &str, preset: &DeviceLimits) -> (usize, usize) {
    let i = ssdo_core::limits::PRESET_NAMES
        .iter()
        .position(|n| *n == name)
        .expect("listed preset");
    let wider = presets().split_off(i + 1);
    for w in &wider {
        assert!(
            w.covers(preset),
            "{} is listed after {name} but offers less: {w:?}",
            w.source
        );
    }
    let (mut accepted, mut refused) = (0, 0);
    let mut failures = Vec::new();
    for v in space::all() {
        match v.check(preset) {
            Err(r) => {
                refused += 1;
                let text = r.to_string();
                if r.knob.is_empty() || r.limit.is_empty() || !text.contains(&r.value) {
                    failures.push(format!("{v}: refusal without knob, value or limit: {text}"));
                }
            }
            Ok(()) => {
                accepted += 1;
                for w in &wider {
                    if let Err(r) = v.check(w) {
                        failures.push(format!(
                            "{v}: accepted under {name} but refused under the wider {}: {r}",
                            w.source
                        ));
                    }
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} under {name}:\n{}",
        failures.len(),
        failures.join("\n")
    );
    (accepted, refused)
}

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

/// The child's part: `PRESET START END` builds variants START..END of those PRESET builds
/// ([`built_under`]) on a device lowered to PRESET and prints `built B refused R`; any
/// failure panics, naming each variant.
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
    let (built, refused) = run_preset(&ctx, &built_under(name)[start..end]);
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
                    _ => ssdo_wgpu::methods::create(ctx, v, g.views()).map(|_| ()),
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

/// Every variant under `name`'s preset: each refusal checked here, each variant it is the
/// narrowest to accept built in a child per [`CHUNK`]; or, for a preset beyond this adapter,
/// its refusal by name.
fn preset(native: &GpuContext, name: &str) {
    let preset = DeviceLimits::preset(name).expect("listed preset");
    let all = space::all().len();
    let (accepted, refused) = check_everywhere(name, &preset);
    assert_eq!(accepted + refused, all);
    let adapter = crate::harness::current_adapter();
    match GpuContext::nth(adapter, Some(&preset)) {
        Ok(ctx) => {
            let source = ctx.limits.source.clone();
            drop(ctx);
            let here = built_under(name).len();
            let (mut built, mut peak) = (0, 0);
            for start in (0..here).step_by(CHUNK) {
                let end = (start + CHUNK).min(here);
                let out = in_child("limits", &format!("{name} {start} {end}"));
                let counts: Vec<usize> = out
                    .split_whitespace()
                    .filter_map(|w| w.parse().ok())
                    .collect();
                let [b, r, mib] = counts[..] else {
                    panic!("{name} {start}..{end}: the child printed {out:?}")
                };
                eprintln!(
                    "{source}, its variants {start}..{end}: {b} built, {r} refused, child's peak RSS {mib} MiB"
                );
                assert_eq!((b, r), (end - start, 0), "{name} {start}..{end}");
                built += b;
                peak = peak.max(mib);
            }
            eprintln!(
                "{source}: {built} built here, {} accepted and built under a narrower preset, {refused} refused; the children's peak RSS {peak} MiB",
                accepted - built
            );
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
