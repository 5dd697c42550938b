//! Hard inputs for the numerical-stability suite (`ssdo stress`): depth encodings over wide
//! near/far ranges, HDR colour, constants, single-pixel features and one-ulp steps; the boxes
//! it queries; and the f64 (and, for the u32 mode, exact integer) box sums it compares with.
//!
//! Every input is a pure function of `(x, y)` (a hash, no stored image), so a 16384x16384 input
//! is generated strip by strip for upload and its reference box sums are recomputed from the
//! same function, never from a table that could share the GPU's mistakes.

use crate::output::F16_MAX;
use crate::reference::sat::{Rect, quantise, random_rects};
use crate::sat::MAX_EXACT_BOX_TEXELS;
use serde::Serialize;

/// How a depth buffer stores view-space depth `z` in `[near, far]`, normalised to `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DepthEncoding {
    /// `z / far`: linear view depth, as the G-buffer's `nd.w` holds it (scaled).
    Linear,
    /// `far (z - near) / (z (far - near))`: the [0, 1] NDC depth of a standard projection.
    Ndc,
    /// `near (far - z) / (z (far - near))`: reversed-Z, 1 at the near plane.
    ReversedZ,
}

impl DepthEncoding {
    /// Every encoding.
    pub const ALL: [DepthEncoding; 3] = [
        DepthEncoding::Linear,
        DepthEncoding::Ndc,
        DepthEncoding::ReversedZ,
    ];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            DepthEncoding::Linear => "linear",
            DepthEncoding::Ndc => "ndc",
            DepthEncoding::ReversedZ => "revz",
        }
    }

    /// The stored value of depth `z` (f64, then rounded to f32 by the caller).
    pub fn encode(self, z: f64, near: f64, far: f64) -> f64 {
        match self {
            DepthEncoding::Linear => z / far,
            DepthEncoding::Ndc => far * (z - near) / (z * (far - near)),
            DepthEncoding::ReversedZ => near * (far - z) / (z * (far - near)),
        }
    }

    /// View-space distance between two depths whose stored values differ by `step` at depth `z`
    /// (`step / |d encode / dz|`): what one quantisation step of the u32 mode means in the scene.
    pub fn world_step(self, z: f64, near: f64, far: f64, step: f64) -> f64 {
        let slope = match self {
            DepthEncoding::Linear => 1.0 / far,
            DepthEncoding::Ndc | DepthEncoding::ReversedZ => far * near / (z * z * (far - near)),
        };
        step / slope
    }
}

/// The near/far ranges the suite covers: from 0.01 to 10,000 (ratios 10^4 to 10^6).
pub const DEPTH_RANGES: &[(f64, f64)] = &[(0.01, 100.0), (0.1, 1000.0), (0.01, 10000.0)];

/// One hard input: a scalar image, a pure function of the texel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Pattern {
    /// A scene-like depth field (a receding ramp with blocks in front), log-uniform over
    /// `[near, far]`, stored in `encoding`.
    Depth {
        /// Storage of the depth.
        encoding: DepthEncoding,
        /// Near plane.
        near: f64,
        /// Far plane.
        far: f64,
    },
    /// HDR colour: f16 values log-uniform from 2^-14 to the f16 maximum, 65504.
    Hdr,
    /// The same value everywhere.
    Constant {
        /// The value.
        value: f32,
    },
    /// Zero everywhere except one texel of 1 in every 97x89 cell and the far corner texel.
    SinglePixel,
    /// `0.5 + k ulp(0.5)` with `k` in 0..4 per texel: features one ulp tall.
    UlpSteps,
    /// Uniform noise in [0, 1).
    Noise,
    /// 0 and 1 in a checkerboard: the highest frequency there is.
    Checker,
}

