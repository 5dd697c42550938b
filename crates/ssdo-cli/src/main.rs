//! `ssdo`: run, check and benchmark SSDO shader variants on a real adapter.

mod bench;
mod compare;
mod failure;
mod files;
mod fit;
mod judge;
mod lineup;
mod parse;
mod picture;
mod plan;
mod render;
mod sat;
mod scene_args;
mod settings;
mod stage;
mod stress;
mod table;
mod tune;

use crate::failure::Failure;
use crate::files::write_file;
use crate::parse::parse_size;
use clap::{Parser, Subcommand};
use ssdo_core::DeviceLimits;
use ssdo_wgpu::GpuError;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "ssdo",
    version,
    about = "Generate, run, measure and tune SSDO shader variants on wgpu"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

// Parsed once per process, so the size of the largest arguments does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    /// Build one SAT variant's table over seeded random input, check it against the f64
    /// reference and time it against the copy kernel.
    Sat(sat::SatArgs),
    /// Rasterise a scene, run the methods on its G-buffer and write PNGs and a contact sheet.
    Render(render::RenderArgs),
    /// Compare the methods with a ray-traced ground truth of the same view (visibility and
    /// indirect bounce): table, JSON and a picture.
    Compare(compare::CompareArgs),
    /// Fit one method's numeric settings to the ray-traced truth on the training views
    /// (final-colour FLIP), and report every view before and after.
    Fit(fit::FitArgs),
    /// List the built-in scenes: split, views, radius and what each exercises.
    Scenes,
    /// Find where each SAT precision mode stops being right (hard inputs, sizes up to the
    /// device's largest texture), and run every method on hostile G-buffers.
    Stress(stress::StressArgs),
    /// Benchmark the methods on one G-buffer (`ssdo bench`), the planned against the full
    /// variants (`ssdo bench --plan auto`), or sweep SAT variants (`ssdo bench sat`).
    Bench(bench::BenchArgs),
    /// Measure a frame's features on the GPU and print the plan each method gets from them:
    /// the variant, the region, and every skip with its rule and reason.
    Plan(plan::PlanArgs),
    /// Trade run time against error: search variants and settings for the Pareto front
    /// (cached, resumable, shardable), with a report, a T4 export and a tuned profile;
    /// `ssdo tune merge` joins caches.
    Tune(tune::TuneCommand),
    /// List the adapters this machine offers.
    Adapters,
    /// List the variant space, with why each variant is refused on a device or preset.
    Variants {
        /// Limits preset (webgpu, lavapipe, desktop); default: the first adapter's real limits.
        #[arg(long)]
        limits: Option<String>,
        /// Show only variants that fit.
        #[arg(long)]
        fit: bool,
        /// Also write a JSON summary here: `variants`, `modules`, `distinct_modules` (by code),
        /// `distinct_module_sets` and `same_modules` (groups of names whose every module has
        /// the same code), `fit` per preset and for these limits, and every refusal with its
        /// reason.
        #[arg(long)]
        json: Option<std::path::PathBuf>,
    },
    /// The main job: render the default scene with every method (PNGs and a contact sheet),
    /// benchmark the methods on it (table and JSON), plan it (what B and C skip, and why),
    /// then a short tune report.
    Demo {
        /// Adapter name (substring, case-insensitive).
        #[arg(long)]
        adapter: Option<String>,
        /// Frame size.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        /// Output folder.
        #[arg(long, default_value = "ssdo-out")]
        out: std::path::PathBuf,
    },
}

/// The JSON document of `ssdo variants --json`.
#[derive(serde::Serialize)]
struct VariantsReport {
    limits: String,
    variants: usize,
    modules: usize,
    distinct_modules: usize,
    distinct_module_sets: usize,
    same_modules: Vec<Vec<String>>,
    fit: std::collections::BTreeMap<String, usize>,
    refused: Vec<(String, String)>,
}

