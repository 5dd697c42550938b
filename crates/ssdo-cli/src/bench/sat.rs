//! `ssdo bench sat`: sweeps the SAT space on one adapter, best first.
//!
//! Stage 1 runs every shape (tile, elements per invocation, scan, padding, columns, storage)
//! that fits the device at a small probe size, one input in the f32-offset mode, once each.
//! Stage 2 re-measures the fastest shapes of each storage kind in every precision mode and
//! input count at every size, with full repeats, and prints one table per size.

use super::SatBench;
use crate::failure::Failure;
use serde::Serialize;
use ssdo_core::{InputSet, Precision, SatVariant, Storage, Variant};
use ssdo_wgpu::GpuContext;
use ssdo_wgpu::measure::{MeasureOptions, SatMeasurement, measure};
use std::io::Write;

#[derive(Serialize)]
struct Row {
    adapter: String,
    stage: u32,
    #[serde(flatten)]
    m: SatMeasurement,
    sat_over_copy: f64,
    /// Every box average within its tolerance (`ssdo_core::reference::sat::box_tolerance`).
    within_tolerance: bool,
}

/// A variant that could not be measured, or whose error is outside its tolerance: reported,
/// never dropped.
#[derive(Serialize)]
struct Failed {
    variant: String,
    width: u32,
    height: u32,
    stage: u32,
    error: String,
}

/// The JSON document of `ssdo bench sat --json`.
#[derive(Serialize)]
struct SatBenchReport {
    rows: Vec<Row>,
    failed: Vec<Failed>,
}

/// Runs `ssdo bench sat`.
pub fn run(b: &SatBench) -> Result<(), Failure> {
    if b.sizes.is_empty() {
        return Err(Failure::input("--sizes is empty"));
    }
    let ctx = GpuContext::new(b.adapter.as_deref())?;
    if b.sizes
        .iter()
        .chain([&b.probe])
        .any(|&(w, h)| w == 0 || h == 0)
    {
        return Err(Failure::input("sizes must be at least 1x1"));
    }
    let (w0, h0) = b.probe;
    let shapes = shapes(b, &ctx);
    let quick = MeasureOptions {
        warmup: 0,
        repeats: 1,
        boxes: 256,
        ..Default::default()
    };
    let mut rows = Vec::new();
    let mut failed: Vec<Failed> = Vec::new();
    let mut stage1 = Vec::new();
    for (i, v) in shapes.iter().enumerate() {
        eprint!(
            "\rstage 1 at {w0}x{h0}: [{}/{}] {v}        ",
            i + 1,
            shapes.len()
        );
        let _ = std::io::stderr().flush();
        match measure(&ctx, *v, w0, h0, &quick) {
            // Outside its tolerance: reported as failed, and not a candidate for stage 2.
            Ok(m) if !m.error.within_tolerance() => {
                let why = crate::sat::outside_tolerance(&m).expect_err("outside");
                fail(&mut failed, v, (w0, h0), 1, why.message)
            }
            Ok(m) => stage1.push((*v, m)),
            Err(e) => fail(&mut failed, v, (w0, h0), 1, e.to_string()),
        }
    }
    eprintln!();
    stage1.sort_by(|a, b| a.1.gpu_ms.median.total_cmp(&b.1.gpu_ms.median));
    let mut keep: Vec<SatVariant> = Vec::new();
    for storage in [Storage::Buffer, Storage::Texture] {
        keep.extend(
            stage1
                .iter()
                .filter(|(v, _)| v.storage == storage)
                .take(b.keep)
                .map(|(v, _)| *v),
        );
    }
    for (_, m) in &stage1 {
        rows.push(Row {
            adapter: ctx.name().into(),
            stage: 1,
            sat_over_copy: m.gpu_ms.median / m.copy_ms.median,
            within_tolerance: m.error.within_tolerance(),
            m: m.clone(),
        });
    }
    let full = MeasureOptions {
        warmup: 2,
        repeats: b.repeats.max(1),
        boxes: 4096,
        ..Default::default()
    };
    for &(w, h) in &b.sizes {
        let mut table = stage_two(&ctx, &keep, (w, h), &full, &mut failed);
        eprintln!();
        table.sort_by(|a, b| a.gpu_ms.median.total_cmp(&b.gpu_ms.median));
        println!("\n{w}x{h}, best first:");
        crate::sat::print_table(ctx.name(), &table);
        for m in table {
            rows.push(Row {
                adapter: ctx.name().into(),
                stage: 2,
                sat_over_copy: m.gpu_ms.median / m.copy_ms.median,
                within_tolerance: m.error.within_tolerance(),
                m,
            });
        }
    }
    let report = SatBenchReport { rows, failed };
    if let Some(path) = &b.json {
        let text = serde_json::to_string_pretty(&report).expect("serialises");
        crate::files::write_file(path, text.as_bytes())?;
    }
    if report.failed.is_empty() {
        Ok(())
    } else {
        let names: Vec<String> = report
            .failed
            .iter()
            .map(|f| format!("{} at {}x{}", f.variant, f.width, f.height))
            .collect();
        Err(Failure {
            code: 1,
            message: format!(
                "{} SAT variants failed (listed above and under `failed` in the JSON): {}",
                names.len(),
                names.join(", ")
            ),
        })
    }
}