/// A 64-bit mix of a texel and a salt (SplitMix64's finaliser).
fn hash(x: u32, y: u32, salt: u64) -> u64 {
    let mut z = ((x as u64) << 32 | y as u64) ^ salt.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform f64 in [0, 1) from a hash.
fn unit(h: u64) -> f64 {
    (h >> 11) as f64 / (1u64 << 53) as f64
}

impl Pattern {
    /// Short name, unique within [`patterns`].
    pub fn name(&self) -> String {
        match self {
            Pattern::Depth {
                encoding,
                near,
                far,
            } => format!("depth-{}-{near}-{far}", encoding.name()),
            Pattern::Hdr => "hdr".into(),
            Pattern::Constant { value } => format!("constant-{value}"),
            Pattern::SinglePixel => "single-pixel".into(),
            Pattern::UlpSteps => "ulp-steps".into(),
            Pattern::Noise => "noise".into(),
            Pattern::Checker => "checker".into(),
        }
    }

    /// True for the depth inputs (the ones `first_failing_resolution` is judged on).
    pub fn is_depth(&self) -> bool {
        matches!(self, Pattern::Depth { .. })
    }

    /// True where the values exceed [0, 1], which the u32 mode clamps (HDR colour).
    pub fn exceeds_unit_range(&self) -> bool {
        matches!(self, Pattern::Hdr)
    }

    /// The value at texel `(x, y)` of a `width x height` image, exactly as uploaded (f32).
    pub fn value(&self, x: u32, y: u32, width: u32, height: u32) -> f32 {
        match *self {
            Pattern::Depth {
                encoding,
                near,
                far,
            } => {
                let t = depth_t(x, y, width, height);
                let z = near * (far / near).powf(t);
                encoding.encode(z, near, far) as f32
            }
            Pattern::Hdr => {
                let lo = (2.0f64).powi(-14).ln();
                let v = (lo + unit(hash(x, y, 11)) * (F16_MAX.ln() - lo)).exp();
                // Rounded to a value an rgba16float texture can hold.
                half_round(v.min(F16_MAX))
            }
            Pattern::Constant { value } => value,
            Pattern::SinglePixel => {
                let far_corner = x == width - 1 && y == height - 1;
                if far_corner || (x % 97 == 48 && y % 89 == 44) {
                    1.0
                } else {
                    0.0
                }
            }
            Pattern::UlpSteps => {
                let k = (hash(x, y, 13) & 3) as f32;
                0.5 + k * f32::EPSILON * 0.5
            }
            Pattern::Noise => unit(hash(x, y, 17)) as f32,
            Pattern::Checker => ((x + y) & 1) as f32,
        }
    }

    /// The u32 mode's quantisation step in the input's own units (values are clamped to
    /// [0, 1] and stored as multiples of 1/65535).
    pub fn quantisation_step(&self) -> f64 {
        1.0 / crate::sat::FIXED_SCALE as f64
    }
}

/// The depth field's position in `[0, 1]` between near and far: a ramp from the bottom row
/// (near) to the top (far), with a quarter of the 37x37 cells holding a block at a depth of
/// its own (sharp steps, as object silhouettes make).
fn depth_t(x: u32, y: u32, width: u32, height: u32) -> f64 {
    let (cx, cy) = (x / 37, y / 37);
    let h = hash(cx, cy, 7);
    if h & 3 == 0 {
        return unit(h >> 2);
    }
    let ramp = 1.0 - (y as f64 + 0.5) / height as f64;
    (0.9 * ramp + 0.1 * (x as f64 + 0.5) / width as f64).clamp(0.0, 1.0)
}

/// `v` rounded to the nearest f16 (ties to even), as f32.
fn half_round(v: f64) -> f32 {
    // f16 has 11 significant bits: round the f64 mantissa to them.
    if v == 0.0 {
        return 0.0;
    }
    let e = v.abs().log2().floor().max(-14.0);
    let quantum = (2.0f64).powf(e - 10.0);
    ((v / quantum).round_ties_even() * quantum) as f32
}

/// Every input of the suite, in a fixed order: the depth encodings over every range first.
pub fn patterns() -> Vec<Pattern> {
    let mut out = Vec::new();
    for &(near, far) in DEPTH_RANGES {
        for encoding in DepthEncoding::ALL {
            out.push(Pattern::Depth {
                encoding,
                near,
                far,
            });
        }
    }
    out.extend([
        Pattern::Hdr,
        Pattern::Constant { value: 0.7 },
        Pattern::SinglePixel,
        Pattern::UlpSteps,
        Pattern::Noise,
        Pattern::Checker,
    ]);
    out
}

/// Where a box lies, for the report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BoxPlace {
    /// Touching the origin (top-left): the smallest corner values.
    Origin,
    /// Touching the far corner (bottom-right): the largest corner values, where f32 is worst.
    FarCorner,
    /// The whole image.
    Whole,
    /// Anywhere, of any size.
    Random,
}

/// One box query of the suite.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Probe {
    /// The box.
    pub rect: Rect,
    /// Where it lies.
    pub place: BoxPlace,
}

/// Sides of the square boxes at the origin and at the far corner: one texel to 4096.
pub const CORNER_SIDES: &[u32] = &[1, 2, 16, 255, 4096];