fn variants(
    limits: Option<String>,
    fit: bool,
    json: Option<&std::path::Path>,
) -> Result<(), Failure> {
    let limits = match limits {
        Some(name) => DeviceLimits::preset(&name).map_err(Failure::input)?,
        None => ssdo_wgpu::GpuContext::new(None)?.limits,
    };
    let mut fits = 0;
    let mut all = ssdo_core::space::all();
    all.extend(ssdo_core::space::planned());
    let mut refused = Vec::new();
    // `--fit`: the names alone, one a line; otherwise a table with each refusal's reason.
    let mut t = table::new(["variant", "refused"], []);
    for v in &all {
        match v.check(&limits) {
            Ok(()) => {
                fits += 1;
                if fit {
                    println!("{v}");
                } else {
                    t.add_row([v.name(), String::new()]);
                }
            }
            Err(r) => {
                if !fit {
                    t.add_row([v.name(), r.to_string()]);
                }
                refused.push((v.name(), r.to_string()));
            }
        }
    }
    if !fit {
        println!("{t}");
    }
    eprintln!("{fits} of {} variants fit {}", all.len(), limits.source);
    let Some(path) = json else { return Ok(()) };
    // Every variant's modules by the hash of their code (comments and names aside).
    let mut sets: std::collections::BTreeMap<Vec<String>, Vec<String>> = Default::default();
    let mut distinct = std::collections::HashSet::new();
    let mut modules = 0;
    for v in &all {
        // B's tables are built by its SAT variant's own modules: they belong to its set.
        let fail = |e: ssdo_codegen::CodegenError| Failure {
            code: 1,
            message: format!("{v}: {e}"),
        };
        let mods = ssdo_codegen::render_with_tables(v).map_err(fail)?;
        let hashes = ssdo_codegen::module_hashes(&mods);
        modules += hashes.len();
        distinct.extend(mods.iter().map(|m| ssdo_codegen::code_hash(&m.wgsl)));
        sets.entry(hashes).or_default().push(v.name());
    }
    let mut per_preset: std::collections::BTreeMap<String, usize> = ssdo_core::limits::PRESET_NAMES
        .iter()
        .map(|&p| {
            let l = DeviceLimits::preset(p).expect("listed preset");
            (
                p.to_string(),
                all.iter().filter(|v| v.check(&l).is_ok()).count(),
            )
        })
        .collect();
    if !ssdo_core::limits::PRESET_NAMES
        .iter()
        .any(|p| format!("preset {p}") == limits.source)
    {
        per_preset.insert(limits.source.clone(), fits);
    }
    let report = VariantsReport {
        limits: limits.source.clone(),
        variants: all.len(),
        modules,
        distinct_modules: distinct.len(),
        distinct_module_sets: sets.len(),
        same_modules: sets.into_values().filter(|names| names.len() > 1).collect(),
        fit: per_preset,
        refused,
    };
    let text = serde_json::to_string_pretty(&report).expect("serialises");
    write_file(path, text.as_bytes())?;
    eprintln!(
        "{} variants, {} modules, {} distinct; {} distinct module sets; wrote {}",
        report.variants,
        report.modules,
        report.distinct_modules,
        report.distinct_module_sets,
        path.display()
    );
    Ok(())
}

/// `ssdo scenes`: the catalog.
fn scenes() -> Result<(), Failure> {
    let mut t = table::new(["scene", "split", "radius", "views", "exercises"], [2]);
    for e in ssdo_scenes::CATALOG {
        let scene = ssdo_scenes::builtin(e.name).map_err(Failure::input)?;
        let views = ssdo_scenes::views(e.name).map_err(Failure::input)?;
        let names: Vec<&str> = views.iter().map(|v| v.name.as_str()).collect();
        t.add_row([
            e.name.to_string(),
            format!("{:?}", e.split),
            scene.reach().0.to_string(),
            names.join(","),
            e.exercises.to_string(),
        ]);
    }
    println!("{t}");
    Ok(())
}

