//! `ssdo plan`: a frame's features and the plan each method gets from them, with the reason
//! for every skip. (`ssdo bench --plan auto`, which times and judges the plans, is
//! `bench::plan`.)

use crate::failure::Failure;
use crate::lineup::MethodArgs;
use crate::parse::parse_size;
use crate::picture::Picture;
use crate::scene_args::SceneArgs;
use crate::stage::Stage;
use clap::Args;
use serde::Serialize;
use ssdo_core::DeviceKind;
use ssdo_core::features::SceneFeatures;
use ssdo_core::plan::{Plan, Quality, Skip, plan};
use ssdo_core::{Method, Region, Variant};
use ssdo_wgpu::{GpuContext, methods, run_frame};
use std::path::PathBuf;

/// Arguments of `ssdo plan`.
#[derive(Args, Clone)]
pub struct PlanArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub methods: MethodArgs,
    /// Frame size.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// The plan's quality target: `exact` (only skips that leave the picture as it is) or
    /// `balanced` (also skips within 2% of the full variant's FLIP against the truth).
    #[arg(long, default_value = "balanced", value_parser = Quality::parse)]
    pub plan_quality: Quality,
    /// Adapter name (substring).
    #[arg(long)]
    pub adapter: Option<String>,
    /// Also write the plan as JSON here: `variant` and `skipped` (of the first planned
    /// method), `features`, and every method's plan under `methods`.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Also write a picture here (PNG): the frame's tiles (sky dimmed, the window outlined),
    /// then each method's final colour, full and planned.
    #[arg(long)]
    pub picture: Option<PathBuf>,
}

/// One method's plan in the JSON report.
#[derive(Serialize)]
struct MethodPlan {
    method: &'static str,
    full: String,
    variant: String,
    region: Option<Region>,
    skipped: Vec<Skip>,
}

/// The JSON document of `ssdo plan --json`.
#[derive(Serialize)]
struct PlanReport<'a> {
    adapter: &'a str,
    scene: &'a str,
    width: u32,
    height: u32,
    plan_quality: Quality,
    variant: String,
    skipped: Vec<Skip>,
    region: Option<Region>,
    features: &'a SceneFeatures,
    methods: Vec<MethodPlan>,
}

/// The methods a plan is made for, with their full variants: the lineup's B and C (the
/// planner has no rule for A); `all` gives B and C.
pub fn planned_methods(
    m: &MethodArgs,
    kind: DeviceKind,
) -> Result<Vec<(Method, Variant)>, Failure> {
    let out: Vec<(Method, Variant)> = m
        .lineup(kind)?
        .into_iter()
        .filter(|(k, _)| matches!(k, Method::B | Method::C))
        .filter_map(|(k, v)| v.map(|v| (k, v)))
        .collect();
    if out.is_empty() {
        return Err(Failure::input(
            "the planner plans SSDO-B and SSDO-C (it has no rule for A or none): pass --method b, c or all",
        ));
    }
    Ok(out)
}

