//! `ssdo stress`: where each SAT precision mode stops being right, and what the methods make
//! of hostile G-buffers. SAT half here; the methods' half in `stress_methods`.

use crate::failure::Failure;
use crate::{stress_methods, stress_plot};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use ssdo_core::reference::sat::{Corners, offset_for, quantise};
use ssdo_core::sat::{DEFAULT_OFFSET, ELEMENT_BYTES, MAX_EXACT_BOX_TEXELS};
use ssdo_core::stress::{
    BoxPlace, BoxSums, DEPTH_RANGES, DepthEncoding, Pattern, Probe, box_sums,
    f32_box_average_bound, patterns, probes, u32_exact_range,
};
use ssdo_core::{Precision, SatVariant, ScanAlgorithm, Storage};
use ssdo_wgpu::GpuContext;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Box-average error of depth (normalised to [0, 1]) above which a mode counts as failing.
pub const DEPTH_TOLERANCE: f64 = 1e-4;

/// Arguments of `ssdo stress`.
#[derive(Args)]
pub struct StressArgs {
    /// The subset CI runs (small sizes, within a minute on lavapipe).
    #[arg(long)]
    quick: bool,
    /// Write the report as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write a plot (SVG) of depth box-average error against resolution per mode here.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Largest side to run (default: the device's maximum texture size).
    #[arg(long)]
    max_size: Option<u32>,
    /// Run these sizes instead of the grid (repeatable), WIDTHxHEIGHT.
    #[arg(long = "size", value_parser = crate::parse::parse_size)]
    sizes: Vec<(u32, u32)>,
    /// Adapter name (substring, case-insensitive); default: the first adapter.
    #[arg(long)]
    adapter: Option<String>,
    /// Seed of the random boxes and hostile G-buffers.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Skip the methods' half (hostile G-buffers through A, B and C).
    #[arg(long)]
    no_methods: bool,
    /// Skip the SAT half.
    #[arg(long, conflicts_with = "no_methods")]
    no_sat: bool,
    /// Run the methods' half at these sizes instead of its defaults (repeatable), WIDTHxHEIGHT.
    #[arg(long = "method-size", value_parser = crate::parse::parse_size)]
    method_sizes: Vec<(u32, u32)>,
    /// Run only the SAT inputs whose name contains this (e.g. `depth-ndc`, `hdr`); a string
    /// that matches none is refused with the list of names.
    #[arg(long)]
    only: Option<String>,
}

/// The scans each mode is built with: the default barrier-free serial scan (64-wide tiles, so
/// wide rows cross many tiles) and a tree scan (raking, 1024-wide tiles), whose additions
/// happen in another order.
fn scans(texels: u64) -> Vec<SatVariant> {
    let serial = SatVariant {
        storage: Storage::Texture,
        ..SatVariant::default()
    };
    let raking = SatVariant {
        tile: 1024,
        per_invocation: 4,
        scan: ScanAlgorithm::Raking,
        ..serial
    };
    // Above 4096^2 the tree scan's extra run would double the time of the largest sizes; the
    // sizes below show how far the two orders of addition differ (docs/stability.md).
    if texels > TREE_SCAN_MAX_TEXELS {
        vec![serial]
    } else {
        vec![serial, raking]
    }
}

/// The largest size the tree scan runs at.
const TREE_SCAN_MAX_TEXELS: u64 = 4096 * 4096;

