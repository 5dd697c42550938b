//! `ssdo bench` (methods): none, A, B and C on one G-buffer, interleaved, with per-pass
//! times, dispatches per frame, the ratios B/A and C/A beside the paper's, and each
//! method's error against its f64 reference; `--external` shaders are timed beside them
//! (no reference: no error column).

use super::MethodBench;
use crate::failure::Failure;
use crate::settings::RunSettings;
use crate::stage::Stage;
use serde::Serialize;
use ssdo_core::{Method, OutputError, Variant};
use ssdo_wgpu::measure::Stats;
use ssdo_wgpu::method_measure::{MethodTiming, measure_methods};
use ssdo_wgpu::{ExternalPass, ExternalShader, GpuContext, SsdoPass, methods};
use std::io::Write;

/// The paper's technique times (Table 1, ms_R): A 0.91, B 2.41, C 0.12 ms.
const PAPER_MS: [(Method, f64); 3] = [(Method::A, 0.91), (Method::B, 2.41), (Method::C, 0.12)];

/// One method's row of the JSON report.
#[derive(Serialize)]
struct Row {
    method: &'static str,
    variant: Option<String>,
    /// The preset class this row ran (`low` .. `ultra`), `null` where it is no preset.
    quality: Option<ssdo_core::Quality>,
    /// Whether this is the yardstick's row, which every `ratio_to_a*` is to.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    yardstick: bool,
    dispatches: u32,
    timing: &'static str,
    gpu_ms_median: f64,
    gpu_ms_min: f64,
    gpu_ms_max: f64,
    runs: usize,
    ratio_to_a: Option<f64>,
    /// Ratio of the fastest runs: steadier than the medians' on a shared machine.
    ratio_to_a_min: Option<f64>,
    /// Median over the runs of this method's time over A's in the same run: the machine's
    /// speed changes between runs cancel in each ratio.
    ratio_to_a_paired: Option<f64>,
    paper_ratio_to_a: Option<f64>,
    passes: Vec<ssdo_wgpu::method_measure::PassTiming>,
    error: Option<OutputError>,
    /// The error within the bounds of the method's GPU test (`None` without a reference).
    within_tolerance: Option<bool>,
    /// An `--external` shader's file and code hash (method `external`).
    #[serde(skip_serializing_if = "Option::is_none")]
    external: Option<ExternalSource>,
}

/// Where an `external` row's shader came from.
#[derive(Serialize)]
struct ExternalSource {
    path: String,
    code_hash: String,
    /// Its declared settings as run (a manifest's; empty for a single `.wgsl`).
    settings: std::collections::BTreeMap<String, f32>,
}

/// The yardstick's times in this run ([`ssdo_core::YARDSTICK`]), which every ratio is to.
struct Baseline {
    median: Option<f64>,
    min: Option<f64>,
    runs: Option<Vec<f64>>,
}

impl Row {
    /// An `--external` shader's timed row, with its file, code hash and settings.
    fn external(s: &ExternalShader, t: MethodTiming, a: &Baseline) -> Row {
        let mut row = Row::timed("external", t, a, None);
        row.quality = s.quality;
        row.external = Some(ExternalSource {
            path: s.path.display().to_string(),
            code_hash: s.code_hash.clone(),
            settings: s
                .settings
                .iter()
                .zip(&s.values)
                .map(|(d, v)| (d.name.clone(), *v))
                .collect(),
        });
        row
    }

    /// `none`'s row: no time, every ratio 0 where there is a yardstick.
    fn none(a_ms: Option<f64>) -> Row {
        Row {
            method: Method::None.label(),
            variant: None,
            quality: None,
            yardstick: false,
            dispatches: 0,
            timing: "none",
            gpu_ms_median: 0.0,
            gpu_ms_min: 0.0,
            gpu_ms_max: 0.0,
            runs: 0,
            ratio_to_a: a_ms.map(|_| 0.0),
            ratio_to_a_min: a_ms.map(|_| 0.0),
            ratio_to_a_paired: a_ms.map(|_| 0.0),
            paper_ratio_to_a: Some(0.0),
            passes: vec![],
            error: None,
            within_tolerance: None,
            external: None,
        }
    }

    /// A timed row: `t`'s times and their ratios to A's.
    fn timed(method: &'static str, t: MethodTiming, a: &Baseline, paper: Option<f64>) -> Row {
        let MethodTiming {
            variant,
            dispatches,
            timing,
            total_ms,
            runs_ms,
            passes,
        } = t;
        let paired = a.runs.as_ref().map(|a| {
            let ratios: Vec<f64> = runs_ms.iter().zip(a).map(|(m, a)| m / a).collect();
            Stats::of(&ratios).median
        });
        Row {
            method,
            yardstick: variant == ssdo_core::YARDSTICK,
            variant: Some(variant),
            quality: None,
            dispatches,
            timing,
            gpu_ms_median: total_ms.median,
            gpu_ms_min: total_ms.min,
            gpu_ms_max: total_ms.max,
            runs: total_ms.runs,
            ratio_to_a: a.median.map(|a| total_ms.median / a),
            ratio_to_a_min: a.min.map(|a| total_ms.min / a),
            ratio_to_a_paired: paired,
            paper_ratio_to_a: paper,
            passes,
            error: None,
            within_tolerance: None,
            external: None,
        }
    }
}

