//! The GPU test harness, in the spirit of wgpu's: every GPU test of the workspace is one entry
//! in one binary (`tests/gpu/main.rs`, `harness = false`, run by `libtest-mimic`), declared with
//! what it needs of an adapter and where it is known to fail, and run once on every adapter
//! this machine has, named with it (`cases::sat_cases_match_the_f64_reference [llvmpipe]`).
//!
//! - **Needs** ([`GpuTest::features`], [`GpuTest::limits`], [`GpuTest::min_adapter`]): an
//!   adapter that lacks one is skipped for that test, with the reason; under
//!   `SSDO_REQUIRE_ADAPTER=1` a test that no adapter here can run fails instead, and so does
//!   every test when there is no adapter at all (`cargo xtask test` and CI set it).
//! - **Known failures** ([`GpuTest::known_failure`]: backend, driver, reason): on a matching
//!   adapter the test still runs; its failure is reported as ignored with the reason, and a
//!   pass fails the test (the entry is stale and must go).
//! - Each test opens a fresh device on its adapter ([`GpuContext::nth`]), and gets the seed
//!   its name hashes to (`ssdo_tests::test_seed`, as under libtest).
//! - With `SSDO_TEST_TIMES=FILE`, each test's wall time is appended to FILE
//!   (`seconds<TAB>name`): `cargo xtask test` prints the ten slowest from it.
//! - [`in_child`] runs a part of a test in a child process of this binary (on the same
//!   adapter), for tests whose driver memory only a process exit gives back (`limits.rs`).

use libtest_mimic::{Arguments, Completion, Failed, Trial};
use ssdo_core::DeviceLimits;
use ssdo_tests::REQUIRE;
use ssdo_wgpu::GpuContext;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// A test's body: it gets a fresh device on the adapter it runs on.
pub type Body = Arc<dyn Fn(&GpuContext) + Send + Sync>;

/// One GPU test: its name, its body, what it needs and where it is known to fail.
pub struct GpuTest {
    name: String,
    body: Body,
    features: wgpu::Features,
    limits: Option<wgpu::Limits>,
    min_adapter: Option<&'static str>,
    known: Vec<KnownFailure>,
}

/// `gpu_test!(f)`: the test named `f` whose body is the function `f(&GpuContext)`.
#[macro_export]
macro_rules! gpu_test {
    ($f:ident) => {
        $crate::harness::GpuTest::new(stringify!($f), $f)
    };
}

/// Where a test is known to fail: every given field must match the adapter.
#[derive(Clone, Debug)]
pub struct KnownFailure {
    /// The backend (`None`: any).
    pub backend: Option<wgpu::Backend>,
    /// A case-insensitive part of the adapter's name, driver or driver info (`None`: any).
    pub driver: Option<&'static str>,
    /// Why it fails there (printed with the outcome).
    pub reason: &'static str,
}

impl KnownFailure {
    fn matches(&self, info: &wgpu::AdapterInfo) -> bool {
        let backend = self.backend.is_none_or(|b| b == info.backend);
        let driver = self.driver.is_none_or(|d| {
            let d = d.to_lowercase();
            [&info.name, &info.driver, &info.driver_info]
                .iter()
                .any(|s| s.to_lowercase().contains(&d))
        });
        backend && driver
    }
}

impl GpuTest {
    /// A test that needs any adapter.
    pub fn new(
        name: impl Into<String>,
        body: impl Fn(&GpuContext) + Send + Sync + 'static,
    ) -> Self {
        GpuTest {
            name: name.into(),
            body: Arc::new(body),
            features: wgpu::Features::empty(),
            limits: None,
            min_adapter: None,
            known: Vec::new(),
        }
    }

    /// Needs these device features (of those `GpuContext` asks for: `SUBGROUP`,
    /// `TIMESTAMP_QUERY`, `PASSTHROUGH_SHADERS`).
    pub fn features(mut self, features: wgpu::Features) -> Self {
        self.features |= features;
        self
    }