/// Sizes of the grid: squares, non-powers of two and rows many tiles wide, by texel count,
/// up to `max` a side; the full grid ends with the largest square and the widest image whose
/// 16-byte-texel tables fit one allocation (`max_buffer_size`: lavapipe refuses textures
/// above 2 GiB, so a 16384^2 vec4 table cannot exist there; 16384x8191 can).
fn sizes(quick: bool, max: u32, max_alloc: u64) -> Vec<(u32, u32)> {
    let all: &[(u32, u32)] = if quick {
        &[(64, 64), (128, 128), (256, 256), (3001, 7), (1000, 600)]
    } else {
        &[
            (64, 64),
            (128, 128),
            (256, 256),
            (12345, 77),
            (16384, 64),
            (1000, 1000),
            (1920, 1080),
            (4096, 4096),
            (8191, 8191),
        ]
    };
    let fits = |&(w, h): &(u32, u32)| {
        w <= max && h <= max && w as u64 * h as u64 * ELEMENT_BYTES as u64 <= max_alloc
    };
    let mut out: Vec<(u32, u32)> = all.iter().copied().filter(fits).collect();
    if !quick {
        // The widest image whose table fits one allocation: rows of `max` texels, the far
        // corner at the last column the device has.
        let rows = (max_alloc / ELEMENT_BYTES as u64 / max as u64).min(max as u64) as u32;
        if rows > 0 && !out.contains(&(max, rows)) {
            out.push((max, rows));
        }
    }
    out.sort_by_key(|&(w, h)| (w as u64 * h as u64, w));
    out
}

/// One box of one input through one mode and scan.
#[derive(Debug, Clone, Serialize)]
pub struct BoxOutcome {
    /// Absolute error of the box average against f64.
    pub abs_error: f64,
    /// The same relative to the true average (where it is not zero).
    pub rel_error: f64,
    /// The a priori bound of f32 modes (`None` for u32).
    pub bound: Option<f64>,
    /// u32 mode, box within its exact range: the wrapping sum equals the quantised sum.
    pub exact: Option<bool>,
    /// A table corner or the average was NaN or infinite.
    pub non_finite: bool,
}

/// One input at one size through one mode and scan: the worst box.
#[derive(Debug, Clone, Serialize)]
pub struct InputRow {
    /// `WIDTHxHEIGHT`.
    pub resolution: String,
    /// The SAT variant.
    pub variant: String,
    /// Precision mode name.
    pub mode: String,
    /// The input.
    pub input: String,
    /// Largest absolute box-average error (u32: boxes within its exact range only).
    pub max_abs_error: f64,
    /// Largest relative error.
    pub max_rel_error: f64,
    /// Where the worst box lies, and its area.
    pub worst_place: BoxPlace,
    /// Area of the worst box.
    pub worst_area: u64,
    /// Largest error over the a priori bound (f32 modes; at most 1 when the bound holds).
    pub max_error_over_bound: Option<f64>,
    /// u32 mode: every box within range summed exactly.
    pub exact: Option<bool>,
    /// Boxes measured (u32: within range).
    pub boxes: usize,
    /// Non-finite corners or averages.
    pub non_finite: usize,
}

/// Per precision mode: the answer the suite is for.
#[derive(Debug, Clone, Serialize)]
pub struct ModeSummary {
    /// The first resolution (by texel count) where the depth box-average error exceeds
    /// [`DEPTH_TOLERANCE`]; `None` (null): never, up to the largest size run.
    pub first_failing_resolution: Option<String>,
    /// Largest depth box-average error per resolution (over every depth input and scan).
    pub max_abs_error: BTreeMap<String, f64>,
    /// The largest error over the a priori bound anywhere (f32 modes).
    pub max_error_over_bound: Option<f64>,
    /// u32: box sums exact (after quantisation) on every box within range, every input.
    pub exact_box_sums: Option<bool>,
    /// u32: the largest box it sums exactly, in texels.
    pub box_limit_texels: Option<u64>,
    /// The input's quantisation step (u32, in the input's units).
    pub quantisation_step: Option<f64>,
}

/// What one u32 quantisation step means in the scene, per depth input.
#[derive(Debug, Clone, Serialize)]
pub struct DepthStep {
    /// The input.
    pub input: String,
    /// One step, in view-space units, at the near plane.
    pub world_step_near: f64,
    /// One step at the far plane.
    pub world_step_far: f64,
}

