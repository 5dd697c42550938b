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
    /// The final colour of the light model on the G-buffer's stored direct colour: at each
    /// compared pixel the rasteriser's `color` (as the methods read it, rounded to
    /// `rgba16float` by the driver) plus the truth's own change to it, `final - direct_G` (the
    /// sky's occlusion and the bounce), so that no method is charged for how its input was
    /// stored (sky colour for sky pixels).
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
    let compared: Vec<bool> = (0..gt.depth.len())
        .map(|i| gt.is_hit(i) && !is_sky(nd[i][3]))
        .collect();
    let color = on_stored_color(gt, &gbuffer.levels[0].color, &compared);
    Ok(TruthFrame {
        width: w,
        height: h,
        visibility: gt.visibility.clone(),
        indirect: gt.indirect.iter().map(|v| v.to_array()).collect(),
        color,
        compared,
        samples: truth.samples,
        noise: truth.noise,
        reached: truth.reached,
    })
}

/// The truth's final colour moved onto the G-buffer's stored direct colour: `stored +
/// (final - direct_G)` at each compared pixel, the truth's own colour elsewhere. The G-buffer
/// holds the direct colour in `rgba16float`, and a driver may round it toward zero (lavapipe
/// does: 0.04-0.08% low in one channel or another); the final colours are compared in sRGB8,
/// where a bias that small moves a whole flat floor by one code, 0.047 of FLIP a pixel, for
/// `none` and every method alike (2026-12-24: 97% of the unoccluded pixels of `ground main`).
/// The truth is the default light model ([`truth_frame`]: the sun unshadowed, as the
/// rasteriser has it), so its `direct_G` is what the rasteriser wrote before the rounding.
pub fn on_stored_color(
    gt: &ssdo_scenes::GroundTruth,
    stored: &[[f32; 4]],
    compared: &[bool],
) -> Vec<[f32; 3]> {
    (0..gt.color.len())
        .map(|i| {
            if compared[i] {
                let change = gt.color[i] - gt.direct_gbuffer[i];
                let s = stored[i];
                [s[0] + change.x, s[1] + change.y, s[2] + change.z]
            } else {
                gt.color[i].to_array()
            }
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use ssdo_tune::metrics::srgb8;

    /// A flat floor lit as `ground`'s (albedo 0.55, 0.55, 0.5): the truth's direct colour, and
    /// the G-buffer's as a driver that rounds `rgba16float` toward zero stores it.
    fn floor(n: usize) -> (ssdo_scenes::GroundTruth, Vec<[f32; 4]>) {
        let c = Vec3::new(0.511_86, 0.542_95, 0.530_1);
        // Each channel rounded down to a multiple of 2^-11, rgba16float's step in [0.5, 1).
        let stored = vec![[1048.0 / 2048.0, 1111.0 / 2048.0, 1085.0 / 2048.0, 1.0]; n];
        let gt = ssdo_scenes::GroundTruth {
            width: n as u32,
            height: 1,
            depth: vec![1.0; n],
            normal: vec![Vec3::Y; n],
            albedo: vec![Vec3::new(0.55, 0.55, 0.5); n],
            visibility: vec![1.0; n],
            direct: vec![c; n],
            indirect: vec![Vec3::ZERO; n],
            color: vec![c; n],
            direct_gbuffer: vec![c; n],
        };
        (gt, stored)
    }

    #[test]
    fn the_truth_stands_on_the_stored_colour_and_keeps_its_own_change() {
        let (mut gt, stored) = floor(4);
        // The stored colour is one sRGB8 code below the truth's in green: FLIP would see it.
        assert_ne!(srgb8(stored[0][1]), srgb8(gt.color[0].y));
        // Pixel 1 is occluded: its sky light drops and a bounce comes in.
        let change = Vec3::new(-0.1, -0.08, -0.05);
        gt.color[1] += change;
        // Pixel 3 is not compared (the rasteriser saw sky there): the truth's own colour.
        let compared = [true, true, true, false];
        let c = on_stored_color(&gt, &stored, &compared);
        // An unoccluded pixel is the stored colour exactly: `none` is not charged for it.
        assert_eq!(c[0], [stored[0][0], stored[0][1], stored[0][2]]);
        for k in 0..3 {
            assert!((c[1][k] - (stored[1][k] + change[k])).abs() < 1e-6, "{c:?}");
        }
        assert_eq!(c[3], gt.color[3].to_array());
    }
}
