//! `ssdo tune`: run time against error over the variant space and the numeric settings.
//! A strategy asks for candidates; each is measured on every view of the scenes (final-colour
//! FLIP against the ray-traced truth, time paired run by run against a fixed baseline, and
//! a check against its own f64 reference), one cache line per view; then the front, the
//! picks per budget, the JSON, the report, the T4 export and the tuned profile.

use crate::compare_cmd::TruthArgs;
use crate::failure::Failure;
use crate::parse::parse_size;
use crate::tune_measure::{Bench, Ctx, Runnable, measure, pictures_of, scene_names, variant_code};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use ssdo_core::{Method, SsdoSettings};
use ssdo_tune::cache::{Cache, Outcome, Record};
use ssdo_tune::evaluation::{Evaluation, fastest_within, most_accurate_within, pareto};
use ssdo_tune::pareto::{Point, hypervolume};
use ssdo_tune::shard::Shard;
use ssdo_tune::space::{Candidate, Space, SpaceSpec};
use ssdo_tune::strategy::{Ask, Fidelity, Observations};
use ssdo_wgpu::GpuContext;
use ssdo_wgpu::measure::Stats;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by the Ctrl-C handler: the sweep stops after the measurement in flight.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Exit code of an interrupted sweep (128 + SIGINT, as shells report it).
pub const INTERRUPTED_CODE: u8 = 130;

/// `ssdo tune` and its subcommands.
#[derive(Args, Clone)]
#[command(args_conflicts_with_subcommands = true)]
pub struct TuneCommand {
    #[command(subcommand)]
    pub sub: Option<TuneSub>,
    #[command(flatten)]
    pub run: TuneArgs,
}

/// `ssdo tune merge`.
#[derive(Subcommand, Clone)]
pub enum TuneSub {
    /// Join the caches of several sweeps (shards, machines) into one; measurements of
    /// different adapters stay apart (the adapter is part of every key).
    Merge {
        /// The caches to join; where two hold the same key, the first wins.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// The merged cache.
        #[arg(long)]
        out: PathBuf,
    },
}

/// Arguments of a sweep.
#[derive(Args, Clone)]
pub struct TuneArgs {
    /// Scenes (repeatable): a built-in name, a scene file, `train` (the training scenes) or
    /// `held-out`. Every named view of a built-in scene is measured.
    #[arg(long, default_value = ssdo_scenes::DEFAULT_SCENE, value_delimiter = ',')]
    pub scene: Vec<String>,
    /// Only this view of each built-in scene (default: all its views).
    #[arg(long)]
    pub view: Option<String>,
    /// Methods to tune together, comma-separated: none, a, b, c, or all.
    #[arg(long, default_value = "all", value_delimiter = ',')]
    pub method: Vec<String>,
    /// Search strategy: exhaustive, random, halving, evolve (NSGA-II style), surrogate
    /// (Bayesian optimisation with a Gaussian process).
    #[arg(long, default_value = "surrogate")]
    pub strategy: String,
    /// Full measurements the strategy may ask for (exhaustive: all, whatever this says).
    #[arg(long, default_value_t = 32)]
    pub budget: usize,
    /// Seed of the strategy.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Image size of every view.
    #[arg(long, default_value = "320x180", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Timed runs per measurement (after one untimed run), each paired with the baseline.
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
    /// Settings to vary (comma-separated names from `ssdo_core::tuning::RANGES`); the others
    /// keep each method's shipped values.
    #[arg(long, value_delimiter = ',')]
    pub settings: Vec<String>,
    /// Values per varied setting across its declared range, besides the shipped value.
    #[arg(long, default_value_t = 2)]
    pub levels: u32,
    /// Only variants whose name contains one of these (comma-separated).
    #[arg(long, value_delimiter = ',')]
    pub filter: Vec<String>,
    /// Your own AO methods, a `.wgsl` or a manifest (see the README's "Your own AO beside
    /// ours"), measured beside the methods: each at its defaults first (whatever the strategy
    /// and budget, as `none` is), then its presets and the grid of `--external-settings`.
    #[arg(long)]
    pub external: Vec<PathBuf>,
    /// Settings of the `--external` manifests to vary (comma-separated, as their `[settings]`
    /// name them), each over `--levels` values across its range besides its default; default:
    /// each manifest's integer settings (GTAO's slices, steps and bounce).
    #[arg(long, value_delimiter = ',')]
    pub external_settings: Vec<String>,
    /// The measurement cache (JSON lines); a rerun resumes from it.
    #[arg(long, default_value = "ssdo-out/tune/cache.jsonl")]
    pub cache: PathBuf,
    /// Write a Markdown report with plots and pictures here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Write the results in the T4 format here.
    #[arg(long)]
    pub t4: Option<PathBuf>,
    /// Write the results as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Where the tuned profile goes (default: `profile.toml` beside the cache).
    #[arg(long)]
    pub profile_out: Option<PathBuf>,
    /// Report the fastest candidate with mean FLIP at most this.
    #[arg(long)]
    pub error_budget: Option<f64>,
    /// Report the most accurate candidate within this many ms.
    #[arg(long)]
    pub time_budget: Option<f64>,
    /// Hypervolume reference point `RATIO,FLIP` (time as a ratio to the baseline); default:
    /// the slowest valid candidate's ratio and the no-occlusion FLIP.
    #[arg(long)]
    pub hv_reference: Option<String>,
    /// Run only share K of N (0-based) of the candidates; also read from
    /// `SLURM_ARRAY_TASK_ID`/`SLURM_ARRAY_TASK_COUNT` or `JOB_COMPLETION_INDEX`/`SSDO_SHARDS`.
    #[arg(long)]
    pub shard: Option<String>,
    /// A measurement that takes longer than this (seconds) is recorded as a timeout.
    #[arg(long, default_value_t = 120.0)]
    pub timeout: f64,
    /// Output folder of the truth cache.
    #[arg(long, default_value = "ssdo-out")]
    pub out: PathBuf,
    #[command(flatten)]
    pub truth: TruthArgs,
    /// Adapter name (substring).
    #[arg(long)]
    pub adapter: Option<String>,
}

