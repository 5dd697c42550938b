//! SSDO-B's knobs: adaptive layer count, input mip level, and the SAT variant that builds
//! every table.

use crate::error::{NameFields, ParseError, Refusal};
use crate::image_pass::MAX_MIP;
use crate::limits::DeviceLimits;
use crate::sat::{ColumnPass, InputSet, Precision, SatVariant, ScanAlgorithm, Storage};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Layer counts the space enumerates: 1 (plain StatVO), 2, 4 (the paper) and 8.
pub const LAYER_COUNTS: &[u32] = &[1, 2, 4, 8];

/// One SSDO-B variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct BVariant {
    /// Adaptive depth layers (a power of two: each split level doubles them).
    pub layers: u32,
    /// G-buffer mip level the tables are built from (the paper: 1).
    pub mip: u32,
    /// The SAT builder of every table (two inputs: normal+depth and colour+count).
    pub sat: SatVariant,
}

impl Default for BVariant {
    /// The paper's 4 layers from mip 1, with the SAT variant that was fastest on lavapipe
    /// (serial rows and columns, no barriers) in the offset f32 mode (error near f32's floor).
    fn default() -> Self {
        BVariant {
            layers: 4,
            mip: 1,
            sat: SatVariant {
                tile: 256,
                per_invocation: 2,
                scan: ScanAlgorithm::Serial,
                inputs: InputSet::Two,
                precision: Precision::F32Offset,
                columns: ColumnPass::Serial,
                storage: Storage::Buffer,
                ..SatVariant::default()
            },
        }
    }
}

impl BVariant {
    /// Stable name, e.g. `ssdo-b-l4-m1-sat-t256-e2-serial-nopad-x2-f32off-colserial-buf`.
    pub fn name(&self) -> String {
        format!("ssdo-b-l{}-m{}-{}", self.layers, self.mip, self.sat.name())
    }

    /// Split levels: log2 of the layer count.
    pub fn levels(&self) -> u32 {
        self.layers.trailing_zeros()
    }

    /// Tables built per frame: the root, then one per sibling pair at every level (the
    /// second sibling is the parent minus the first): as many as there are layers.
    pub fn tables(&self) -> u32 {
        self.layers
    }

    /// Compute dispatches per frame: prepare, two per table, one split per level, shade.
    pub fn dispatches(&self) -> u32 {
        1 + 2 * self.tables() + self.levels() + 1
    }

    /// Checks the knobs against the space's rules.
    pub fn check_structure(&self) -> Result<(), Refusal> {
        if !LAYER_COUNTS.contains(&self.layers) {
            return Err(Refusal::new(
                "layers",
                self.layers,
                format!("one of {LAYER_COUNTS:?}"),
            ));
        }
        if self.mip > MAX_MIP {
            return Err(Refusal::new("mip", self.mip, format!("0..={MAX_MIP}")));
        }
        if self.sat.inputs != InputSet::Two {
            return Err(Refusal::new(
                "sat inputs",
                self.sat.inputs.count(),
                "2 (normal+depth and colour+count are scanned together)",
            ));
        }
        if self.sat.storage != Storage::Buffer {
            return Err(Refusal::new(
                "sat storage",
                "tex",
                "buf (the shading pass reads tables as storage buffers)",
            ));
        }
        if self.sat.precision == Precision::FixedU32 {
            return Err(Refusal::new(
                "sat precision",
                "u32fix",
                "f32 or f32off (depth and HDR colour are not confined to [0, 1])",
            ));
        }
        self.sat.check_structure()
    }

    /// Checks against a device (the SAT variant's workgroup limits).
    pub fn check(&self, limits: &DeviceLimits) -> Result<(), Refusal> {
        self.check_structure()?;
        crate::image_pass::check_image_workgroup(limits)?;
        self.sat.check(limits)
    }

    /// Parses a name written by [`BVariant::name`].
    pub fn parse(name: &str) -> Result<Self, ParseError> {
        let n = NameFields::split(
            name,
            "ssdo-b-",
            3,
            "ssdo-b-l{layers}-m{mip}-{sat variant name}",
        )?;
        let sat = SatVariant::parse(n.fields[2]).map_err(|e| n.bad(&e.reason))?;
        Ok(BVariant {
            layers: n.number(0, "l", "layers")?,
            mip: n.number(1, "m", "mip")?,
            sat,
        })
    }

    /// Every SSDO-B variant over a few SAT shapes (the SAT space itself is swept by `sat`).
    pub fn space() -> Vec<BVariant> {
        let base = BVariant::default();
        let sats = [
            base.sat,
            SatVariant {
                precision: Precision::F32,
                ..base.sat
            },
            SatVariant {
                tile: 512,
                scan: ScanAlgorithm::Blelloch,
                padding: crate::sat::BankPadding::Gems { log_banks: 4 },
                columns: ColumnPass::Tree,
                ..base.sat
            },
        ];
        let mut out = Vec::new();
        for &layers in LAYER_COUNTS {
            for mip in 0..=MAX_MIP {
                for sat in sats {
                    out.push(BVariant { layers, mip, sat });
                }
            }
        }
        out
    }
}

impl fmt::Display for BVariant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_bad_knobs_are_named() {
        for v in BVariant::space() {
            assert_eq!(BVariant::parse(&v.name()).unwrap(), v);
            v.check_structure().unwrap();
        }
        assert_eq!(BVariant::default().dispatches(), 12);
        let r = BVariant {
            layers: 3,
            ..Default::default()
        }
        .check_structure()
        .unwrap_err();
        assert_eq!(r.knob, "layers");
        let mut v = BVariant::default();
        v.sat.inputs = InputSet::One;
        assert_eq!(v.check_structure().unwrap_err().knob, "sat inputs");
    }
}