    /// Needs at least these device limits (e.g. `wgpu::Limits { max_texture_dimension_2d:
    /// 4096, ..wgpu::Limits::downlevel_webgl2_defaults() }`).
    pub fn limits(mut self, limits: wgpu::Limits) -> Self {
        self.limits = Some(limits);
        self
    }

    /// Needs an adapter that hosts this `ssdo_core::limits` preset (`webgpu`, `lavapipe`,
    /// `desktop`): every limit at least the preset's, its subgroups and timestamps if it has
    /// them.
    #[allow(dead_code)] // no test declares one yet
    pub fn min_adapter(mut self, preset: &'static str) -> Self {
        DeviceLimits::preset(preset).unwrap_or_else(|e| panic!("{}: {e}", self.name));
        self.min_adapter = Some(preset);
        self
    }

    /// Known to fail on adapters that match `failure`.
    #[allow(dead_code)] // no test declares one yet
    pub fn known_failure(mut self, failure: KnownFailure) -> Self {
        self.known.push(failure);
        self
    }

    /// What `adapter` lacks of this test's needs; `None` when it has them all.
    fn unmet(&self, a: &Adapter) -> Option<String> {
        let mut lacks = Vec::new();
        let missing = self.features - a.features;
        if !missing.is_empty() {
            lacks.push(format!("features {missing:?}"));
        }
        if let Some(want) = &self.limits {
            want.check_limits_with_fail_fn(&a.limits, false, |name, want, have| {
                lacks.push(format!("{name} {want} (has {have})"))
            });
        }
        if let Some(p) = self.min_adapter {
            let preset = DeviceLimits::preset(p).expect("checked in min_adapter");
            let short = shortfall(&a.ssdo, &preset);
            if !short.is_empty() {
                lacks.push(format!("the {p} preset: {}", short.join(", ")));
            }
        }
        (!lacks.is_empty()).then(|| format!("needs {}", lacks.join("; ")))
    }
}

/// The limits of `preset` that `have` falls short of.
fn shortfall(have: &DeviceLimits, preset: &DeviceLimits) -> Vec<String> {
    let mut out = Vec::new();
    let mut at_least = |name: &str, have: u64, want: u64| {
        if have < want {
            out.push(format!("{name} {want} (has {have})"));
        }
    };
    at_least(
        "max_invocations_per_workgroup",
        have.max_invocations_per_workgroup.into(),
        preset.max_invocations_per_workgroup.into(),
    );
    at_least(
        "max_workgroup_size_x",
        have.max_workgroup_size_x.into(),
        preset.max_workgroup_size_x.into(),
    );
    at_least(
        "max_workgroup_storage_bytes",
        have.max_workgroup_storage_bytes.into(),
        preset.max_workgroup_storage_bytes.into(),
    );
    at_least(
        "max_workgroups_per_dimension",
        have.max_workgroups_per_dimension.into(),
        preset.max_workgroups_per_dimension.into(),
    );
    at_least(
        "max_texture_dimension_2d",
        have.max_texture_dimension_2d.into(),
        preset.max_texture_dimension_2d.into(),
    );
    at_least(
        "max_storage_buffer_binding_size",
        have.max_storage_buffer_binding_size,
        preset.max_storage_buffer_binding_size,
    );
    at_least(
        "max_buffer_size",
        have.max_buffer_size,
        preset.max_buffer_size,
    );
    at_least(
        "max_storage_buffers_per_shader_stage",
        have.max_storage_buffers_per_shader_stage.into(),
        preset.max_storage_buffers_per_shader_stage.into(),
    );
    at_least("subgroups", have.subgroups.into(), preset.subgroups.into());
    at_least(
        "timestamps",
        have.timestamps.into(),
        preset.timestamps.into(),
    );
    out
}

/// An adapter as a test sees it: what its `GpuContext` device has.
struct Adapter {
    index: usize,
    label: String,
    info: wgpu::AdapterInfo,
    features: wgpu::Features,
    limits: wgpu::Limits,
    ssdo: DeviceLimits,
}

