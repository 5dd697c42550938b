//! `ssdo compare`: every method against the ray-traced ground truth of the same scene, view
//! and light model: final colour (RMSE, FLIP, SSIM), visibility and the indirect bounce, each
//! beside "none", as a table, JSON and a picture; `--external` shaders are judged the same way.

use crate::failure::Failure;
use crate::judge::{Judgement, TruthArgs, TruthFrame, judge, truth_cache};
use crate::lineup::{MethodArgs, Run, label, runs};
use crate::parse::parse_size;
use crate::picture::{INDIRECT_GAIN, Picture, contact_sheet};
use crate::scene_args::SceneArgs;
use crate::stage::Stage;
use clap::Args;
use serde::Serialize;
use ssdo_core::Method;
use ssdo_wgpu::GpuContext;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `ssdo compare`.
#[derive(Args, Clone)]
pub struct CompareArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub methods: MethodArgs,
    #[command(flatten)]
    pub truth: TruthArgs,
    /// Image size: the ray tracer's cost grows with it.
    #[arg(long, default_value = "640x360", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Output folder (one subfolder per scene) for `truth-sheet.png`, and the truth cache.
    #[arg(long, default_value = "ssdo-out")]
    pub out: PathBuf,
    /// Also write the results as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Adapter name (substring).
    #[arg(long)]
    pub adapter: Option<String>,
}

/// One row of the report.
#[derive(Serialize)]
struct Row {
    /// `none`, `SSDO-A`, `SSDO-B`, `SSDO-C` or `external`, as in `ssdo bench --json`.
    method: &'static str,
    variant: Option<String>,
    /// The preset class this row ran (`low` .. `ultra`; `null` for none, a `--variant` that is
    /// no preset, a profile's pick or an external shader).
    quality: Option<ssdo_core::Quality>,
    final_rmse: f64,
    final_flip: f64,
    final_ssim: f64,
    visibility_rms: f64,
    visibility_bias: f64,
    visibility_correlation: Option<f64>,
    indirect_rms: f64,
    final_rmse_ratio_to_none: Option<f64>,
    final_flip_ratio_to_none: Option<f64>,
    visibility_rms_ratio_to_none: Option<f64>,
    indirect_rms_ratio_to_none: Option<f64>,
    pixels: usize,
}

/// The JSON report.
#[derive(Serialize)]
struct Report<'a> {
    scene: &'a str,
    view: Option<&'a str>,
    adapter: &'a str,
    width: u32,
    height: u32,
    radius: f32,
    radius_source: &'a str,
    truth_samples: u32,
    truth_noise_rms: f32,
    truth_noise_target: f32,
    truth_noise_reached: bool,
    methods: Vec<Row>,
}

fn ratio(x: f64, none: Option<f64>) -> Option<f64> {
    none.filter(|n| *n > 0.0).map(|n| x / n)
}

