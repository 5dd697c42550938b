//! The knob space: every variant worth generating, and the curated set shipped in `shaders/`.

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

/// The forms the planner (`crate::plan`) makes of the B and C spaces: without the colour
/// tables or colour blur (they read the plan's mean colour), for a white sun, both; and B's
/// tree-scan variants with single-tile lines. `cargo xtask validate` checks them with
/// [`all`].
pub fn planned() -> Vec<Variant> {
    use crate::ssdo_b::BVariant;
    use crate::ssdo_c::CVariant;
    let mut out = Vec::new();
    for b in BVariant::space() {
        let plain = BVariant {
            color: false,
            sat: SatVariant {
                inputs: InputSet::One,
                ..b.sat
            },
            ..b
        };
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
    for c in CVariant::space() {
        for (color, white) in [(false, false), (true, true), (false, true)] {
            out.push(Variant::C(CVariant { color, white, ..c }));
        }
    }
    out
}

/// The curated method variants: each method's default preset, plus the layer counts the
/// pictures compare (B with 1 layer shows StatVO's halos) and the blur-free A.
pub fn curated_methods() -> Vec<Variant> {
    use crate::ssdo_a::AVariant;
    use crate::ssdo_b::BVariant;
    use crate::ssdo_c::CVariant;
    vec![
        Variant::A(AVariant::default()),
        Variant::A(AVariant {
            blur: 0,
            ..AVariant::default()
        }),
        Variant::B(BVariant::default()),
        Variant::B(BVariant {
            layers: 1,
            ..BVariant::default()
        }),
        Variant::C(CVariant::default()),
        // What the planner makes of the defaults for a grey scene under a white sun.
        Variant::B(BVariant {
            color: false,
            white: true,
            sat: SatVariant {
                inputs: InputSet::One,
                ..BVariant::default().sat
            },
            ..BVariant::default()
        }),
        Variant::C(CVariant {
            color: false,
            white: true,
            ..CVariant::default()
        }),
    ]
}

/// The curated set written to `shaders/`: the default, the paper's configuration (fixed and
/// as its code ran), and the variants that won somewhere, in each precision mode.
pub fn curated() -> Vec<Variant> {
    let base = SatVariant::default();
    let mut out = Vec::new();
    let shapes = [
        // The default: portable (fits WebGPU's default limits).
        base,
        // The paper's scheme: Blelloch, 2 per invocation, tile 512, padded, tree columns.
        SatVariant {
            tile: 512,
            per_invocation: 2,
            scan: ScanAlgorithm::Blelloch,
            padding: BankPadding::Gems { log_banks: 4 },
            columns: ColumnPass::Tree,
            ..base
        },
        // The paper's code as it ran: its padding macro evaluated to zero.
        SatVariant {
            tile: 512,
            per_invocation: 2,
            scan: ScanAlgorithm::Blelloch,
            padding: BankPadding::None,
            columns: ColumnPass::Tree,
            ..base
        },
        // Raking: workgroup memory independent of elements per invocation; wide tiles.
        SatVariant {
            tile: 1024,
            per_invocation: 4,
            scan: ScanAlgorithm::Raking,
            ..base
        },
        SatVariant {
            tile: 4096,
            per_invocation: 8,
            scan: ScanAlgorithm::Raking,
            ..base
        },
        // Subgroup scan where the device has subgroups.
        SatVariant {
            tile: 1024,
            per_invocation: 4,
            scan: ScanAlgorithm::Subgroup,
            ..base
        },
        // Texture output: no storage-binding size limit (4096x4096 and beyond).
        SatVariant {
            storage: Storage::Texture,
            ..base
        },
    ];
    for shape in shapes {
        for precision in Precision::ALL {
            for inputs in [InputSet::One, InputSet::Two] {
                out.push(Variant::Sat(SatVariant {
                    precision,
                    inputs,
                    ..shape
                }));
            }
        }
    }
    out.extend(curated_methods());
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

    #[test]
    fn curated_variants_are_structurally_valid_and_unique() {
        let c = curated();
        let names: HashSet<String> = c.iter().map(|v| v.name()).collect();
        assert_eq!(names.len(), c.len());
        for v in &c {
            v.check_structure().unwrap();
        }
    }
}