/// Every adapter here that opens, labelled by its name up to " (" (with the backend, then
/// its index, where two would read the same); or why there is none.
fn adapters() -> Result<Vec<Adapter>, String> {
    let names = ssdo_wgpu::context::adapter_names();
    let mut out = Vec::new();
    let mut errors = Vec::new();
    for (index, name) in names.iter().enumerate() {
        match GpuContext::nth(index, None) {
            Ok(ctx) => out.push(Adapter {
                index,
                label: ctx
                    .name()
                    .split(" (")
                    .next()
                    .unwrap_or("")
                    .trim()
                    .to_string(),
                info: ctx.info.clone(),
                features: ctx.device.features(),
                limits: ctx.device.limits(),
                ssdo: ctx.limits.clone(),
            }),
            Err(e) => errors.push(format!("{name}: {e}")),
        }
    }
    for e in &errors {
        eprintln!("gpu harness: an adapter does not open, no test runs on it: {e}");
    }
    let count = |a: &[Adapter], l: &str| a.iter().filter(|b| b.label == l).count();
    for k in 0..out.len() {
        if count(&out, &out[k].label) > 1 {
            out[k].label = format!("{}/{:?}", out[k].label, out[k].info.backend).to_lowercase();
        }
    }
    for k in 0..out.len() {
        if count(&out, &out[k].label) > 1 {
            out[k].label = format!("{}#{}", out[k].label, out[k].index);
        }
    }
    if out.is_empty() {
        let why = match GpuContext::new(None) {
            Err(e) => e.to_string(),
            Ok(_) => "no adapter opened".into(),
        };
        return Err(if errors.is_empty() {
            why
        } else {
            errors.join("; ")
        });
    }
    Ok(out)
}

