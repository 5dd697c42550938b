//! Final-colour error against the ground truth: linear RMSE, FLIP and SSIM, over the pixels
//! both images see as geometry.
//!
//! The perceptual metrics see the images as a viewer does, tone-mapped by [`srgb8`] (linear
//! radiance clamped to [0, 1], then the sRGB transfer function: the toolkit's one tone
//! mapping). Pixels outside the mask are copied from the truth into the test image before
//! FLIP and SSIM run, so they add no error, and both maps are averaged over the mask only: a
//! scene with much sky is not flattered by its empty pixels.

use serde::Serialize;

/// One linear value tone-mapped to an 8-bit sRGB code (non-finite values are 0).
pub fn srgb8(v: f32) -> u8 {
    let v = if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

/// Two linear-RGB images of one size and the pixels to compare.
#[derive(Debug, Clone, Copy)]
pub struct ImagePair<'a> {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The reference (the ray-traced final colour), row-major.
    pub truth: &'a [[f32; 3]],
    /// The image judged, row-major.
    pub test: &'a [[f32; 3]],
    /// Pixels compared.
    pub mask: &'a [bool],
}

/// Why two images cannot be compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricError {
    /// A buffer's length is not width x height.
    #[error("{what} holds {len} pixels; a {width}x{height} image needs {expected}")]
    Size {
        /// Which buffer.
        what: &'static str,
        /// Its length.
        len: usize,
        /// Image width.
        width: u32,
        /// Image height.
        height: u32,
        /// width x height.
        expected: usize,
    },
}

/// Final-colour error of one image against the truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FinalError {
    /// Pixels compared.
    pub pixels: usize,
    /// RMS over the compared pixels and the rgb channels of the linear difference.
    pub rmse: f64,
    /// Mean of FLIP's per-pixel error (0 identical .. 1) over the compared pixels.
    pub flip: f64,
    /// Mean of SSIM's per-pixel similarity (1 identical) on luma over the compared pixels.
    pub ssim: f64,
}

/// The FLIP error map (0..1 per pixel, row-major) beside the summary.
#[derive(Debug, Clone)]
pub struct FinalComparison {
    /// The summary.
    pub error: FinalError,
    /// FLIP's per-pixel error, zero outside the mask.
    pub flip_map: Vec<f32>,
}

impl<'a> ImagePair<'a> {
    fn check(&self) -> Result<usize, MetricError> {
        let expected = self.width as usize * self.height as usize;
        for (what, len) in [
            ("the truth", self.truth.len()),
            ("the test image", self.test.len()),
            ("the mask", self.mask.len()),
        ] {
            if len != expected {
                return Err(MetricError::Size {
                    what,
                    len,
                    width: self.width,
                    height: self.height,
                    expected,
                });
            }
        }
        Ok(expected)
    }

    /// Linear RMSE over the mask (0 for an empty mask).
    pub fn rmse(&self) -> Result<f64, MetricError> {
        let n = self.check()?;
        let (mut sum, mut count) = (0.0f64, 0usize);
        for i in (0..n).filter(|&i| self.mask[i]) {
            for k in 0..3 {
                let d = self.test[i][k] as f64 - self.truth[i][k] as f64;
                sum += if d.is_finite() { d * d } else { 1.0 };
            }
            count += 1;
        }
        Ok((sum / (3 * count.max(1)) as f64).sqrt())
    }

    /// The tone-mapped truth and test images, the test copied from the truth outside the mask.
    fn tone_mapped(&self) -> (Vec<u8>, Vec<u8>) {
        let truth: Vec<u8> = self.truth.iter().flat_map(|c| c.map(srgb8)).collect();
        let mut test = truth.clone();
        for (i, c) in self.test.iter().enumerate() {
            if self.mask[i] {
                test[3 * i..3 * i + 3].copy_from_slice(&c.map(srgb8));
            }
        }
        (truth, test)
    }

    /// RMSE, FLIP and SSIM, and FLIP's error map.
    pub fn compare(&self) -> Result<FinalComparison, MetricError> {
        let n = self.check()?;
        let rmse = self.rmse()?;
        let pixels = self.mask.iter().filter(|m| **m).count();
        if pixels == 0 || self.width == 0 || self.height == 0 {
            return Ok(FinalComparison {
                error: FinalError {
                    pixels,
                    rmse,
                    flip: 0.0,
                    ssim: 1.0,
                },
                flip_map: vec![0.0; n],
            });
        }
        let (truth, test) = self.tone_mapped();
        let (w, h) = (self.width, self.height);
        let map = nv_flip::flip(
            nv_flip::FlipImageRgb8::with_data(w, h, &truth),
            nv_flip::FlipImageRgb8::with_data(w, h, &test),
            nv_flip::DEFAULT_PIXELS_PER_DEGREE,
        )
        .to_vec();
        let flip_map: Vec<f32> = map
            .iter()
            .zip(self.mask)
            .map(|(e, m)| if *m { *e } else { 0.0 })
            .collect();
        let flip = flip_map.iter().map(|e| *e as f64).sum::<f64>() / pixels as f64;
        let ssim = ssim_over_mask(w, h, &truth, &test, self.mask);
        Ok(FinalComparison {
            error: FinalError {
                pixels,
                rmse,
                flip,
                ssim,
            },
            flip_map,
        })
    }
}