/// Runs `ssdo compare`.
pub fn run(a: &CompareArgs) -> Result<(), Failure> {
    let budget = a.truth.budget()?;
    let ctx = GpuContext::new(a.adapter.as_deref())?;
    let mut lineup = a.methods.lineup(ctx.kind())?;
    let externals = a.methods.externals()?;
    // "none" is always a row: every ratio is to it.
    if !lineup.iter().any(|(m, _)| *m == Method::None) {
        lineup.insert(0, (Method::None, None));
    }
    let scene = a.scene.load()?;
    let settings = a.methods.settings(&scene)?;
    let (w, h) = a.size;
    let mut stage = Stage::read_back(&ctx, scene, a.size)?;
    let start = Instant::now();
    stage.trace(&truth_cache(&a.out), settings.reach.radius, budget)?;
    let truth = stage.truth();
    eprintln!(
        "ground truth: {} rays per pixel, visibility noise {:.4} ({} the target {}), {:.1} s",
        truth.samples,
        truth.noise,
        if truth.reached { "within" } else { "ABOVE" },
        budget.target_noise,
        start.elapsed().as_secs_f64()
    );
    let mut sheet = Sheet::new(truth, w, h);
    let mut judged: Vec<Judged> = Vec::new();
    for run in runs(&lineup, &externals) {
        let (out, name, method, variant, quality) = match run {
            Run::Method(method, variant) => {
                let params = settings.params_for(&stage.frame, *method, variant.as_ref());
                let out = stage.run_method(&params, variant.as_ref())?;
                let quality = settings.quality_of(*method, variant.as_ref());
                let shown = (!settings.presets.is_empty()).then_some(quality).flatten();
                let name = label(&lineup, *method, variant.as_ref(), shown);
                (
                    out,
                    name,
                    method.label(),
                    variant.as_ref().map(|v| v.name()),
                    quality,
                )
            }
            Run::External(shader) => {
                let params = settings.external_params(&stage.frame);
                let out = stage.run_external(&params, shader)?;
                (
                    out,
                    shader.name.clone(),
                    "external",
                    Some(shader.name.clone()),
                    shader.quality,
                )
            }
        };
        let (j, flip_map) = judge(&out, truth)?;
        sheet.push(&name, &out, &flip_map);
        judged.push((name, method, variant, quality, j));
    }
    let rows = rows_of(judged);
    println!(
        "\n{}{} at {w}x{h} on {} against the ray tracer ({} rays per pixel, radius {}; {} of {} pixels compared)",
        stage.scene.name,
        a.scene
            .view
            .as_ref()
            .map_or(String::new(), |v| format!(" ({v})")),
        ctx.name(),
        truth.samples,
        settings.reach.radius,
        truth.compared.iter().filter(|c| **c).count(),
        truth.compared.len()
    );
    print_table(&rows);
    println!(
        "the truth's own sampling noise in visibility: rms {:.4}",
        truth.noise
    );
    let dir = a.out.join(&stage.scene.name);
    let path = dir.join("truth-sheet.png");
    contact_sheet(&sheet.rows()).save(&path)?;
    println!("wrote {}", path.display());
    if let Some(json) = &a.json {
        let report = Report {
            scene: &stage.scene.name,
            view: a.scene.view.as_deref(),
            adapter: ctx.name(),
            width: w,
            height: h,
            radius: settings.reach.radius,
            radius_source: &settings.reach.source,
            truth_samples: truth.samples,
            truth_noise_rms: truth.noise,
            truth_noise_target: budget.target_noise,
            truth_noise_reached: truth.reached,
            methods: rows.into_iter().map(|(_, row)| row).collect(),
        };
        let text = serde_json::to_string_pretty(&report).map_err(Failure::input)?;
        std::fs::write(json, text)
            .map_err(|e| Failure::input(format!("{}: {e}", json.display())))?;
        println!("wrote {}", json.display());
    }
    Ok(())
}

/// (label, method label, variant or shader name, preset class, figures)
type Judged = (
    String,
    &'static str,
    Option<String>,
    Option<ssdo_core::Quality>,
    Judgement,
);

/// The picture's four rows: final colour, FLIP error, visibility and the bounce, the truth
/// first in each.
struct Sheet {
    width: u32,
    height: u32,
    finals: Vec<(String, Picture)>,
    flips: Vec<(String, Picture)>,
    visibility: Vec<(String, Picture)>,
    indirect: Vec<(String, Picture)>,
}

/// Visibility as the alpha of texels, as `Picture::grey` reads it.
fn as_texels(vis: &[f32]) -> Vec<[f32; 4]> {
    vis.iter().map(|&v| [0.0, 0.0, 0.0, v]).collect()
}

