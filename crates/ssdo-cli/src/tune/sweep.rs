//! `ssdo tune`'s search loop: the space (ours and the external methods'), the cache, the
//! strategy's asks measured view by view, and the drift-cancelled result.

use super::measure::{Bench, Ctx, Runnable, measure, variant_code};
use super::{INTERRUPTED_CODE, SweepResult, TuneArgs, scene_names};
use crate::failure::Failure;
use indicatif::{ProgressBar, ProgressStyle};
use ssdo_core::Method;
use ssdo_tune::cache::{Cache, Outcome, Record};
use ssdo_tune::evaluation::Evaluation;
use ssdo_tune::pareto::Point;
use ssdo_tune::shard::Shard;
use ssdo_tune::space::{Candidate, Space, SpaceSpec};
use ssdo_tune::strategy::{Ask, Fidelity, Observations, Strategy};
use ssdo_wgpu::GpuContext;
use ssdo_wgpu::measure::Stats;
use std::collections::{BTreeMap, HashMap};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by the Ctrl-C handler: the sweep stops after the measurement in flight.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Runs a sweep.
pub fn run(a: &TuneArgs) -> Result<(), Failure> {
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            // A second Ctrl-C: the user means it.
            std::process::exit(INTERRUPTED_CODE as i32);
        }
        eprintln!("\ninterrupted: finishing the measurement in flight, then stopping");
    });
    let methods = methods_of(a)?;
    check_numbers(a)?;
    let mut strategy =
        ssdo_tune::strategy::by_name(&a.strategy, a.budget, a.seed).map_err(Failure::input)?;
    let shard =
        Shard::resolve(a.shard.as_deref(), |k| std::env::var(k).ok()).map_err(Failure::input)?;
    let hv_ref = hv_reference(a)?;
    let gpu = GpuContext::new(a.adapter.as_deref())?;
    let externals = a
        .external
        .iter()
        .map(|p| ssdo_wgpu::external::ExternalShader::load(p))
        .collect::<Result<Vec<_>, _>>()?;
    let space = space_of(a, methods, &gpu, &externals, shard)?;
    let candidates = space.candidates.clone();
    let (runnables, codes, code_of) = runnables_of(&candidates, &externals)?;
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
    let cache = open_cache(a, &cx, &code_of)?;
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
    let mut search = Search {
        cx: &cx,
        candidates: &candidates,
        runnables: &runnables,
        codes: &codes,
        cache,
        benches: HashMap::new(),
        seen: Observations::new(),
        evals: HashMap::new(),
        measured: 0,
        cached: 0,
        bar: ProgressBar::new(0).with_style(
            ProgressStyle::with_template(
                "{msg} [{bar:30}] {pos}/{len} measurements ({elapsed}, ETA {eta})",
            )
            .expect("a valid template")
            .progress_chars("=> "),
        ),
        tty: std::io::IsTerminal::is_terminal(&std::io::stderr()),
    };
    let interrupted = search.run(strategy.as_mut())?;
    search.bar.finish_and_clear();
    if interrupted {
        return Err(Failure {
            code: INTERRUPTED_CODE,
            message: format!(
                "interrupted after {} new measurements; every one is in {} — run the same command again to resume",
                search.measured,
                a.cache.display()
            ),
        });
    }
    // Drift cancelled: every time is its paired ratio times the baseline's median over the
    // whole sweep.
    let baseline_ms = search.baseline_ms();
    let (n_evals, measured, cached) = (search.seen.len(), search.measured, search.cached);
    let mut full: Vec<Evaluation> = search
        .evals
        .into_values()
        .filter(|e| e.fidelity == Fidelity::Full)
        .collect();
    full.sort_by_key(|e| e.index);
    for e in &mut full {
        e.set_baseline(baseline_ms);
    }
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
    super::summary::write(
        &cx,
        &result,
        hv_ref,
        n_evals,
        measured,
        cached,
        shard.map(|s| s.0),
    )
}

/// The methods `--method` names, in table order.
fn methods_of(a: &TuneArgs) -> Result<Vec<Method>, Failure> {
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
    Ok(m)
}

