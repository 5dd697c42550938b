//! SAT variants on the GPU against the f64 reference: every precision mode, every scan, both
//! storages, at sizes that are not powers of two and span several tiles.
//!
//! Norm: the largest absolute error of box averages over 2,048 random boxes (half of them up to
//! 32 texels a side), every channel. Tolerances: f32 1e-2 and f32-offset 1e-3 (f32 rounding of
//! corner sums that grow with the image; a scan bug errs by whole tile sums, far above these);
//! u32 fixed point 0.5/65535 (quantisation of the input only), and its box sums bit-exact.

use ssdo_core::reference::{GpuTable, quantise, random_rects, random_texels};
use ssdo_core::sat::MAX_EXACT_BOX_TEXELS;
use ssdo_core::{BankPadding, ColumnPass, InputSet, Precision, SatVariant, ScanAlgorithm, Storage};
use ssdo_tests::gpu;
use ssdo_wgpu::measure::{MeasureOptions, measure};
use ssdo_wgpu::sat::Table;
use ssdo_wgpu::{GpuError, SatPass};

fn tolerance(p: Precision) -> f64 {
    match p {
        Precision::F32 => 1e-2,
        Precision::F32Offset => 1e-3,
        Precision::FixedU32 => 0.5 / 65535.0 + 1e-9,
    }
}

fn variants() -> Vec<SatVariant> {
    let mut out = Vec::new();
    let scans = [
        (
            ScanAlgorithm::Blelloch,
            2,
            BankPadding::Gems { log_banks: 4 },
            ColumnPass::Tree,
        ),
        (
            ScanAlgorithm::Raking,
            2,
            BankPadding::Gems { log_banks: 3 },
            ColumnPass::Serial,
        ),
        (
            ScanAlgorithm::Subgroup,
            4,
            BankPadding::None,
            ColumnPass::Tree,
        ),
        (
            ScanAlgorithm::Serial,
            2,
            BankPadding::None,
            ColumnPass::Serial,
        ),
    ];
    for (i, (scan, per_invocation, padding, columns)) in scans.into_iter().enumerate() {
        for (j, precision) in [Precision::F32, Precision::F32Offset, Precision::FixedU32]
            .into_iter()
            .enumerate()
        {
            for storage in [Storage::Buffer, Storage::Texture] {
                let inputs = if (i + j) % 2 == 0 {
                    InputSet::One
                } else {
                    InputSet::Two
                };
                out.push(SatVariant {
                    tile: 64,
                    per_invocation,
                    scan,
                    padding,
                    inputs,
                    precision,
                    columns,
                    storage,
                    ..SatVariant::default()
                });
            }
        }
    }
    out
}

#[test]
fn every_precision_and_scan_matches_the_f64_reference() {
    let Some(ctx) = gpu() else { return };
    let opts = MeasureOptions {
        seed: 0xC0FFEE,
        warmup: 0,
        repeats: 1,
        boxes: 2048,
    };
    // 333: six 64-wide tiles per row; 5x300: five tiles down each column; 1000x3: sixteen.
    let sizes = [(333, 77), (5, 300), (1000, 3)];
    let mut failures = Vec::new();
    let mut ran = 0;
    for v in variants() {
        if v.check(&ctx.limits).is_err() {
            eprintln!("{v}: refused on {}, not run", ctx.name());
            continue;
        }
        for (k, &(w, h)) in sizes.iter().enumerate() {
            let opts = MeasureOptions {
                seed: opts.seed + k as u64,
                ..opts
            };
            let m = measure(&ctx, v, w, h, &opts).unwrap_or_else(|e| panic!("{v} at {w}x{h}: {e}"));
            ran += 1;
            // Negated so that a NaN error fails too.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            let over = !(m.error.max_abs <= tolerance(v.precision));
            if over {
                failures.push(format!(
                    "{v} at {w}x{h}: max {:.3e} > {:.1e}",
                    m.error.max_abs,
                    tolerance(v.precision)
                ));
            }
        }
    }
    assert!(ran >= 36, "only {ran} runs");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn u32_box_sums_are_exact_at_4096_squared() {
    let Some(ctx) = gpu() else { return };
    let (w, h) = (4096u32, 4096u32);
    let v = SatVariant {
        precision: Precision::FixedU32,
        storage: Storage::Texture,
        ..SatVariant::default()
    };
    let texels = random_texels(w, h, 99);
    let tex = ssdo_wgpu::texture::upload_rgba32f(&ctx, "input", w, h, &texels).unwrap();
    let view = tex.create_view(&Default::default());
    let pass = SatPass::new(&ctx, v, &[&view], w, h).unwrap();
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    pass.encode(&mut enc, None);
    ctx.queue.submit([enc.finish()]);
    let Table::Texture { table, .. } = pass.table() else {
        panic!("texture variant")
    };
    let bytes = ssdo_wgpu::readback::read_texture_16b(&ctx, table, "table").unwrap();
    let table: Vec<[u32; 4]> = bytemuck::pod_collect_to_vec(&bytes);
    let gpu = GpuTable::U32(&table);
    let mut rects = random_rects(w, h, 300, 7, MAX_EXACT_BOX_TEXELS);
    // The corner farthest from the origin, where f32 tables are worst.
    rects.push(ssdo_core::reference::Rect {
        x0: w - 256,
        y0: h - 256,
        x1: w - 1,
        y1: h - 1,
    });
    for r in rects {
        let mut want = [0u64; 4];
        for y in r.y0..=r.y1 {
            for x in r.x0..=r.x1 {
                let t = texels[(y * w + x) as usize];
                for c in 0..4 {
                    want[c] += quantise(t[c]) as u64;
                }
            }
        }
        let got = gpu.box_sum_u32(w, r).unwrap();
        assert_eq!(got.map(u64::from), want, "{r:?}");
    }
}

#[test]
fn device_limits_refuse_before_any_shader_is_built() {
    let Some(ctx) = gpu() else { return };
    let tex =
        ssdo_wgpu::texture::upload_rgba32f(&ctx, "input", 8, 8, &random_texels(8, 8, 1)).unwrap();
    let view = tex.create_view(&Default::default());
    let too_big = SatVariant {
        tile: 8192,
        per_invocation: 2,
        scan: ScanAlgorithm::Blelloch,
        ..SatVariant::default()
    };
    match SatPass::new(&ctx, too_big, &[&view], 8, 8) {
        Err(GpuError::Refused { refusal, .. }) => {
            assert!(refusal.to_string().contains("invocations"), "{refusal}")
        }
        other => panic!("expected a refusal, got {:?}", other.err()),
    }
    match SatPass::new(&ctx, SatVariant::default(), &[&view], 0, 8) {
        Err(GpuError::Size { what: "width", .. }) => {}
        other => panic!("expected a size error, got {:?}", other.err()),
    }
    let huge = ctx.limits.max_texture_dimension_2d;
    let buf = SatVariant {
        storage: Storage::Buffer,
        ..SatVariant::default()
    };
    match SatPass::new(&ctx, buf, &[&view], huge, huge) {
        Err(GpuError::Size { limit, .. }) => {
            assert!(limit.contains("max_storage_buffer_binding_size"), "{limit}")
        }
        other => panic!("expected a size error, got {:?}", other.err()),
    }
}
