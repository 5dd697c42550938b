//! `ssdo stress`, SAT half: hard inputs through every precision mode and scan at every size,
//! each box's average against brute-force f64 sums.

use super::{BoxOutcome, DEPTH_TOLERANCE, DepthStep, InputRow, ModeSummary};
use crate::failure::Failure;
use indicatif::ProgressBar;
use rayon::prelude::*;
use ssdo_core::reference::sat::{Corners, offset_for, quantise};
use ssdo_core::sat::{DEFAULT_OFFSET, ELEMENT_BYTES, MAX_EXACT_BOX_TEXELS};
use ssdo_core::stress::{
    BoxPlace, BoxSums, DEPTH_RANGES, DepthEncoding, Pattern, Probe, box_sums,
    f32_box_average_bound, patterns, probes, u32_exact_range,
};
use ssdo_core::{Precision, SatVariant, ScanAlgorithm, Storage};
use ssdo_wgpu::GpuContext;
use std::collections::BTreeMap;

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
pub fn sizes(quick: bool, max: u32, max_alloc: u64) -> Vec<(u32, u32)> {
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
pub fn run(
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
pub fn selected(only: Option<&str>) -> Result<Vec<Pattern>, Failure> {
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
pub fn summarise_modes(rows: &[InputRow], sizes: &[(u32, u32)]) -> BTreeMap<String, ModeSummary> {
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
pub fn depth_steps() -> Vec<DepthStep> {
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
