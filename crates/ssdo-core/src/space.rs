//! The knob space: every variant worth generating (the curated set shipped in `shaders/` is
//! the `shaders` rows of the case files, `crate::cases`).

use crate::sat::{
    BankPadding, ColumnPass, InputSet, LOG_BANKS, MAX_TILE, MIN_TILE, PER_INVOCATION, Precision,
    SatVariant, ScanAlgorithm, Storage,
};
use crate::variant::Variant;

/// Tile widths the space enumerates: powers of two from `MIN_TILE` to `MAX_TILE`.
pub fn tiles() -> impl Iterator<Item = u32> {
    (MIN_TILE.trailing_zeros()..=MAX_TILE.trailing_zeros()).map(|s| 1u32 << s)
}

/// Every structurally meaningful SAT variant (device limits not yet applied).
pub fn sat_space() -> Vec<SatVariant> {
    let mut out = Vec::new();
    for tile in tiles() {
        for &per_invocation in PER_INVOCATION {
            for scan in ScanAlgorithm::ALL {
                let paddings: Vec<BankPadding> = match scan {
                    ScanAlgorithm::Subgroup | ScanAlgorithm::Serial => vec![BankPadding::None],
                    _ => std::iter::once(BankPadding::None)
                        .chain(
                            LOG_BANKS
                                .iter()
                                .map(|&log_banks| BankPadding::Gems { log_banks }),
                        )
                        .collect(),
                };
                for padding in paddings {
                    for inputs in [InputSet::One, InputSet::Two] {
                        for precision in Precision::ALL {
                            for columns in [ColumnPass::Tree, ColumnPass::Serial] {
                                if scan == ScanAlgorithm::Serial && columns == ColumnPass::Tree {
                                    continue;
                                }
                                for storage in [Storage::Buffer, Storage::Texture] {
                                    out.push(SatVariant {
                                        tile,
                                        per_invocation,
                                        scan,
                                        padding,
                                        inputs,
                                        precision,
                                        columns,
                                        storage,
                                        single_tile: false,
                                    });
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    // Only shaders of their own: a padding that moves no index is its nopad twin.
    out.retain(|v| v.check_structure().is_ok());
    out
}

/// Every variant of every method that runs on its own (what the tuner searches). The
/// planner's forms, which need a plan's uniforms, are [`planned`].
pub fn all() -> Vec<Variant> {
    let mut out: Vec<Variant> = sat_space().into_iter().map(Variant::Sat).collect();
    out.extend(crate::ssdo_a::AVariant::space().into_iter().map(Variant::A));
    out.extend(crate::ssdo_b::BVariant::space().into_iter().map(Variant::B));
    out.extend(crate::ssdo_c::CVariant::space().into_iter().map(Variant::C));
    out
}

/// The forms the planner (`crate::plan`) makes of the B and C spaces: [`planned_forms`] of
/// every B and C variant. `cargo xtask validate` checks them with [`all`].
pub fn planned() -> Vec<Variant> {
    let b = crate::ssdo_b::BVariant::space().into_iter().map(Variant::B);
    let c = crate::ssdo_c::CVariant::space().into_iter().map(Variant::C);
    b.chain(c).flat_map(|v| planned_forms(&v)).collect()
}

/// The forms the planner may run in place of one variant: without the colour tables or
/// colour blur (they read the plan's mean colour), for a white sun, both; and B's tree-scan
/// variants with single-tile lines. None for A and SAT variants.
pub fn planned_forms(v: &Variant) -> Vec<Variant> {
    use crate::ssdo_b::BVariant;
    use crate::ssdo_c::CVariant;
    let mut out = Vec::new();
    match *v {
        Variant::B(b) => {
            let plain = b.without_color();
            for v in [
                plain,
                BVariant { white: true, ..b },
                BVariant {
                    white: true,
                    ..plain
                },
            ] {
                out.push(Variant::B(v));
            }
            if b.sat.scan != ScanAlgorithm::Serial {
                out.push(Variant::B(BVariant {
                    sat: SatVariant {
                        single_tile: true,
                        ..b.sat
                    },
                    ..b
                }));
            }
        }
        Variant::C(c) => {
            for (color, white) in [(false, false), (true, true), (false, true)] {
                out.push(Variant::C(CVariant { color, white, ..c }));
            }
        }
        Variant::A(_) | Variant::Sat(_) => {}
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::limits::DeviceLimits;
    use std::collections::HashSet;

    #[test]
    fn space_is_large_unique_and_mostly_fits_lavapipe() {
        let all = sat_space();
        let names: HashSet<String> = all.iter().map(|v| v.name()).collect();
        assert_eq!(names.len(), all.len(), "names must be unique");
        let fits = all
            .iter()
            .filter(|v| v.check(&DeviceLimits::lavapipe()).is_ok())
            .count();
        assert!(fits >= 200, "only {fits} variants fit lavapipe");
        assert!(
            fits < all.len(),
            "some variants must be refused by lavapipe's limits"
        );
    }
}