/// `ssdo demo`: `ssdo render`, `ssdo bench`, then a short `ssdo tune` on the default scene.
fn demo(adapter: Option<String>, size: (u32, u32), out: std::path::PathBuf) -> Result<(), Failure> {
    use clap::Parser as _;
    let size_arg = format!("{}x{}", size.0, size.1);
    let scene_out = out.join(ssdo_scenes::DEFAULT_SCENE);
    let render = vec![
        "render".to_string(),
        "--size".into(),
        size_arg.clone(),
        "--out".into(),
        out.display().to_string(),
    ];
    let bench = vec![
        "bench".to_string(),
        "--size".into(),
        size_arg.clone(),
        "--json".into(),
        scene_out.join("bench.json").display().to_string(),
    ];
    // What the planner would skip on this frame, and why (a picture beside it).
    let plan = vec![
        "plan".to_string(),
        "--size".into(),
        size_arg,
        "--json".into(),
        scene_out.join("plan.json").display().to_string(),
        "--picture".into(),
        scene_out.join("plan.png").display().to_string(),
    ];
    // A short sweep: successive halving over every method's variants, 24 screened at 80x45,
    // the best 8 measured on the scene's three views at 160x90 (about half a minute on
    // lavapipe; the cache makes a rerun instant).
    let tune_dir = scene_out.join("tune");
    let tune: Vec<String> = [
        "tune",
        "--method",
        "all",
        "--strategy",
        "halving",
        "--budget",
        "8",
        "--size",
        "160x90",
        "--repeats",
        "3",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([
        "--cache".into(),
        tune_dir.join("cache.jsonl").display().to_string(),
        "--report".into(),
        tune_dir.display().to_string(),
        "--json".into(),
        tune_dir.join("tune.json").display().to_string(),
        "--out".into(),
        out.display().to_string(),
    ])
    .collect();
    for mut args in [render, bench, plan, tune] {
        if let Some(a) = &adapter {
            args.extend(["--adapter".into(), a.clone()]);
        }
        let cli =
            Cli::try_parse_from(std::iter::once("ssdo".to_string()).chain(args)).map_err(|e| {
                Failure {
                    code: 1,
                    message: e.to_string(),
                }
            })?;
        match cli.command {
            Command::Render(a) => render::run(&a)?,
            Command::Plan(a) => plan::run(&a)?,
            Command::Bench(b) => run_bench(&b)?,
            Command::Tune(t) => run_tune(&t)?,
            _ => unreachable!("built above"),
        }
    }
    Ok(())
}

/// `ssdo bench`: the methods (the default), or a family's sweep.
fn run_bench(args: &bench::BenchArgs) -> Result<(), Failure> {
    match &args.family {
        None => bench::methods::run(&args.methods),
        Some(bench::Family::Methods(m)) => bench::methods::run(m),
        Some(bench::Family::Sat(b)) => bench::sat::run(b),
    }
}

/// `ssdo tune`: a sweep, or `ssdo tune merge`.
fn run_tune(c: &tune::TuneCommand) -> Result<(), Failure> {
    match &c.sub {
        Some(tune::TuneSub::Merge { inputs, out }) => tune::merge::run(inputs, out),
        None => tune::sweep::run(&c.run),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Sat(args) => sat::run(&args),
        Command::Render(args) => render::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Fit(args) => fit::run(&args),
        Command::Scenes => scenes(),
        Command::Stress(args) => stress::suite::run(&args),
        Command::Bench(args) => run_bench(&args),
        Command::Plan(args) => plan::run(&args),
        Command::Tune(args) => run_tune(&args),
        Command::Adapters => (|| {
            let names = ssdo_wgpu::context::adapter_names();
            if names.is_empty() {
                Err(GpuError::NoAdapter {
                    hint: ssdo_wgpu::context::DRIVER_HINT.into(),
                }
                .into())
            } else {
                for n in &names {
                    let ctx = ssdo_wgpu::GpuContext::new(Some(n))?;
                    let i = &ctx.info;
                    // The kind of device (CPU, integrated, discrete): lavapipe's costs (dear
                    // barriers, cheap scattered loads) are not a GPU's.
                    let b = ssdo_core::default_variant(ssdo_core::Method::B, ctx.kind())
                        .expect("B has a default");
                    println!(
                        "{n} ({:?}, {:?}, driver {} {})\nshaders: {}\ndefaults: the {} ones (SSDO-B {b}; ssdo_core::defaults says why)\n{}",
                        i.device_type,
                        i.backend,
                        i.driver,
                        i.driver_info,
                        ctx.shaders.describe(),
                        ctx.kind().token(),
                        serde_json::to_string_pretty(&ctx.limits).expect("serialises")
                    );
                }
                Ok(())
            }
        })(),
        Command::Variants { limits, fit, json } => variants(limits, fit, json.as_deref()),
        Command::Demo { adapter, size, out } => demo(adapter, size, out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