/// The boxes queried at a size: squares of every [`CORNER_SIDES`] side at the origin and at
/// the far corner (clipped to the image), the whole image, and `random` seeded boxes (half of
/// them small, as SSDO reads; areas up to 2^20 texels so that brute-force sums stay cheap).
pub fn probes(width: u32, height: u32, random: usize, seed: u64) -> Vec<Probe> {
    let mut out = Vec::new();
    for &s in CORNER_SIDES {
        let (sw, sh) = (s.min(width), s.min(height));
        out.push(Probe {
            rect: Rect {
                x0: 0,
                y0: 0,
                x1: sw - 1,
                y1: sh - 1,
            },
            place: BoxPlace::Origin,
        });
        out.push(Probe {
            rect: Rect {
                x0: width - sw,
                y0: height - sh,
                x1: width - 1,
                y1: height - 1,
            },
            place: BoxPlace::FarCorner,
        });
    }
    out.push(Probe {
        rect: Rect {
            x0: 0,
            y0: 0,
            x1: width - 1,
            y1: height - 1,
        },
        place: BoxPlace::Whole,
    });
    out.extend(
        random_rects(width, height, random, seed, 1 << 20)
            .into_iter()
            .map(|rect| Probe {
                rect,
                place: BoxPlace::Random,
            }),
    );
    out.dedup();
    out
}

/// The exact sums of one box: in f64 over the f32 input, and in integers over the u32
/// mode's quantised input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxSums {
    /// Sum of the values as uploaded.
    pub f64_sum: f64,
    /// Sum of their 16-bit fixed-point quantisation.
    pub quantised_sum: u64,
}

/// The sums of `pattern` over a box, by brute force. Whole-image boxes of large images take a
/// while (2^28 texels at 16384^2): the suite computes those once per pattern and size.
pub fn box_sums(pattern: &Pattern, rect: Rect, width: u32, height: u32) -> BoxSums {
    let mut f = 0.0f64;
    let mut q = 0u64;
    for y in rect.y0..=rect.y1 {
        let mut row_f = 0.0f64;
        let mut row_q = 0u64;
        for x in rect.x0..=rect.x1 {
            let v = pattern.value(x, y, width, height);
            row_f += v as f64;
            row_q += quantise(v) as u64;
        }
        f += row_f;
        q += row_q;
    }
    BoxSums {
        f64_sum: f,
        quantised_sum: q,
    }
}

/// True where the u32 mode promises an exact sum for the box (at most
/// [`MAX_EXACT_BOX_TEXELS`] texels); larger boxes wrap.
pub fn u32_exact_range(rect: Rect) -> bool {
    rect.area() <= MAX_EXACT_BOX_TEXELS
}