/// Runs `ssdo tune`.
pub fn run(c: &TuneCommand) -> Result<(), Failure> {
    match &c.sub {
        Some(TuneSub::Merge { inputs, out }) => merge(inputs, out),
        None => sweep(&c.run),
    }
}

fn merge(inputs: &[PathBuf], out: &Path) -> Result<(), Failure> {
    let (report, warnings) = ssdo_tune::cache::merge(inputs, out).map_err(|e| Failure {
        code: 1,
        message: e.to_string(),
    })?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    println!(
        "merged {} caches into {}: {} measurements ({} repeated keys dropped)",
        inputs.len(),
        out.display(),
        report.records,
        report.duplicates
    );
    for (adapter, n) in &report.per_adapter {
        println!("  {n:>6}  {adapter}");
    }
    Ok(())
}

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

/// What the sweep found, for the report writers.
pub struct SweepResult<'a> {
    /// The arguments.
    pub args: &'a TuneArgs,
    /// Adapter name.
    pub adapter: String,
    /// The strategy's name.
    pub strategy: String,
    /// Every full-fidelity evaluation.
    pub evals: Vec<Evaluation>,
    /// The space's refusals.
    pub refused: Vec<ssdo_tune::space::Refused>,
    /// The scenes.
    pub scenes: Vec<String>,
    /// The baseline's median (ms).
    pub baseline_ms: f64,
    /// Candidates in the (sharded) space.
    pub candidates: usize,
}