/// The JSON document of `ssdo stress --json`.
#[derive(Debug, Serialize)]
pub struct StressReport {
    /// Adapter.
    pub adapter: String,
    /// `--quick` was given.
    pub quick: bool,
    /// Depth tolerance behind `first_failing_resolution`.
    pub depth_tolerance: f64,
    /// Resolutions run, by texel count.
    pub resolutions: Vec<String>,
    /// Per precision mode.
    pub modes: BTreeMap<String, ModeSummary>,
    /// Every input, size, mode and scan.
    pub inputs: Vec<InputRow>,
    /// u32 quantisation in scene units.
    pub depth_steps: Vec<DepthStep>,
    /// Hostile G-buffers through every method.
    pub methods: Vec<stress_methods::MethodRow>,
    /// What one u32 step of SSDO-B's table values is on every built-in view.
    pub b_u32_steps: Vec<stress_methods::BU32Row>,
    /// Non-finite values over the whole grid (SAT corners and averages, method outputs).
    pub non_finite_outputs: usize,
}

/// Uploads four inputs as the channels of one texture (the SAT scans all four at once) and
/// returns it with each channel's whole-image sums, accumulated while the strips are drawn.
fn upload_group(
    ctx: &GpuContext,
    group: &[Pattern; 4],
    width: u32,
    height: u32,
) -> Result<(ssdo_wgpu::wgpu::Texture, [BoxSums; 4]), Failure> {
    let mut whole = [BoxSums {
        f64_sum: 0.0,
        quantised_sum: 0,
    }; 4];
    let tex = ssdo_wgpu::texture::upload_rgba32f_strips(
        ctx,
        "stress input",
        width,
        height,
        |y0, strip| {
            let rows: Vec<[(f64, u64); 4]> = strip
                .par_chunks_mut(width as usize)
                .enumerate()
                .map(|(i, row)| {
                    let y = y0 + i as u32;
                    let mut acc = [(0.0f64, 0u64); 4];
                    for (x, t) in row.iter_mut().enumerate() {
                        for (c, p) in group.iter().enumerate() {
                            let v = p.value(x as u32, y, width, height);
                            t[c] = v;
                            acc[c].0 += v as f64;
                            acc[c].1 += quantise(v) as u64;
                        }
                    }
                    acc
                })
                .collect();
            for r in rows {
                for c in 0..4 {
                    whole[c].f64_sum += r[c].0;
                    whole[c].quantised_sum += r[c].1;
                }
            }
        },
    )?;
    Ok((tex, whole))
}

/// Judges one box: the GPU's corners against the exact sums.
fn judge(
    corners: &Corners,
    sums: &BoxSums,
    probe: &Probe,
    pattern: &Pattern,
    channel: usize,
    precision: Precision,
    (width, height): (u32, u32),
) -> BoxOutcome {
    let area = probe.rect.area();
    let offset = offset_for(precision, DEFAULT_OFFSET);
    let got = corners.average(area, offset)[channel];
    let want = sums.f64_sum / area as f64;
    let err = (got - want).abs();
    let non_finite = !corners.finite() || !got.is_finite();
    let abs_error = if err.is_finite() { err } else { f64::INFINITY };
    let rel_error = if want != 0.0 {
        abs_error / want.abs()
    } else {
        abs_error
    };
    let (bound, exact) = match precision {
        Precision::FixedU32 => {
            let exact = u32_exact_range(probe.rect).then(|| {
                let sum = corners.sum_u32().expect("u32 corners")[channel];
                sums.quantised_sum < (1u64 << 32) && sum as u64 == sums.quantised_sum
            });
            (None, exact)
        }
        _ => {
            let m = if pattern.exceeds_unit_range() {
                ssdo_core::output::F16_MAX
            } else {
                (offset as f64).max(1.0 - offset as f64)
            };
            (Some(f32_box_average_bound(width, height, area, m)), None)
        }
    };
    BoxOutcome {
        abs_error,
        rel_error,
        bound,
        exact,
        non_finite,
    }
}

