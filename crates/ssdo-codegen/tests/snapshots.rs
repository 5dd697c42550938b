//! Snapshots of the generated WGSL for a representative subset of the space: every value of
//! every knob appears at least once (checked below), each module a snapshot of its own.

use ssdo_codegen::{render, render_copy};
use ssdo_core::space::tiles;
use ssdo_core::{
    BankPadding, ColumnPass, InputSet, Precision, SatVariant, ScanAlgorithm, Storage, Variant,
};
use std::collections::HashSet;

fn subset() -> Vec<SatVariant> {
    use BankPadding::{Gems, None as NoPad};
    use ScanAlgorithm::*;
    let v = |tile, per_invocation, scan, padding, inputs, precision, columns, storage| SatVariant {
        tile,
        per_invocation,
        scan,
        padding,
        inputs,
        precision,
        columns,
        storage,
        ..SatVariant::default()
    };
    vec![
        v(
            64,
            2,
            Serial,
            NoPad,
            InputSet::One,
            Precision::F32Offset,
            ColumnPass::Serial,
            Storage::Buffer,
        ),
        v(
            128,
            4,
            Blelloch,
            Gems { log_banks: 3 },
            InputSet::Two,
            Precision::F32,
            ColumnPass::Tree,
            Storage::Texture,
        ),
        v(
            256,
            8,
            Raking,
            Gems { log_banks: 4 },
            InputSet::One,
            Precision::FixedU32,
            ColumnPass::Tree,
            Storage::Buffer,
        ),
        v(
            512,
            2,
            Blelloch,
            Gems { log_banks: 5 },
            InputSet::One,
            Precision::F32,
            ColumnPass::Tree,
            Storage::Buffer,
        ),
        v(
            1024,
            4,
            Subgroup,
            NoPad,
            InputSet::Two,
            Precision::FixedU32,
            ColumnPass::Serial,
            Storage::Texture,
        ),
        v(
            2048,
            8,
            Raking,
            NoPad,
            InputSet::Two,
            Precision::F32Offset,
            ColumnPass::Serial,
            Storage::Texture,
        ),
        v(
            4096,
            8,
            Subgroup,
            NoPad,
            InputSet::One,
            Precision::F32,
            ColumnPass::Tree,
            Storage::Buffer,
        ),
        v(
            8192,
            8,
            Serial,
            NoPad,
            InputSet::Two,
            Precision::FixedU32,
            ColumnPass::Serial,
            Storage::Texture,
        ),
    ]
}

#[test]
fn subset_covers_every_knob_value() {
    let s = subset();
    let tiles_seen: HashSet<u32> = s.iter().map(|v| v.tile).collect();
    assert!(
        tiles().all(|t| tiles_seen.contains(&t)),
        "a tile width is missing"
    );
    let count = |f: &dyn Fn(&SatVariant) -> String| s.iter().map(f).collect::<HashSet<_>>().len();
    assert_eq!(
        count(&|v| v.per_invocation.to_string()),
        ssdo_core::sat::PER_INVOCATION.len()
    );
    assert_eq!(count(&|v| format!("{:?}", v.scan)), 4);
    assert_eq!(
        count(&|v| format!("{:?}", v.padding)),
        1 + ssdo_core::sat::LOG_BANKS.len()
    );
    assert_eq!(count(&|v| format!("{:?}", v.inputs)), 2);
    assert_eq!(count(&|v| format!("{:?}", v.precision)), 3);
    assert_eq!(count(&|v| format!("{:?}", v.columns)), 2);
    assert_eq!(count(&|v| format!("{:?}", v.storage)), 2);
}

#[test]
fn generated_wgsl_snapshots() {
    for v in subset() {
        for m in render(&Variant::Sat(v)).unwrap() {
            insta::assert_snapshot!(m.stem(), m.wgsl);
        }
    }
    for inputs in [InputSet::One, InputSet::Two] {
        for storage in [Storage::Buffer, Storage::Texture] {
            let m = render_copy(inputs, storage).unwrap();
            insta::assert_snapshot!(m.stem(), m.wgsl);
        }
    }
}

