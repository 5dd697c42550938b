//! Every method on a hostile G-buffer (`ssdo_core::gbuffer::hostile`: the synthetic G-buffer
//! laced with NaN, infinite, negative, zero, denormal and huge depths, zero, tiny, short, long,
//! huge, NaN and infinite normals, and HDR, infinite, NaN and negative-infinite colours),
//! uploaded through the normal G-buffer path (level 0 uploaded, mips built on the GPU, all read
//! back as the references' input). The rule for each bad value is docs/bad-values.md.
//!
//! Checked, per method, for its default variant and non-default ones (other sample counts,
//! rotations and blurs for A; other layer counts and mip 0 for B; other kernels, mips and edge
//! fix for C; the paper's shading for B and C; C's normal-weighted blur), at an even and an
//! odd size:
//! - no texel of either output (final colour + visibility, indirect) is NaN or infinite;
//! - every bad-depth texel is sky in the output: its colour (the sanitised G-buffer colour),
//!   visibility 1, no indirect light;
//! - the output matches the method's f64 reference under the norm and bounds of that method's
//!   own GPU test (`ssdo_core::Bounds`: a per-channel tolerance beyond one f16 step, a share of
//!   outlier pixels and an rms; B's are those for tables that carry cancellation error, see
//!   `B_BOUNDS`), that
//!   is `OutputError` over every channel of both outputs, with one change the HDR colours
//!   force: each channel is measured in units of the largest magnitude its computation
//!   involves, where that exceeds 1 (both sides divided by it): the reference value itself, the
//!   pixel's own (clean) colour, and for B and C the neighbourhood's colour average `c_avg`
//!   that the bounce multiplies (C's nearest blurred texel; B's root box mean). Where all of
//!   them are at most 1, the norm is the existing one unchanged. Above, f32 rounding scales
//!   with those magnitudes, not with the output: f16's own storage step is 32 at 65504, and an
//!   occlusion of 2e-4 computed in f32 to 1% (its depths cancel) times a `c_avg` of 5000 is an
//!   indirect term of 1 that is off by 0.01.
//! - the G-buffer's mips match the f64 `downsample` of the level above (relative difference
//!   1e-3) and hold no non-finite value.
//!
//! Seeds are fixed per test and printed; replay one with `SSDO_TEST_SEED` (`ssdo_tests::test_seed`).

use crate::harness::GpuTest;
use ssdo_core::gbuffer::{
    GBufferData, HOSTILE_KINDS, clean_color, downsample, hostile, hostile_texels, is_sky,
    synthetic_frame,
};
use ssdo_core::image_pass::mip_size;
use ssdo_core::reference::a::reference as reference_a;
use ssdo_core::reference::b::{self as reference_b, reference as ssdo_b};
use ssdo_core::reference::c::{self as reference_c, reference as ssdo_c};
use ssdo_core::{
    AVariant, BVariant, Bounds, CVariant, FrameInfo, MethodOutput, OutputError, Rotation,
    SsdoParams, SsdoSettings,
};
use ssdo_tests::test_seed;
use ssdo_wgpu::ssdo_a::SsdoA;
use ssdo_wgpu::ssdo_b::SsdoB;
use ssdo_wgpu::ssdo_c::SsdoC;
use ssdo_wgpu::{GBuffer, GpuContext, SsdoPass};

/// This module's GPU tests (`harness.rs`).
pub fn tests() -> Vec<GpuTest> {
    vec![
        crate::gpu_test!(hostile_gbuffer_holds_every_kind_and_its_mips_stay_finite),
        crate::gpu_test!(ssdo_a_is_finite_and_matches_its_reference_on_hostile_input),
        crate::gpu_test!(ssdo_b_is_finite_and_matches_its_reference_on_hostile_input),
        crate::gpu_test!(ssdo_c_is_finite_and_matches_its_reference_on_hostile_input),
    ]
}

/// The sizes every variant runs at: even, and odd (mips that drop a column and a row).
const SIZES: [(u32, u32); 2] = [(64, 48), (45, 31)];

/// `ssdo_a.rs`'s bounds, per variant (marched directions have their own).
fn a_bounds(v: AVariant) -> Bounds {
    Bounds::for_variant(&ssdo_core::Variant::A(v)).expect("a method variant")
}
/// `ssdo_b.rs`'s bounds for plain-f32 tables, whose box means carry f32 cancellation
/// error, which is what HDR colours do to every table: a 65504 texel adds 65504 to every
/// corner sum below and right of it, whose f32 rounding (about 65504 2^-24 per such texel) no
/// longer cancels between corners. The variants here build u32 tables (B's default), and
/// measured at most 2.5e-4 (relative), within either bound.
const B_BOUNDS: Bounds = Bounds::B_F32;
/// `ssdo_c.rs`'s bounds.
const C_BOUNDS: Bounds = Bounds::C;

