//! `ssdo tune`: run time against error over the variant space and the numeric settings.
//! A strategy asks for candidates; each is measured on every view of the scenes (final-colour
//! FLIP against the ray-traced truth, time paired run by run against a fixed baseline, and
//! a check against its own f64 reference), one cache line per view; then the front, the
//! picks per budget, the JSON, the report, the T4 export and the tuned profile.
//!
//! `sweep` runs the search loop, `measure` measures one candidate on one view, `summary`
//! prints the front and writes the JSON, the T4 export and the profile, `report` writes the
//! Markdown report, its plots and the profile's entries; `merge` joins caches. This module
//! holds their arguments and what they hand each other.

pub mod measure;
pub mod merge;
pub mod report;
pub mod summary;
pub mod sweep;

use crate::judge::TruthArgs;
use crate::parse::parse_size;
use clap::{Args, Subcommand};
use ssdo_scenes::{CATALOG, Split};
use ssdo_tune::evaluation::Evaluation;
use std::path::PathBuf;

/// Exit code of an interrupted sweep (128 + SIGINT, as shells report it).
pub const INTERRUPTED_CODE: u8 = 130;

/// The variant every candidate is timed against, run by run (with A's fitted settings):
/// SSDO-A's Medium preset from 2026-12-23 until A lost it on 2026-12-24. Fixed rather than
/// A's default, because a cache line keeps a paired ratio and its key does not name the
/// baseline: a baseline that followed the presets would mix ratios to two variants in one front.
pub const BASELINE: &str = "ssdo-a-s4-rot4x4-b0-m4";

/// [`BASELINE`] as a variant.
pub fn baseline() -> ssdo_core::Variant {
    ssdo_core::Variant::parse(BASELINE).expect("the tune baseline's name parses (tested)")
}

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

/// Pictures per scene: `(title, [(label, width, height, linear rgba)])`.
pub type Shots = Vec<(String, Vec<(String, u32, u32, Vec<[f32; 4]>)>)>;

/// The scenes a `--scene` list names.
pub fn scene_names(specs: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    for s in specs {
        let split = match s.as_str() {
            "train" => Some(Split::Train),
            "held-out" | "heldout" => Some(Split::HeldOut),
            _ => None,
        };
        match split {
            Some(sp) => out.extend(
                CATALOG
                    .iter()
                    .filter(|e| e.split == sp)
                    .map(|e| e.name.to_string()),
            ),
            None => out.push(s.clone()),
        }
    }
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_baseline_is_an_ssdo_a_variant_that_fits_webgpu_and_ships_prebuilt() {
        let v = baseline();
        assert_eq!(v.name(), BASELINE);
        assert_eq!(v.ssdo_method(), Some(ssdo_core::Method::A));
        let webgpu = ssdo_core::DeviceLimits::preset("webgpu").expect("the preset");
        assert_eq!(v.check(&webgpu), Ok(()));
        assert!(
            ssdo_codegen::prebuilt::stems().any(|s| s.starts_with(&format!("{BASELINE}."))),
            "{BASELINE} is not in shaders/: keep its case in tests/cases/ssdo_a.toml"
        );
    }
}
