//! Each method's passes by name: the generator renders one module per pass and the wgpu side
//! dispatches them, both from these lists, so neither counts passes by position.

use crate::{AVariant, BVariant, CVariant};

/// SSDO-A's passes, in dispatch order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum APass {
    /// Hemisphere sampling (composes the output when there is no blur).
    Sample,
    /// The blur along x.
    BlurH,
    /// The blur along y, composing the output.
    BlurV,
}

impl APass {
    /// The pass's name (module stems, timing rows).
    pub const fn name(self) -> &'static str {
        match self {
            APass::Sample => "sample",
            APass::BlurH => "blur_h",
            APass::BlurV => "blur_v",
        }
    }

    /// The passes a variant runs.
    pub fn of(v: &AVariant) -> &'static [APass] {
        if v.blur == 0 {
            &[APass::Sample]
        } else {
            &[APass::Sample, APass::BlurH, APass::BlurV]
        }
    }
}

/// SSDO-B's own passes, in dispatch order (the SAT passes that build its tables between them
/// are the SAT variant's).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BPass {
    /// The root layer's table inputs.
    Prepare,
    /// Split level `j` (`0..levels()`).
    Split(u32),
    /// The full-resolution shading (with the blur on: the blocked share and bounce colour the
    /// blur passes shade).
    Shade,
    /// The blur along x.
    BlurH,
    /// The blur along y, shading the output.
    BlurV,
}

/// Names of B's split levels, one per level of the largest layer count.
const SPLIT_NAMES: [&str; 3] = ["split0", "split1", "split2"];
// The names cover every level `LAYER_COUNTS` allows.
const _: () = assert!(
    SPLIT_NAMES.len() as u32
        == crate::ssdo_b::LAYER_COUNTS[crate::ssdo_b::LAYER_COUNTS.len() - 1].trailing_zeros()
);

impl BPass {
    /// The pass's name (module stems, timing rows).
    pub fn name(self) -> &'static str {
        match self {
            BPass::Prepare => "prepare",
            BPass::Split(j) => SPLIT_NAMES.get(j as usize).copied().unwrap_or("split"),
            BPass::Shade => "shade",
            BPass::BlurH => APass::BlurH.name(),
            BPass::BlurV => APass::BlurV.name(),
        }
    }

    /// The passes a variant runs.
    pub fn of(v: &BVariant) -> Vec<BPass> {
        let mut out = vec![BPass::Prepare];
        out.extend((0..v.levels()).map(BPass::Split));
        out.push(BPass::Shade);
        if v.blur > 0 {
            out.extend([BPass::BlurH, BPass::BlurV]);
        }
        out
    }
}

/// SSDO-C's passes, in dispatch order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CPass {
    /// The aware blur along x (G-buffer mip to a buffer).
    BlurH,
    /// The aware blur along y.
    BlurV,
    /// The four horizons once per texel of the blurred mip (`CVariant::coarse` only).
    Horizons,
    /// StatVO shading at full resolution.
    Shade,
}

impl CPass {
    /// Every pass, in dispatch order (`horizons` only with `CVariant::coarse`).
    pub const ALL: [CPass; 4] = [CPass::BlurH, CPass::BlurV, CPass::Horizons, CPass::Shade];

    /// The pass's name (module stems, timing rows).
    pub const fn name(self) -> &'static str {
        match self {
            CPass::BlurH => "blur_h",
            CPass::BlurV => "blur_v",
            CPass::Horizons => "horizons",
            CPass::Shade => "shade",
        }
    }

    /// The passes a variant runs.
    pub fn of(v: &CVariant) -> &'static [CPass] {
        if v.coarse {
            &Self::ALL
        } else {
            &[CPass::BlurH, CPass::BlurV, CPass::Shade]
        }
    }
}

/// A SAT variant's two passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SatLines {
    /// Every row scanned.
    Rows,
    /// Every column scanned.
    Columns,
}

impl SatLines {
    /// Both passes, in dispatch order.
    pub const ALL: [SatLines; 2] = [SatLines::Rows, SatLines::Columns];

    /// The pass's name (module stems, timing rows).
    pub const fn name(self) -> &'static str {
        match self {
            SatLines::Rows => "rows",
            SatLines::Columns => "columns",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pass_lists_match_the_dispatch_counts() {
        for v in AVariant::space() {
            assert_eq!(APass::of(&v).len() as u32, v.dispatches());
        }
        for v in BVariant::space() {
            // Two SAT dispatches per table sit between B's own passes.
            assert_eq!(BPass::of(&v).len() as u32 + 2 * v.tables(), v.dispatches());
            let names: Vec<&str> = BPass::of(&v).iter().map(|p| p.name()).collect();
            let mut unique = names.clone();
            unique.dedup();
            assert_eq!(names, unique, "{}", v.name());
        }
        for v in CVariant::space() {
            assert_eq!(CPass::of(&v).len() as u32, v.dispatches());
        }
    }
}