/// A priori bound on the box-average error of an f32 table built by sequential sums (rows,
/// then columns), to first order in `u = 2^-24`: every entry is a sum of at most `W + H`
/// rounded additions of partial sums no larger than `m W H` (`m` the largest
/// `|value - offset|`), so it is off by at most `(W + H) u m W H`; a box reads four entries,
/// and its three subtractions, the division by the area and the offset added back round once
/// each (at most `8 u m W H` more). Tree scans add in a shallower order and stay inside it.
pub fn f32_box_average_bound(width: u32, height: u32, area: u64, max_abs_value: f64) -> f64 {
    let (w, h) = (width as f64, height as f64);
    let u = f64::from(f32::EPSILON) * 0.5;
    (4.0 * (w + h) + 8.0) * u * max_abs_value * w * h / area as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encodings_map_near_and_far_to_their_ends() {
        for &(near, far) in DEPTH_RANGES {
            assert!((DepthEncoding::Linear.encode(far, near, far) - 1.0).abs() < 1e-12);
            assert!(DepthEncoding::Ndc.encode(near, near, far).abs() < 1e-12);
            assert!((DepthEncoding::Ndc.encode(far, near, far) - 1.0).abs() < 1e-12);
            assert!((DepthEncoding::ReversedZ.encode(near, near, far) - 1.0).abs() < 1e-12);
            assert!(DepthEncoding::ReversedZ.encode(far, near, far).abs() < 1e-12);
        }
    }

    #[test]
    fn world_step_is_the_inverse_slope() {
        let (near, far, z) = (0.1, 1000.0, 37.0);
        for e in DepthEncoding::ALL {
            let h = 1e-4;
            let slope = (e.encode(z + h, near, far) - e.encode(z - h, near, far)) / (2.0 * h);
            let step = e.world_step(z, near, far, 1e-3);
            assert!((step * slope.abs() - 1e-3).abs() < 1e-8, "{e:?}");
        }
    }

    #[test]
    fn patterns_are_in_range_and_deterministic() {
        let (w, h) = (301, 157);
        for p in patterns() {
            let mut distinct = std::collections::BTreeSet::new();
            for y in (0..h).step_by(7) {
                for x in (0..w).step_by(5) {
                    let v = p.value(x, y, w, h);
                    assert_eq!(v.to_bits(), p.value(x, y, w, h).to_bits());
                    assert!(v.is_finite() && v >= 0.0, "{} at {x},{y}: {v}", p.name());
                    if !p.exceeds_unit_range() {
                        assert!(v <= 1.0, "{} at {x},{y}: {v}", p.name());
                    }
                    distinct.insert(v.to_bits());
                }
            }
            let constant = matches!(p, Pattern::Constant { .. });
            assert_eq!(distinct.len() == 1, constant, "{}", p.name());
        }
        let hdr_max = (0..2000)
            .map(|i| Pattern::Hdr.value(i, 3, w, h))
            .fold(0.0f32, f32::max);
        assert!(hdr_max > 1e4 && hdr_max as f64 <= F16_MAX, "{hdr_max}");
        assert_eq!(half_round(65504.0), 65504.0);
        assert_eq!(half_round(1.0 + 1.0 / 4096.0), 1.0);
    }

    #[test]
    fn probes_touch_both_corners_and_stay_inside() {
        for (w, h) in [(1, 1), (256, 256), (1000, 3), (16384, 64)] {
            let ps = probes(w, h, 40, 9);
            assert!(ps.iter().any(|p| p.place == BoxPlace::Whole));
            for p in &ps {
                assert!(p.rect.x0 <= p.rect.x1 && p.rect.x1 < w, "{p:?}");
                assert!(p.rect.y0 <= p.rect.y1 && p.rect.y1 < h, "{p:?}");
            }
            let far = ps.iter().filter(|p| p.place == BoxPlace::FarCorner);
            assert!(
                far.clone()
                    .all(|p| p.rect.x1 == w - 1 && p.rect.y1 == h - 1)
            );
            assert!(far.count() == CORNER_SIDES.len());
        }
    }

    #[test]
    fn brute_force_sums_count_every_texel() {
        let (w, h) = (97, 89);
        let r = Rect {
            x0: 0,
            y0: 0,
            x1: w - 1,
            y1: h - 1,
        };
        let s = box_sums(&Pattern::SinglePixel, r, w, h);
        // The cell texel at (48, 44) and the far corner.
        assert_eq!(s.f64_sum, 2.0);
        assert_eq!(s.quantised_sum, 2 * 65535);
        let c = box_sums(&Pattern::Constant { value: 0.7 }, r, w, h);
        assert!((c.f64_sum - 0.7f32 as f64 * (w * h) as f64).abs() < 1e-9);
    }

    #[test]
    fn the_f32_bound_holds_for_a_sequential_f32_table() {
        // A sequential f32 SAT of noise, checked against the a priori bound on every box.
        let (w, h) = (300u32, 200u32);
        let p = Pattern::Noise;
        let mut t = vec![0.0f32; (w * h) as usize];
        for y in 0..h {
            let mut row = 0.0f32;
            for x in 0..w {
                row += p.value(x, y, w, h);
                let above = if y > 0 {
                    t[((y - 1) * w + x) as usize]
                } else {
                    0.0
                };
                t[(y * w + x) as usize] = above + row;
            }
        }
        let at = |x: i64, y: i64| {
            if x < 0 || y < 0 {
                0.0
            } else {
                t[(y as u32 * w + x as u32) as usize] as f64
            }
        };
        for pr in probes(w, h, 200, 3) {
            let r = pr.rect;
            let (x0, y0, x1, y1) = (r.x0 as i64 - 1, r.y0 as i64 - 1, r.x1 as i64, r.y1 as i64);
            let got = (at(x1, y1) - at(x1, y0) - at(x0, y1) + at(x0, y0)) / r.area() as f64;
            let want = box_sums(&p, r, w, h).f64_sum / r.area() as f64;
            let bound = f32_box_average_bound(w, h, r.area(), 1.0);
            assert!(
                (got - want).abs() <= bound,
                "{r:?}: {got} vs {want} > {bound}"
            );
        }
    }
}
