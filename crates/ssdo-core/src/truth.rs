//! A method's output against a ray-traced ground truth: how far its visibility and its
//! indirect bounce are from the physical quantities the method approximates.

use crate::output::MethodOutput;
use serde::Serialize;

/// The ground truth's per-pixel buffers that the methods approximate, row-major.
pub struct Truth<'a> {
    /// Cosine-weighted fraction of the hemisphere unoccluded within the radius.
    pub visibility: &'a [f32],
    /// One diffuse bounce of sunlight from occluders within the radius (rgb).
    pub indirect: &'a [[f32; 3]],
    /// Pixels to compare: geometry in both the ray tracer's and the rasteriser's image (a
    /// silhouette pixel one of them calls sky is left out).
    pub compared: &'a [bool],
    /// Hemisphere rays per pixel behind `visibility`.
    pub samples: u32,
}

/// How one output compares with the truth over the compared pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TruthError {
    /// Pixels compared.
    pub pixels: usize,
    /// RMS of visibility minus the truth's.
    pub visibility_rms: f64,
    /// Mean of visibility minus the truth's (negative: darker than the truth).
    pub visibility_bias: f64,
    /// Pearson correlation of visibility with the truth's: whether the darkening lands where
    /// the occlusion is, whatever its scale. `None` where either side is constant.
    pub visibility_correlation: Option<f64>,
    /// RMS over the rgb channels of the indirect bounce minus the truth's.
    pub indirect_rms: f64,
}

impl TruthError {
    /// Compares `out` (visibility in the colour's alpha) with `truth`.
    pub fn between(out: &MethodOutput, truth: &Truth) -> Self {
        let n = out.color.len();
        assert!(
            truth.visibility.len() == n && truth.indirect.len() == n && truth.compared.len() == n,
            "output and truth differ in size"
        );
        let (mut count, mut sv, mut st, mut svv, mut stt, mut svt, mut sd, mut sdd, mut sii) =
            (0usize, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for i in (0..n).filter(|&i| truth.compared[i]) {
            let v = out.color[i][3] as f64;
            let t = truth.visibility[i] as f64;
            count += 1;
            sv += v;
            st += t;
            svv += v * v;
            stt += t * t;
            svt += v * t;
            sd += v - t;
            sdd += (v - t) * (v - t);
            for k in 0..3 {
                let d = out.indirect[i][k] as f64 - truth.indirect[i][k] as f64;
                sii += d * d;
            }
        }
        let c = count.max(1) as f64;
        let cov = svt / c - (sv / c) * (st / c);
        let var_v = svv / c - (sv / c).powi(2);
        let var_t = stt / c - (st / c).powi(2);
        // Below this variance a side counts as constant (f32 visibilities of one value).
        const MIN_VARIANCE: f64 = 1e-12;
        TruthError {
            pixels: count,
            visibility_rms: (sdd / c).sqrt(),
            visibility_bias: sd / c,
            visibility_correlation: (var_v > MIN_VARIANCE && var_t > MIN_VARIANCE)
                .then(|| (cov / (var_v * var_t).sqrt()).clamp(-1.0, 1.0)),
            indirect_rms: (sii / (3.0 * c)).sqrt(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn output(vis: &[f32], ind: f32) -> MethodOutput {
        MethodOutput {
            width: vis.len() as u32,
            height: 1,
            color: vis.iter().map(|&v| [0.5, 0.5, 0.5, v]).collect(),
            indirect: vec![[ind, ind, ind, 0.0]; vis.len()],
        }
    }

    #[test]
    fn matching_the_truth_gives_zero_error_and_full_correlation() {
        let vis = [1.0, 0.5, 0.25, 0.75, 0.9];
        let ind = [[0.1f32; 3]; 5];
        let compared = [true; 5];
        let truth = Truth {
            visibility: &vis,
            indirect: &ind,
            compared: &compared,
            samples: 64,
        };
        let e = TruthError::between(&output(&vis, 0.1), &truth);
        assert_eq!(e.pixels, 5);
        assert!(e.visibility_rms < 1e-12 && e.indirect_rms < 1e-9, "{e:?}");
        assert!((e.visibility_correlation.unwrap() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn scale_shows_in_rms_and_bias_but_not_in_correlation() {
        let vis = [1.0, 0.5, 0.25, 0.75];
        let darker: Vec<f32> = vis.iter().map(|v| v * 0.5).collect();
        let ind = [[0.0f32; 3]; 4];
        // The last pixel is left out: its wild value must not count.
        let mut shown = darker.clone();
        shown.push(-7.0);
        let mut tv = vis.to_vec();
        tv.push(1.0);
        let mut ti = ind.to_vec();
        ti.push([0.0; 3]);
        let compared = [true, true, true, true, false];
        let truth = Truth {
            visibility: &tv,
            indirect: &ti,
            compared: &compared,
            samples: 64,
        };
        let e = TruthError::between(&output(&shown, 0.2), &truth);
        assert_eq!(e.pixels, 4);
        assert!((e.visibility_bias + 0.3125).abs() < 1e-9, "{e:?}");
        assert!((e.visibility_correlation.unwrap() - 1.0).abs() < 1e-9);
        assert!((e.indirect_rms - 0.2).abs() < 1e-6);
        // A constant output (`none`) has no correlation.
        let flat = TruthError::between(&output(&[1.0; 5], 0.0), &truth);
        assert_eq!(flat.visibility_correlation, None);
    }
}
