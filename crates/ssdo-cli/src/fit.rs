//! `ssdo fit`: fits one method's numeric settings to the ray-traced truth on the training
//! views (final-colour FLIP), then reports every view, training and held-out apart, before
//! and after. Held-out views are built only after the search has finished.

use crate::failure::Failure;
use crate::judge::TruthArgs;
use crate::judge::{Judgement, judge, truth_cache};
use crate::parse::parse_size;
use crate::stage::Stage;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use ssdo_core::tuning::ranges_for;
use ssdo_core::{Method, MethodOutput, SsdoParams, SsdoSettings, Variant};
use ssdo_scenes::{CATALOG, Split};
use ssdo_tune::fit::{FitConfig, FitResult, RangeEnd, at_range_ends, fit};
use ssdo_wgpu::{GpuContext, SsdoPass, methods};
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;

/// Arguments of `ssdo fit`.
#[derive(Args, Clone)]
pub struct FitArgs {
    /// The method to fit: a, b or c.
    #[arg(long)]
    pub method: String,
    /// The variant to fit (default: the method's default variant).
    #[arg(long)]
    pub variant: Option<String>,
    /// Image sizes, comma-separated: the objective is the mean over every training view at
    /// every size, so that no setting fits one resolution only (the truth's cost grows with
    /// the size).
    #[arg(long, default_value = "320x180,640x360", value_delimiter = ',', value_parser = parse_size)]
    pub size: Vec<(u32, u32)>,
    /// Output folder: `fit-{method}.toml`, `fit-{method}.md`, `fit-{method}.json`, and the
    /// truth cache under `cache/truth`.
    #[arg(long, default_value = "ssdo-out")]
    pub out: PathBuf,
    /// Seed of the search.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Random points before the coordinate search.
    #[arg(long, default_value_t = FitConfig::default().scatter)]
    pub scatter: u32,
    /// Rounds of coordinate search.
    #[arg(long, default_value_t = FitConfig::default().rounds)]
    pub rounds: u32,
    /// Values per setting and round.
    #[arg(long, default_value_t = FitConfig::default().steps)]
    pub steps: u32,
    /// Only these settings (comma-separated; default: every setting that acts on the method).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Start the search from this settings file (as `--settings` takes it, e.g. an earlier
    /// fit's `fit-{method}.toml`) instead of the unfitted defaults: a refinement. Settings it
    /// names but the search leaves alone keep its values, and the written TOML names them too.
    #[arg(long)]
    pub from: Option<PathBuf>,
    #[command(flatten)]
    pub truth: TruthArgs,
    /// Adapter name (substring).
    #[arg(long)]
    pub adapter: Option<String>,
}

/// Where the search starts: the unfitted defaults, or `--from`'s settings for `method`
/// (which may not name a radius: that belongs to each scene).
fn start_settings(a: &FitArgs, method: Method) -> Result<SsdoSettings, Failure> {
    let Some(p) = &a.from else {
        return Ok(SsdoSettings::default());
    };
    let unfitted = ssdo_core::MethodSettings {
        a: SsdoSettings::default(),
        b: SsdoSettings::default(),
        c: SsdoSettings::default(),
    };
    let (ms, _, reach, _) = crate::settings::read_settings(p, unfitted)?;
    if reach.is_some() {
        return Err(Failure::input(format!(
            "--from {}: names `radius`, which belongs to each scene (a fit tunes `radius_scale`)",
            p.display()
        )));
    }
    Ok(*ms.get(method))
}

/// One view of a built-in scene, ready to run: its stage (G-buffer and truth) and the
/// method's pass.
struct Case<'a> {
    scene: &'static str,
    view: String,
    split: Split,
    radius: f32,
    stage: Stage<'a>,
    pass: Box<dyn SsdoPass>,
    none: Judgement,
}

/// The views of every scene in `split` at every `--size`, ready to run `variant`.
fn cases<'a>(
    ctx: &'a GpuContext,
    a: &FitArgs,
    variant: &Variant,
    split: Split,
) -> Result<Vec<Case<'a>>, Failure> {
    let mut out = Vec::new();
    for &size in &a.size {
        out.extend(cases_at(ctx, a, variant, split, size)?);
    }
    Ok(out)
}

