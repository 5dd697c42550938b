//! Property tests of the SAT kernels on the GPU: random sizes, contents, boxes and variants
//! against brute-force f64 sums (not the f64 table, so a corner mistake shared by the table
//! code cannot hide). proptest shrinks a failure to a minimal size and box and prints it;
//! `PROPTEST_CASES` sets the number of cases (default below; CI runs the default).
//!
//! Norms, per box and channel:
//! - u32 fixed point: the wrapping box sum equals the exact sum of the quantised input, and
//!   the average is within half a quantisation step (0.5/65535) of the f64 one.
//! - f32 and f32-offset: |GPU average - f64 average| within the a priori rounding bound of a
//!   sequential table (`ssdo_core::stress::f32_box_average_bound`) taken with the input's own
//!   largest |value - offset|, and never NaN. A corner one texel off moves a small box's
//!   average by a whole texel's value, far outside the bound wherever the table's sums are
//!   small, which is where the offset mode keeps them.

use crate::harness::GpuTest;
use proptest::prelude::*;
use ssdo_core::reference::sat::{GpuTable, Rect, offset_for, quantise, random_texels};
use ssdo_core::sat::DEFAULT_OFFSET;
use ssdo_core::stress::f32_box_average_bound;
use ssdo_core::{BankPadding, ColumnPass, InputSet, Precision, SatVariant, ScanAlgorithm, Storage};
use ssdo_wgpu::sat::Table;
use ssdo_wgpu::{GpuContext, SatPass};

/// Cases per property when `PROPTEST_CASES` is unset: about 20 s on lavapipe.
const CASES: u32 = 24;

/// This module's GPU test (`harness.rs`): needs subgroups, as the variants drawn include
/// subgroup scans.
pub fn tests() -> Vec<GpuTest> {
    vec![crate::gpu_test!(box_queries_match_brute_force_f64).features(wgpu::Features::SUBGROUP)]
}

/// The variants drawn from: every scan, both storages, every precision.
fn variant() -> impl Strategy<Value = SatVariant> {
    let shapes = prop_oneof![
        Just((
            64,
            2,
            ScanAlgorithm::Serial,
            BankPadding::None,
            ColumnPass::Serial
        )),
        Just((
            256,
            4,
            ScanAlgorithm::Raking,
            BankPadding::Gems { log_banks: 4 },
            ColumnPass::Tree
        )),
        Just((
            128,
            2,
            ScanAlgorithm::Blelloch,
            BankPadding::Gems { log_banks: 3 },
            ColumnPass::Serial
        )),
        Just((
            128,
            4,
            ScanAlgorithm::Subgroup,
            BankPadding::None,
            ColumnPass::Tree
        )),
    ];
    let precision = prop_oneof![
        Just(Precision::F32),
        Just(Precision::F32Offset),
        Just(Precision::FixedU32)
    ];
    let storage = prop_oneof![Just(Storage::Buffer), Just(Storage::Texture)];
    (shapes, precision, storage).prop_map(
        |((tile, per_invocation, scan, padding, columns), precision, storage)| SatVariant {
            tile,
            per_invocation,
            scan,
            padding,
            inputs: InputSet::One,
            precision,
            columns,
            storage,
            ..SatVariant::default()
        },
    )
}

/// Texel contents: seeded noise and ramps, sparse single-texel spikes, or one constant.
#[derive(Debug, Clone)]
enum Content {
    Noise(u64),
    Spikes(u64),
    Constant(f32),
}

fn content() -> impl Strategy<Value = Content> {
    prop_oneof![
        any::<u64>().prop_map(Content::Noise),
        any::<u64>().prop_map(Content::Spikes),
        (0.0f32..=1.0).prop_map(Content::Constant),
    ]
}

fn texels(c: &Content, w: u32, h: u32) -> Vec<[f32; 4]> {
    match *c {
        Content::Noise(seed) => random_texels(w, h, seed),
        Content::Spikes(seed) => random_texels(w, h, seed)
            .into_iter()
            .map(|t| t.map(|v| if v > 0.97 { 1.0 } else { 0.0 }))
            .collect(),
        Content::Constant(v) => vec![[v; 4]; (w * h) as usize],
    }
}

