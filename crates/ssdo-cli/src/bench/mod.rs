//! `ssdo bench`: the methods on one G-buffer (`methods`), the planned against the full
//! variants (`plan`, `ssdo bench --plan auto`), or a sweep of the SAT space (`sat`). This
//! module holds their arguments.

pub mod methods;
pub mod plan;
pub mod sat;

use crate::judge::TruthArgs;
use crate::lineup::MethodArgs;
use crate::parse::parse_size;
use crate::scene_args::SceneArgs;
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// Arguments of `ssdo bench`: the methods by default, or a family's sweep.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub family: Option<Family>,
    #[command(flatten)]
    pub methods: MethodBench,
}

// Parsed once per process, so the size of the largest arguments does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
pub enum Family {
    /// none, SSDO-A, B and C on one G-buffer (the default).
    Methods(MethodBench),
    /// Sweep summed-area-table variants.
    Sat(SatBench),
}

/// Arguments of `ssdo bench sat`.
#[derive(Args)]
pub struct SatBench {
    /// Sizes, comma-separated WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720,1920x1080,4096x2160", value_delimiter = ',', value_parser = parse_size)]
    pub sizes: Vec<(u32, u32)>,
    /// Size of the stage-1 probe over every shape.
    #[arg(long, default_value = "640x360", value_parser = parse_size)]
    pub probe: (u32, u32),
    /// Shapes of each storage kind carried into stage 2.
    #[arg(long, default_value_t = 4)]
    pub keep: usize,
    /// Timed runs in stage 2 (stage 1 runs each shape once).
    #[arg(long, default_value_t = 7)]
    pub repeats: usize,
    /// Only shapes whose name contains this (e.g. `serial`, `-tex`).
    #[arg(long)]
    pub filter: Option<String>,
    /// Adapter name (substring).
    #[arg(long)]
    pub adapter: Option<String>,
    /// Also write every measurement as JSON here.
    #[arg(long)]
    pub json: Option<std::path::PathBuf>,
}

/// Arguments of `ssdo bench` for the methods.
#[derive(Args, Clone)]
pub struct MethodBench {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub methods: MethodArgs,
    /// Frame size.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Untimed runs first.
    #[arg(long, default_value_t = 3)]
    pub warmup: usize,
    /// Timed runs. 21: on a shared 2-core machine that switches between a fast and a slow
    /// mode, C/A then stayed within 0.112-0.116 over four runs; with 11 it ranged 0.10-0.16.
    #[arg(long, default_value_t = 21)]
    pub repeats: usize,
    /// Skip the f64 references (no error column).
    #[arg(long)]
    pub no_error: bool,
    /// Adapter name (substring).
    #[arg(long)]
    pub adapter: Option<String>,
    /// Also write the results as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// `auto`: run each method's planned variant beside its full one (`ssdo plan` says
    /// what is skipped and why), timed interleaved, both judged against the ray-traced truth;
    /// `--scene all` runs every built-in scene's every view, a built-in scene without
    /// `--view` all its views. Exits 1 when a plan raises the FLIP by more than 2%.
    #[arg(long, value_parser = ["auto"])]
    pub plan: Option<String>,
    /// The plan's quality target (exact or balanced).
    #[arg(long, default_value = "balanced", value_parser = ssdo_core::plan::Quality::parse)]
    pub plan_quality: ssdo_core::plan::Quality,
    #[command(flatten)]
    pub truth: TruthArgs,
    /// Where `--plan auto` caches the ray-traced truths (under `cache/truth`).
    #[arg(long, default_value = "ssdo-out")]
    pub out: PathBuf,
}