/// The hostile G-buffer of `seed`, uploaded with its mips built on the GPU, and what the GPU
/// holds read back.
fn hostile_gbuffer(ctx: &GpuContext, w: u32, h: u32, seed: u64) -> (GBuffer, GBufferData) {
    let data = hostile(w, h, seed);
    let g = GBuffer::new(ctx, w, h).expect("G-buffer");
    g.upload(ctx, &data).expect("upload");
    let back = g.read(ctx).expect("readback");
    (g, back)
}

/// Records one frame of `pass`, waits and reads its output back.
fn run(ctx: &GpuContext, pass: &dyn SsdoPass, params: &SsdoParams) -> MethodOutput {
    pass.set_frame(&ctx.queue, params);
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    pass.encode(&mut encoder, None);
    ctx.queue.submit([encoder.finish()]);
    ctx.wait().expect("GPU work finishes");
    pass.output().read(ctx).expect("output readback")
}

/// The kind planted at each texel of the hostile G-buffer (`None`: none).
fn kinds_at(w: u32, h: u32, seed: u64) -> Vec<Option<&'static str>> {
    let mut at = vec![None; (w * h) as usize];
    for (x, y, kind) in hostile_texels(w, h, seed) {
        at[(y * w + x) as usize] = Some(kind);
    }
    at
}

/// Panics, naming the texels and their planted kinds, if any output channel is not finite.
fn assert_finite(out: &MethodOutput, kinds: &[Option<&str>], what: &str) {
    let bad: Vec<String> = (0..out.color.len())
        .filter(|&i| {
            !out.color[i]
                .iter()
                .chain(&out.indirect[i])
                .all(|v| v.is_finite())
        })
        .map(|i| {
            let (x, y) = (i as u32 % out.width, i as u32 / out.width);
            format!(
                "({x},{y}) {} {:?} {:?}",
                kinds[i].unwrap_or("-"),
                out.color[i],
                out.indirect[i]
            )
        })
        .collect();
    assert!(
        bad.is_empty(),
        "{what}: {} non-finite texels, first: {:?}",
        bad.len(),
        &bad[..bad.len().min(8)]
    );
}

/// Every bad-depth texel is sky in the output: the G-buffer colour sanitised (clamped to
/// [0, 65504], NaN as 0), visibility 1, no indirect light.
fn assert_bad_depth_is_sky(out: &MethodOutput, data: &GBufferData, what: &str) {
    let l0 = &data.levels[0];
    for i in 0..out.color.len() {
        if !is_sky(l0.nd[i][3]) {
            continue;
        }
        let c = clean_color(l0.color[i]);
        assert_eq!(
            out.color[i],
            [c[0], c[1], c[2], 1.0],
            "{what}: sky texel {i} (depth {})",
            l0.nd[i][3]
        );
        assert_eq!(out.indirect[i], [0.0; 4], "{what}: sky texel {i}");
    }
}

/// Both outputs with every channel divided by the larger of its reference magnitude and
/// `scale` of its pixel (at least 1): the comparison in units of the largest magnitude the
/// computation involves (see the module docs).
fn relative(
    got: &MethodOutput,
    want: &MethodOutput,
    scale: &[f64],
) -> (MethodOutput, MethodOutput) {
    let (mut g, mut w) = (got.clone(), want.clone());
    for (gs, ws) in [
        (&mut g.color, &mut w.color),
        (&mut g.indirect, &mut w.indirect),
    ] {
        for (i, (a, b)) in gs.iter_mut().zip(ws.iter_mut()).enumerate() {
            for k in 0..4 {
                let s = (b[k].abs() as f64).max(scale[i]).max(1.0);
                a[k] = (a[k] as f64 / s) as f32;
                b[k] = (b[k] as f64 / s) as f32;
            }
        }
    }
    (g, w)
}

/// Per pixel, the largest channel of its clean G-buffer colour and of `averages` (a colour
/// average per pixel, or none).
fn colour_scale(data: &GBufferData, averages: Option<&[[f64; 3]]>) -> Vec<f64> {
    let l0 = &data.levels[0];
    (0..l0.color.len())
        .map(|i| {
            let c = clean_color(l0.color[i]);
            let own = c[0].max(c[1]).max(c[2]) as f64;
            averages.map_or(own, |a| own.max(a[i][0]).max(a[i][1]).max(a[i][2]))
        })
        .collect()
}