/// Every shape of one input in the f32-offset mode that fits the device at the probe size
/// (and `--filter`).
fn shapes(b: &SatBench, ctx: &GpuContext) -> Vec<SatVariant> {
    let (w0, h0) = b.probe;
    ssdo_core::space::sat_space()
        .into_iter()
        .filter(|v| v.inputs == InputSet::One && v.precision == Precision::F32Offset)
        .filter(|v| {
            b.filter
                .as_ref()
                .is_none_or(|f| v.name().contains(f.as_str()))
        })
        .filter(|v| Variant::Sat(*v).check(&ctx.limits).is_ok())
        .filter(|v| ssdo_wgpu::sat::check_size(v, &ctx.limits, w0, h0).is_ok())
        .collect()
}

/// Stage 2 at one size: every precision mode and input count of the kept shapes, with full
/// repeats.
fn stage_two(
    ctx: &GpuContext,
    keep: &[SatVariant],
    (w, h): (u32, u32),
    full: &MeasureOptions,
    failed: &mut Vec<Failed>,
) -> Vec<SatMeasurement> {
    let mut table = Vec::new();
    let candidates: Vec<SatVariant> = keep
        .iter()
        .flat_map(|&s| {
            Precision::ALL.into_iter().flat_map(move |precision| {
                [InputSet::One, InputSet::Two].map(|inputs| SatVariant {
                    precision,
                    inputs,
                    ..s
                })
            })
        })
        .collect();
    for (i, v) in candidates.iter().enumerate() {
        if let Err(e) = ssdo_wgpu::sat::check_size(v, &ctx.limits, w, h) {
            eprintln!("\r{v} skipped at {w}x{h}: {e}");
            continue;
        }
        eprint!(
            "\rstage 2 at {w}x{h}: [{}/{}] {v}        ",
            i + 1,
            candidates.len()
        );
        let _ = std::io::stderr().flush();
        match measure(ctx, *v, w, h, full) {
            Ok(m) if !m.error.within_tolerance() => {
                let why = crate::sat::outside_tolerance(&m).expect_err("outside");
                fail(failed, v, (w, h), 2, why.message)
            }
            Ok(m) => table.push(m),
            Err(e) => fail(failed, v, (w, h), 2, e.to_string()),
        }
    }
    table
}

/// Reports a variant that could not be measured, or whose error is outside its tolerance.
fn fail(
    failed: &mut Vec<Failed>,
    v: &SatVariant,
    (width, height): (u32, u32),
    stage: u32,
    error: String,
) {
    eprintln!("\n{v} at {width}x{height}: FAILED: {error}");
    failed.push(Failed {
        variant: v.name(),
        width,
        height,
        stage,
        error,
    });
}
