//! What a sweep prints and writes: the front's table, the picks per budget, the JSON, the T4
//! export, the tuned profile, and (with `--report`) the report.

use super::SweepResult;
use super::measure::{Ctx, pictures_of};
use crate::failure::Failure;
use serde::Serialize;
use ssdo_core::SsdoSettings;
use ssdo_tune::evaluation::{Evaluation, fastest_within, most_accurate_within, pareto};
use ssdo_tune::pareto::{Point, hypervolume};
use ssdo_tune::shard::Shard;
use ssdo_tune::space::Candidate;
use std::collections::BTreeMap;

/// A front member in the JSON.
#[derive(Serialize)]
struct FrontRow<'a> {
    method: &'a str,
    variant: &'a str,
    settings: &'a BTreeMap<String, f32>,
    /// Every setting the candidate runs with (the varied ones and the method's shipped rest).
    run_settings: SsdoSettings,
    gpu_ms_median: f64,
    final_flip: f64,
    paired_ratio: f64,
    gpu_ms_raw: f64,
    per_scene: &'a BTreeMap<String, f64>,
}

impl<'a> From<&'a Evaluation> for FrontRow<'a> {
    fn from(e: &'a Evaluation) -> Self {
        FrontRow {
            method: &e.method,
            variant: &e.variant,
            settings: &e.settings,
            run_settings: Candidate {
                method: e.method.clone(),
                variant: e.variant.clone(),
                settings: e.settings.clone(),
            }
            .run_settings(),
            gpu_ms_median: e.gpu_ms_median,
            final_flip: e.final_flip,
            paired_ratio: e.paired_ratio,
            gpu_ms_raw: e.gpu_ms_raw,
            per_scene: &e.per_scene,
        }
    }
}

/// The JSON report of a sweep.
#[derive(Serialize)]
struct TuneJson<'a> {
    strategy: String,
    seed: u64,
    adapter: &'a str,
    driver: &'a str,
    backend: &'a str,
    scenes: Vec<String>,
    size: [u32; 2],
    candidates: usize,
    refused: &'a [ssdo_tune::space::Refused],
    shard: Option<Shard>,
    /// Candidates the strategy asked for (each once per fidelity).
    evaluations: usize,
    /// Of those, measured at full fidelity.
    full_evaluations: usize,
    /// Measurements taken now (cache lines appended).
    measured: usize,
    /// Measurements found in the cache.
    cached: usize,
    failed: usize,
    baseline: String,
    baseline_ms: f64,
    front: Vec<FrontRow<'a>>,
    fastest_within_error_budget: Option<FrontRow<'a>>,
    most_accurate_within_time_budget: Option<FrontRow<'a>>,
    hypervolume: f64,
    hv_reference: [f64; 2],
    results: Vec<&'a Evaluation>,
}