/// The views of every scene in `split` at `size`.
fn cases_at<'a>(
    ctx: &'a GpuContext,
    a: &FitArgs,
    variant: &Variant,
    split: Split,
    size: (u32, u32),
) -> Result<Vec<Case<'a>>, Failure> {
    let budget = a.truth.budget()?;
    let cache = truth_cache(&a.out);
    let mut out = Vec::new();
    for entry in CATALOG.iter().filter(|e| e.split == split) {
        let base = ssdo_scenes::builtin(entry.name).map_err(Failure::input)?;
        for view in ssdo_scenes::views(entry.name).map_err(Failure::input)? {
            let mut scene = base.clone();
            scene.camera = view.camera;
            let radius = scene.reach().0;
            let mut stage = Stage::read_back(ctx, scene, size)?;
            let truth = stage.trace(&cache, radius, budget)?;
            if !truth.reached {
                eprintln!(
                    "note: {} ({}) at {}x{}: truth noise {:.4} above the target {} at {} rays",
                    entry.name,
                    view.name,
                    size.0,
                    size.1,
                    truth.noise,
                    budget.target_noise,
                    truth.samples
                );
            }
            let none = stage.judge_none()?;
            let pass = methods::create(ctx, variant, stage.gbuffer.views())?;
            out.push(Case {
                scene: entry.name,
                view: view.name.clone(),
                split,
                radius,
                stage,
                pass,
                none,
            });
        }
    }
    Ok(out)
}

/// One frame of `case`'s pass with settings `s` at the case's radius, read back.
fn run_case(ctx: &GpuContext, case: &Case, s: &SsdoSettings) -> Result<MethodOutput, Failure> {
    let params = SsdoParams::new(&case.stage.frame, &s.with_scene_radius(case.radius));
    Ok(ssdo_wgpu::run_frame(ctx, case.pass.as_ref(), &params)?)
}

/// Mean final FLIP of settings `s` over `cases` (every view at every size, each size weighing
/// the same: every size has the same views).
fn mean_flip(ctx: &GpuContext, cases: &[Case], s: &SsdoSettings) -> Result<f64, Failure> {
    let mut sum = 0.0;
    for c in cases {
        sum += judge(&run_case(ctx, c, s)?, c.stage.truth())?
            .0
            .final_error
            .flip;
    }
    Ok(sum / cases.len().max(1) as f64)
}

/// One report row: a view before and after.
#[derive(Serialize)]
struct ViewRow {
    scene: &'static str,
    view: String,
    width: u32,
    height: u32,
    split: Split,
    none: Judgement,
    before: Judgement,
    after: Judgement,
}

/// The JSON written beside the Markdown report.
#[derive(Serialize)]
struct FitReport<'a> {
    method: &'static str,
    variant: String,
    adapter: &'a str,
    /// The first size (for readers of the single-size report).
    width: u32,
    height: u32,
    /// Every size the objective covered.
    sizes: Vec<(u32, u32)>,
    config: FitConfig,
    tuned: Vec<&'static str>,
    start: SsdoSettings,
    shipped: SsdoSettings,
    fitted: SsdoSettings,
    train_flip_before: f64,
    train_flip_after: f64,
    trials: usize,
    /// The searched settings whose fitted value sits at an end of its range: (name, value,
    /// end).
    at_range_ends: Vec<(&'static str, f32, RangeEnd)>,
    views: Vec<ViewRow>,
}

/// The method to fit and the variant `--variant` names for it (checked).
fn method_and_variant(a: &FitArgs) -> Result<(Method, Option<Variant>), Failure> {
    let method: Method = a.method.parse().map_err(Failure::input)?;
    if method == Method::None {
        return Err(Failure::input(
            "--method none: none has no settings; fit a, b or c",
        ));
    }
    let named = match &a.variant {
        Some(name) => {
            let v = Variant::parse(name).map_err(Failure::input)?;
            if methods::method_of(&v) != Some(method) {
                return Err(Failure::input(format!(
                    "--variant {name} is not an SSDO-{} variant",
                    method.token().to_uppercase()
                )));
            }
            Some(v)
        }
        None => None,
    };
    Ok((method, named))
}

