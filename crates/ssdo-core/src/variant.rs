//! `Variant`: the single source of truth for one shader's knobs, whatever its method.

use crate::error::{ParseError, Refusal};
use crate::limits::DeviceLimits;
use crate::sat::SatVariant;
use serde::Serialize;
use std::fmt;

/// One point of the knob space. Later methods (SSDO-A/B/C) join as further cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(tag = "method", rename_all = "snake_case")]
pub enum Variant {
    /// A summed-area-table builder (rows then columns).
    Sat(SatVariant),
}

impl Variant {
    /// The method family, as a word.
    pub fn method(&self) -> &'static str {
        match self {
            Variant::Sat(_) => "sat",
        }
    }

    /// The stable name (file names, manifest rows, cache keys, `--variant`).
    pub fn name(&self) -> String {
        match self {
            Variant::Sat(v) => v.name(),
        }
    }

    /// Parses a stable name.
    pub fn parse(name: &str) -> Result<Self, ParseError> {
        if name.starts_with("sat-") {
            return SatVariant::parse(name).map(Variant::Sat);
        }
        Err(ParseError {
            name: name.into(),
            reason: "unknown method prefix; variant names start with `sat-`".into(),
        })
    }

    /// Checks every constraint against a device.
    pub fn check(&self, limits: &DeviceLimits) -> Result<(), Refusal> {
        match self {
            Variant::Sat(v) => v.check(limits),
        }
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}
