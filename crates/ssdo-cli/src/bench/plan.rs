//! `ssdo bench --plan auto`: the planned and the full variant side by side, timed
//! interleaved, both judged against the ray-traced truth.

use super::MethodBench;
use crate::failure::Failure;
use crate::judge::{TruthBudget, judge, truth_cache};
use crate::plan::planned_methods;
use crate::scene_args::SceneArgs;
use crate::stage::Stage;
use serde::Serialize;
use ssdo_core::plan::{Plan, Quality, plan};
use ssdo_core::{Method, Variant};
use ssdo_scenes::{BUILTIN_NAMES, Scene};
use ssdo_wgpu::method_measure::measure_methods;
use ssdo_wgpu::{GpuContext, SsdoPass, methods, run_frame};
use std::io::Write;

/// Largest relative rise of the final-colour FLIP against the truth a plan may cause (the
/// planner's promise at the balanced target).
pub const FLIP_TOLERANCE: f64 = 0.02;

/// The views `ssdo bench --plan auto` runs: `--scene all` is every built-in scene's every
/// view; a built-in scene without `--view` all its views; otherwise the one scene.
fn views_of(scene: &SceneArgs) -> Result<Vec<(String, Scene)>, Failure> {
    let names: Vec<&str> = if scene.scene == "all" {
        BUILTIN_NAMES.to_vec()
    } else if scene.view.is_none() && BUILTIN_NAMES.contains(&scene.scene.as_str()) {
        vec![scene.scene.as_str()]
    } else {
        return Ok(vec![(scene.scene.clone(), scene.load()?)]);
    };
    let mut out = Vec::new();
    for name in names {
        for v in ssdo_scenes::views(name).map_err(Failure::input)? {
            let args = SceneArgs {
                scene: name.to_string(),
                view: Some(v.name.clone()),
                ..scene.clone()
            };
            out.push((format!("{name}/{}", v.name), args.load()?));
        }
    }
    Ok(out)
}

/// One row of `ssdo bench --plan auto`.
#[derive(Serialize, Clone)]
struct PlanRow {
    view: String,
    method: &'static str,
    full: String,
    planned: String,
    rules: Vec<&'static str>,
    full_ms: f64,
    planned_ms: f64,
    /// Median over the runs of the planned time over the full one in the same run.
    ratio_paired: f64,
    full_flip: f64,
    planned_flip: f64,
    /// planned_flip / full_flip - 1.
    flip_change: f64,
    within_tolerance: bool,
    /// A rule fired and the planned variant was faster.
    faster: Option<bool>,
    /// Each dispatch of the full variant alone (median ms).
    full_passes: Vec<(String, f64)>,
    /// Each dispatch of the planned variant alone.
    planned_passes: Vec<(String, f64)>,
}

/// The JSON document of `ssdo bench --plan auto --json`.
#[derive(Serialize)]
struct PlanBenchReport<'a> {
    adapter: &'a str,
    width: u32,
    height: u32,
    plan_quality: Quality,
    repeats: usize,
    flip_tolerance: f64,
    rows: &'a [PlanRow],
    all_within_tolerance: bool,
    all_faster_where_fired: bool,
}

/// A method, its plan, its full pass and its planned pass.
type PlannedPair = (Method, Plan, Box<dyn SsdoPass>, Box<dyn SsdoPass>);

