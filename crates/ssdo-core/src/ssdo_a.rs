//! SSDO-A's knobs: sample count, per-pixel rotation pattern, the geometry-aware blur.

use crate::error::{NameFields, ParseError, Refusal};
use crate::limits::DeviceLimits;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Sample counts the space enumerates (the authors' code used 14; 16 is the default).
pub const SAMPLE_COUNTS: &[u32] = &[4, 8, 12, 16, 24, 32, 48, 64];
/// Blur sizes the space enumerates (0 = no blur); odd, so the kernel has a centre.
pub const BLUR_SIZES: &[u32] = &[0, 3, 5, 7, 9];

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
}

impl Default for AVariant {
    /// 16 samples (the authors' 14, rounded up to fill the 4x4 pattern evenly), the 4x4
    /// rotation (16 kernels x 16 samples = 256 directions over a block) and a 5-tap blur
    /// (covers the 4-texel period of the pattern).
    fn default() -> Self {
        AVariant {
            samples: 16,
            rotation: Rotation::Interleaved4,
            blur: 5,
        }
    }
}

impl AVariant {
    /// Stable name, e.g. `ssdo-a-s16-rot4x4-b5`.
    pub fn name(&self) -> String {
        format!(
            "ssdo-a-s{}-{}-b{}",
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
        Ok(())
    }

    /// Checks against a device: the 8x8 image workgroup fits every WebGPU device.
    pub fn check(&self, limits: &DeviceLimits) -> Result<(), Refusal> {
        self.check_structure()?;
        crate::image_pass::check_image_workgroup(limits)
    }

    /// Parses a name written by [`AVariant::name`].
    pub fn parse(name: &str) -> Result<Self, ParseError> {
        let n = NameFields::split(
            name,
            "ssdo-a-",
            3,
            "ssdo-a-s{samples}-{rotnone|rot4x4|rothash}-b{blur}",
        )?;
        let r = n.fields[1];
        let rotation = Rotation::ALL
            .into_iter()
            .find(|x| x.token() == r)
            .ok_or_else(|| n.bad(&format!("bad rotation `{r}`")))?;
        Ok(AVariant {
            samples: n.number(0, "s", "samples")?,
            rotation,
            blur: n.number(2, "b", "blur")?,
        })
    }

    /// Every SSDO-A variant.
    pub fn space() -> Vec<AVariant> {
        let mut out = Vec::new();
        for &samples in SAMPLE_COUNTS {
            for rotation in Rotation::ALL {
                for &blur in BLUR_SIZES {
                    out.push(AVariant {
                        samples,
                        rotation,
                        blur,
                    });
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
        assert!(AVariant::parse("ssdo-a-s16-rotx-b5").is_err());
    }
}