/// SSDO-C's `c_avg` per full-resolution pixel: the colour of its nearest texel of the f64 blur.
fn c_averages(data: &GBufferData, v: &CVariant, params: &SsdoParams) -> Vec<[f64; 3]> {
    let blurred = reference_c::blur(data, v, params).expect("reference blur");
    let l0 = &data.levels[0];
    let (mw, mh) = mip_size(l0.width, l0.height, v.mip);
    (0..l0.height)
        .flat_map(|y| (0..l0.width).map(move |x| (x, y)))
        .map(|(x, y)| {
            let (tx, ty) = ((x >> v.mip).min(mw - 1), (y >> v.mip).min(mh - 1));
            let c = blurred[(ty * mw + tx) as usize].color;
            [c[0], c[1], c[2]]
        })
        .collect()
}

/// SSDO-B's `c_avg` per full-resolution pixel: the root layer's mean colour over the box of
/// its mip texel (sized as `reference_b::reference` sizes it), zero where the box is empty.
fn b_averages(data: &GBufferData, v: &BVariant, params: &SsdoParams) -> Vec<[f64; 3]> {
    let l0 = &data.levels[0];
    let level = &data.levels[v.mip as usize];
    let (mw, mh) = (level.width, level.height);
    // As `reference_b::reference` runs the variant: its frame's uniforms, its tables' encoding.
    let params = &v.frame_params(params);
    let encoding =
        (v.sat.precision == ssdo_core::Precision::FixedU32).then(|| v.table_encoding(params));
    let layers = reference_b::Layers::build(level, params, v.layers, v.mip, l0, encoding);
    (0..l0.height)
        .flat_map(|y| (0..l0.width).map(move |x| (x, y)))
        .map(|(x, y)| {
            let (tx, ty) = ((x >> v.mip).min(mw - 1), (y >> v.mip).min(mh - 1));
            let zq = level.nd[(ty * mw + tx) as usize][3];
            let z = if is_sky(zq) {
                l0.nd[l0.index(tx << v.mip, ty << v.mip)][3]
            } else {
                zq
            };
            if is_sky(z) {
                return [0.0; 3];
            }
            let h = reference_b::box_half(params, z as f64, v.mip, mw, mh);
            let s = layers.node_sums(0, reference_b::box_rect(tx, ty, h, mw, mh));
            let n = s.color[3].max(reference_b::MIN_COUNT);
            [s.color[0] / n, s.color[1] / n, s.color[2] / n]
        })
        .collect()
}

/// All three checks for one output against its reference; `scale` per pixel as
/// [`relative`] takes it.
fn check(
    got: &MethodOutput,
    want: &MethodOutput,
    data: &GBufferData,
    scale: &[f64],
    kinds: &[Option<&str>],
    bounds: Bounds,
    what: &str,
) {
    assert_finite(got, kinds, what);
    assert_finite(want, kinds, &format!("{what} (reference)"));
    assert_bad_depth_is_sky(got, data, what);
    assert_bad_depth_is_sky(want, data, &format!("{what} (reference)"));
    let (g, w) = relative(got, want, scale);
    let e = OutputError::between(&g, &w, bounds.channel);
    eprintln!("{what}: {e:?}");
    assert_eq!(e.non_finite, 0, "{what}: {e:?}");
    assert!(
        e.rms <= bounds.rms,
        "{what}: rms {} > {} ({e:?})",
        e.rms,
        bounds.rms
    );
    assert!(
        e.outlier_fraction <= bounds.outliers,
        "{what}: outlier fraction {} > {} ({e:?})",
        e.outlier_fraction,
        bounds.outliers
    );
}

/// The frame of a size with the default settings, and with the given ones.
fn params(frame: &FrameInfo, settings: &SsdoSettings) -> SsdoParams {
    SsdoParams::new(frame, settings)
}