/// Runs the SAT half over every size: one upload per group of four inputs, every mode and
/// scan built over it, corners read per box.
fn run_sat(
    ctx: &GpuContext,
    sizes: &[(u32, u32)],
    seed: u64,
    only: Option<&str>,
    bar: &ProgressBar,
) -> Result<Vec<InputRow>, Failure> {
    let chosen = selected(only)?;
    // Four inputs a texture; a short last group repeats its first input (skipped below).
    let groups: Vec<[Pattern; 4]> = chosen
        .chunks(4)
        .map(|c| std::array::from_fn(|i| c.get(i).copied().unwrap_or(c[0])))
        .collect();
    let mut rows = Vec::new();
    // Largest first, while the driver's memory is unfragmented (lavapipe could not allocate
    // a 2 GiB texture after a run of smaller ones); the report sorts by size again.
    for &(w, h) in sizes.iter().rev() {
        let resolution = format!("{w}x{h}");
        let ps = probes(w, h, 96, seed ^ (w as u64) << 20 ^ h as u64);
        for group in &groups {
            bar.set_message(format!("{resolution}: uploading {}", group[0].name()));
            let at = |f: Failure| Failure {
                message: format!("{resolution}: {}", f.message),
                ..f
            };
            let (tex, whole) = upload_group(ctx, group, w, h).map_err(at)?;
            let view = tex.create_view(&Default::default());
            bar.set_message(format!("{resolution}: f64 sums"));
            // sums[c][i]: channel c, probe i.
            let sums: Vec<Vec<BoxSums>> = (0..4)
                .map(|c| {
                    ps.par_iter()
                        .map(|p| match p.place {
                            BoxPlace::Whole => whole[c],
                            _ => box_sums(&group[c], p.rect, w, h),
                        })
                        .collect()
                })
                .collect();
            let rects: Vec<_> = ps.iter().map(|p| p.rect).collect();
            for precision in Precision::ALL {
                for scan in scans(w as u64 * h as u64) {
                    let variant = SatVariant { precision, ..scan };
                    bar.set_message(format!("{resolution}: {variant}"));
                    let corners = ssdo_wgpu::stress::probe_boxes(ctx, variant, &view, w, h, &rects)
                        .map_err(|e| at(e.into()))?;
                    for (c, pattern) in group.iter().enumerate() {
                        if rows.iter().any(|r: &InputRow| {
                            r.resolution == resolution
                                && r.variant == variant.name()
                                && r.input == pattern.name()
                        }) {
                            continue; // a padding repeat of the last group
                        }
                        let outcomes: Vec<(BoxOutcome, &Probe)> = ps
                            .iter()
                            .zip(&corners)
                            .zip(&sums[c])
                            .filter(|((p, _), _)| {
                                precision != Precision::FixedU32 || u32_exact_range(p.rect)
                            })
                            .map(|((p, k), s)| (judge(k, s, p, pattern, c, precision, (w, h)), p))
                            .collect();
                        rows.push(summarise(
                            &resolution,
                            &variant,
                            pattern,
                            precision,
                            &outcomes,
                        ));
                    }
                }
            }
            // Free the input now, not when the allocator gets round to it: the largest sizes
            // need the memory back before the next upload.
            drop(view);
            tex.destroy();
            ctx.wait()?;
            bar.inc(1);
        }
    }
    Ok(rows)
}

/// The inputs `--only` selects (all without it).
fn selected(only: Option<&str>) -> Result<Vec<Pattern>, Failure> {
    let all = patterns();
    let Some(f) = only else { return Ok(all) };
    let chosen: Vec<Pattern> = all
        .iter()
        .copied()
        .filter(|p| p.name().contains(f))
        .collect();
    if chosen.is_empty() {
        let names: Vec<String> = all.iter().map(|p| p.name()).collect();
        return Err(Failure::input(format!(
            "--only {f}: no input's name contains it; the inputs are {}",
            names.join(", ")
        )));
    }
    Ok(chosen)
}