/// The method passes: every value of every SSDO-A, B and C knob at least once (checked),
/// plus the G-buffer raster and mip passes.
fn method_subset() -> Vec<Variant> {
    use ssdo_core::{AVariant, BVariant, CVariant, Rotation};
    let b = BVariant::default();
    let b_space = BVariant::space();
    let blelloch = b_space
        .iter()
        .find(|v| v.sat.scan == ScanAlgorithm::Blelloch)
        .expect("a Blelloch SAT in the B space")
        .sat;
    vec![
        Variant::A(AVariant {
            samples: 4,
            rotation: Rotation::None,
            blur: 0,
        }),
        Variant::A(AVariant::default()),
        Variant::A(AVariant {
            samples: 32,
            rotation: Rotation::Hash,
            blur: 9,
        }),
        Variant::B(BVariant {
            layers: 1,
            mip: 0,
            sat: SatVariant {
                precision: Precision::F32,
                ..b.sat
            },
            ..BVariant::default()
        }),
        Variant::B(b),
        Variant::B(BVariant {
            layers: 8,
            mip: 2,
            sat: blelloch,
            ..BVariant::default()
        }),
        Variant::B(BVariant {
            layers: 2,
            sat: SatVariant {
                precision: Precision::F32Offset,
                ..b.sat
            },
            ..b
        }),
        Variant::C(CVariant {
            kernel: 3,
            mip: 0,
            edge_fix: false,
            ..CVariant::default()
        }),
        Variant::C(CVariant::default()),
        // The default at mip 1, the level the paper's "second mip level" may also mean.
        Variant::C(CVariant {
            mip: 1,
            ..CVariant::default()
        }),
        Variant::C(CVariant {
            kernel: 7,
            mip: 2,
            edge_fix: true,
            ..CVariant::default()
        }),
        Variant::C(CVariant {
            kernel: 9,
            mip: 1,
            edge_fix: false,
            ..CVariant::default()
        }),
        // The planner's forms: no colour tables / blur, a white sun, single-tile scans.
        Variant::B(BVariant {
            color: false,
            white: true,
            sat: SatVariant {
                inputs: ssdo_core::InputSet::One,
                ..b.sat
            },
            ..b
        }),
        Variant::B(BVariant {
            layers: 2,
            sat: SatVariant {
                single_tile: true,
                ..blelloch
            },
            ..b
        }),
        Variant::C(CVariant {
            color: false,
            white: true,
            ..CVariant::default()
        }),
    ]
}

#[test]
fn method_subset_covers_every_knob_value() {
    let vs = method_subset();
    let a: Vec<_> = vs
        .iter()
        .filter_map(|v| {
            if let Variant::A(a) = v {
                Some(*a)
            } else {
                None
            }
        })
        .collect();
    let b: Vec<_> = vs
        .iter()
        .filter_map(|v| {
            if let Variant::B(b) = v {
                Some(*b)
            } else {
                None
            }
        })
        .collect();
    let c: Vec<_> = vs
        .iter()
        .filter_map(|v| {
            if let Variant::C(c) = v {
                Some(*c)
            } else {
                None
            }
        })
        .collect();
    let distinct = |xs: Vec<String>| xs.into_iter().collect::<HashSet<_>>().len();
    assert_eq!(
        distinct(a.iter().map(|v| format!("{:?}", v.rotation)).collect()),
        3
    );
    assert_eq!(
        distinct(a.iter().map(|v| (v.blur > 0).to_string()).collect()),
        2
    );
    assert_eq!(
        distinct(b.iter().map(|v| v.layers.to_string()).collect()),
        ssdo_core::ssdo_b::LAYER_COUNTS.len()
    );
    assert_eq!(distinct(b.iter().map(|v| v.mip.to_string()).collect()), 3);
    assert_eq!(
        distinct(b.iter().map(|v| format!("{:?}", v.sat.precision)).collect()),
        Precision::ALL.len()
    );
    assert_eq!(
        distinct(c.iter().map(|v| v.kernel.to_string()).collect()),
        ssdo_core::ssdo_c::KERNELS.len()
    );
    assert_eq!(distinct(c.iter().map(|v| v.mip.to_string()).collect()), 3);
    assert_eq!(
        distinct(c.iter().map(|v| v.edge_fix.to_string()).collect()),
        2
    );
}

#[test]
fn method_wgsl_snapshots() {
    for v in method_subset() {
        for m in render(&v).unwrap() {
            insta::assert_snapshot!(m.stem(), m.wgsl);
        }
    }
    for m in [
        ssdo_codegen::render_gbuffer().unwrap(),
        ssdo_codegen::render_mip().unwrap(),
        ssdo_codegen::render_features().unwrap(),
    ] {
        insta::assert_snapshot!(m.stem(), m.wgsl);
    }
}
