//! `ssdo sat` and `ssdo demo`.

use crate::failure::Failure;
use crate::parse::{parse_size, parse_variant};
use clap::Args;
use ssdo_core::SatVariant;
use ssdo_wgpu::GpuContext;
use ssdo_wgpu::measure::{MeasureOptions, SatMeasurement, measure};

/// Arguments of `ssdo sat`.
#[derive(Args)]
pub struct SatArgs {
    /// Variant name (see `ssdo variants`); default: the default for this kind of device (CPU or GPU).
    #[arg(long)]
    variant: Option<String>,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1920x1080", value_parser = parse_size)]
    size: (u32, u32),
    /// Adapter name (substring, case-insensitive); default: the first adapter.
    #[arg(long)]
    adapter: Option<String>,
    /// Seed of the random input and boxes.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Untimed runs before timing.
    #[arg(long, default_value_t = 2)]
    warmup: usize,
    /// Timed runs.
    #[arg(long, default_value_t = 9)]
    repeats: usize,
    /// Random boxes for the error.
    #[arg(long, default_value_t = 4096)]
    boxes: usize,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// The JSON document of `ssdo sat --json`.
#[derive(serde::Serialize)]
struct SatReport<'a> {
    adapter: &'a str,
    variant: &'a str,
    width: u32,
    height: u32,
    timing: &'a str,
    gpu_ms_median: f64,
    gpu_ms_min: f64,
    gpu_ms_max: f64,
    rows_ms_median: f64,
    columns_ms_median: f64,
    copy_ms_median: f64,
    sat_over_copy: f64,
    max_abs_error: f64,
    rms_error: f64,
    max_error_over_tolerance: f64,
    within_tolerance: bool,
    boxes: usize,
    runs: usize,
}

fn report<'a>(adapter: &'a str, m: &'a SatMeasurement) -> SatReport<'a> {
    SatReport {
        adapter,
        variant: &m.variant,
        width: m.width,
        height: m.height,
        timing: m.timing,
        gpu_ms_median: m.gpu_ms.median,
        gpu_ms_min: m.gpu_ms.min,
        gpu_ms_max: m.gpu_ms.max,
        rows_ms_median: m.rows_ms.median,
        columns_ms_median: m.columns_ms.median,
        copy_ms_median: m.copy_ms.median,
        sat_over_copy: m.gpu_ms.median / m.copy_ms.median,
        max_abs_error: m.error.max_abs,
        rms_error: m.error.rms,
        max_error_over_tolerance: m.error.max_over_tolerance,
        within_tolerance: m.error.within_tolerance(),
        boxes: m.error.boxes,
        runs: m.gpu_ms.runs,
    }
}

/// Prints measurements as a table: time, ratio to the copy kernel measured beside each
/// one, error, and which clock timed it.
pub(crate) fn print_table(adapter: &str, rows: &[SatMeasurement]) {
    println!("adapter: {adapter}");
    let mut t = crate::table::new(
        [
            "variant", "size", "sat ms", "spread", "rows ms", "cols ms", "copy ms", "÷copy",
            "max err", "rms err", "err/tol", "clock",
        ],
        1..11,
    );
    for m in rows {
        t.add_row([
            m.variant.to_string(),
            format!("{}x{}", m.width, m.height),
            format!("{:.3}", m.gpu_ms.median),
            format!("{:.3}", m.gpu_ms.max - m.gpu_ms.min),
            format!("{:.3}", m.rows_ms.median),
            format!("{:.3}", m.columns_ms.median),
            format!("{:.3}", m.copy_ms.median),
            format!("{:.2}", m.gpu_ms.median / m.copy_ms.median),
            format!("{:.2e}", m.error.max_abs),
            format!("{:.2e}", m.error.rms),
            if m.error.within_tolerance() {
                format!("{:.1e}", m.error.max_over_tolerance)
            } else {
                format!("{:.1e}!", m.error.max_over_tolerance)
            },
            m.timing.to_string(),
        ]);
    }
    println!("{t}");
}

/// Runs `ssdo sat`.
pub fn run(args: &SatArgs) -> Result<(), Failure> {
    let named = args.variant.as_deref().map(parse_variant).transpose()?;
    // Device-independent constraints first: no adapter is needed to refuse a bad tile.
    if let Some(variant) = &named {
        variant
            .check_structure()
            .map_err(|r| Failure::input(format!("variant {variant} refused: {r}")))?;
    }
    let ctx = GpuContext::new(args.adapter.as_deref())?;
    // Without --variant: the builder for this kind of device (`ssdo_core::defaults`).
    let variant = named.unwrap_or_else(|| SatVariant::default_for(ctx.kind()));
    let opts = MeasureOptions {
        seed: args.seed,
        warmup: args.warmup,
        repeats: args.repeats.max(1),
        boxes: args.boxes.max(1),
    };
    let (w, h) = args.size;
    let m = measure(&ctx, variant, w, h, &opts)?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report(ctx.name(), &m)).expect("serialises")
        );
    } else {
        print_table(ctx.name(), std::slice::from_ref(&m));
    }
    outside_tolerance(&m)
}

/// A failure when a measurement's box averages are outside their tolerance
/// (`ssdo_core::reference::sat::box_tolerance`: exact u32 sums, the a priori f32 bound).
pub(crate) fn outside_tolerance(m: &SatMeasurement) -> Result<(), Failure> {
    if m.error.within_tolerance() {
        return Ok(());
    }
    Err(Failure {
        code: 1,
        message: format!(
            "{} at {}x{}: a box average is {:.2}x its tolerance (largest error {:.3e})",
            m.variant, m.width, m.height, m.error.max_over_tolerance, m.error.max_abs
        ),
    })
}