/// The worst box of one input.
fn summarise(
    resolution: &str,
    variant: &SatVariant,
    pattern: &Pattern,
    precision: Precision,
    outcomes: &[(BoxOutcome, &Probe)],
) -> InputRow {
    let worst = outcomes
        .iter()
        .max_by(|a, b| a.0.abs_error.total_cmp(&b.0.abs_error))
        .expect("at least one box");
    let over_bound = outcomes
        .iter()
        .filter_map(|(o, _)| o.bound.map(|b| o.abs_error / b))
        .fold(None, |m: Option<f64>, r| Some(m.map_or(r, |m| m.max(r))));
    InputRow {
        resolution: resolution.into(),
        variant: variant.name(),
        mode: precision.token().into(),
        input: pattern.name(),
        max_abs_error: worst.0.abs_error,
        max_rel_error: outcomes
            .iter()
            .map(|(o, _)| o.rel_error)
            .fold(0.0, f64::max),
        worst_place: worst.1.place,
        worst_area: worst.1.rect.area(),
        max_error_over_bound: over_bound,
        exact: (precision == Precision::FixedU32)
            .then(|| outcomes.iter().all(|(o, _)| o.exact != Some(false))),
        boxes: outcomes.len(),
        non_finite: outcomes.iter().filter(|(o, _)| o.non_finite).count(),
    }
}

/// Per mode: the first failing resolution and the error per resolution, over depth inputs.
fn summarise_modes(rows: &[InputRow], sizes: &[(u32, u32)]) -> BTreeMap<String, ModeSummary> {
    let mut out = BTreeMap::new();
    for precision in Precision::ALL {
        let name = precision.token();
        let mine: Vec<&InputRow> = rows.iter().filter(|r| r.mode == name).collect();
        let depth = |r: &&&InputRow| r.input.starts_with("depth-");
        let mut max_abs = BTreeMap::new();
        let mut first = None;
        for &(w, h) in sizes {
            let res = format!("{w}x{h}");
            let e = mine
                .iter()
                .filter(depth)
                .filter(|r| r.resolution == res)
                .map(|r| r.max_abs_error)
                .fold(0.0, f64::max);
            if first.is_none() && e > DEPTH_TOLERANCE {
                first = Some(res.clone());
            }
            max_abs.insert(res, e);
        }
        let u32_mode = precision == Precision::FixedU32;
        out.insert(
            name.to_string(),
            ModeSummary {
                first_failing_resolution: first,
                max_abs_error: max_abs,
                max_error_over_bound: mine
                    .iter()
                    .filter_map(|r| r.max_error_over_bound)
                    .fold(None, |m: Option<f64>, r| Some(m.map_or(r, |m| m.max(r)))),
                exact_box_sums: u32_mode.then(|| mine.iter().all(|r| r.exact == Some(true))),
                box_limit_texels: u32_mode.then_some(MAX_EXACT_BOX_TEXELS),
                quantisation_step: u32_mode.then(|| Pattern::Noise.quantisation_step()),
            },
        );
    }
    out
}

/// What one u32 step of each depth input means in view space.
fn depth_steps() -> Vec<DepthStep> {
    let step = Pattern::Noise.quantisation_step();
    let mut out = Vec::new();
    for &(near, far) in DEPTH_RANGES {
        for e in DepthEncoding::ALL {
            out.push(DepthStep {
                input: Pattern::Depth {
                    encoding: e,
                    near,
                    far,
                }
                .name(),
                world_step_near: e.world_step(near, near, far, step),
                world_step_far: e.world_step(far, near, far, step),
            });
        }
    }
    out
}