/// Luma (Rec. 601 weights) SSIM over the masked pixels: image-compare's windowed SSIM of the
/// whole image (whose unmasked pixels are identical, so they are similar by 1), with its
/// dissimilarity `1 - score` rescaled from the whole image to the masked share of it.
fn ssim_over_mask(w: u32, h: u32, truth: &[u8], test: &[u8], mask: &[bool]) -> f64 {
    let luma = |rgb: &[u8]| {
        image::GrayImage::from_fn(w, h, |x, y| {
            let i = 3 * (y * w + x) as usize;
            let l = 0.299 * rgb[i] as f32 + 0.587 * rgb[i + 1] as f32 + 0.114 * rgb[i + 2] as f32;
            image::Luma([l.round().clamp(0.0, 255.0) as u8])
        })
    };
    let Ok(s) = image_compare::gray_similarity_structure(
        &image_compare::Algorithm::MSSIMSimple,
        &luma(truth),
        &luma(test),
    ) else {
        return f64::NAN;
    };
    let share = mask.iter().filter(|m| **m).count() as f64 / mask.len().max(1) as f64;
    1.0 - (1.0 - s.score) / share.max(f64::MIN_POSITIVE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn noise_image(w: u32, h: u32, seed: u64) -> Vec<[f32; 3]> {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        (0..w * h)
            .map(|i| {
                // A smooth gradient with a little noise: a plausible rendered image.
                let x = (i % w) as f32 / w as f32;
                let y = (i / w) as f32 / h as f32;
                [0, 1, 2].map(|k| {
                    (0.2 + 0.5 * x * (k as f32 + 1.0) / 3.0
                        + 0.2 * y
                        + rng.random_range(-0.02..0.02))
                    .clamp(0.0, 1.0)
                })
            })
            .collect()
    }

    #[test]
    fn srgb8_matches_the_transfer_function_and_clamps() {
        assert_eq!(srgb8(0.0), 0);
        assert_eq!(srgb8(1.0), 255);
        assert_eq!(srgb8(7.0), 255);
        assert_eq!(srgb8(-1.0), 0);
        assert_eq!(srgb8(f32::NAN), 0);
        // 0.5 linear is 0.7354 in sRGB: code 188.
        assert_eq!(srgb8(0.5), 188);
    }

    #[test]
    fn identical_images_have_no_error_and_darker_ones_do() {
        let (w, h) = (48, 32);
        let truth = noise_image(w, h, 1);
        let mask = vec![true; (w * h) as usize];
        let same = ImagePair {
            width: w,
            height: h,
            truth: &truth,
            test: &truth,
            mask: &mask,
        }
        .compare()
        .unwrap();
        assert_eq!(same.error.rmse, 0.0);
        assert!(same.error.flip < 1e-6, "{:?}", same.error);
        assert!((same.error.ssim - 1.0).abs() < 1e-6, "{:?}", same.error);
        let darker: Vec<[f32; 3]> = truth.iter().map(|c| c.map(|v| v * 0.6)).collect();
        let dark = ImagePair {
            test: &darker,
            ..ImagePair {
                width: w,
                height: h,
                truth: &truth,
                test: &truth,
                mask: &mask,
            }
        }
        .compare()
        .unwrap();
        assert!(dark.error.rmse > 0.05, "{:?}", dark.error);
        assert!(dark.error.flip > 0.05, "{:?}", dark.error);
        assert!(dark.error.ssim < same.error.ssim);
        // Darker still is worse in every metric.
        let darkest: Vec<[f32; 3]> = truth.iter().map(|c| c.map(|v| v * 0.2)).collect();
        let worse = ImagePair {
            width: w,
            height: h,
            truth: &truth,
            test: &darkest,
            mask: &mask,
        }
        .compare()
        .unwrap();
        assert!(worse.error.rmse > dark.error.rmse && worse.error.flip > dark.error.flip);
    }

    #[test]
    fn pixels_outside_the_mask_add_no_error() {
        let (w, h) = (40, 24);
        let truth = noise_image(w, h, 2);
        let mut test = truth.clone();
        let mask: Vec<bool> = (0..w * h).map(|i| i % w < w / 2).collect();
        // Wild values on the right half, which is masked out.
        for (i, c) in test.iter_mut().enumerate() {
            if !mask[i] {
                *c = [f32::NAN, 9.0, -3.0];
            }
        }
        let e = ImagePair {
            width: w,
            height: h,
            truth: &truth,
            test: &test,
            mask: &mask,
        }
        .compare()
        .unwrap();
        assert_eq!(e.error.pixels, (w * h / 2) as usize);
        assert_eq!(e.error.rmse, 0.0);
        assert!(e.error.flip < 1e-6 && e.flip_map.iter().all(|v| *v < 1e-6));
    }

    #[test]
    fn mismatched_sizes_are_refused_with_the_numbers() {
        let truth = vec![[0.5f32; 3]; 12];
        let mask = vec![true; 11];
        let err = ImagePair {
            width: 4,
            height: 3,
            truth: &truth,
            test: &truth,
            mask: &mask,
        }
        .compare()
        .unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("11") && msg.contains("4x3") && msg.contains("12"),
            "{msg}"
        );
    }
}