/// Runs `ssdo bench --plan auto`.
pub fn run(b: &MethodBench) -> Result<(), Failure> {
    let budget: TruthBudget = b.truth.budget()?;
    let ctx = GpuContext::new(b.adapter.as_deref())?;
    let wanted = planned_methods(&b.methods, ctx.kind())?;
    let (w, h) = b.size;
    let cache = truth_cache(&b.out);
    let mut rows: Vec<PlanRow> = Vec::new();
    for (label, scene) in views_of(&b.scene)? {
        let settings = b.methods.settings(&scene)?;
        let mut stage = Stage::read_back(&ctx, scene, b.size)?;
        stage.trace(&cache, settings.reach.radius, budget)?;
        let truth = stage.truth();
        let f = stage.features(&settings.params(&stage.frame, Method::B))?;
        // Per method: the full pass and the planned pass.
        let mut passes: Vec<PlannedPair> = Vec::new();
        for (m, full) in &wanted {
            let params = settings.params_for(&stage.frame, *m, Some(full));
            let mut fm = f.clone();
            fm.indirect_strength = params.indirect_strength as f64;
            let p = plan(full, &fm, &ctx.limits, b.plan_quality);
            let full_pass = methods::create(&ctx, full, stage.gbuffer.views())?;
            full_pass.set_frame(&ctx.queue, &params);
            let planned_pass = methods::create(&ctx, &p.planned, stage.gbuffer.views())?;
            planned_pass.set_frame(&ctx.queue, &p.params(&params));
            passes.push((*m, p, full_pass, planned_pass));
        }
        let refs: Vec<&dyn SsdoPass> = passes
            .iter()
            .flat_map(|(_, _, a, b)| [a.as_ref(), b.as_ref()])
            .collect();
        let timings = measure_methods(&ctx, &refs, b.warmup, b.repeats, |r, n| {
            eprint!("\r{label}: run {}/{n}", r + 1);
            let _ = std::io::stderr().flush();
        })?;
        eprintln!();
        for (k, (m, p, full_pass, planned_pass)) in passes.iter().enumerate() {
            let (tf, tp) = (&timings[2 * k], &timings[2 * k + 1]);
            let full = Variant::parse(&p.full).map_err(Failure::input)?;
            let params = settings.params_for(&stage.frame, *m, Some(&full));
            let full_out = run_frame(&ctx, full_pass.as_ref(), &params)?;
            let planned_out = run_frame(&ctx, planned_pass.as_ref(), &p.params(&params))?;
            let (jf, _) = judge(&full_out, truth)?;
            let (jp, _) = judge(&planned_out, truth)?;
            let (ff, fp) = (jf.final_error.flip, jp.final_error.flip);
            let ratios: Vec<f64> = tp
                .runs_ms
                .iter()
                .zip(&tf.runs_ms)
                .map(|(p, f)| p / f)
                .collect();
            let ratio = ssdo_wgpu::measure::Stats::of(&ratios).median;
            let change = if ff > 0.0 { fp / ff - 1.0 } else { 0.0 };
            let rules: Vec<&'static str> = p.skipped.iter().map(|s| s.rule).collect();
            rows.push(PlanRow {
                view: label.clone(),
                method: m.label(),
                full: p.full.clone(),
                planned: p.variant.clone(),
                faster: (!rules.is_empty()).then_some(ratio < 1.0),
                rules,
                full_ms: tf.total_ms.median,
                planned_ms: tp.total_ms.median,
                ratio_paired: ratio,
                full_flip: ff,
                planned_flip: fp,
                flip_change: change,
                within_tolerance: change <= FLIP_TOLERANCE,
                full_passes: passes_of(tf),
                planned_passes: passes_of(tp),
            });
        }
    }
    print_rows(ctx.name(), w, h, &rows);
    let all_within = rows.iter().all(|r| r.within_tolerance);
    let all_faster = rows.iter().all(|r| r.faster != Some(false));
    if let Some(path) = &b.json {
        let report = PlanBenchReport {
            adapter: ctx.name(),
            width: w,
            height: h,
            plan_quality: b.plan_quality,
            repeats: b.repeats,
            flip_tolerance: FLIP_TOLERANCE,
            rows: &rows,
            all_within_tolerance: all_within,
            all_faster_where_fired: all_faster,
        };
        crate::files::write_json(path, &report)?;
        eprintln!("wrote {}", path.display());
    }
    if !all_within {
        let bad: Vec<String> = rows
            .iter()
            .filter(|r| !r.within_tolerance)
            .map(|r| format!("{} {} ({:+.1}%)", r.view, r.method, 100.0 * r.flip_change))
            .collect();
        return Err(Failure {
            code: 1,
            message: format!(
                "the plan raised the FLIP against the truth by more than {:.0}% on: {}",
                100.0 * FLIP_TOLERANCE,
                bad.join(", ")
            ),
        });
    }
    Ok(())
}

fn passes_of(t: &ssdo_wgpu::method_measure::MethodTiming) -> Vec<(String, f64)> {
    t.passes
        .iter()
        .map(|p| (p.name.clone(), p.ms.median))
        .collect()
}

fn print_rows(adapter: &str, w: u32, h: u32, rows: &[PlanRow]) {
    println!(
        "planned against full variants at {w}x{h} on {adapter} (times: medians, ratio: paired)"
    );
    let mut t = crate::table::new(
        [
            "view", "method", "full ms", "plan ms", "ratio", "FLIP", "planned", "change", "rules",
        ],
        2..8,
    );
    for r in rows {
        t.add_row([
            r.view.to_string(),
            r.method.to_string(),
            format!("{:.3}", r.full_ms),
            format!("{:.3}", r.planned_ms),
            format!("{:.3}", r.ratio_paired),
            format!("{:.4}", r.full_flip),
            format!("{:.4}", r.planned_flip),
            format!("{:+.1}%", 100.0 * r.flip_change),
            if r.rules.is_empty() {
                "-".to_string()
            } else {
                r.rules.join(", ")
            },
        ]);
    }
    println!("{t}");
}