/// Runs `ssdo plan`.
pub fn run(a: &PlanArgs) -> Result<(), Failure> {
    let ctx = GpuContext::new(a.adapter.as_deref())?;
    let wanted = planned_methods(&a.methods, ctx.kind())?;
    let scene = a.scene.load()?;
    let settings = a.methods.settings(&scene)?;
    let (w, h) = a.size;
    let mut stage = Stage::new(&ctx, scene, a.size)?;
    let f = stage.features(&settings.params(&stage.frame, Method::B))?;
    print_features(&stage.scene.name, w, h, &f);
    let mut plans = Vec::new();
    for (m, full) in &wanted {
        // Each method's own settings (its indirect strength) decide its plan.
        let mut fm = f.clone();
        fm.indirect_strength = settings.settings_for(*m, Some(full)).indirect_strength as f64;
        let p = plan(full, &fm, &ctx.limits, a.plan_quality);
        print_plan(*m, &p);
        plans.push((*m, p));
    }
    if let Some(path) = &a.picture {
        let data = stage.read()?;
        let mut row = vec![("tiles and window".to_string(), tiles_picture(data, &f))];
        for (m, p) in &plans {
            let full = Variant::parse(&p.full).map_err(Failure::input)?;
            let params = settings.params_for(&stage.frame, *m, Some(&full));
            let full_out = stage.run_method(&params, Some(&full))?;
            let pass = methods::create(&ctx, &p.planned, stage.gbuffer.views())?;
            let planned_out = run_frame(&ctx, pass.as_ref(), &p.params(&params))?;
            for (label, out) in [("full", full_out), ("planned", planned_out)] {
                row.push((
                    format!("{} {label}", m.label()),
                    Picture::from_linear(w, h, &out.color, 1.0),
                ));
            }
        }
        crate::picture::contact_sheet(&[row]).save(path)?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &a.json {
        let (_, first) = &plans[0];
        let report = PlanReport {
            adapter: ctx.name(),
            scene: &stage.scene.name,
            width: w,
            height: h,
            plan_quality: a.plan_quality,
            variant: first.variant.clone(),
            skipped: first.skipped.clone(),
            region: first.region,
            features: &f,
            methods: plans
                .iter()
                .map(|(m, p)| MethodPlan {
                    method: m.label(),
                    full: p.full.clone(),
                    variant: p.variant.clone(),
                    region: p.region,
                    skipped: p.skipped.clone(),
                })
                .collect(),
        };
        crate::files::write_json(path, &report)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

/// The frame's direct colour with its sky tiles dimmed and the geometry's window outlined.
fn tiles_picture(data: &ssdo_core::gbuffer::GBufferData, f: &SceneFeatures) -> Picture {
    let l = &data.levels[0];
    let (w, h) = (l.width, l.height);
    let tile = ssdo_core::features::TILE;
    let window = f.geometry_region;
    let texels: Vec<[f32; 4]> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let c = ssdo_core::gbuffer::clean_color(l.color[l.index(x, y)]);
            let t = ((y / tile) * f.tiles_x + x / tile) as usize;
            let sky_tile = f.tile_geometry.get(t).is_some_and(|&n| n == 0);
            let on_edge = window.is_some_and(|r| {
                let inside = (r.x0..r.x1).contains(&x) && (r.y0..r.y1).contains(&y);
                inside && (x == r.x0 || x + 1 == r.x1 || y == r.y0 || y + 1 == r.y1)
            });
            if on_edge {
                [1.0, 0.8, 0.0, 1.0]
            } else if sky_tile {
                [c[0] * 0.3, c[1] * 0.3, c[2] * 0.3, 1.0]
            } else {
                c
            }
        })
        .collect();
    Picture::from_linear(w, h, &texels, 1.0)
}

fn print_features(scene: &str, w: u32, h: u32, f: &SceneFeatures) {
    println!("features of {scene} at {w}x{h}:");
    println!(
        "  sky {:.1}% ({} of {} tiles hold geometry), geometry window {}",
        100.0 * f.sky_share,
        f.geometry_tiles,
        f.tiles_x * f.tiles_y,
        f.geometry_region.map_or("none".into(), |r| format!(
            "{}x{} at ({}, {}), {:.0}% of the frame",
            r.width(),
            r.height(),
            r.x0,
            r.y0,
            100.0 * f.region_share
        ))
    );
    println!(
        "  depth steps {:.2} geometry sizes long, depth {}",
        f.depth_steps,
        f.depth_range
            .map_or("none".into(), |[a, b]| format!("{a:.3}..{b:.3}"))
    );
    println!(
        "  albedo saturation {:.3}, variance {:.4}, mean colour ({:.3}, {:.3}, {:.3}), sun {}",
        f.albedo_saturation,
        f.albedo_variance,
        f.mean_color[0],
        f.mean_color[1],
        f.mean_color[2],
        if f.light_white { "white" } else { "coloured" }
    );
}

fn print_plan(m: Method, p: &Plan) {
    println!("{}: {}", m.label(), p.variant);
    if p.variant != p.full {
        println!("  (full: {})", p.full);
    }
    if p.skipped.is_empty() {
        println!("  nothing skipped: every rule's condition fails");
    }
    for s in &p.skipped {
        println!("  - {}: {}", s.rule, s.reason);
    }
}
