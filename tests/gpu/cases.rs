//! Every `gpu` row of `tests/cases/*.toml` on the GPU against its f64 reference, at each of
//! its sizes, on synthetic G-buffers drawn from the test's seed (fixed per test, printed; replay it with
//! `SSDO_TEST_SEED`). Adding a row to a case file is enough for it to run here.
//!
//! Methods: `ssdo_tests::check_method`, under the variant's `ssdo_core::Bounds` (each
//! method's module docs in ssdo_{a,b,c}.rs say why its bounds are what they are), and the
//! comparison must not be vacuous: the reference shows occlusion somewhere. SAT variants: the
//! largest absolute error of box averages over 2,048 random boxes, every channel, within
//! `ssdo_core::reference::sat::box_tolerance` for the precision (half a step for u32 fixed point,
//! the a priori f32 rounding bound otherwise). Under `SSDO_REQUIRE_ADAPTER=1` a row the adapter
//! refuses fails; otherwise it is named as refused and skipped.

use crate::harness::GpuTest;
use ssdo_core::Variant;
use ssdo_core::cases::{self, Family};
use ssdo_core::gbuffer::synthetic_frame;
use ssdo_tests::{REQUIRE, check_method, synthetic_gbuffer, test_seed};
use ssdo_wgpu::GpuContext;
use ssdo_wgpu::measure::{MeasureOptions, measure};

/// This module's GPU tests (`harness.rs`).
pub fn tests() -> Vec<GpuTest> {
    vec![
        crate::gpu_test!(ssdo_a_cases_match_the_f64_reference),
        crate::gpu_test!(ssdo_b_cases_match_the_f64_reference),
        crate::gpu_test!(ssdo_c_cases_match_the_f64_reference),
        crate::gpu_test!(every_default_with_its_fitted_settings_matches_the_f64_reference),
        crate::gpu_test!(sat_cases_match_the_f64_reference),
    ]
}

/// Whether the adapter runs `v`: a refusal is printed, and fails the test under
/// `SSDO_REQUIRE_ADAPTER=1` (the adapter CI runs on claims every case).
fn runs(ctx: &GpuContext, v: &Variant) -> bool {
    match v.check(&ctx.limits) {
        Ok(()) => true,
        Err(refusal) if std::env::var_os(REQUIRE).is_some() => {
            panic!("{v} refused on {}: {refusal}", ctx.name())
        }
        Err(refusal) => {
            eprintln!("{v}: refused on {}, not run: {refusal}", ctx.name());
            false
        }
    }
}

fn method_cases(ctx: &GpuContext, family: Family) {
    let seed = test_seed();
    let rows = cases::gpu(family).unwrap_or_else(|e| panic!("{e}"));
    assert!(!rows.is_empty(), "{}: no gpu case", family.path());
    for case in rows {
        if !runs(ctx, &case.variant) {
            continue;
        }
        for &(w, h) in &case.sizes {
            let (g, data) = synthetic_gbuffer(ctx, w, h, seed ^ ((w as u64) << 16 | h as u64));
            let (_, want, _) = check_method(
                ctx,
                &g,
                &data,
                &synthetic_frame(w, h),
                &case.variant,
                &format!("{} ({})", family.path(), case.why),
            );
            let occluded = want.color.iter().filter(|c| c[3] < 0.999).count();
            assert!(
                occluded > 0,
                "{}: no occlusion in the reference",
                case.variant
            );
        }
    }
}

fn ssdo_a_cases_match_the_f64_reference(ctx: &GpuContext) {
    method_cases(ctx, Family::A);
}

fn ssdo_b_cases_match_the_f64_reference(ctx: &GpuContext) {
    method_cases(ctx, Family::B);
}

fn ssdo_c_cases_match_the_f64_reference(ctx: &GpuContext) {
    method_cases(ctx, Family::C);
}

/// Each method's default variant with the settings it ships with (`SsdoSettings::for_method`:
/// A's `far_side` and thickness, B's and C's fitted reach, C's normal-weighted blur), which
/// the case rows (run at the unfitted defaults) leave out. Not vacuous: for A, the fitted far
/// side changes the reference's bounce on the synthetic scene.
fn every_default_with_its_fitted_settings_matches_the_f64_reference(ctx: &GpuContext) {
    use ssdo_core::{DeviceKind, Method, SsdoParams, SsdoSettings, default_variant};
    let seed = test_seed();
    for method in [Method::A, Method::B, Method::C] {
        let v = default_variant(method, DeviceKind::Cpu).expect("a method");
        let settings = SsdoSettings::for_method(method);
        for (w, h) in [(64, 48), (45, 31)] {
            let (g, data) = synthetic_gbuffer(ctx, w, h, seed ^ ((w as u64) << 16 | h as u64));
            let params = SsdoParams::new(&synthetic_frame(w, h), &settings);
            let label = format!("{method:?} fitted");
            let (_, want, _) = ssdo_tests::check_method_with(ctx, &g, &data, &params, &v, &label);
            let occluded = want.color.iter().filter(|c| c[3] < 0.999).count();
            assert!(occluded > 0, "{v}: no occlusion in the reference");
            if method == Method::A {
                let near = SsdoParams::new(
                    &synthetic_frame(w, h),
                    &SsdoSettings {
                        far_side: 0.0,
                        ..settings
                    },
                );
                let own = ssdo_core::reference::run(&v, &data, &near)
                    .expect("a method variant")
                    .expect("the reference runs");
                assert_ne!(own.indirect, want.indirect, "{v}: far_side changed nothing");
            }
        }
    }
}

fn sat_cases_match_the_f64_reference(ctx: &GpuContext) {
    let rows = cases::gpu(Family::Sat).unwrap_or_else(|e| panic!("{e}"));
    let mut failures = Vec::new();
    let mut ran = 0;
    for case in rows {
        let Variant::Sat(v) = case.variant else {
            unreachable!("the SAT file holds SAT variants (cases::parse checks)")
        };
        if !runs(ctx, &case.variant) {
            continue;
        }
        for (k, &(w, h)) in case.sizes.iter().enumerate() {
            let opts = MeasureOptions {
                seed: 0xC0FFEE + k as u64,
                warmup: 0,
                repeats: 1,
                boxes: 2048,
            };
            let m = measure(ctx, v, w, h, &opts).unwrap_or_else(|e| panic!("{v} at {w}x{h}: {e}"));
            ran += 1;
            eprintln!(
                "{v} at {w}x{h}: max {:.3e}, {:.2} of its box's tolerance",
                m.error.max_abs, m.error.max_over_tolerance
            );
            // A NaN makes max_over_tolerance infinite, so it fails too.
            if !m.error.within_tolerance() {
                failures.push(format!(
                    "{v} at {w}x{h} ({}): max {:.3e}, {:.2} of its tolerance",
                    case.why, m.error.max_abs, m.error.max_over_tolerance
                ));
            }
        }
    }
    assert!(ran > 0, "no SAT case ran");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
