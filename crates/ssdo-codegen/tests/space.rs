//! Every variant of the space either passes naga or is refused by a constraint with a reason:
//! nothing reaches naga and fails there.

use proptest::prelude::*;
use ssdo_codegen::{CodegenError, render, spirv};
use ssdo_core::space::sat_space;
use ssdo_core::{
    BankPadding, ColumnPass, InputSet, Precision, SatVariant, ScanAlgorithm, Storage, Variant,
};

fn naga_ok_or_refused(v: SatVariant) -> Result<(), String> {
    match render(&Variant::Sat(v)) {
        Err(CodegenError::Refused { refusal, .. }) => {
            // A refusal must say which knob, which value and which limit.
            if refusal.knob.is_empty() || refusal.value.is_empty() || refusal.limit.is_empty() {
                return Err(format!("{v}: empty refusal {refusal:?}"));
            }
            Ok(())
        }
        Err(e) => Err(format!("{v}: {e}")),
        Ok(mods) => {
            for m in &mods {
                spirv::validate(m).map_err(|e| e.to_string())?;
            }
            Ok(())
        }
    }
}

fn any_variant() -> impl Strategy<Value = SatVariant> {
    (
        prop_oneof![
            Just(32u32),
            Just(48),
            Just(64),
            Just(1000),
            Just(4096),
            1u32..20000
        ],
        prop_oneof![Just(1u32), Just(2), Just(3), Just(4), Just(8), Just(16)],
        prop_oneof![
            Just(ScanAlgorithm::Blelloch),
            Just(ScanAlgorithm::Raking),
            Just(ScanAlgorithm::Subgroup)
        ],
        prop_oneof![
            Just(BankPadding::None),
            (0u32..8).prop_map(|log_banks| BankPadding::Gems { log_banks })
        ],
        prop_oneof![Just(InputSet::One), Just(InputSet::Two)],
        prop_oneof![
            Just(Precision::F32),
            Just(Precision::F32Offset),
            Just(Precision::FixedU32)
        ],
        prop_oneof![Just(ColumnPass::Tree), Just(ColumnPass::Serial)],
        prop_oneof![Just(Storage::Buffer), Just(Storage::Texture)],
    )
        .prop_map(
            |(tile, per_invocation, scan, padding, inputs, precision, columns, storage)| {
                SatVariant {
                    tile,
                    per_invocation,
                    scan,
                    padding,
                    inputs,
                    precision,
                    columns,
                    storage,
                    ..SatVariant::default()
                }
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn any_knob_combination_validates_or_is_refused(v in any_variant()) {
        prop_assert!(naga_ok_or_refused(v).is_ok(), "{:?}", naga_ok_or_refused(v));
    }
}

#[test]
fn the_whole_enumerated_space_passes_naga() {
    let failures: Vec<String> = sat_space()
        .into_iter()
        .filter_map(|v| naga_ok_or_refused(v).err())
        .collect();
    assert!(
        failures.is_empty(),
        "{} failures, first: {}",
        failures.len(),
        failures.first().unwrap()
    );
}
