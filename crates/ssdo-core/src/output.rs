//! What every method writes, on the CPU, and how a GPU result is compared with its f64
//! reference.

use serde::Serialize;

/// A method's output: `color` holds the final colour (rgb) and the visibility (a, in
/// [0, 1], 1 = unoccluded); `indirect` holds the indirect bounce (rgb; a = 0). Row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodOutput {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Final colour and visibility.
    pub color: Vec<[f32; 4]>,
    /// Indirect bounce.
    pub indirect: Vec<[f32; 4]>,
}

/// Largest finite f16: what an `rgba16float` output texel can hold.
pub const F16_MAX: f64 = 65504.0;

/// An output channel as the shaders store it (`templates/ssdo/output.wgsl`'s `pack_f16`):
/// clamped to f16's finite range `[-F16_MAX, F16_MAX]` (a larger f32 would become inf in the
/// texture), NaN as 0. Every reference writes its outputs through this.
pub fn storable(x: f64) -> f32 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(-F16_MAX, F16_MAX) as f32
    }
}

/// How close a method's GPU output must stay to its f64 reference, by [`OutputError`]: one
/// set per method, the bounds its GPU tests (`tests/gpu/cases.rs`, `tests/gpu/ssdo_{a,b,c}.rs`)
/// hold it to, and that `ssdo bench` and `ssdo stress` apply too.
///
/// Each bound is the level measured on lavapipe times a stated margin (`docs/tolerances.md`:
/// every GPU comparison of the tests over five seeds, 2026-12-18, and the stress suite's
/// method rows up to 1920x1080). An outlier budget stays below one image row at every size
/// the tests run (a row of 64x48 is 2.1% of its pixels), so a broken row fails.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bounds {
    /// Per-channel difference beyond one f16 step that makes a pixel an outlier.
    pub channel: f64,
    /// Largest RMS over every channel.
    pub rms: f64,
    /// Largest share of outlier pixels.
    pub outliers: f64,
}

impl Bounds {
    /// SSDO-A. RMS: measured 1.45e-4 at most (165 comparisons), x3.4. Outliers: 0.57% at most
    /// (a sample whose depth test flips on rounding changes a pixel by more than 1e-3), x2.6.
    pub const A: Bounds = Bounds {
        channel: 1e-3,
        rms: 5e-4,
        outliers: 0.015,
    };
    /// SSDO-A with marched directions (`march > 0`). Its up to 16 depth tests per direction
    /// flip on rounding more often than one point test, and one flipped direction moves an
    /// unblurred pixel by its share of the cosine weight (up to 0.19 at 4 directions): at 45x31
    /// one such pixel is an RMS of 2.3e-3 on its own. RMS: measured 2.3e-3 at most (28
    /// comparisons over five seeds, 2026-12-18: that one pixel of `s4-rothash-b0-m4`; the
    /// blurred default 3.7e-4); the bound holds about three such pixels. Outliers: 0.59% at
    /// most, A's 1.5%.
    pub const A_MARCHED: Bounds = Bounds {
        channel: 1e-3,
        rms: 4e-3,
        outliers: 0.015,
    };
    /// SSDO-B with u32 or offset-f32 tables. RMS: measured 1.1e-4 at most (250 comparisons),
    /// x3.6. Outliers: none in the tests; 0.10% in the stress suite (far depths at 640x360),
    /// x3.
    pub const B: Bounds = Bounds {
        channel: 1e-3,
        rms: 4e-4,
        outliers: 0.003,
    };
    /// SSDO-B with plain f32 tables, whose box means carry the tables' cancellation error:
    /// the channel threshold is 2e-3, above the 1.5e-3 largest difference the stress suite
    /// measured at 1920x1080 (4.9e-4 in the tests); otherwise B's.
    pub const B_F32: Bounds = Bounds {
        channel: 2e-3,
        ..Bounds::B
    };
    /// SSDO-C. RMS: measured 9.9e-5 at most (540 comparisons), x4. Outliers: none measured in
    /// the tests or the stress suite; 0.1% is three pixels of 64x48.
    pub const C: Bounds = Bounds {
        channel: 1e-4,
        rms: 4e-4,
        outliers: 0.001,
    };

    /// The bounds of a method variant (`None` for a SAT variant).
    pub fn for_variant(v: &crate::Variant) -> Option<Bounds> {
        match v {
            crate::Variant::A(a) if a.march > 0 => Some(Bounds::A_MARCHED),
            crate::Variant::A(_) => Some(Bounds::A),
            crate::Variant::B(b) if b.sat.precision == crate::Precision::F32 => Some(Bounds::B_F32),
            crate::Variant::B(_) => Some(Bounds::B),
            crate::Variant::C(_) => Some(Bounds::C),
            crate::Variant::Sat(_) => None,
        }
    }