#[derive(Serialize)]
struct Report {
    adapter: String,
    scene: String,
    width: u32,
    height: u32,
    warmup: usize,
    repeats: usize,
    /// The variant every `ratio_to_a*` is to.
    yardstick: &'static str,
    methods: Vec<Row>,
}

fn paper_ratio(m: Method) -> Option<f64> {
    let a = PAPER_MS[0].1;
    PAPER_MS.iter().find(|(k, _)| *k == m).map(|(_, ms)| ms / a)
}

/// Runs the method benchmark.
pub fn run(b: &MethodBench) -> Result<(), Failure> {
    if b.plan.is_some() {
        return super::plan::run(b);
    }
    let ctx = GpuContext::new(b.adapter.as_deref())?;
    let mut lineup = b.methods.lineup(ctx.kind())?;
    // Every ratio is to the yardstick: timed beside the rest when the lineup lacks it.
    let yardstick = ssdo_core::quality::yardstick();
    if !lineup.iter().any(|(_, v)| v.as_ref() == Some(&yardstick)) {
        let at = lineup
            .iter()
            .take_while(|(m, _)| *m == Method::None)
            .count();
        lineup.insert(at, (Method::A, Some(yardstick)));
    }
    let externals = b.methods.externals()?;
    let scene = b.scene.load()?;
    let settings = b.methods.settings(&scene)?;
    let (w, h) = b.size;
    let mut stage = Stage::new(&ctx, scene, b.size)?;
    let (passes, frame_params, external_passes) = passes(&stage, &lineup, &externals, &settings)?;
    let refs: Vec<&dyn SsdoPass> = passes
        .iter()
        .map(|(_, _, p)| p.as_ref())
        .chain(external_passes.iter().map(|p| p as &dyn SsdoPass))
        .collect();
    eprintln!(
        "benchmarking {} at {w}x{h} on {}: {} warm-up + {} timed runs, interleaved",
        stage.scene.name,
        ctx.name(),
        b.warmup,
        b.repeats
    );
    let mut timings = measure_methods(&ctx, &refs, b.warmup, b.repeats, |r, n| {
        eprint!("\rrun {}/{n}", r + 1);
        let _ = std::io::stderr().flush();
    })?;
    let external_timings = timings.split_off(passes.len());
    eprintln!();
    if !b.no_error {
        stage.read()?;
    }
    let data = stage.data.as_ref();
    let mut rows = Vec::new();
    let a = passes
        .iter()
        .zip(&timings)
        .find(|((_, v, _), _)| *v == yardstick)
        .map(|(_, t)| t);
    let a = Baseline {
        median: a.map(|s| s.total_ms.median),
        min: a.map(|s| s.total_ms.min),
        runs: a.map(|s| s.runs_ms.clone()),
    };
    let a_ms = a.median;
    if lineup.iter().any(|(m, _)| *m == Method::None) {
        rows.push(Row::none(a_ms));
    }
    for (((m, v, p), t), params) in passes.iter().zip(timings).zip(&frame_params) {
        let error = match data {
            None => None,
            Some(data) => Some(error_of(&ctx, v, p.as_ref(), data, params)?),
        };
        let mut row = Row::timed(m.label(), t, &a, paper_ratio(*m));
        row.quality = settings.quality_of(*m, Some(v));
        if let Some((e, ok)) = error {
            row.error = Some(e);
            row.within_tolerance = Some(ok);
        }
        rows.push(row);
    }
    for (s, t) in externals.iter().zip(external_timings) {
        rows.push(Row::external(s, t, &a));
    }
    print_table(ctx.name(), &stage.scene.name, w, h, &rows);
    let outside: Vec<String> = rows
        .iter()
        .filter(|r| r.within_tolerance == Some(false))
        .filter_map(|r| r.variant.clone())
        .collect();
    if let Some(path) = &b.json {
        let report = Report {
            adapter: ctx.name().into(),
            scene: stage.scene.name.clone(),
            width: w,
            height: h,
            warmup: b.warmup,
            repeats: b.repeats,
            yardstick: ssdo_core::YARDSTICK,
            methods: rows,
        };
        let text = serde_json::to_string_pretty(&report).expect("serialises");
        std::fs::write(path, text + "\n").map_err(|e| Failure {
            code: 1,
            message: format!("{}: {e}", path.display()),
        })?;
        println!("wrote {}", path.display());
    }
    if outside.is_empty() {
        Ok(())
    } else {
        Err(Failure {
            code: 1,
            message: format!(
                "outside the bounds of their GPU tests against the f64 reference: {}",
                outside.join(", ")
            ),
        })
    }
}