/// Prints the report for people.
fn print_report(r: &StressReport) {
    println!("adapter: {}", r.adapter);
    println!(
        "\nwhere each SAT precision mode breaks (depth box average, |error| > {:.0e}):",
        r.depth_tolerance
    );
    let mut t = comfy_table::Table::new();
    t.load_style(comfy_table::presets::UTF8_FULL_CONDENSED);
    t.set_header(
        ["mode", "first fails"]
            .iter()
            .map(|s| s.to_string())
            .chain(r.resolutions.iter().cloned())
            .collect::<Vec<_>>(),
    );
    for (name, m) in &r.modes {
        t.add_row(
            [
                name.clone(),
                m.first_failing_resolution
                    .clone()
                    .unwrap_or_else(|| "never".into()),
            ]
            .into_iter()
            .chain(
                r.resolutions
                    .iter()
                    .map(|res| format!("{:.2e}", m.max_abs_error[res])),
            )
            .collect::<Vec<_>>(),
        );
    }
    right_align(&mut t, 1);
    println!("{t}");
    // Per input: the worst box over every size and scan, per mode (every row is in the JSON).
    println!(
        "\nworst box average per input, over every size and scan (abs error; rel in brackets):"
    );
    let mut t = comfy_table::Table::new();
    t.load_style(comfy_table::presets::UTF8_FULL_CONDENSED);
    t.set_header(
        std::iter::once("input".to_string())
            .chain(r.modes.keys().cloned())
            .chain(std::iter::once("err/bound".to_string()))
            .collect::<Vec<_>>(),
    );
    let mut inputs: Vec<&str> = r.inputs.iter().map(|x| x.input.as_str()).collect();
    inputs.dedup();
    let mut seen = std::collections::BTreeSet::new();
    for input in inputs.into_iter().filter(|i| seen.insert(*i)) {
        let mut row = vec![input.to_string()];
        let mut over: f64 = 0.0;
        for name in r.modes.keys() {
            let rows = r
                .inputs
                .iter()
                .filter(|x| x.input == input && &x.mode == name);
            let worst = rows
                .clone()
                .max_by(|a, b| a.max_abs_error.total_cmp(&b.max_abs_error));
            over = rows
                .filter_map(|x| x.max_error_over_bound)
                .fold(over, f64::max);
            row.push(match worst {
                Some(w) => format!(
                    "{:.1e} ({:.0e}){}",
                    w.max_abs_error,
                    w.max_rel_error,
                    match w.exact {
                        Some(true) => " exact",
                        Some(false) => " INEXACT",
                        None => "",
                    }
                ),
                None => "-".into(),
            });
        }
        row.push(format!("{over:.1e}"));
        t.add_row(row);
    }
    right_align(&mut t, 1);
    println!("{t}");
    if !r.methods.is_empty() {
        stress_methods::print_rows(&r.methods);
    }
    let (lo, hi) = r
        .b_u32_steps
        .iter()
        .map(|b| b.x_step_over_radius.max(b.z_step_over_radius))
        .fold((f64::MAX, 0.0f64), |(lo, hi), s| (lo.min(s), hi.max(s)));
    if !r.b_u32_steps.is_empty() {
        println!(
            "\nSSDO-B's u32 tables: one step of a position is {lo:.1e} to {hi:.1e} radii over the \
             {} built-in views (their box means err by at most half a step)",
            r.b_u32_steps.len()
        );
    }
    println!(
        "\nnon-finite outputs over the grid: {}",
        r.non_finite_outputs
    );
}

/// Right-aligns every column from `from` on (the numbers).
fn right_align(t: &mut comfy_table::Table, from: usize) {
    for c in t.column_iter_mut().skip(from) {
        c.set_cell_alignment(comfy_table::CellAlignment::Right);
    }
}

