//! Judging method outputs against the ray-traced truth of the same view: the truth (from the
//! disk cache, noise-controlled, with a progress bar) and every figure `compare` and `fit`
//! report.

use crate::failure::Failure;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use ssdo_core::MethodOutput;
use ssdo_core::gbuffer::{GBufferData, is_sky};
use ssdo_core::truth::{Truth, TruthError};
use ssdo_scenes::{CacheOutcome, GroundTruthParams, Scene, TruthCache};
use ssdo_tune::metrics::{FinalError, ImagePair};
use std::path::Path;

/// How much ray tracing a truth gets.
#[derive(Debug, Clone, Copy)]
pub struct TruthBudget {
    /// Rays per pixel of the first batch.
    pub samples: u32,
    /// Stop adding rays once the visibility noise (RMS standard error) is at most this.
    pub target_noise: f32,
    /// Never more rays per pixel than this.
    pub max_samples: u32,
}

/// The truth of one view, in the shapes the metrics take.
pub struct TruthFrame {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Cosine-weighted visibility within the radius.
    pub visibility: Vec<f32>,
    /// The bounce.
    pub indirect: Vec<[f32; 3]>,
    /// The final colour of the light model (sky colour for sky pixels).
    pub color: Vec<[f32; 3]>,
    /// Pixels both the tracer and the rasteriser see as geometry.
    pub compared: Vec<bool>,
    /// Rays per pixel.
    pub samples: u32,
    /// Visibility noise (RMS standard error over the hit pixels).
    pub noise: f32,
    /// Whether the noise reached the target.
    pub reached: bool,
}

/// The truth of `scene`'s camera at `w` x `h` with radius `radius`, from `cache` where it is
/// there; `gbuffer` decides which pixels are compared.
pub fn truth_frame(
    cache: &TruthCache,
    scene: &Scene,
    (w, h): (u32, u32),
    radius: f32,
    budget: TruthBudget,
    gbuffer: &GBufferData,
) -> Result<TruthFrame, Failure> {
    let bar = ProgressBar::new(h as u64).with_style(
        ProgressStyle::with_template(
            "{msg} [{bar:30}] {pos}/{len} rows ({elapsed}, about {eta} left in this batch)",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    bar.set_message(format!("ray-tracing {} ({w}x{h})", scene.name));
    let params = GroundTruthParams {
        samples: budget.samples,
        radius,
        ..Default::default()
    };
    let progress = |p: ssdo_scenes::Progress| {
        bar.set_message(format!(
            "ray-tracing {} ({w}x{h}), to {} rays",
            scene.name, p.samples
        ));
        bar.set_length(p.total_rows as u64);
        bar.set_position(p.done_rows as u64);
    };
    let (truth, outcome) = cache
        .get_or_render(
            scene,
            &scene.camera,
            w,
            h,
            &params,
            budget.target_noise,
            budget.max_samples,
            &progress,
        )
        .map_err(|e| Failure {
            code: 1,
            message: e.to_string(),
        })?;
    bar.finish_and_clear();
    if let CacheOutcome::Rebuilt { reason } = &outcome {
        eprintln!("warning: the cached truth was unusable ({reason}); rebuilt it");
    }
    let gt = &truth.truth;
    let nd = &gbuffer.levels[0].nd;
    let compared = (0..gt.depth.len())
        .map(|i| gt.is_hit(i) && !is_sky(nd[i][3]))
        .collect();
    Ok(TruthFrame {
        width: w,
        height: h,
        visibility: gt.visibility.clone(),
        indirect: gt.indirect.iter().map(|v| v.to_array()).collect(),
        color: gt.color.iter().map(|v| v.to_array()).collect(),
        compared,
        samples: truth.samples,
        noise: truth.noise,
        reached: truth.reached,
    })
}

/// The truth cache under an output folder.
pub fn truth_cache(out: &Path) -> TruthCache {
    TruthCache::new(out.join("cache").join("truth"))
}

/// One output's figures against the truth.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Judgement {
    /// Final colour: linear RMSE, FLIP, SSIM.
    #[serde(flatten)]
    pub final_error: FinalError,
    /// Visibility and indirect figures.
    #[serde(flatten)]
    pub truth_error: TruthError,
}

/// Judges `out` against `truth`; the FLIP map comes too.
pub fn judge(out: &MethodOutput, truth: &TruthFrame) -> Result<(Judgement, Vec<f32>), Failure> {
    let t = Truth {
        visibility: &truth.visibility,
        indirect: &truth.indirect,
        compared: &truth.compared,
        samples: truth.samples,
    };
    let truth_error = TruthError::between(out, &t);
    let test: Vec<[f32; 3]> = out.color.iter().map(|c| [c[0], c[1], c[2]]).collect();
    let cmp = ImagePair {
        width: truth.width,
        height: truth.height,
        truth: &truth.color,
        test: &test,
        mask: &truth.compared,
    }
    .compare()
    .map_err(Failure::input)?;
    Ok((
        Judgement {
            final_error: cmp.error,
            truth_error,
        },
        cmp.flip_map,
    ))
}

/// How the ground truth is traced: shared by `ssdo compare`, `ssdo fit`, `ssdo tune` and `ssdo bench --plan auto`.
#[derive(Args, Clone)]
pub struct TruthArgs {
    /// Hemisphere rays per pixel of the truth's first batch.
    #[arg(long, default_value_t = 256)]
    pub samples: u32,
    /// Rays are added (doubling) until the truth's visibility noise, an RMS of per-pixel
    /// standard errors, is at most this.
    #[arg(long, default_value_t = ssdo_scenes::DEFAULT_TARGET_NOISE)]
    pub noise: f32,
    /// Never more rays per pixel than this (the report says when the noise target was missed).
    #[arg(long, default_value_t = 2048)]
    pub max_samples: u32,
}

impl TruthArgs {
    /// The budget, checked.
    pub fn budget(&self) -> Result<TruthBudget, Failure> {
        if self.samples == 0 {
            return Err(Failure::input(
                "--samples 0: the ground truth needs at least 1 ray per pixel",
            ));
        }
        if !(self.noise.is_finite() && self.noise >= 0.0) {
            return Err(Failure::input(format!(
                "--noise {}: must be a finite number >= 0",
                self.noise
            )));
        }
        Ok(TruthBudget {
            samples: self.samples,
            target_noise: self.noise,
            max_samples: self.max_samples.max(self.samples),
        })
    }
}