/// Prints the front and writes the JSON, the T4 export, the profile and (with `--report`)
/// the report.
#[allow(clippy::too_many_arguments)]
pub fn write(
    cx: &Ctx,
    r: &SweepResult,
    hv_ref: Option<Point>,
    n_evals: usize,
    measured: usize,
    cached: usize,
    shard: Option<Shard>,
) -> Result<(), Failure> {
    let a = r.args;
    let all: Vec<&Evaluation> = r.evals.iter().collect();
    let front = pareto(&all);
    let valid: Vec<&Evaluation> = all.iter().copied().filter(|e| e.valid()).collect();
    let none_flip = all
        .iter()
        .find(|e| e.method == "none")
        .map(|e| e.final_flip)
        .unwrap_or_else(|| valid.iter().map(|e| e.final_flip).fold(0.0, f64::max));
    let reference = hv_ref.unwrap_or(Point {
        time: valid.iter().map(|e| e.paired_ratio).fold(0.0, f64::max) * 1.0001,
        error: none_flip * 1.0001,
    });
    let ratio_pts: Vec<Point> = valid
        .iter()
        .map(|e| Point {
            time: e.paired_ratio,
            error: e.final_flip,
        })
        .collect();
    let hv = hypervolume(&ratio_pts, reference);
    let failed = all.iter().filter(|e| !e.valid()).count();
    let by_error = a.error_budget.and_then(|b| fastest_within(&all, b));
    let by_time = a.time_budget.and_then(|b| most_accurate_within(&all, b));
    // The table.
    println!(
        "\n{} on {}: {} candidates asked for ({} at full fidelity), {measured} measured now, {cached} from the cache, {failed} failed",
        r.strategy,
        r.adapter,
        n_evals,
        r.evals.len()
    );
    println!(
        "front (time = ratio to the baseline {} x its median {:.3} ms, run by run; FLIP = mean over {} views):",
        super::BASELINE,
        r.baseline_ms,
        r.evals.first().map_or(0, |e| e.views)
    );
    print_front(a, &front, &all, by_error, by_time, hv, reference);
    if let Some(path) = &a.json {
        let doc = TuneJson {
            strategy: r.strategy.clone(),
            seed: a.seed,
            adapter: &r.adapter,
            driver: &cx.driver,
            backend: &cx.backend,
            scenes: r.scenes.clone(),
            size: [a.size.0, a.size.1],
            candidates: r.candidates,
            refused: &r.refused,
            shard,
            evaluations: n_evals,
            full_evaluations: r.evals.len(),
            measured,
            cached,
            failed,
            baseline: super::BASELINE.to_string(),
            baseline_ms: r.baseline_ms,
            front: front.iter().map(|e| FrontRow::from(*e)).collect(),
            fastest_within_error_budget: by_error.map(FrontRow::from),
            most_accurate_within_time_budget: by_time.map(FrontRow::from),
            hypervolume: hv,
            hv_reference: [reference.time, reference.error],
            results: all.clone(),
        };
        let text = serde_json::to_string_pretty(&doc).expect("serialises");
        crate::files::write_file(path, (text + "\n").as_bytes())?;
        println!("wrote {}", path.display());
    }
    if let Some(path) = &a.t4 {
        write_t4(path, cx, r, &all)?;
    }
    let profile_path = a
        .profile_out
        .clone()
        .unwrap_or_else(|| a.cache.with_file_name("profile.toml"));
    let profile = super::report::profile(r, &front, &cx.gpu);
    crate::files::write_file(&profile_path, profile.to_toml().as_bytes())?;
    println!("wrote {}", profile_path.display());
    if let Some(dir) = &a.report {
        super::report::write(
            dir,
            r,
            &front,
            by_error,
            by_time,
            hv,
            reference,
            &cx.gpu,
            |e| pictures_of(cx, e),
        )?;
    }
    Ok(())
}

/// The front's table, the picks per budget, the hypervolume and the first failures.
fn print_front(
    a: &super::TuneArgs,
    front: &[&Evaluation],
    all: &[&Evaluation],
    by_error: Option<&Evaluation>,
    by_time: Option<&Evaluation>,
    hv: f64,
    reference: Point,
) {
    let mut t = crate::table::new(
        ["ms", "x base", "FLIP", "method", "variant / settings"],
        0..3,
    );
    for e in front {
        t.add_row([
            format!("{:.3}", e.gpu_ms_median),
            format!("{:.3}", e.paired_ratio),
            format!("{:.5}", e.final_flip),
            e.method.to_string(),
            Candidate {
                method: e.method.clone(),
                variant: e.variant.clone(),
                settings: e.settings.clone(),
            }
            .id(),
        ]);
    }
    println!("{t}");
    if let (Some(b), Some(e)) = (a.error_budget, by_error) {
        println!(
            "fastest with FLIP <= {b}: {} ({:.3} ms, FLIP {:.5})",
            e.variant, e.gpu_ms_median, e.final_flip
        );
    } else if let Some(b) = a.error_budget {
        println!("fastest with FLIP <= {b}: none reaches it");
    }
    if let (Some(b), Some(e)) = (a.time_budget, by_time) {
        println!(
            "most accurate within {b} ms: {} ({:.3} ms, FLIP {:.5})",
            e.variant, e.gpu_ms_median, e.final_flip
        );
    } else if let Some(b) = a.time_budget {
        println!("most accurate within {b} ms: nothing fits");
    }
    println!(
        "hypervolume {hv:.6} (reference: ratio {:.4}, FLIP {:.5})",
        reference.time, reference.error
    );
    for e in all.iter().filter(|e| !e.valid()).take(5) {
        if let Some((k, m)) = &e.failure {
            println!("failed ({}): {}: {}", k.token(), e.variant, m);
        }
    }
}

/// The results in the T4 format.
fn write_t4(
    path: &std::path::Path,
    cx: &Ctx,
    r: &SweepResult,
    all: &[&Evaluation],
) -> Result<(), Failure> {
    let a = r.args;
    let meta = ssdo_tune::t4::Meta {
        adapter: &r.adapter,
        driver: &cx.driver,
        backend: &cx.backend,
        strategy: &r.strategy,
        scenes: &r.scenes,
        size: a.size,
    };
    let doc = ssdo_tune::t4::export(all, &r.refused, &meta);
    let text = serde_json::to_string_pretty(&doc).expect("serialises");
    crate::files::write_file(path, (text + "\n").as_bytes())?;
    println!("wrote {}", path.display());
    Ok(())
}
