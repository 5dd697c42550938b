//! One SAT variant measured end to end: seeded input, build, readback, error against the f64
//! reference, and GPU time interleaved with the copy kernel over the same input.

use crate::context::GpuContext;
use crate::copy::CopyPass;
use crate::error::GpuError;
use crate::sat::SatPass;
use crate::timer::Timer;
use serde::Serialize;
use ssdo_core::reference::sat::{
    BoxError, GpuTable, SatF64, box_error, box_tolerance, max_box_texels, offset_for, random_rects,
    random_texels,
};
use ssdo_core::sat::DEFAULT_OFFSET;
use ssdo_core::{Precision, SatLines, SatVariant};
use std::time::Instant;

/// Median and spread of repeated timings, in milliseconds.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Stats {
    /// Median.
    pub median: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
    /// Runs.
    pub runs: usize,
}

impl Stats {
    /// Summarises samples (at least one).
    pub fn of(samples: &[f64]) -> Self {
        let mut s = samples.to_vec();
        s.sort_by(f64::total_cmp);
        let n = s.len();
        let median = if n % 2 == 1 {
            s[n / 2]
        } else {
            0.5 * (s[n / 2 - 1] + s[n / 2])
        };
        Stats {
            median,
            min: s[0],
            max: s[n - 1],
            runs: n,
        }
    }
}

/// How a measurement was taken.
#[derive(Debug, Clone, Serialize)]
pub struct SatMeasurement {
    /// Variant name.
    pub variant: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// `timestamps` (GPU timestamp queries) or `wall-clock` (fallback: submit to completion).
    pub timing: &'static str,
    /// Rows + columns.
    pub gpu_ms: Stats,
    /// Rows pass alone.
    pub rows_ms: Stats,
    /// Columns pass alone.
    pub columns_ms: Stats,
    /// The copy kernel over the same input.
    pub copy_ms: Stats,
    /// Box-average error against the f64 reference of the unquantised input (plane 0 and, for
    /// two inputs, the worst of both).
    pub error: BoxError,
}

/// Options of a measurement.
#[derive(Debug, Clone, Copy)]
pub struct MeasureOptions {
    /// Seed of the input and of the boxes.
    pub seed: u64,
    /// Untimed runs first.
    pub warmup: usize,
    /// Timed runs.
    pub repeats: usize,
    /// Random boxes for the error.
    pub boxes: usize,
}

impl Default for MeasureOptions {
    fn default() -> Self {
        MeasureOptions {
            seed: 1,
            warmup: 2,
            repeats: 9,
            boxes: 4096,
        }
    }
}

/// Seeded inputs of a variant: one texel set per input texture.
pub fn inputs(variant: &SatVariant, width: u32, height: u32, seed: u64) -> Vec<Vec<[f32; 4]>> {
    (0..variant.inputs.count() as u64)
        .map(|k| random_texels(width, height, seed.wrapping_add(k * 7919)))
        .collect()
}

/// Reads a table plane back and measures its error against the reference.
pub fn table_error(
    ctx: &GpuContext,
    pass: &SatPass,
    texels: &[Vec<[f32; 4]>],
    width: u32,
    height: u32,
    opts: &MeasureOptions,
) -> Result<BoxError, GpuError> {
    let v = pass.variant();
    let plane = width as usize * height as usize;
    let rects = random_rects(
        width,
        height,
        opts.boxes,
        opts.seed ^ 0x5eed,
        max_box_texels(v.precision),
    );
    let offset = offset_for(v.precision, DEFAULT_OFFSET);
    let tolerance = |r| box_tolerance(v.precision, offset, width, height, r);
    let mut worst: Option<BoxError> = None;
    let all = match pass.table() {
        crate::sat::Table::Buffer(b) => crate::readback::read_bytes(
            ctx,
            b,
            crate::sat::table_bytes(&v, width, height),
            "SAT table",
        )?,
        crate::sat::Table::Texture { table, .. } => {
            crate::readback::read_texture_16b(ctx, table, "SAT table")?
        }
    };
    for (k, t) in texels.iter().enumerate() {
        let bytes = &all[k * plane * 16..(k + 1) * plane * 16];
        let reference = SatF64::build(width, height, t, |x| x as f64);
        let e = match v.precision {
            Precision::FixedU32 => {
                let table: Vec<[u32; 4]> = bytemuck::pod_collect_to_vec(bytes);
                box_error(
                    &reference,
                    &GpuTable::U32(&table),
                    width,
                    &rects,
                    offset,
                    tolerance,
                )
            }
            _ => {
                let table: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(bytes);
                box_error(
                    &reference,
                    &GpuTable::F32(&table),
                    width,
                    &rects,
                    offset,
                    tolerance,
                )
            }
        };
        // The worst plane, and the worst box against its tolerance over both planes.
        let over = worst.map_or(e.max_over_tolerance, |w: BoxError| {
            w.max_over_tolerance.max(e.max_over_tolerance)
        });
        let mut chosen = match worst {
            Some(w) if w.max_abs >= e.max_abs => w,
            _ => e,
        };
        chosen.max_over_tolerance = over;
        worst = Some(chosen);
    }
    Ok(worst.expect("at least one input"))
}

