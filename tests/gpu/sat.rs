//! SAT builds on the GPU beyond the case rows (`tests/cases/sat.toml`, run in
//! `cases.rs`: every precision mode, every scan, both storages, at sizes that are not
//! powers of two and span several tiles): exact u32 sums at 4096x4096, and refusals.
//!
//! Norm: u32 fixed-point box sums bit-exact against the f64 sums of the quantised input.

use crate::harness::GpuTest;
use ssdo_core::reference::sat::{GpuTable, quantise, random_rects, random_texels};
use ssdo_core::sat::MAX_EXACT_BOX_TEXELS;
use ssdo_core::{Precision, SatVariant, ScanAlgorithm, Storage};
use ssdo_wgpu::GpuContext;
use ssdo_wgpu::sat::Table;
use ssdo_wgpu::{GpuError, SatPass};

/// This module's GPU tests (`harness.rs`).
pub fn tests() -> Vec<GpuTest> {
    vec![
        crate::gpu_test!(u32_box_sums_are_exact_at_4096_squared).limits(wgpu::Limits {
            max_texture_dimension_2d: 4096,
            // The 4096x4096 rgba32uint table read back whole.
            max_buffer_size: 1 << 28,
            ..wgpu::Limits::downlevel_webgl2_defaults()
        }),
        crate::gpu_test!(device_limits_refuse_before_any_shader_is_built),
        crate::gpu_test!(measured_error_does_not_depend_on_the_timing_runs),
    ]
}

fn u32_box_sums_are_exact_at_4096_squared(ctx: &GpuContext) {
    let (w, h) = (4096u32, 4096u32);
    let v = SatVariant {
        precision: Precision::FixedU32,
        storage: Storage::Texture,
        ..SatVariant::default()
    };
    let texels = random_texels(w, h, 99);
    let tex = ssdo_wgpu::texture::upload_rgba32f(ctx, "input", w, h, &texels).unwrap();
    let view = tex.create_view(&Default::default());
    let pass = SatPass::new(ctx, v, &[&view], w, h).unwrap();
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    pass.encode(&mut enc, None);
    ctx.queue.submit([enc.finish()]);
    let Table::Texture { table, .. } = pass.table() else {
        panic!("texture variant")
    };
    let bytes = ssdo_wgpu::readback::read_texture_16b(ctx, table, "table").unwrap();
    let table: Vec<[u32; 4]> = bytemuck::pod_collect_to_vec(&bytes);
    let gpu = GpuTable::U32(&table);
    let mut rects = random_rects(w, h, 300, 7, MAX_EXACT_BOX_TEXELS);
    // The corner farthest from the origin, where f32 tables are worst.
    rects.push(ssdo_core::reference::sat::Rect {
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

fn device_limits_refuse_before_any_shader_is_built(ctx: &GpuContext) {
    let tex =
        ssdo_wgpu::texture::upload_rgba32f(ctx, "input", 8, 8, &random_texels(8, 8, 1)).unwrap();
    let view = tex.create_view(&Default::default());
    let too_big = SatVariant {
        tile: 8192,
        per_invocation: 2,
        scan: ScanAlgorithm::Blelloch,
        ..SatVariant::default()
    };
    match SatPass::new(ctx, too_big, &[&view], 8, 8) {
        Err(GpuError::Refused { refusal, .. }) => {
            assert!(refusal.to_string().contains("invocations"), "{refusal}")
        }
        other => panic!("expected a refusal, got {:?}", other.err()),
    }
    match SatPass::new(ctx, SatVariant::default(), &[&view], 0, 8) {
        Err(GpuError::Size { what: "width", .. }) => {}
        other => panic!("expected a size error, got {:?}", other.err()),
    }
    let huge = ctx.limits.max_texture_dimension_2d;
    let buf = SatVariant {
        storage: Storage::Buffer,
        ..SatVariant::default()
    };
    match SatPass::new(ctx, buf, &[&view], huge, huge) {
        Err(GpuError::Size { limit, .. }) => {
            assert!(limit.contains("max_storage_buffer_binding_size"), "{limit}")
        }
        other => panic!("expected a size error, got {:?}", other.err()),
    }
}

/// `measure` rotates the order of the copy, row and column passes between runs; a buffer
/// table's column pass scans in place, so the error must come from a build of its own
/// (before, two runs left the columns scanned twice: errors of 6.5e4).
fn measured_error_does_not_depend_on_the_timing_runs(ctx: &GpuContext) {
    let v = SatVariant {
        precision: Precision::F32Offset,
        ..SatVariant::default()
    };
    assert_eq!(v.storage, Storage::Buffer);
    for repeats in 1..=3 {
        let opts = ssdo_wgpu::measure::MeasureOptions {
            seed: 5,
            warmup: 1,
            repeats,
            boxes: 512,
        };
        let m = ssdo_wgpu::measure::measure(ctx, v, 97, 61, &opts).unwrap();
        assert!(m.error.within_tolerance(), "{repeats} runs: {:?}", m.error);
    }
}
