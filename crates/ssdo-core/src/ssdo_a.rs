//! SSDO-A's knobs: sample count, per-pixel rotation pattern, the geometry-aware blur.

use crate::error::{NameFields, ParseError, Refusal, strip_number};
use crate::limits::DeviceLimits;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Sample counts the space enumerates (the authors' code used 14; the marched default 8).
pub const SAMPLE_COUNTS: &[u32] = &[4, 8, 12, 16, 24, 32, 48, 64];
/// Blur sizes the space enumerates (0 = no blur); odd, so the kernel has a centre.
pub const BLUR_SIZES: &[u32] = &[0, 3, 5, 7, 9];
/// Steps per direction the space enumerates: 0 = the paper's point samples, more = each
/// sample is a ray marched in that many steps (the first step it finds occluded ends it).
pub const MARCH_STEPS: &[u32] = &[0, 4, 8, 16];

/// How the sample kernel is rotated about the normal from pixel to pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Rotation {
    /// Every pixel uses the same kernel: banding instead of noise.
    None,
    /// A 4x4 interleaved (Bayer-ordered) pattern of 16 angles: structured noise a 4-wide blur removes.
    Interleaved4,
    /// A per-pixel integer hash: white noise, no pattern, needs a wider blur.
    Hash,
}

impl Rotation {
    /// Every rotation pattern.
    pub const ALL: [Rotation; 3] = [Rotation::None, Rotation::Interleaved4, Rotation::Hash];

    /// Name token.
    pub fn token(self) -> &'static str {
        match self {
            Rotation::None => "rotnone",
            Rotation::Interleaved4 => "rot4x4",
            Rotation::Hash => "rothash",
        }
    }
}

/// One SSDO-A variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct AVariant {
    /// Hemisphere samples per pixel (N in eq. 5 and 6).
    pub samples: u32,
    /// Per-pixel kernel rotation.
    pub rotation: Rotation,
    /// Taps of the separable geometry-aware blur per direction; 0 turns it off.
    pub blur: u32,
    /// 0: the paper's point samples (eq. 5 and 6: a sample behind the depth buffer is
    /// occluded and sends its texel's colour back as a disc). n > 0: each sample is a
    /// direction marched in n steps to the radius; the first occluded step blocks it and the
    /// direction brings its texel's colour instead of the sky's (the truth's own definition
    /// of visibility and bounce). Named `-m{n}` at the end, only when not 0.
    pub march: u32,
}

impl Default for AVariant {
    /// The most accurate marched form, A's Ultra preset and the presets' yardstick (the
    /// method's default is its High preset, since A has no Medium: `crate::quality`,
    /// `crate::default_variant`):
    /// 8 directions marched in 16 steps, the 4x4 rotation (16 kernels x 8 directions = 128
    /// directions over a block) and a 5-tap blur (covers the 4-texel period of the pattern).
    /// Marched because the paper's point samples count a volume, not the directions the truth
    /// integrates: at the same 128 loads, 16 directions of 8 steps measured a higher error
    /// than 8 of 16 on the three views tried (`docs/accuracy.md`, "SSDO-A: marched directions").
    fn default() -> Self {
        AVariant {
            samples: 8,
            rotation: Rotation::Interleaved4,
            blur: 5,
            march: 16,
        }
    }
}

impl AVariant {
    /// Stable name, e.g. `ssdo-a-s16-rot4x4-b5` or, marched, `ssdo-a-s16-rot4x4-b5-m4`.
    pub fn name(&self) -> String {
        let march = match self.march {
            0 => String::new(),
            n => format!("-m{n}"),
        };
        format!(
            "ssdo-a-s{}-{}-b{}{march}",
            self.samples,
            self.rotation.token(),
            self.blur
        )
    }

    /// Compute dispatches per frame: the sampling pass, plus two blur passes when on.
    pub fn dispatches(&self) -> u32 {
        if self.blur == 0 { 1 } else { 3 }
    }

    /// Checks the knobs against the space's rules.
    pub fn check_structure(&self) -> Result<(), Refusal> {
        if !SAMPLE_COUNTS.contains(&self.samples) {
            return Err(Refusal::new(
                "samples",
                self.samples,
                format!("one of {SAMPLE_COUNTS:?}"),
            ));
        }
        if !BLUR_SIZES.contains(&self.blur) {
            return Err(Refusal::new(
                "blur",
                self.blur,
                format!("one of {BLUR_SIZES:?} (0 = off)"),
            ));
        }
        if !MARCH_STEPS.contains(&self.march) {
            return Err(Refusal::new(
                "march",
                self.march,
                format!("one of {MARCH_STEPS:?} (0 = point samples)"),
            ));
        }
        Ok(())
    }

    /// Checks against a device: the 8x8 image workgroup fits every WebGPU device.
    pub fn check(&self, limits: &DeviceLimits) -> Result<(), Refusal> {
        self.check_structure()?;
        crate::image_pass::check_image_workgroup(limits)
    }

    /// Parses a name written by [`AVariant::name`].
    pub fn parse(name: &str) -> Result<Self, ParseError> {
        let form = "ssdo-a-s{samples}-{rotnone|rot4x4|rothash}-b{blur}[-m{march}]";
        let (base, march) = strip_number(name, name, "m", "march", &format!("; expected {form}"))?;
        let march = march.unwrap_or(0);
        let n = NameFields::split(base, "ssdo-a-", 3, form)?;
        let r = n.fields[1];
        let rotation = Rotation::ALL
            .into_iter()
            .find(|x| x.token() == r)
            .ok_or_else(|| n.bad(&format!("bad rotation `{r}`")))?;
        Ok(AVariant {
            samples: n.number(0, "s", "samples")?,
            rotation,
            blur: n.number(2, "b", "blur")?,
            march,
        })
    }

    /// Every SSDO-A variant.
    pub fn space() -> Vec<AVariant> {
        let mut out = Vec::new();
        for &samples in SAMPLE_COUNTS {
            for rotation in Rotation::ALL {
                for &blur in BLUR_SIZES {
                    for &march in MARCH_STEPS {
                        out.push(AVariant {
                            samples,
                            rotation,
                            blur,
                            march,
                        });
                    }
                }
            }
        }
        out
    }
}

impl fmt::Display for AVariant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_bad_knobs_are_named() {
        for v in AVariant::space() {
            assert_eq!(AVariant::parse(&v.name()).unwrap(), v);
            v.check_structure().unwrap();
        }
        let r = AVariant {
            samples: 10,
            ..Default::default()
        }
        .check_structure()
        .unwrap_err();
        assert_eq!(r.knob, "samples");
        let r = AVariant {
            blur: 4,
            ..Default::default()
        }
        .check_structure()
        .unwrap_err();
        assert_eq!(r.knob, "blur");
        let r = AVariant {
            march: 3,
            ..Default::default()
        }
        .check_structure()
        .unwrap_err();
        assert_eq!(r.knob, "march");
        assert!(AVariant::parse("ssdo-a-s16-rotx-b5").is_err());
        assert!(AVariant::parse("ssdo-a-s16-rot4x4-b5-mx").is_err());
        assert_eq!(AVariant::parse("ssdo-a-s16-rot4x4-b5-m4").unwrap().march, 4);
    }
}