fn sweep(a: &TuneArgs) -> Result<(), Failure> {
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            // A second Ctrl-C: the user means it.
            std::process::exit(INTERRUPTED_CODE as i32);
        }
        eprintln!("\ninterrupted: finishing the measurement in flight, then stopping");
    });
    let methods: Vec<Method> = {
        let mut m = Vec::new();
        for s in &a.method {
            if s.eq_ignore_ascii_case("all") {
                m.extend(Method::ALL);
            } else {
                m.push(s.parse().map_err(Failure::input)?);
            }
        }
        m.sort_by_key(|x| *x as u8);
        m.dedup();
        m
    };
    for (name, v) in [
        ("--timeout", Some(a.timeout)),
        ("--error-budget", a.error_budget),
        ("--time-budget", a.time_budget),
    ] {
        if let Some(v) = v.filter(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(Failure::input(format!(
                "{name} {v}: must be a finite number > 0"
            )));
        }
    }
    if a.repeats == 0 {
        return Err(Failure::input(
            "--repeats 0: at least 1 timed run is needed",
        ));
    }
    let mut strategy =
        ssdo_tune::strategy::by_name(&a.strategy, a.budget, a.seed).map_err(Failure::input)?;
    let shard =
        Shard::resolve(a.shard.as_deref(), |k| std::env::var(k).ok()).map_err(Failure::input)?;
    let hv_ref = match &a.hv_reference {
        None => None,
        Some(s) => {
            let v: Vec<f64> = s
                .split(',')
                .map(|t| t.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| Failure::input(format!("--hv-reference `{s}`: must be RATIO,FLIP")))?;
            match v[..] {
                [t, e] if t > 0.0 && e > 0.0 => Some(Point { time: t, error: e }),
                _ => {
                    return Err(Failure::input(format!(
                        "--hv-reference `{s}`: must be two positive numbers RATIO,FLIP"
                    )));
                }
            }
        }
    };
    let gpu = GpuContext::new(a.adapter.as_deref())?;
    let externals = a
        .external
        .iter()
        .map(|p| ssdo_wgpu::external::ExternalShader::load(p))
        .collect::<Result<Vec<_>, _>>()?;
    let spec = SpaceSpec {
        methods: methods.clone(),
        settings: a.settings.clone(),
        levels: a.levels,
        filter: a.filter.clone(),
    };
    let mut space: Space = ssdo_tune::space::build(&spec, &gpu.limits).map_err(Failure::input)?;
    space.candidates.extend(external_candidates(
        &externals,
        &a.external_settings,
        a.levels,
    )?);
    if let Some((s, from)) = shard {
        let before = space.candidates.len();
        space.candidates.retain(|c| s.holds(&c.id()));
        eprintln!(
            "shard {}/{} (from {from}): {} of {before} candidates",
            s.index,
            s.count,
            space.candidates.len()
        );
    }
    let candidates = space.candidates.clone();
    // What each candidate runs and the hash of its code.
    let mut runnables = Vec::with_capacity(candidates.len());
    let mut codes: Vec<String> = Vec::with_capacity(candidates.len());
    let mut code_of: HashMap<String, String> = HashMap::new();
    for c in &candidates {
        let r = Runnable::of(c, &externals)?;
        let code = match &r {
            Runnable::None => "none".to_string(),
            Runnable::External(x) => x.code_hash.clone(),
            Runnable::Ours(v) => match code_of.get(&c.variant) {
                Some(h) => h.clone(),
                None => {
                    let h = variant_code(v)?;
                    code_of.insert(c.variant.clone(), h.clone());
                    h
                }
            },
        };
        runnables.push(r);
        codes.push(code);
    }
    let info = &gpu.info;
    let cx = Ctx {
        a,
        driver: format!("{} {}", info.driver, info.driver_info)
            .trim()
            .to_string(),
        backend: format!("{:?}", info.backend).to_ascii_lowercase(),
        gpu,
        externals,
    };
    let mut cache = Cache::open(&a.cache).map_err(|e| Failure {
        code: 1,
        message: e.to_string(),
    })?;
    for w in cache.report.warnings(&a.cache) {
        eprintln!("warning: {w}");
    }
    // Entries of these variants on this adapter whose code has changed since: never matched.
    let stale = cache
        .records()
        .filter(|r| r.key.adapter == cx.gpu.name())
        .filter(|r| {
            code_of
                .get(&r.key.variant)
                .is_some_and(|h| *h != r.key.code)
        })
        .count();
    if stale > 0 {
        eprintln!(
            "note: {stale} cached measurements are of shader code that has changed since; they are ignored"
        );
    }
    eprintln!(
        "tuning {} candidates ({} refused by {}) with {} on {}, cache {} ({} measurements)",
        candidates.len(),
        space.refused.len(),
        cx.gpu.name(),
        strategy.name(),
        a.size.0.to_string() + "x" + &a.size.1.to_string(),
        a.cache.display(),
        cache.report.records
    );
    let mut benches: HashMap<Fidelity, Bench> = HashMap::new();
    let mut seen = Observations::new();
    let mut evals: HashMap<(usize, Fidelity), Evaluation> = HashMap::new();
    let (mut measured, mut cached) = (0usize, 0usize);
    let bar = ProgressBar::new(0).with_style(
        ProgressStyle::with_template(
            "{msg} [{bar:30}] {pos}/{len} measurements ({elapsed}, ETA {eta})",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    let tty = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let mut interrupted = false;
    let mut idle_rounds = 0;
    // No occlusion costs no GPU time: every strategy gets it first, so every front starts at
    // zero time. Each external method named is measured at its defaults first too, so it is
    // on every front and in every report whatever the strategy and budget.
    let mut first: Vec<Ask> = candidates
        .iter()
        .enumerate()
        .filter(|(_, c)| c.method == "none" || (c.method == "external" && c.settings.is_empty()))
        .map(|(index, _)| Ask {
            index,
            fidelity: Fidelity::Full,
        })
        .collect();
    'search: loop {
        let mut asks: Vec<Ask> = if first.is_empty() {
            strategy.ask(&candidates, &seen)
        } else {
            std::mem::take(&mut first)
        };
        if asks.is_empty() {
            break;
        }
        asks.retain(|x| !seen.contains_key(&(x.index, x.fidelity)));
        if asks.is_empty() {
            idle_rounds += 1;
            if idle_rounds > 3 {
                break;
            }
            continue;
        }
        // Grouped by variant, so each variant's passes are built once per batch.
        asks.sort_by(|x, y| {
            (
                x.fidelity == Fidelity::Full,
                &candidates[x.index].variant,
                x.index,
            )
                .cmp(&(
                    y.fidelity == Fidelity::Full,
                    &candidates[y.index].variant,
                    y.index,
                ))
        });
        // The whole batch goes on the bar at once, so its ETA covers the batch.
        for ask in &asks {
            if let std::collections::hash_map::Entry::Vacant(slot) = benches.entry(ask.fidelity) {
                bar.suspend(|| eprintln!("preparing the {:?} views", ask.fidelity));
                slot.insert(cx.bench(ask.fidelity)?);
            }
        }
        bar.inc_length(
            asks.iter()
                .map(|a| benches[&a.fidelity].cases.len() as u64)
                .sum(),
        );
        for ask in asks {
            let b = benches.get_mut(&ask.fidelity).expect("inserted");
            let c = &candidates[ask.index];
            let mut records: Vec<Record> = Vec::new();
            for ci in 0..b.cases.len() {
                let key = cx.key(&codes[ask.index], c, &b.cases[ci], b);
                if let Some(r) = cache.get(&key) {
                    cached += 1;
                    records.push(r.clone());
                    bar.inc(1);
                    continue;
                }
                if INTERRUPTED.load(Ordering::SeqCst) {
                    interrupted = true;
                    break 'search;
                }
                bar.set_message(short(&c.id()));
                let outcome = measure(&cx, b, c, &runnables[ask.index], ci)?;
                let r = cache.put(key, outcome).map_err(|e| Failure {
                    code: 1,
                    message: e.to_string(),
                })?;
                measured += 1;
                // Without a terminal the bar is hidden: a line every 100 measurements instead.
                if !tty && measured.is_multiple_of(100) {
                    eprintln!(
                        "{measured} measured now and {cached} from the cache, of {} planned so far; {:.0?} elapsed, about {:.0?} left",
                        bar.length().unwrap_or(0),
                        bar.elapsed(),
                        bar.eta()
                    );
                }
                records.push(r.clone());
                bar.inc(1);
            }
            let refs: Vec<&Record> = records.iter().collect();
            let e = Evaluation::join(ask.index, c, ask.fidelity, &refs);
            seen.insert(
                (ask.index, ask.fidelity),
                e.valid().then_some(Point {
                    time: e.paired_ratio,
                    error: e.final_flip,
                }),
            );
            evals.insert((ask.index, ask.fidelity), e);
        }
    }
    bar.finish_and_clear();
    if interrupted {
        return Err(Failure {
            code: INTERRUPTED_CODE,
            message: format!(
                "interrupted after {measured} new measurements; every one is in {} — run the same command again to resume",
                a.cache.display()
            ),
        });
    }
    // Drift cancelled: every time is its paired ratio times the baseline's median over the
    // whole sweep.
    let baseline_ms = {
        let v: Vec<f64> = evals
            .values()
            .filter(|e| e.fidelity == Fidelity::Full)
            .flat_map(|e| {
                let idx = e.index;
                let b = benches.get(&Fidelity::Full);
                b.into_iter().flat_map(move |b| {
                    b.cases
                        .iter()
                        .filter(|c| c.timed)
                        .map(move |case| (idx, case))
                })
            })
            .filter_map(|(idx, case)| {
                let b = &benches[&Fidelity::Full];
                cache
                    .get(&cx.key(&codes[idx], &candidates[idx], case, b))
                    .and_then(|r| match &r.outcome {
                        Outcome::Ok { baseline_ms, .. } => *baseline_ms,
                        _ => None,
                    })
            })
            .collect();
        if v.is_empty() {
            0.0
        } else {
            Stats::of(&v).median
        }
    };
    let mut full: Vec<Evaluation> = evals
        .into_values()
        .filter(|e| e.fidelity == Fidelity::Full)
        .collect();
    full.sort_by_key(|e| e.index);
    for e in &mut full {
        e.set_baseline(baseline_ms);
    }
    let n_evals = seen.len();
    let result = SweepResult {
        args: a,
        adapter: cx.gpu.name().to_string(),
        strategy: strategy.name(),
        evals: full,
        refused: space.refused.clone(),
        scenes: scene_names(&a.scene),
        baseline_ms,
        candidates: candidates.len(),
    };
    report(
        &cx,
        &result,
        hv_ref,
        n_evals,
        measured,
        cached,
        shard.map(|s| s.0),
    )
}