/// The settings to fit: every one that acts on `method`, or `--only`'s (checked).
fn ranges_of(
    a: &FitArgs,
    method: Method,
) -> Result<Vec<&'static ssdo_core::tuning::SettingRange>, Failure> {
    let mut ranges = ranges_for(method);
    if !a.only.is_empty() {
        for name in &a.only {
            let r = ssdo_core::tuning::range(name).map_err(Failure::input)?;
            if !r.methods.contains(&method) {
                return Err(Failure::input(format!(
                    "--only {name}: it does not act on {method}"
                )));
            }
        }
        ranges.retain(|r| a.only.iter().any(|n| n == r.name));
    }
    Ok(ranges)
}

/// The seeded search over `ranges` from `start`, each trial the mean FLIP over `train`, with
/// a progress bar on a terminal and a line per trial otherwise.
fn search(
    ctx: &GpuContext,
    train: &[Case],
    start: SsdoSettings,
    ranges: &[&ssdo_core::tuning::SettingRange],
    config: &FitConfig,
) -> Result<FitResult, Failure> {
    let total =
        1 + config.scatter as u64 + (config.rounds * config.steps) as u64 * ranges.len() as u64;
    let bar = ProgressBar::new(total).with_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/~{len} trials ({elapsed})")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    // Without a terminal (a log, CI) the bar draws nothing: a line per trial instead.
    let plain = !std::io::stderr().is_terminal();
    let started = std::time::Instant::now();
    // A point already measured is not measured again, and its trial is not counted twice.
    let mut printed = 0;
    let mut failure: Option<Failure> = None;
    let result: FitResult = fit(
        start,
        ranges,
        config,
        |s| match mean_flip(ctx, train, s) {
            Ok(v) => v,
            Err(e) => {
                failure.get_or_insert(e);
                f64::INFINITY
            }
        },
        |n, best| {
            bar.set_position(n as u64);
            bar.set_message(format!("best train FLIP {best:.5}"));
            if plain && n > printed {
                printed = n;
                eprintln!(
                    "trial {n}/~{total}: best train FLIP {best:.5} ({:.0} s)",
                    started.elapsed().as_secs_f64()
                );
            }
        },
    );
    bar.finish_and_clear();
    match failure {
        Some(e) => Err(e),
        None => Ok(result),
    }
}