fn hostile_gbuffer_holds_every_kind_and_its_mips_stay_finite(ctx: &GpuContext) {
    let seed = test_seed();
    for (w, h) in SIZES {
        let texels = hostile_texels(w, h, seed);
        for kind in HOSTILE_KINDS {
            let n = texels.iter().filter(|t| t.2 == *kind).count();
            assert!(n >= 4, "{w}x{h}: {kind} at only {n} texels");
        }
        let (_, back) = hostile_gbuffer(ctx, w, h, seed);
        for k in 1..back.levels.len() {
            let want = downsample(&back.levels[k - 1]);
            let got = &back.levels[k];
            let pairs = got
                .nd
                .iter()
                .zip(&want.nd)
                .chain(got.color.iter().zip(&want.color));
            for (i, (a, b)) in pairs.enumerate() {
                for c in 0..4 {
                    assert!(a[c].is_finite(), "{w}x{h} level {k} texel {i}: {a:?}");
                    let d = (a[c] as f64 - b[c] as f64).abs() / (b[c].abs() as f64).max(1.0);
                    assert!(
                        d < 1e-3,
                        "{w}x{h} level {k} texel {i}: GPU {a:?}, f64 {b:?}"
                    );
                }
            }
        }
    }
}

fn ssdo_a_is_finite_and_matches_its_reference_on_hostile_input(ctx: &GpuContext) {
    let seed = test_seed();
    let variants = [
        AVariant::default(),
        AVariant {
            samples: 32,
            rotation: Rotation::Hash,
            blur: 9,
            march: 0,
        },
        AVariant {
            samples: 4,
            rotation: Rotation::None,
            blur: 0,
            march: 0,
        },
    ];
    for (w, h) in SIZES {
        let (g, back) = hostile_gbuffer(ctx, w, h, seed);
        let kinds = kinds_at(w, h, seed);
        let p = params(&synthetic_frame(w, h), &SsdoSettings::default());
        for v in variants {
            let pass = SsdoA::new(ctx, v, g.views()).expect("SsdoA");
            let got = run(ctx, &pass, &p);
            let want = reference_a(&back, &p, &v).expect("reference");
            let scale = colour_scale(&back, None);
            let what = format!("{w}x{h} {v}");
            check(&got, &want, &back, &scale, &kinds, a_bounds(v), &what);
        }
    }
}

fn ssdo_b_is_finite_and_matches_its_reference_on_hostile_input(ctx: &GpuContext) {
    let seed = test_seed();
    let variants = [
        BVariant::default(),
        BVariant {
            layers: 1,
            ..Default::default()
        },
        BVariant {
            layers: 8,
            mip: 0,
            ..Default::default()
        },
    ];
    let paper = SsdoSettings {
        paper_shading: 1.0,
        ..SsdoSettings::default()
    };
    for (w, h) in SIZES {
        let (g, back) = hostile_gbuffer(ctx, w, h, seed);
        let kinds = kinds_at(w, h, seed);
        let frame = synthetic_frame(w, h);
        for v in variants {
            let pass = SsdoB::new(ctx, v, g.views()).expect("SsdoB");
            for (label, settings) in [("", SsdoSettings::default()), (" paper", paper)] {
                let p = params(&frame, &settings);
                let got = run(ctx, &pass, &p);
                let want = ssdo_b(&back, &p, &v).expect("reference");
                let scale = colour_scale(&back, Some(&b_averages(&back, &v, &p)));
                let what = format!("{w}x{h} {}{label}", v.name());
                check(&got, &want, &back, &scale, &kinds, B_BOUNDS, &what);
            }
        }
    }
}

fn ssdo_c_is_finite_and_matches_its_reference_on_hostile_input(ctx: &GpuContext) {
    let seed = test_seed();
    let variants = [
        CVariant::default(),
        CVariant {
            kernel: 3,
            mip: 0,
            edge_fix: false,
            ..CVariant::default()
        },
        CVariant {
            kernel: 9,
            mip: 1,
            edge_fix: true,
            ..CVariant::default()
        },
    ];
    let settings = [
        ("", SsdoSettings::default()),
        (
            " paper",
            SsdoSettings {
                paper_shading: 1.0,
                ..SsdoSettings::default()
            },
        ),
        (
            " normal power 8",
            SsdoSettings {
                average_normal_power: 8.0,
                ..SsdoSettings::default()
            },
        ),
    ];
    for (w, h) in SIZES {
        let (g, back) = hostile_gbuffer(ctx, w, h, seed);
        let kinds = kinds_at(w, h, seed);
        let frame = synthetic_frame(w, h);
        for v in variants {
            let pass = SsdoC::new(ctx, v, g.views()).expect("SsdoC");
            for (label, s) in &settings {
                let p = params(&frame, s);
                let got = run(ctx, &pass, &p);
                let want = ssdo_c(&back, &p, &v).expect("reference");
                let scale = colour_scale(&back, Some(&c_averages(&back, &v, &p)));
                let what = format!("{w}x{h} {v}{label}");
                check(&got, &want, &back, &scale, &kinds, C_BOUNDS, &what);
            }
        }
    }
}