thread_local! {
    static ADAPTER: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// The index ([`GpuContext::nth`]) of the adapter the calling test runs on.
pub fn current_adapter() -> usize {
    ADAPTER.with(|a| a.get())
}

/// The environment variable that makes this binary a child: `NAME ARG`, run by the entry
/// named NAME of the child table `main` passes to [`main`].
const CHILD: &str = "SSDO_GPU_CHILD";
const CHILD_ADAPTER: &str = "SSDO_GPU_CHILD_ADAPTER";

/// A part of a test that runs in a child process: `(name, body(adapter index, arg))`; it
/// prints its result on stdout and panics to fail.
pub type Child = (&'static str, fn(usize, &str));

/// Runs child `name` with `arg` in a child process of this binary on the calling test's
/// adapter; returns its stdout, or fails with its exit status and the end of its stderr.
pub fn in_child(name: &str, arg: &str) -> String {
    let exe = std::env::current_exe().expect("the test binary's path");
    let out = std::process::Command::new(exe)
        .env(CHILD, format!("{name} {arg}"))
        .env(CHILD_ADAPTER, current_adapter().to_string())
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap_or_else(|e| panic!("child {name} {arg}: {e}"));
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        let tail: Vec<&str> = stderr.lines().rev().take(60).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        panic!("child {name} {arg}: {}:\n{}", out.status, tail.join("\n"));
    }
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// This process's peak resident set, in MiB (`VmHWM`), where `/proc` has it.
pub fn peak_rss_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let kb: f64 = s
        .lines()
        .find(|l| l.starts_with("VmHWM:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()?;
    Some(kb / 1024.0)
}

/// The harness's entry: a child's part when [`CHILD`] is set, else every test on every
/// adapter, filtered and reported as libtest does (`--list`, `--exact`, `--skip`, ...).
pub fn main(modules: Vec<(&'static str, Vec<GpuTest>)>, children: &[Child]) {
    if let Ok(job) = std::env::var(CHILD) {
        let (name, arg) = job.split_once(' ').unwrap_or((&job, ""));
        let adapter = std::env::var(CHILD_ADAPTER)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(0);
        let (_, body) = children
            .iter()
            .find(|(n, _)| *n == name)
            .unwrap_or_else(|| panic!("{CHILD}={job}: no such child"));
        body(adapter, arg);
        return;
    }
    let args = Arguments::from_args();
    let required = std::env::var_os(REQUIRE).is_some();
    let adapters = adapters();
    let times: Arc<Mutex<Vec<(f64, String)>>> = Arc::default();
    let mut trials = Vec::new();
    for (module, tests) in modules {
        for t in tests {
            let name = format!("{module}::{}", t.name);
            trials.extend(trials_of(t, &name, &adapters, required, &times));
        }
    }
    let conclusion = libtest_mimic::run(&args, trials);
    if let Some(path) = std::env::var_os("SSDO_TEST_TIMES") {
        use std::io::Write as _;
        let lines: String = times
            .lock()
            .unwrap()
            .iter()
            .map(|(s, n)| format!("{s:.3}\t{n}\n"))
            .collect();
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path);
        if let Ok(mut f) = file {
            let _ = f.write_all(lines.as_bytes());
        }
    }
    if !args.list
        && let Some(mib) = peak_rss_mib()
    {
        eprintln!("gpu harness: peak RSS of this process {mib:.0} MiB");
    }
    conclusion.exit();
}

/// The trials of one test: one per adapter, or one that fails or is skipped without any.
fn trials_of(
    t: GpuTest,
    name: &str,
    adapters: &Result<Vec<Adapter>, String>,
    required: bool,
    times: &Arc<Mutex<Vec<(f64, String)>>>,
) -> Vec<Trial> {
    let adapters = match adapters {
        Ok(a) => a,
        Err(why) => {
            let why = why.clone();
            return vec![Trial::ignorable_test(
                format!("{name} [no adapter]"),
                move || {
                    if required {
                        Err(format!("{REQUIRE} is set but: {why}").into())
                    } else {
                        Ok(Completion::ignored_with(format!(
                            "no adapter (set {REQUIRE}=1 to fail instead): {why}"
                        )))
                    }
                },
            )];
        }
    };
    let runnable = adapters.iter().any(|a| t.unmet(a).is_none());
    let seed_name: Arc<str> = t.name.as_str().into();
    adapters
        .iter()
        .map(|a| {
            let full = format!("{name} [{}]", a.label);
            if let Some(why) = t.unmet(a) {
                return Trial::ignorable_test(full, move || {
                    if required && !runnable {
                        Err(format!("{REQUIRE} is set and no adapter here runs it: {why}").into())
                    } else {
                        Ok(Completion::ignored_with(why))
                    }
                });
            }
            let known = t.known.iter().find(|k| k.matches(&a.info)).cloned();
            let (body, index, times) = (t.body.clone(), a.index, times.clone());
            let (seed_name, label) = (seed_name.clone(), full.clone());
            Trial::ignorable_test(full, move || {
                let start = Instant::now();
                ssdo_tests::set_test_name(&seed_name);
                ADAPTER.with(|c| c.set(index));
                let ran = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    let ctx = GpuContext::nth(index, None).unwrap_or_else(|e| panic!("{e}"));
                    body(&ctx)
                }));
                times
                    .lock()
                    .unwrap()
                    .push((start.elapsed().as_secs_f64(), label));
                match (ran, known) {
                    (Ok(()), None) => Ok(Completion::Completed),
                    (Err(p), None) => Err(panic_text(&p).into()),
                    (Err(p), Some(k)) => Ok(Completion::ignored_with(format!(
                        "known failure: {} (it failed: {})",
                        k.reason,
                        panic_text(&p)
                    ))),
                    (Ok(()), Some(k)) => Err(Failed::from(format!(
                        "passed, but is declared a known failure here ({k:?}): remove the entry"
                    ))),
                }
            })
        })
        .collect()
}

fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "a panic".into())
}