/// Records `record` (and the timer's resolve) in an encoder of its own, submits it, waits,
/// and returns the wall-clock milliseconds and the timer's timestamps.
pub fn submit_timed(
    ctx: &GpuContext,
    timer: Option<&Timer>,
    record: impl FnOnce(&mut wgpu::CommandEncoder),
) -> Result<(f64, Option<Vec<f64>>), GpuError> {
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    record(&mut enc);
    if let Some(t) = timer {
        t.resolve(&mut enc);
    }
    let start = Instant::now();
    ctx.queue.submit([enc.finish()]);
    ctx.wait()?;
    let wall = start.elapsed().as_secs_f64() * 1e3;
    let ns = match timer {
        Some(t) => Some(t.read_ns(ctx)?),
        None => None,
    };
    Ok((wall, ns))
}

/// Builds, checks and times one variant.
pub fn measure(
    ctx: &GpuContext,
    variant: SatVariant,
    width: u32,
    height: u32,
    opts: &MeasureOptions,
) -> Result<SatMeasurement, GpuError> {
    crate::sat::check_size(&variant, &ctx.limits, width, height)?;
    let texels = inputs(&variant, width, height, opts.seed);
    let textures: Vec<wgpu::Texture> = texels
        .iter()
        .map(|t| crate::texture::upload_rgba32f(ctx, "ssdo sat input", width, height, t))
        .collect::<Result<_, _>>()?;
    let views: Vec<wgpu::TextureView> = textures
        .iter()
        .map(|t| t.create_view(&Default::default()))
        .collect();
    let view_refs: Vec<&wgpu::TextureView> = views.iter().collect();
    let sat = SatPass::new(ctx, variant, &view_refs, width, height)?;
    let copy = CopyPass::new(ctx, &view_refs, variant.storage, width, height)?;
    let timer = Timer::new(ctx, 3);

    // Each pass runs in a submission of its own, in an order that rotates every run: some
    // drivers (lavapipe) write a pass's end timestamp before its work is done unless the
    // work is waited for, so each submission is also timed on the wall clock and the
    // timestamps are used only when they account for at least half of it.
    // The kernels timed, in the order of `samples`: the copy, then the SAT's passes.
    const KERNELS: [Option<SatLines>; 3] = [None, Some(SatLines::Rows), Some(SatLines::Columns)];
    let mut samples: [Vec<f64>; 3] = Default::default();
    let mut walls: [Vec<f64>; 3] = Default::default();
    for run in 0..opts.warmup + opts.repeats.max(1) {
        for step in 0..3 {
            let which = (step + run) % 3;
            let pair = timer.as_ref().map(|t| (t, which as u32));
            let (wall, ns) = submit_timed(ctx, timer.as_ref(), |enc| match KERNELS[which] {
                None => copy.encode(enc, pair),
                Some(pass) => sat.encode_pass(enc, pass, pair),
            })?;
            if run >= opts.warmup {
                walls[which].push(wall);
                if let Some(ns) = ns {
                    samples[which].push(Timer::span_ms(&ns, which as u32, which as u32));
                }
            }
        }
    }
    let plausible = timer.is_some()
        && (0..3).all(|i| Stats::of(&samples[i]).median >= 0.5 * Stats::of(&walls[i]).median);
    let chosen = if plausible { &samples } else { &walls };
    let gpu: Vec<f64> = chosen[1]
        .iter()
        .zip(&chosen[2])
        .map(|(r, c)| r + c)
        .collect();
    let (copies, rows, cols) = (&chosen[0], &chosen[1], &chosen[2]);
    // The rotation leaves the passes in any order, and a buffer table's column pass scans in
    // place (running it twice, or last before the rows, leaves no SAT): the error is measured
    // on one more build, rows then columns.
    submit_timed(ctx, None, |enc| sat.encode(enc, None))?;
    let error = table_error(ctx, &sat, &texels, width, height, opts)?;
    Ok(SatMeasurement {
        variant: variant.name(),
        width,
        height,
        timing: if plausible {
            "timestamps"
        } else {
            "wall-clock"
        },
        gpu_ms: Stats::of(&gpu),
        rows_ms: Stats::of(rows),
        columns_ms: Stats::of(cols),
        copy_ms: Stats::of(copies),
        error,
    })
}