/// Runs `ssdo stress`.
pub fn run(args: &StressArgs) -> Result<(), Failure> {
    let ctx = GpuContext::new(args.adapter.as_deref())?;
    let device_max = ctx.limits.max_texture_dimension_2d;
    let max = match args.max_size {
        Some(0) => return Err(Failure::input("--max-size 0: the smallest side is 1")),
        Some(m) if m > device_max => {
            return Err(Failure::input(format!(
                "--max-size {m} exceeds the device's largest texture side, {device_max} \
                 (max_texture_dimension_2d of {})",
                ctx.name()
            )));
        }
        Some(m) => m,
        None => device_max,
    };
    let sizes = if args.sizes.is_empty() {
        sizes(args.quick, max, ctx.limits.max_buffer_size)
    } else {
        let mut s = args.sizes.clone();
        if let Some(&(w, h)) = s.iter().find(|&&(w, h)| w > device_max || h > device_max) {
            return Err(Failure::input(format!(
                "--size {w}x{h} exceeds the device's largest texture side, {device_max} \
                 (max_texture_dimension_2d of {})",
                ctx.name()
            )));
        }
        let alloc = ctx.limits.max_buffer_size;
        if let Some(&(w, h)) = s
            .iter()
            .find(|&&(w, h)| w as u64 * h as u64 * ELEMENT_BYTES as u64 > alloc)
        {
            return Err(Failure::input(format!(
                "--size {w}x{h}: its table needs {} bytes (16 per texel), more than the {alloc} \
                 bytes of one allocation (max_buffer_size of {}; lavapipe refuses larger \
                 textures too)",
                w as u64 * h as u64 * ELEMENT_BYTES as u64,
                ctx.name()
            )));
        }
        s.sort_by_key(|&(w, h)| (w as u64 * h as u64, w));
        s.dedup();
        s
    };
    if sizes.is_empty() && !args.no_sat {
        return Err(Failure::input(format!(
            "--max-size {max} leaves no size of the grid (the smallest is 64x64); name sizes \
             with --size WIDTHxHEIGHT"
        )));
    }
    let groups = selected(args.only.as_deref())?.len().div_ceil(4) as u64;
    let bar = ProgressBar::new(sizes.len() as u64 * groups).with_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} uploads ({elapsed})")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    let mut inputs = if args.no_sat {
        Vec::new()
    } else {
        run_sat(&ctx, &sizes, args.seed, args.only.as_deref(), &bar)?
    };
    let order = |r: &InputRow| {
        sizes
            .iter()
            .position(|&(w, h)| r.resolution == format!("{w}x{h}"))
    };
    inputs.sort_by_key(order);
    let methods = if args.no_methods {
        Vec::new()
    } else {
        let sizes = if args.method_sizes.is_empty() {
            stress_methods::default_sizes(args.quick)
        } else {
            args.method_sizes.clone()
        };
        bar.set_message("methods on hostile G-buffers");
        stress_methods::run(&ctx, &sizes, args.seed)?
    };
    bar.finish_and_clear();
    let non_finite = inputs.iter().map(|r| r.non_finite).sum::<usize>()
        + methods.iter().map(|m| m.non_finite).sum::<usize>();
    let report = StressReport {
        adapter: ctx.name().to_string(),
        quick: args.quick,
        depth_tolerance: DEPTH_TOLERANCE,
        resolutions: sizes.iter().map(|(w, h)| format!("{w}x{h}")).collect(),
        modes: summarise_modes(&inputs, &sizes),
        inputs,
        depth_steps: depth_steps(),
        methods,
        b_u32_steps: stress_methods::b_u32_rows()?,
        non_finite_outputs: non_finite,
    };
    print_report(&report);
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&report).expect("serialises");
        crate::files::write_file(path, text.as_bytes())?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &args.plot {
        stress_plot::write(path, &report)?;
        eprintln!("wrote {}", path.display());
    }
    let bound_broken = report
        .modes
        .values()
        .any(|m| m.max_error_over_bound.is_some_and(|b| b > 1.0));
    let inexact = report
        .modes
        .values()
        .any(|m| m.exact_box_sums == Some(false));
    let method_fail = report.methods.iter().any(|m| !m.within_tolerance);
    if report.non_finite_outputs > 0 || bound_broken || inexact || method_fail {
        return Err(Failure {
            code: 1,
            message: format!(
                "stress found broken promises: {} non-finite outputs{}{}{}",
                report.non_finite_outputs,
                if bound_broken {
                    ", an f32 error above its a priori bound"
                } else {
                    ""
                },
                if inexact {
                    ", an inexact u32 box sum"
                } else {
                    ""
                },
                if method_fail {
                    ", a method outside its reference tolerance"
                } else {
                    ""
                },
            ),
        });
    }
    Ok(())
}