/// The first 70 characters of an id, for the progress line.
fn short(id: &str) -> String {
    if id.len() > 70 {
        format!("{}...", &id[..67])
    } else {
        id.to_string()
    }
}

#[allow(clippy::too_many_arguments)]
fn report(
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
        "front (time = ratio to the default SSDO-A x its median {:.3} ms, run by run; FLIP = mean over {} views):",
        r.baseline_ms,
        r.evals.first().map_or(0, |e| e.views)
    );
    let mut t = crate::table::new(
        ["ms", "x base", "FLIP", "method", "variant / settings"],
        0..3,
    );
    for e in &front {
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
            // A's default is the same on every kind of device (`ssdo_core::defaults`).
            baseline: ssdo_core::default_variant(Method::A, ssdo_core::DeviceKind::Cpu)
                .expect("A has a default")
                .name(),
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
        let meta = ssdo_tune::t4::Meta {
            adapter: &r.adapter,
            driver: &cx.driver,
            backend: &cx.backend,
            strategy: &r.strategy,
            scenes: &r.scenes,
            size: a.size,
        };
        let doc = ssdo_tune::t4::export(&all, &r.refused, &meta);
        let text = serde_json::to_string_pretty(&doc).expect("serialises");
        crate::files::write_file(path, (text + "\n").as_bytes())?;
        println!("wrote {}", path.display());
    }
    let profile_path = a
        .profile_out
        .clone()
        .unwrap_or_else(|| a.cache.with_file_name("profile.toml"));
    let profile = crate::tune_report::profile(r, &front, &cx.gpu);
    crate::files::write_file(&profile_path, profile.to_toml().as_bytes())?;
    println!("wrote {}", profile_path.display());
    if let Some(dir) = &a.report {
        crate::tune_report::write(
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

/// The candidates of the external methods: each at its defaults, at each of its presets, and
/// over the grid of `names` (each setting at `levels` values across its range and its
/// default; whole numbers for integer settings; no names: each manifest's integer settings).
/// A name no manifest declares is refused.
fn external_candidates(
    externals: &[ssdo_wgpu::external::ExternalShader],
    names: &[String],
    levels: u32,
) -> Result<Vec<Candidate>, Failure> {
    for n in names {
        if !externals.iter().any(|x| x.declares(n)) {
            return Err(Failure::input(format!(
                "--external-settings {n}: no --external manifest declares it ({})",
                externals
                    .iter()
                    .map(|x| format!(
                        "{}: {}",
                        x.name,
                        ssdo_wgpu::external::manifest::names(&x.settings)
                    ))
                    .collect::<Vec<_>>()
                    .join("; ")
            )));
        }
    }
    let mut out: Vec<Candidate> = Vec::new();
    for x in externals {
        let mut points: Vec<BTreeMap<String, f32>> = vec![BTreeMap::new()];
        for q in ssdo_core::Quality::ALL {
            if let Some(p) = x.at_quality(q) {
                points.push(p.changed());
            }
        }
        let mut grid: Vec<BTreeMap<String, f32>> = vec![BTreeMap::new()];
        let varied = |s: &&ssdo_wgpu::external::Setting| {
            if names.is_empty() {
                s.integer
            } else {
                names.contains(&s.name)
            }
        };
        for s in x.settings.iter().filter(varied) {
            let mut values = vec![s.default];
            for i in 0..levels {
                let t = if levels == 1 {
                    0.5
                } else {
                    i as f32 / (levels - 1) as f32
                };
                let v = s.range[0] + (s.range[1] - s.range[0]) * t;
                values.push(if s.integer {
                    v.round()
                } else {
                    ssdo_tune::space::round4(v)
                });
            }
            values.sort_by(f32::total_cmp);
            values.dedup();
            grid = grid
                .into_iter()
                .flat_map(|g| {
                    values.iter().map(move |v| {
                        let mut g = g.clone();
                        if *v != s.default {
                            g.insert(s.name.clone(), *v);
                        }
                        g
                    })
                })
                .collect();
        }
        points.extend(grid);
        let mut seen = std::collections::HashSet::new();
        for settings in points {
            let c = Candidate {
                method: "external".into(),
                variant: x.name.clone(),
                settings,
            };
            if seen.insert(c.id()) {
                out.push(c);
            }
        }
    }
    Ok(out)
}