/// Runs `ssdo fit`.
pub fn run(a: &FitArgs) -> Result<(), Failure> {
    let (method, named) = method_and_variant(a)?;
    let ranges = ranges_of(a, method)?;
    if let Some((w, h)) = a.size.iter().find(|(w, h)| *w == 0 || *h == 0) {
        return Err(Failure::input(format!(
            "--size {w}x{h}: both sides must be at least 1"
        )));
    }
    let config = FitConfig {
        seed: a.seed,
        scatter: a.scatter,
        rounds: a.rounds,
        steps: a.steps.max(2),
        ..Default::default()
    };
    // The search starts from the unfitted defaults (or `--from`'s file), so a rerun does not
    // depend on what an earlier fit shipped; "before" in the report is what ships now.
    let start = start_settings(a, method)?;
    let ctx = GpuContext::new(a.adapter.as_deref())?;
    let variant = named
        .or_else(|| methods::default_variant(&ctx, method))
        .expect("a, b and c have defaults");
    eprintln!("fitting {variant} on the training views at {}", sizes(a));
    let train = cases(&ctx, a, &variant, Split::Train)?;
    let shipped = SsdoSettings::for_method(method);
    let result = search(&ctx, &train, start, &ranges, &config)?;
    eprintln!(
        "train FLIP {:.5} -> {:.5} in {} trials",
        result.start_score,
        result.best_score,
        result.trials.len()
    );
    let ends = at_range_ends(&result.best, &ranges);
    let end_lines = range_end_lines(&ends);
    for line in &end_lines {
        eprintln!("{line}");
    }
    // Only now are the held-out views built.
    let held_out = cases(&ctx, a, &variant, Split::HeldOut)?;
    let mut views = Vec::new();
    for c in train.iter().chain(&held_out) {
        views.push(ViewRow {
            scene: c.scene,
            view: c.view.clone(),
            width: c.stage.size.0,
            height: c.stage.size.1,
            split: c.split,
            none: c.none,
            before: judge(&run_case(&ctx, c, &shipped)?, c.stage.truth())?.0,
            after: judge(&run_case(&ctx, c, &result.best)?, c.stage.truth())?.0,
        });
    }
    let tuned: Vec<&'static str> = ranges.iter().map(|r| r.name).collect();
    std::fs::create_dir_all(&a.out)
        .map_err(|e| Failure::input(format!("{}: {e}", a.out.display())))?;
    let stem = a.out.join(format!("fit-{}", method.token()));
    let write = |ext: &str, text: String| -> Result<PathBuf, Failure> {
        let path = stem.with_extension(ext);
        std::fs::write(&path, text)
            .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
        println!("wrote {}", path.display());
        Ok(path)
    };
    write("toml", settings_toml(a, method, &ctx, &result, &tuned))?;
    write(
        "md",
        markdown(
            a, method, &variant, &ctx, &tuned, &shipped, &result, &end_lines, &views,
        ),
    )?;
    let report = FitReport {
        method: method.label(),
        variant: variant.name(),
        adapter: ctx.name(),
        width: a.size[0].0,
        height: a.size[0].1,
        sizes: a.size.clone(),
        config,
        tuned,
        start,
        shipped,
        fitted: result.best,
        train_flip_before: result.start_score,
        train_flip_after: result.best_score,
        trials: result.trials.len(),
        at_range_ends: ends,
        views,
    };
    write(
        "json",
        serde_json::to_string_pretty(&report).map_err(Failure::input)?,
    )?;
    Ok(())
}

/// The fitted settings as a settings file: the tuned ones, and those `--from` fixed.
fn settings_toml(
    a: &FitArgs,
    method: Method,
    ctx: &GpuContext,
    result: &FitResult,
    tuned: &[&str],
) -> String {
    let options = command_options(a);
    let mut toml = format!(
        "# ssdo fit --method {}{options} --seed {} at {} on {}: train FLIP {:.5} -> {:.5}\n[{}]\n",
        method.token(),
        a.seed,
        sizes(a),
        ctx.name(),
        result.start_score,
        result.best_score,
        method.token()
    );
    // The tuned settings, and those `--from` fixed (they differ from the unfitted defaults),
    // so that the file alone reproduces the fitted settings.
    let unfitted = SsdoSettings::default();
    for r in ranges_for(method) {
        let v = result.best.get(r.name).expect("declared");
        if tuned.contains(&r.name) || v != unfitted.get(r.name).expect("declared") {
            writeln!(toml, "{} = {v}", r.name).expect("to a string");
        }
    }
    toml
}