/// Each method's pass (with the uniforms it was given) and each external shader's, bound to
/// the stage's G-buffer.
fn passes(
    stage: &Stage,
    lineup: &[(Method, Option<Variant>)],
    externals: &[ExternalShader],
    settings: &RunSettings,
) -> Result<Passes, Failure> {
    let ctx = stage.ctx;
    let mut passes: Vec<(Method, Variant, Box<dyn SsdoPass>)> = Vec::new();
    // The colour-free variants (`-nocolor`) read the frame's mean colour: measured once.
    let mut features = None;
    let mut params_of = |m: Method, v: &Variant| -> Result<ssdo_core::SsdoParams, Failure> {
        let p = settings.params_for(&stage.frame, m, Some(v));
        if !v.reads_mean_color() {
            return Ok(p);
        }
        if features.is_none() {
            features = Some(stage.features(&p)?);
        }
        Ok(features.as_ref().expect("measured").with_mean_color(&p))
    };
    let mut frame_params = Vec::new();
    for (m, v) in lineup {
        if let Some(v) = v {
            let p = methods::create(ctx, v, stage.gbuffer.views())?;
            let params = params_of(*m, v)?;
            p.set_frame(&ctx.queue, &params);
            frame_params.push(params);
            passes.push((*m, *v, p));
        }
    }
    let mut external_passes = Vec::new();
    for s in externals {
        let p = ExternalPass::new(ctx, s, stage.gbuffer.views())?;
        p.set_frame(&ctx.queue, &settings.external_params(&stage.frame));
        external_passes.push(p);
    }
    Ok((passes, frame_params, external_passes))
}

/// Each method's pass with its method and variant, the uniforms each was given, and each
/// external shader's pass.
type Passes = (
    Vec<(Method, Variant, Box<dyn SsdoPass>)>,
    Vec<ssdo_core::SsdoParams>,
    Vec<ExternalPass>,
);

/// A method's output against its f64 reference, and whether it is within the bounds of the
/// method's own GPU test.
fn error_of(
    ctx: &GpuContext,
    v: &Variant,
    p: &dyn SsdoPass,
    data: &ssdo_core::gbuffer::GBufferData,
    params: &ssdo_core::SsdoParams,
) -> Result<(OutputError, bool), Failure> {
    eprint!("f64 reference of {v}... ");
    let _ = std::io::stderr().flush();
    let reference = ssdo_core::reference::run(v, data, params)
        .ok_or_else(|| Failure::input(format!("{v} has no f64 reference")))?
        .map_err(|r| Failure::input(format!("{v}: {r}")))?;
    let gpu = p.output().read(ctx)?;
    eprintln!("done");
    // The bounds of the method's own GPU test.
    let tol = ssdo_core::Bounds::for_variant(v).expect("a method variant");
    let e = OutputError::between(&gpu, &reference, tol.channel);
    let ok = tol.hold(&e);
    Ok((e, ok))
}

fn print_table(adapter: &str, scene: &str, w: u32, h: u32, rows: &[Row]) {
    println!(
        "\n{scene} at {w}x{h} on {adapter} (medians; x A: ratio of medians, min xA: of the fastest runs, pair xA: median of the ratios run by run, against the yardstick {} in this run)",
        ssdo_core::YARDSTICK
    );
    let mut t = crate::table::new(
        [
            "method",
            "quality",
            "variant",
            "disp",
            "ms",
            "min..max",
            "x A",
            "min xA",
            "pair xA",
            "paper",
            "error rms / outliers",
        ],
        3..11,
    );
    for r in rows {
        let ratio = r.ratio_to_a.map_or("-".into(), |x| format!("{x:.3}"));
        let ratio_min = r.ratio_to_a_min.map_or("-".into(), |x| format!("{x:.3}"));
        let paired = r
            .ratio_to_a_paired
            .map_or("-".into(), |x| format!("{x:.3}"));
        let paper = r.paper_ratio_to_a.map_or("-".into(), |x| format!("{x:.2}"));
        let err = r.error.map_or("-".into(), |e| {
            format!("{:.1e} / {:.2}%", e.rms, 100.0 * e.outlier_fraction)
        });
        let quality = match (r.quality, r.yardstick) {
            (Some(q), true) => format!("{q} (yardstick)"),
            (Some(q), false) => q.to_string(),
            (None, true) => "yardstick".to_string(),
            (None, false) => "-".to_string(),
        };
        t.add_row([
            r.method.to_string(),
            quality,
            r.variant.as_deref().unwrap_or("-").to_string(),
            r.dispatches.to_string(),
            format!("{:.3}", r.gpu_ms_median),
            format!("{:.3}..{:.3}", r.gpu_ms_min, r.gpu_ms_max),
            ratio,
            ratio_min,
            paired,
            paper,
            err,
        ]);
        // Each pass's median under its method, indented.
        for p in &r.passes {
            t.add_row([
                String::new(),
                String::new(),
                format!("  {}", p.name),
                String::new(),
                format!("{:.3}", p.ms.median),
            ]);
        }
    }
    println!("{t}");
    if let Some(r) = rows.first().filter(|_| rows.len() > 1) {
        println!(
            "timing: {}",
            rows.iter()
                .map(|r| r.timing)
                .find(|t| *t != "none")
                .unwrap_or(r.timing)
        );
    }
}
