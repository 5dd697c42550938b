//! `ssdo compare`: every method against the ray-traced ground truth of the same scene and
//! camera (visibility and the indirect bounce), as a table, JSON and a picture.

use crate::picture::{INDIRECT_GAIN, Picture, contact_sheet};
use crate::render_cmd::{MethodArgs, SceneArgs, label, run_method};
use crate::{Failure, parse_size};
use clap::Args;
use serde::Serialize;
use ssdo_core::SsdoParams;
use ssdo_core::gbuffer::is_sky;
use ssdo_core::truth::{Truth, TruthError, truth_noise};
use ssdo_scenes::{GroundTruthParams, ground_truth};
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
    /// Image size: the ray tracer's cost grows with it (640x360 at 256 rays: about 4 s on 2 cores).
    #[arg(long, default_value = "640x360", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Hemisphere rays per pixel of the ground truth.
    #[arg(long, default_value_t = 256)]
    pub samples: u32,
    /// Output folder (one subfolder per scene) for `truth-sheet.png`.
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
    /// `none`, `SSDO-A`, `SSDO-B` or `SSDO-C`, as in `ssdo bench --json`.
    method: &'static str,
    variant: Option<String>,
    #[serde(flatten)]
    error: TruthError,
}

/// The JSON report.
#[derive(Serialize)]
struct Report<'a> {
    scene: &'a str,
    adapter: &'a str,
    width: u32,
    height: u32,
    truth_samples: u32,
    radius: f32,
    truth_noise_rms: f64,
    methods: Vec<Row>,
}

/// Runs `ssdo compare`.
pub fn run(a: &CompareArgs) -> Result<(), Failure> {
    if a.samples == 0 {
        return Err(Failure::input(
            "--samples 0: the ground truth needs at least 1 ray per pixel",
        ));
    }
    let lineup = a.methods.lineup()?;
    let scene = a.scene.load()?;
    let settings = a.methods.settings()?;
    let ctx = GpuContext::new(a.adapter.as_deref())?;
    let (w, h) = a.size;
    eprintln!(
        "ray-tracing the ground truth of {} at {w}x{h}, {} rays per pixel, radius {}",
        scene.name, a.samples, settings.radius
    );
    let start = Instant::now();
    let gt = ground_truth(
        &scene,
        w,
        h,
        &GroundTruthParams {
            samples: a.samples,
            radius: settings.radius,
            ..Default::default()
        },
    );
    eprintln!("ground truth in {:.1} s", start.elapsed().as_secs_f64());
    let (gbuffer, frame) = ssdo_wgpu::render_scene(&ctx, &scene, w, h)?;
    let params = SsdoParams::new(&frame.info, &settings);
    let data = gbuffer.read(&ctx)?;
    let compared: Vec<bool> = (0..gt.depth.len())
        .map(|i| gt.is_hit(i) && !is_sky(data.levels[0].nd[i][3]))
        .collect();
    let indirect: Vec<[f32; 3]> = gt.indirect.iter().map(|v| v.to_array()).collect();
    let truth = Truth {
        visibility: &gt.visibility,
        indirect: &indirect,
        compared: &compared,
        samples: a.samples,
    };
    let noise = truth_noise(&truth);
    let as_texels =
        |vis: &[f32]| -> Vec<[f32; 4]> { vis.iter().map(|&v| [0.0, 0.0, 0.0, v]).collect() };
    let gt_indirect: Vec<[f32; 4]> = indirect.iter().map(|c| [c[0], c[1], c[2], 0.0]).collect();
    let mut vis_row = vec![(
        "ray-traced visibility".to_string(),
        Picture::grey(w, h, &as_texels(&gt.visibility), 3),
    )];
    let mut ind_row = vec![(
        format!("ray-traced indirect x{INDIRECT_GAIN}"),
        Picture::from_linear(w, h, &gt_indirect, INDIRECT_GAIN),
    )];
    let mut rows = Vec::new();
    for (method, variant) in &lineup {
        let out = run_method(&ctx, &gbuffer, &data, &params, variant.as_ref())?;
        let name = label(&lineup, *method, variant.as_ref());
        vis_row.push((
            format!("{name} visibility"),
            Picture::grey(w, h, &out.color, 3),
        ));
        ind_row.push((
            format!("{name} indirect x{INDIRECT_GAIN}"),
            Picture::from_linear(w, h, &out.indirect, INDIRECT_GAIN),
        ));
        rows.push((
            name,
            Row {
                method: method.label(),
                variant: variant.as_ref().map(|v| v.name()),
                error: TruthError::between(&out, &truth),
            },
        ));
    }
    println!(
        "\n{} at {w}x{h} on {} against the ray tracer ({} rays per pixel, radius {}; {} of {} pixels compared)",
        scene.name,
        ctx.name(),
        a.samples,
        settings.radius,
        compared.iter().filter(|c| **c).count(),
        compared.len()
    );
    println!(
        "{:<22} {:>10} {:>10} {:>8} {:>12}",
        "method", "vis rms", "vis bias", "vis corr", "indirect rms"
    );
    for (name, Row { error: e, .. }) in &rows {
        let corr = e
            .visibility_correlation
            .map_or("-".to_string(), |c| format!("{c:.3}"));
        println!(
            "{name:<22} {:>10.4} {:>+10.4} {corr:>8} {:>12.4}",
            e.visibility_rms, e.visibility_bias, e.indirect_rms
        );
    }
    println!("the truth's own sampling noise in visibility: rms {noise:.4}");
    let dir = a.out.join(&scene.name);
    let path = dir.join("truth-sheet.png");
    contact_sheet(&[vis_row, ind_row]).save(&path)?;
    println!("wrote {}", path.display());
    if let Some(json) = &a.json {
        let report = Report {
            scene: &scene.name,
            adapter: ctx.name(),
            width: w,
            height: h,
            truth_samples: a.samples,
            radius: settings.radius,
            truth_noise_rms: noise,
            methods: rows.into_iter().map(|(_, row)| row).collect(),
        };
        let text = serde_json::to_string_pretty(&report).map_err(Failure::input)?;
        std::fs::write(json, text)
            .map_err(|e| Failure::input(format!("{}: {e}", json.display())))?;
        println!("wrote {}", json.display());
    }
    Ok(())
}