/// One line per searched setting whose fitted value sits at an end of its declared range
/// (`ssdo_core::tuning::RANGES`; [`at_range_ends`]): the search could not look past it.
fn range_end_lines(ends: &[(&'static str, f32, RangeEnd)]) -> Vec<String> {
    ends.iter()
        .map(|&(name, v, end)| {
            let end = match end {
                RangeEnd::Low => "low",
                RangeEnd::High => "high",
            };
            format!(
                "`{name}` = {v} is at its range's {end} end (`ssdo_core::tuning::RANGES`): the \
                 search could not look past it; where the setting can go further, widen the \
                 range and rerun"
            )
        })
        .collect()
}

/// The sizes, as `--size` takes them: `320x180,640x360`.
fn sizes(a: &FitArgs) -> String {
    a.size
        .iter()
        .map(|(w, h)| format!("{w}x{h}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// The options that shaped the search beyond method and seed, so the report's title reruns
/// it: ` --variant V`, ` --scatter N`, ` --rounds N` and ` --steps N` where they are not the
/// defaults, ` --only ...`, ` --from FILE`.
fn command_options(a: &FitArgs) -> String {
    let mut s = String::new();
    if let Some(v) = &a.variant {
        let _ = write!(s, " --variant {v}");
    }
    let d = FitConfig::default();
    if a.scatter != d.scatter {
        let _ = write!(s, " --scatter {}", a.scatter);
    }
    if a.rounds != d.rounds {
        let _ = write!(s, " --rounds {}", a.rounds);
    }
    if a.steps != d.steps {
        let _ = write!(s, " --steps {}", a.steps);
    }
    if !a.only.is_empty() {
        let _ = write!(s, " --only {}", a.only.join(","));
    }
    if let Some(p) = &a.from {
        let _ = write!(s, " --from {}", p.display());
    }
    s
}

/// The Markdown report: settings before and after, then every view, train and held-out apart.
#[allow(clippy::too_many_arguments)]
fn markdown(
    a: &FitArgs,
    method: Method,
    variant: &Variant,
    ctx: &GpuContext,
    tuned: &[&str],
    shipped: &SsdoSettings,
    result: &FitResult,
    range_ends: &[String],
    views: &[ViewRow],
) -> String {
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(
        w,
        "# `ssdo fit --method {} --seed {} --size {}{}`\n\nVariant `{variant}` on {}, {} trials. \
         Objective: mean final-colour FLIP against the ray-traced truth over the training views \
         at every size.\n",
        method.token(),
        a.seed,
        sizes(a),
        command_options(a),
        ctx.name(),
        result.trials.len()
    );
    let _ = writeln!(
        w,
        "\"before\" is what ships now (`SsdoSettings::for_method`); the search starts from {} \
         (train FLIP {:.5}) and ends at {:.5}.\n",
        match &a.from {
            Some(p) => format!("`{}`", p.display()),
            None => "the unfitted defaults".to_string(),
        },
        result.start_score,
        result.best_score
    );
    let _ = writeln!(w, "| setting | before | fitted |\n|---|---|---|");
    for name in tuned {
        let _ = writeln!(
            w,
            "| `{name}` | {} | {} |",
            shipped.get(name).expect("declared"),
            result.best.get(name).expect("declared")
        );
    }
    if !range_ends.is_empty() {
        let _ = writeln!(w);
    }
    for line in range_ends {
        let _ = writeln!(w, "- {line}.");
    }
    for (split, title) in [
        (Split::Train, "Training views"),
        (Split::HeldOut, "Held-out views"),
    ] {
        let _ = writeln!(
            w,
            "\n## {title}\n\n| scene | view | size | FLIP none | FLIP before | FLIP after | RMSE none | RMSE after | vis RMS after / none |\n|---|---|---|---|---|---|---|---|---|"
        );
        let rows: Vec<&ViewRow> = views.iter().filter(|v| v.split == split).collect();
        for v in &rows {
            let _ = writeln!(
                w,
                "| {} | {} | {}x{} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.3} |",
                v.scene,
                v.view,
                v.width,
                v.height,
                v.none.final_error.flip,
                v.before.final_error.flip,
                v.after.final_error.flip,
                v.none.final_error.rmse,
                v.after.final_error.rmse,
                v.after.truth_error.visibility_rms / v.none.truth_error.visibility_rms.max(1e-12)
            );
        }
        let n = rows.len().max(1) as f64;
        let mean = |f: &dyn Fn(&ViewRow) -> f64| rows.iter().map(|v| f(v)).sum::<f64>() / n;
        let _ = writeln!(
            w,
            "| **mean** | | | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.3} |",
            mean(&|v| v.none.final_error.flip),
            mean(&|v| v.before.final_error.flip),
            mean(&|v| v.after.final_error.flip),
            mean(&|v| v.none.final_error.rmse),
            mean(&|v| v.after.final_error.rmse),
            mean(&|v| v.after.truth_error.visibility_rms
                / v.none.truth_error.visibility_rms.max(1e-12)),
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn training_and_held_out_scenes_are_disjoint_and_both_exist() {
        let train: Vec<_> = CATALOG.iter().filter(|e| e.split == Split::Train).collect();
        let held: Vec<_> = CATALOG
            .iter()
            .filter(|e| e.split == Split::HeldOut)
            .collect();
        assert!(!train.is_empty() && !held.is_empty());
        assert!(train.iter().all(|t| held.iter().all(|h| h.name != t.name)));
    }
}