/// Boxes as fractions of the image, made concrete once the size is known.
fn boxes() -> impl Strategy<Value = Vec<(f64, f64, f64, f64)>> {
    prop::collection::vec((0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64), 1..12)
}

fn rect(w: u32, h: u32, (a, b, c, d): (f64, f64, f64, f64)) -> Rect {
    let span = |n: u32, p: f64, q: f64| {
        let (i, j) = ((p * n as f64) as u32, (q * n as f64) as u32);
        (i.min(j).min(n - 1), i.max(j).min(n - 1))
    };
    let (x0, x1) = span(w, a, b);
    let (y0, y1) = span(h, c, d);
    Rect { x0, y0, x1, y1 }
}

/// Builds the table on the GPU and reads it back whole.
fn build(ctx: &GpuContext, v: SatVariant, w: u32, h: u32, t: &[[f32; 4]]) -> Vec<u8> {
    let tex = ssdo_wgpu::texture::upload_rgba32f(ctx, "input", w, h, t).expect("upload");
    let view = tex.create_view(&Default::default());
    let pass = SatPass::new(ctx, v, &[&view], w, h).unwrap_or_else(|e| panic!("{v}: {e}"));
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    pass.encode(&mut enc, None);
    ctx.queue.submit([enc.finish()]);
    match pass.table() {
        Table::Buffer(b) => {
            ssdo_wgpu::readback::read_bytes(ctx, b, ssdo_wgpu::sat::table_bytes(&v, w, h), "table")
        }
        Table::Texture { table, .. } => ssdo_wgpu::readback::read_texture_16b(ctx, table, "table"),
    }
    .expect("readback")
}

fn box_queries_match_brute_force_f64(ctx: &GpuContext) {
    let config = ProptestConfig {
        cases: std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(CASES),
        max_shrink_iters: 256,
        ..ProptestConfig::default()
    };
    proptest!(config, |(
        v in variant(),
        w in 1u32..=300,
        h in 1u32..=200,
        c in content(),
        bs in boxes(),
    )| {
        // Every variant drawn here fits lavapipe and any WebGPU device with subgroups; a
        // refusal is reported, not skipped silently.
        if let Err(r) = v.check(&ctx.limits) {
            eprintln!("{v} refused on {}: {r}", ctx.name());
            prop_assume!(false);
        }
        let t = texels(&c, w, h);
        let bytes = build(ctx, v, w, h, &t);
        let offset = offset_for(v.precision, DEFAULT_OFFSET);
        let m = t.iter().flatten().map(|&x| (x - offset).abs() as f64).fold(0.0, f64::max);
        let u32s: Vec<[u32; 4]>;
        let f32s: Vec<[f32; 4]>;
        let table = if v.precision == Precision::FixedU32 {
            u32s = bytemuck::pod_collect_to_vec(&bytes);
            GpuTable::U32(&u32s)
        } else {
            f32s = bytemuck::pod_collect_to_vec(&bytes);
            GpuTable::F32(&f32s)
        };
        for b in bs {
            let r = rect(w, h, b);
            let mut want = [0.0f64; 4];
            let mut want_q = [0u64; 4];
            for y in r.y0..=r.y1 {
                for x in r.x0..=r.x1 {
                    let p = t[(y * w + x) as usize];
                    for k in 0..4 {
                        want[k] += p[k] as f64;
                        want_q[k] += quantise(p[k]) as u64;
                    }
                }
            }
            let area = r.area() as f64;
            let got = table.box_average(w, r, offset);
            let tol = match v.precision {
                Precision::FixedU32 => {
                    let sum = table.box_sum_u32(w, r).expect("u32 table");
                    prop_assert_eq!(sum.map(u64::from), want_q, "{} {}x{} {:?}", v, w, h, r);
                    ssdo_core::reference::sat::box_tolerance(v.precision, offset, w, h, r)
                }
                _ => f32_box_average_bound(w, h, r.area(), m),
            };
            for k in 0..4 {
                let e = (got[k] - want[k] / area).abs();
                prop_assert!(e <= tol, "{} {}x{} {:?} channel {}: |{} - {}| = {:e} > {:e}",
                    v, w, h, r, k, got[k], want[k] / area, e, tol);
            }
        }
    });
}