impl Sheet {
    /// The truth's column.
    fn new(truth: &TruthFrame, w: u32, h: u32) -> Sheet {
        let texels: Vec<[f32; 4]> = truth
            .color
            .iter()
            .map(|c| [c[0], c[1], c[2], 1.0])
            .collect();
        let gt_indirect: Vec<[f32; 4]> = truth
            .indirect
            .iter()
            .map(|c| [c[0], c[1], c[2], 0.0])
            .collect();
        Sheet {
            width: w,
            height: h,
            finals: vec![(
                "ray-traced final".into(),
                Picture::from_linear(w, h, &texels, 1.0),
            )],
            flips: vec![(
                "FLIP error (white = 1)".to_string(),
                Picture::grey(w, h, &as_texels(&vec![0.0; (w * h) as usize]), 3),
            )],
            visibility: vec![(
                "ray-traced visibility".to_string(),
                Picture::grey(w, h, &as_texels(&truth.visibility), 3),
            )],
            indirect: vec![(
                format!("ray-traced indirect x{INDIRECT_GAIN}"),
                Picture::from_linear(w, h, &gt_indirect, INDIRECT_GAIN),
            )],
        }
    }

    /// One method's column.
    fn push(&mut self, name: &str, out: &ssdo_core::MethodOutput, flip_map: &[f32]) {
        let (w, h) = (self.width, self.height);
        self.finals.push((
            name.to_string(),
            Picture::from_linear(w, h, &out.color, 1.0),
        ));
        self.flips.push((
            format!("{name} FLIP"),
            Picture::grey(w, h, &as_texels(flip_map), 3),
        ));
        self.visibility.push((
            format!("{name} visibility"),
            Picture::grey(w, h, &out.color, 3),
        ));
        self.indirect.push((
            format!("{name} indirect x{INDIRECT_GAIN}"),
            Picture::from_linear(w, h, &out.indirect, INDIRECT_GAIN),
        ));
    }

    fn rows(self) -> [Vec<(String, Picture)>; 4] {
        [self.finals, self.flips, self.visibility, self.indirect]
    }
}

/// The report's rows, each with its label, every ratio to `none`'s.
fn rows_of(judged: Vec<Judged>) -> Vec<(String, Row)> {
    let none = judged
        .iter()
        .find(|(_, m, _, _, _)| *m == Method::None.label())
        .map(|(_, _, _, _, j)| *j);
    judged
        .into_iter()
        .map(|(name, method, variant, quality, j)| {
            let (f, t) = (j.final_error, j.truth_error);
            let row = Row {
                method,
                variant,
                quality,
                final_rmse: f.rmse,
                final_flip: f.flip,
                final_ssim: f.ssim,
                visibility_rms: t.visibility_rms,
                visibility_bias: t.visibility_bias,
                visibility_correlation: t.visibility_correlation,
                indirect_rms: t.indirect_rms,
                final_rmse_ratio_to_none: ratio(f.rmse, none.map(|n| n.final_error.rmse)),
                final_flip_ratio_to_none: ratio(f.flip, none.map(|n| n.final_error.flip)),
                visibility_rms_ratio_to_none: ratio(
                    t.visibility_rms,
                    none.map(|n| n.truth_error.visibility_rms),
                ),
                indirect_rms_ratio_to_none: ratio(
                    t.indirect_rms,
                    none.map(|n| n.truth_error.indirect_rms),
                ),
                pixels: f.pixels,
            };
            (name, row)
        })
        .collect()
}

fn print_table(rows: &[(String, Row)]) {
    let mut t = crate::table::new(
        [
            "method", "rmse", "xnone", "FLIP", "xnone", "SSIM", "vis rms", "xnone", "vis cor",
            "ind rms",
        ],
        1..10,
    );
    let x = |r: Option<f64>| r.map_or("-".to_string(), |r| format!("{r:.3}"));
    for (name, r) in rows {
        t.add_row([
            name.to_string(),
            format!("{:.4}", r.final_rmse),
            x(r.final_rmse_ratio_to_none),
            format!("{:.4}", r.final_flip),
            x(r.final_flip_ratio_to_none),
            format!("{:.4}", r.final_ssim),
            format!("{:.4}", r.visibility_rms),
            x(r.visibility_rms_ratio_to_none),
            x(r.visibility_correlation),
            format!("{:.4}", r.indirect_rms),
        ]);
    }
    println!("{t}");
}
