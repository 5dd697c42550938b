//! `ssdo render`: rasterise a scene, run the methods on its G-buffer, write PNGs and a
//! labelled contact sheet.

use crate::failure::Failure;
use crate::lineup::{MethodArgs, Run, label, runs};
use crate::parse::parse_size;
use crate::picture::{INDIRECT_GAIN, Picture, contact_sheet};
use crate::scene_args::SceneArgs;
use crate::stage::Stage;
use clap::Args;
use ssdo_wgpu::GpuContext;
use std::path::PathBuf;

/// Arguments of `ssdo render`.
#[derive(Args, Clone)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub methods: MethodArgs,
    /// Image size.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Output folder (one subfolder per scene).
    #[arg(long, default_value = "ssdo-out")]
    pub out: PathBuf,
    /// Adapter name (substring).
    #[arg(long)]
    pub adapter: Option<String>,
}

/// Runs `ssdo render`.
pub fn run(a: &RenderArgs) -> Result<(), Failure> {
    let ctx = GpuContext::new(a.adapter.as_deref())?;
    let lineup = a.methods.lineup(ctx.kind())?;
    let externals = a.methods.externals()?;
    let scene = a.scene.load()?;
    let settings = a.methods.settings(&scene)?;
    let (w, h) = a.size;
    eprintln!("rendering {} at {w}x{h} on {}", scene.name, ctx.name());
    let stage = Stage::read_back(&ctx, scene, a.size)?;
    let dir = a.out.join(&stage.scene.name);
    let mut finals = Vec::new();
    let mut vis = Vec::new();
    let mut ind = Vec::new();
    for run in runs(&lineup, &externals) {
        let (out, label, tag) = match run {
            Run::Method(method, variant) => {
                let params = settings.params_for(&stage.frame, *method, variant.as_ref());
                let out = stage.run_method(&params, variant.as_ref())?;
                // Files are named by method, or by variant where a method appears more than once.
                let tag = match variant {
                    Some(v) if lineup.iter().filter(|(m, _)| m == method).count() > 1 => v.name(),
                    _ => method.token().to_string(),
                };
                let q = (!settings.presets.is_empty())
                    .then(|| settings.quality_of(*method, variant.as_ref()))
                    .flatten();
                (out, label(&lineup, *method, variant.as_ref(), q), tag)
            }
            Run::External(shader) => {
                let params = settings.external_params(&stage.frame);
                let out = stage.run_external(&params, shader)?;
                (out, shader.name.clone(), shader.name.replace(':', "-"))
            }
        };
        let pics = [
            ("final", Picture::from_linear(w, h, &out.color, 1.0)),
            ("visibility", Picture::grey(w, h, &out.color, 3)),
            (
                "indirect",
                Picture::from_linear(w, h, &out.indirect, INDIRECT_GAIN),
            ),
        ];
        for (kind, p) in &pics {
            let path = dir.join(format!("{tag}-{kind}.png"));
            p.save(&path)?;
            println!("wrote {}", path.display());
        }
        let [f, v, i] = pics.map(|(_, p)| p);
        finals.push((label.clone(), f));
        vis.push((format!("{label} visibility"), v));
        ind.push((format!("{label} indirect x{INDIRECT_GAIN}"), i));
    }
    let sheet = contact_sheet(&[finals, vis, ind]);
    let path = dir.join("contact-sheet.png");
    sheet.save(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