    /// The channel and RMS bounds times `scale` (for outputs `scale` times larger, as HDR
    /// colour makes them).
    pub fn scaled(self, scale: f64) -> Bounds {
        Bounds {
            channel: self.channel * scale,
            rms: self.rms * scale,
            ..self
        }
    }

    /// `e` (measured at `self.channel`) has no non-finite pixel and is within every bound.
    pub fn hold(&self, e: &OutputError) -> bool {
        e.non_finite == 0 && e.rms <= self.rms && e.outlier_fraction <= self.outliers
    }
}

/// The difference between two outputs, over every channel of both textures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OutputError {
    /// Root mean square difference.
    pub rms: f64,
    /// Largest absolute difference.
    pub max_abs: f64,
    /// Fraction of pixels with any channel differing by more than `tolerance` beyond one f16
    /// step (the GPU outputs are stored as f16, see [`f16_step`]).
    pub outlier_fraction: f64,
    /// The per-channel tolerance `outlier_fraction` counts against, on top of one f16 step.
    pub tolerance: f64,
    /// Pixels where either side is NaN or infinite.
    pub non_finite: usize,
}

impl OutputError {
    /// Compares `gpu` with `reference` at a per-channel `tolerance` plus one f16 step of the
    /// larger magnitude (the rounding of the f16 output textures, whichever way the GPU rounds).
    pub fn between(gpu: &MethodOutput, reference: &MethodOutput, tolerance: f64) -> Self {
        assert_eq!((gpu.width, gpu.height), (reference.width, reference.height));
        let (mut sq, mut max_abs, mut outliers, mut non_finite, mut count) =
            (0.0, 0.0f64, 0usize, 0usize, 0usize);
        for i in 0..gpu.color.len() {
            let mut worst = 0.0f64;
            let mut finite = true;
            for (a, b) in [
                (&gpu.color[i], &reference.color[i]),
                (&gpu.indirect[i], &reference.indirect[i]),
            ] {
                for k in 0..4 {
                    if !a[k].is_finite() || !b[k].is_finite() {
                        finite = false;
                        continue;
                    }
                    let (a, b) = (a[k] as f64, b[k] as f64);
                    let d = (a - b).abs();
                    sq += d * d;
                    count += 1;
                    max_abs = max_abs.max(d);
                    worst = worst.max(d - f16_step(a.abs().max(b.abs())));
                }
            }
            if !finite {
                non_finite += 1;
            }
            if worst > tolerance || !finite {
                outliers += 1;
            }
        }
        OutputError {
            rms: (sq / count.max(1) as f64).sqrt(),
            max_abs,
            outlier_fraction: outliers as f64 / gpu.color.len().max(1) as f64,
            tolerance,
            non_finite,
        }
    }
}

/// The spacing of f16 values at magnitude `x`: 2^(e - 10) for a normal f16 of exponent e, and
/// 2^-24 (the subnormal spacing) below 2^-14.
pub fn f16_step(x: f64) -> f64 {
    let x = x.abs();
    if x < (-14f64).exp2() {
        (-24f64).exp2()
    } else {
        (x.log2().floor() - 10.0).exp2()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f16_step_is_the_spacing_of_f16_values() {
        assert_eq!(f16_step(1.0), 1.0 / 1024.0);
        assert_eq!(f16_step(1.999), 1.0 / 1024.0);
        assert_eq!(f16_step(-3.0), 2.0 / 1024.0);
        assert_eq!(f16_step(1e-6), (-24f64).exp2());
        assert_eq!(f16_step(0.0), (-24f64).exp2());
    }

    #[test]
    fn error_allows_one_f16_step_and_no_more() {
        let a = MethodOutput {
            width: 1,
            height: 1,
            color: vec![[1.0; 4]],
            indirect: vec![[0.0; 4]],
        };
        let mut b = a.clone();
        b.color[0][1] = 1.0 + 1.0 / 1024.0;
        assert_eq!(OutputError::between(&a, &b, 0.0).outlier_fraction, 0.0);
        b.color[0][1] = 1.0 + 1.5 / 1024.0;
        let e = OutputError::between(&a, &b, 1e-4);
        assert_eq!(e.outlier_fraction, 1.0);
        assert!((e.max_abs - 1.5 / 1024.0).abs() < 1e-9, "{e:?}");
    }

    #[test]
    fn error_counts_outliers_and_non_finite_pixels() {
        let a = MethodOutput {
            width: 2,
            height: 1,
            color: vec![[0.0; 4], [1.0; 4]],
            indirect: vec![[0.0; 4]; 2],
        };
        let mut b = a.clone();
        b.color[1][0] = 1.5;
        b.indirect[0][2] = f32::NAN;
        let e = OutputError::between(&a, &b, 0.1);
        assert_eq!(e.non_finite, 1);
        assert_eq!(e.outlier_fraction, 1.0);
        assert!((e.max_abs - 0.5).abs() < 1e-12);
    }
}
