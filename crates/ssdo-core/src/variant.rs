//! `Variant`: the single source of truth for one shader's knobs, whatever its method.

use crate::error::{ParseError, Refusal};
use crate::limits::DeviceLimits;
use crate::sat::SatVariant;
use crate::ssdo_a::AVariant;
use crate::ssdo_b::BVariant;
use crate::ssdo_c::CVariant;
use serde::Serialize;
use std::fmt;

/// One point of the knob space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(tag = "method", rename_all = "snake_case")]
pub enum Variant {
    /// A summed-area-table builder (rows then columns).
    Sat(SatVariant),
    /// SSDO-A: hemisphere sampling, indirect bounce, aware blur.
    A(AVariant),
    /// SSDO-B: StatVO on SATs with adaptive layers.
    B(BVariant),
    /// SSDO-C: StatVO on an aware blur of a mip level.
    C(CVariant),
}

/// `true`, for serde defaults of knobs that are on unless a name says otherwise.
pub(crate) fn yes() -> bool {
    true
}

impl Variant {
    /// The method family, as a word.
    pub fn method(&self) -> &'static str {
        match self {
            Variant::Sat(_) => "sat",
            Variant::A(_) => "ssdo-a",
            Variant::B(_) => "ssdo-b",
            Variant::C(_) => "ssdo-c",
        }
    }

    /// The SSDO method this variant runs (`None` for a SAT variant, which is not a method).
    pub fn ssdo_method(&self) -> Option<crate::Method> {
        match self {
            Variant::Sat(_) => None,
            Variant::A(_) => Some(crate::Method::A),
            Variant::B(_) => Some(crate::Method::B),
            Variant::C(_) => Some(crate::Method::C),
        }
    }

    /// The stable name (file names, manifest rows, cache keys, `--variant`).
    pub fn name(&self) -> String {
        match self {
            Variant::Sat(v) => v.name(),
            Variant::A(v) => v.name(),
            Variant::B(v) => v.name(),
            Variant::C(v) => v.name(),
        }
    }

    /// Parses a stable name.
    pub fn parse(name: &str) -> Result<Self, ParseError> {
        if name.starts_with("sat-") {
            return SatVariant::parse(name).map(Variant::Sat);
        }
        if name.starts_with("ssdo-a-") {
            return AVariant::parse(name).map(Variant::A);
        }
        if name.starts_with("ssdo-b-") {
            return BVariant::parse(name).map(Variant::B);
        }
        if name.starts_with("ssdo-c-") {
            return CVariant::parse(name).map(Variant::C);
        }
        Err(ParseError {
            name: name.into(),
            reason: "unknown method prefix; variant names start with `sat-`, `ssdo-a-`, `ssdo-b-` or `ssdo-c-`".into(),
        })
    }

    /// Whether the variant reads the frame's mean colour (`SsdoParams::mean_color`): B
    /// without colour tables, C without the colour blur.
    pub fn reads_mean_color(&self) -> bool {
        match self {
            Variant::B(v) => !v.color,
            Variant::C(v) => !v.color,
            _ => false,
        }
    }

    /// Checks the knobs against the space's rules, without a device.
    pub fn check_structure(&self) -> Result<(), Refusal> {
        match self {
            Variant::Sat(v) => v.check_structure(),
            Variant::A(v) => v.check_structure(),
            Variant::B(v) => v.check_structure(),
            Variant::C(v) => v.check_structure(),
        }
    }

    /// Checks every constraint against a device.
    pub fn check(&self, limits: &DeviceLimits) -> Result<(), Refusal> {
        match self {
            Variant::Sat(v) => v.check(limits),
            Variant::A(v) => v.check(limits),
            Variant::B(v) => v.check(limits),
            Variant::C(v) => v.check(limits),
        }
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}