/// `--timeout`, the budgets and `--repeats`, checked.
fn check_numbers(a: &TuneArgs) -> Result<(), Failure> {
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
    Ok(())
}

/// `--hv-reference RATIO,FLIP`, checked.
fn hv_reference(a: &TuneArgs) -> Result<Option<Point>, Failure> {
    let Some(s) = &a.hv_reference else {
        return Ok(None);
    };
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| Failure::input(format!("--hv-reference `{s}`: must be RATIO,FLIP")))?;
    match v[..] {
        [t, e] if t > 0.0 && e > 0.0 => Ok(Some(Point { time: t, error: e })),
        _ => Err(Failure::input(format!(
            "--hv-reference `{s}`: must be two positive numbers RATIO,FLIP"
        ))),
    }
}

/// The space: our methods' variants and settings on this device, the external methods'
/// candidates, then this shard's share of them.
fn space_of(
    a: &TuneArgs,
    methods: Vec<Method>,
    gpu: &GpuContext,
    externals: &[ssdo_wgpu::external::ExternalShader],
    shard: Option<(Shard, &str)>,
) -> Result<Space, Failure> {
    let spec = SpaceSpec {
        methods,
        settings: a.settings.clone(),
        levels: a.levels,
        filter: a.filter.clone(),
    };
    let mut space: Space = ssdo_tune::space::build(&spec, &gpu.limits).map_err(Failure::input)?;
    space.candidates.extend(external_candidates(
        externals,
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
    Ok(space)
}

/// What each candidate runs and the hash of its code; and the hash of each of our variants.
type Runnables = (Vec<Runnable>, Vec<String>, HashMap<String, String>);

/// What each candidate runs and the hash of its code.
fn runnables_of(
    candidates: &[Candidate],
    externals: &[ssdo_wgpu::external::ExternalShader],
) -> Result<Runnables, Failure> {
    let mut runnables = Vec::with_capacity(candidates.len());
    let mut codes: Vec<String> = Vec::with_capacity(candidates.len());
    let mut code_of: HashMap<String, String> = HashMap::new();
    for c in candidates {
        let r = Runnable::of(c, externals)?;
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
    Ok((runnables, codes, code_of))
}

/// The cache, its warnings printed, and a note of the entries whose code has changed.
fn open_cache(a: &TuneArgs, cx: &Ctx, code_of: &HashMap<String, String>) -> Result<Cache, Failure> {
    let cache = Cache::open(&a.cache).map_err(|e| Failure {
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
    Ok(cache)
}

/// A search under way: the candidates, the views of each fidelity, what has been seen, and
/// the counts.
struct Search<'a> {
    cx: &'a Ctx<'a>,
    candidates: &'a [Candidate],
    runnables: &'a [Runnable],
    codes: &'a [String],
    cache: Cache,
    benches: HashMap<Fidelity, Bench>,
    seen: Observations,
    evals: HashMap<(usize, Fidelity), Evaluation>,
    measured: usize,
    cached: usize,
    bar: ProgressBar,
    tty: bool,
}

impl Search<'_> {
    /// Asks `strategy` for batches until it has no more (or only repeats); true where a
    /// Ctrl-C stopped it.
    fn run(&mut self, strategy: &mut dyn Strategy) -> Result<bool, Failure> {
        let mut idle_rounds = 0;
        // No occlusion costs no GPU time: every strategy gets it first, so every front starts
        // at zero time. Each external method named is measured at its defaults first too, so
        // it is on every front and in every report whatever the strategy and budget.
        let mut first: Vec<Ask> = self
            .candidates
            .iter()
            .enumerate()
            .filter(|(_, c)| {
                c.method == "none" || (c.method == "external" && c.settings.is_empty())
            })
            .map(|(index, _)| Ask {
                index,
                fidelity: Fidelity::Full,
            })
            .collect();
        loop {
            let mut asks: Vec<Ask> = if first.is_empty() {
                strategy.ask(self.candidates, &self.seen)
            } else {
                std::mem::take(&mut first)
            };
            if asks.is_empty() {
                return Ok(false);
            }
            asks.retain(|x| !self.seen.contains_key(&(x.index, x.fidelity)));
            if asks.is_empty() {
                idle_rounds += 1;
                if idle_rounds > 3 {
                    return Ok(false);
                }
                continue;
            }
            if self.batch(asks)? {
                return Ok(true);
            }
        }
    }

    /// One batch of asks, grouped by variant; true where a Ctrl-C stopped it.
    fn batch(&mut self, mut asks: Vec<Ask>) -> Result<bool, Failure> {
        let candidates = self.candidates;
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
            if let std::collections::hash_map::Entry::Vacant(slot) =
                self.benches.entry(ask.fidelity)
            {
                self.bar
                    .suspend(|| eprintln!("preparing the {:?} views", ask.fidelity));
                slot.insert(self.cx.bench(ask.fidelity)?);
            }
        }
        self.bar.inc_length(
            asks.iter()
                .map(|a| self.benches[&a.fidelity].cases.len() as u64)
                .sum(),
        );
        for ask in asks {
            if self.evaluate(ask)? {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// One candidate on every view of its fidelity, from the cache where it is there; true
    /// where a Ctrl-C stopped it (its views so far are in the cache, it is not joined).
    fn evaluate(&mut self, ask: Ask) -> Result<bool, Failure> {
        let cx = self.cx;
        let b = self.benches.get_mut(&ask.fidelity).expect("inserted");
        let c = &self.candidates[ask.index];
        let mut records: Vec<Record> = Vec::new();
        for ci in 0..b.cases.len() {
            let key = cx.key(&self.codes[ask.index], c, &b.cases[ci], b);
            if let Some(r) = self.cache.get(&key) {
                self.cached += 1;
                records.push(r.clone());
                self.bar.inc(1);
                continue;
            }
            if INTERRUPTED.load(Ordering::SeqCst) {
                return Ok(true);
            }
            self.bar.set_message(short(&c.id()));
            let outcome = measure(cx, b, c, &self.runnables[ask.index], ci)?;
            let r = self.cache.put(key, outcome).map_err(|e| Failure {
                code: 1,
                message: e.to_string(),
            })?;
            self.measured += 1;
            // Without a terminal the bar is hidden: a line every 100 measurements instead.
            if !self.tty && self.measured.is_multiple_of(100) {
                eprintln!(
                    "{} measured now and {} from the cache, of {} planned so far; {:.0?} elapsed, about {:.0?} left",
                    self.measured,
                    self.cached,
                    self.bar.length().unwrap_or(0),
                    self.bar.elapsed(),
                    self.bar.eta()
                );
            }
            records.push(r.clone());
            self.bar.inc(1);
        }
        let refs: Vec<&Record> = records.iter().collect();
        let e = Evaluation::join(ask.index, c, ask.fidelity, &refs);
        self.seen.insert(
            (ask.index, ask.fidelity),
            e.valid().then_some(Point {
                time: e.paired_ratio,
                error: e.final_flip,
            }),
        );
        self.evals.insert((ask.index, ask.fidelity), e);
        Ok(false)
    }

    /// The median baseline time over every timed view of every full-fidelity evaluation.
    fn baseline_ms(&self) -> f64 {
        let Some(b) = self.benches.get(&Fidelity::Full) else {
            return 0.0;
        };
        let v: Vec<f64> = self
            .evals
            .values()
            .filter(|e| e.fidelity == Fidelity::Full)
            .flat_map(|e| {
                b.cases
                    .iter()
                    .filter(|c| c.timed)
                    .map(move |case| (e.index, case))
            })
            .filter_map(|(idx, case)| {
                self.cache
                    .get(
                        &self
                            .cx
                            .key(&self.codes[idx], &self.candidates[idx], case, b),
                    )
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
    }
}

/// The first 70 characters of an id, for the progress line.
fn short(id: &str) -> String {
    if id.len() > 70 {
        format!("{}...", &id[..67])
    } else {
        id.to_string()
    }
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
            values.extend(
                ssdo_tune::space::spread(s.range[0], s.range[1], false, levels)
                    .into_iter()
                    .map(|v| if s.integer { v.round() } else { v }),
            );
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
