//! `ssdo stress`: where each SAT precision mode stops being right (`sat`), and what the
//! methods make of hostile G-buffers (`methods`); `suite` runs both, `print` and `plot` show
//! the report. This module holds the arguments and the report.

pub mod methods;
pub mod plot;
pub mod print;
pub mod sat;
pub mod suite;

use clap::Args;
use serde::Serialize;
use ssdo_core::Bounds;
use ssdo_core::stress::BoxPlace;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Box-average error of depth (normalised to [0, 1]) above which a mode counts as failing.
pub const DEPTH_TOLERANCE: f64 = 1e-4;

/// Arguments of `ssdo stress`.
#[derive(Args)]
pub struct StressArgs {
    /// The subset CI runs (small sizes, within a minute on lavapipe).
    #[arg(long)]
    pub quick: bool,
    /// Write the report as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write a plot (SVG) of depth box-average error against resolution per mode here.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Largest side to run (default: the device's maximum texture size).
    #[arg(long)]
    pub max_size: Option<u32>,
    /// Run these sizes instead of the grid (repeatable), WIDTHxHEIGHT.
    #[arg(long = "size", value_parser = crate::parse::parse_size)]
    pub sizes: Vec<(u32, u32)>,
    /// Adapter name (substring, case-insensitive); default: the first adapter.
    #[arg(long)]
    pub adapter: Option<String>,
    /// Seed of the random boxes and hostile G-buffers.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Skip the methods' half (hostile G-buffers through A, B and C).
    #[arg(long)]
    pub no_methods: bool,
    /// Skip the SAT half.
    #[arg(long, conflicts_with = "no_methods")]
    pub no_sat: bool,
    /// Run the methods' half at these sizes instead of its defaults (repeatable), WIDTHxHEIGHT.
    #[arg(long = "method-size", value_parser = crate::parse::parse_size)]
    pub method_sizes: Vec<(u32, u32)>,
    /// Run only the SAT inputs whose name contains this (e.g. `depth-ndc`, `hdr`); a string
    /// that matches none is refused with the list of names.
    #[arg(long)]
    pub only: Option<String>,
}

/// One box of one input through one mode and scan.
#[derive(Debug, Clone, Serialize)]
pub struct BoxOutcome {
    /// Absolute error of the box average against f64.
    pub abs_error: f64,
    /// The same relative to the true average (where it is not zero).
    pub rel_error: f64,
    /// The a priori bound of f32 modes (`None` for u32).
    pub bound: Option<f64>,
    /// u32 mode, box within its exact range: the wrapping sum equals the quantised sum.
    pub exact: Option<bool>,
    /// A table corner or the average was NaN or infinite.
    pub non_finite: bool,
}

/// One input at one size through one mode and scan: the worst box.
#[derive(Debug, Clone, Serialize)]
pub struct InputRow {
    /// `WIDTHxHEIGHT`.
    pub resolution: String,
    /// The SAT variant.
    pub variant: String,
    /// Precision mode name.
    pub mode: String,
    /// The input.
    pub input: String,
    /// Largest absolute box-average error (u32: boxes within its exact range only).
    pub max_abs_error: f64,
    /// Largest relative error.
    pub max_rel_error: f64,
    /// Where the worst box lies, and its area.
    pub worst_place: BoxPlace,
    /// Area of the worst box.
    pub worst_area: u64,
    /// Largest error over the a priori bound (f32 modes; at most 1 when the bound holds).
    pub max_error_over_bound: Option<f64>,
    /// u32 mode: every box within range summed exactly.
    pub exact: Option<bool>,
    /// Boxes measured (u32: within range).
    pub boxes: usize,
    /// Non-finite corners or averages.
    pub non_finite: usize,
}

/// Per precision mode: the answer the suite is for.
#[derive(Debug, Clone, Serialize)]
pub struct ModeSummary {
    /// The first resolution (by texel count) where the depth box-average error exceeds
    /// [`DEPTH_TOLERANCE`]; `None` (null): never, up to the largest size run.
    pub first_failing_resolution: Option<String>,
    /// Largest depth box-average error per resolution (over every depth input and scan).
    pub max_abs_error: BTreeMap<String, f64>,
    /// The largest error over the a priori bound anywhere (f32 modes).
    pub max_error_over_bound: Option<f64>,
    /// u32: box sums exact (after quantisation) on every box within range, every input.
    pub exact_box_sums: Option<bool>,
    /// u32: the largest box it sums exactly, in texels.
    pub box_limit_texels: Option<u64>,
    /// The input's quantisation step (u32, in the input's units).
    pub quantisation_step: Option<f64>,
}

/// What one u32 quantisation step means in the scene, per depth input.
#[derive(Debug, Clone, Serialize)]
pub struct DepthStep {
    /// The input.
    pub input: String,
    /// One step, in view-space units, at the near plane.
    pub world_step_near: f64,
    /// One step at the far plane.
    pub world_step_far: f64,
}

/// The JSON document of `ssdo stress --json`.
#[derive(Debug, Serialize)]
pub struct StressReport {
    /// Adapter.
    pub adapter: String,
    /// `--quick` was given.
    pub quick: bool,
    /// Depth tolerance behind `first_failing_resolution`.
    pub depth_tolerance: f64,
    /// Resolutions run, by texel count.
    pub resolutions: Vec<String>,
    /// Per precision mode.
    pub modes: BTreeMap<String, ModeSummary>,
    /// Every input, size, mode and scan.
    pub inputs: Vec<InputRow>,
    /// u32 quantisation in scene units.
    pub depth_steps: Vec<DepthStep>,
    /// Hostile G-buffers through every method.
    pub methods: Vec<MethodRow>,
    /// What one u32 step of SSDO-B's table values is on every built-in view.
    pub b_u32_steps: Vec<BU32Row>,
    /// Non-finite values over the whole grid (SAT corners and averages, method outputs).
    pub non_finite_outputs: usize,
}

/// One method variant on one hostile input.
#[derive(Debug, Clone, Serialize)]
pub struct MethodRow {
    /// Variant name.
    pub variant: String,
    /// The input (`hostile`, `far-depth`, `hdr-colour`).
    pub input: String,
    /// `WIDTHxHEIGHT`.
    pub resolution: String,
    /// RMS over every channel of both outputs.
    pub rms: f64,
    /// Largest difference.
    pub max_abs: f64,
    /// Share of outlier pixels.
    pub outlier_fraction: f64,
    /// Pixels with a NaN or infinite channel on the GPU or in the reference.
    pub non_finite: usize,
    /// The bounds it was held to.
    pub tolerance: Bounds,
    /// No non-finite pixel, and, where judged, within every bound.
    pub within_tolerance: bool,
    /// Why the bounds were not applied, where they were not.
    pub not_judged: Option<&'static str>,
}

/// What one step of SSDO-B's u32 tables is for its table values (view-space positions) on
/// each built-in view, in radii.
#[derive(Debug, Clone, Serialize)]
pub struct BU32Row {
    /// `scene/view`.
    pub view: String,
    /// Far plane.
    pub far: f32,
    /// The scene's radius.
    pub radius: f32,
    /// One step of x (range: the far plane's width at 16:9) over the radius.
    pub x_step_over_radius: f64,
    /// One step of depth (range: 0 to the far plane) over the radius.
    pub z_step_over_radius: f64,
}
