//! The pass API reads tuned profiles: `methods::create_from_profile` builds the entry's
//! variant with its settings, picks by budget, answers `None` where the profile has nothing,
//! and refuses an entry naming another method's variant.

use crate::harness::GpuTest;
use ssdo_core::{CVariant, Method, Profile, ProfileEntry, SsdoSettings, Variant};
use ssdo_tests::test_seed;
use ssdo_wgpu::GpuContext;
use ssdo_wgpu::{GBuffer, GpuError, methods};
use std::collections::BTreeMap;

/// This module's GPU tests (`harness.rs`).
pub fn tests() -> Vec<GpuTest> {
    vec![crate::gpu_test!(
        create_from_profile_builds_the_pick_within_the_budget
    )]
}

fn entry(method: &str, ms: f64, flip: f64, variant: &str, radius_scale: f32) -> ProfileEntry {
    ProfileEntry {
        method: method.into(),
        gpu_ms: ms,
        final_flip: flip,
        variant: variant.into(),
        settings: BTreeMap::from([("radius_scale".to_string(), radius_scale)]),
    }
}

fn create_from_profile_builds_the_pick_within_the_budget(ctx: &GpuContext) {
    let data = ssdo_core::gbuffer::hostile(40, 24, test_seed());
    let g = GBuffer::new(ctx, 40, 24).unwrap();
    g.upload(ctx, &data).unwrap();
    let fast = CVariant::space()[0];
    let slow = CVariant::default();
    assert_ne!(fast, slow);
    let p = Profile {
        version: ssdo_core::profile::PROFILE_VERSION,
        adapter: ctx.name().into(),
        scenes: vec!["cornell".into()],
        size: [40, 24],
        command: "test".into(),
        entries: vec![
            entry("c", 1.0, 0.05, &fast.name(), 0.7),
            entry("c", 3.0, 0.04, &slow.name(), 1.9),
            entry("b", 1.0, 0.05, &slow.name(), 1.0),
        ],
    };
    let (pass, s) = methods::create_from_profile(ctx, &p, Method::C, None, g.views())
        .unwrap()
        .expect("a C entry");
    assert_eq!(
        pass.variant_name(),
        slow.name(),
        "no budget: the most accurate"
    );
    assert_eq!(s.radius_scale, 1.9);
    assert_eq!(
        s.edge_threshold,
        SsdoSettings::for_method(Method::C).edge_threshold
    );
    let (pass, s) = methods::create_from_profile(ctx, &p, Method::C, Some(2.0), g.views())
        .unwrap()
        .expect("within 2 ms");
    assert_eq!(pass.variant_name(), Variant::C(fast).name());
    assert_eq!(s.radius_scale, 0.7);
    assert!(
        methods::create_from_profile(ctx, &p, Method::C, Some(0.5), g.views())
            .unwrap()
            .is_none()
    );
    assert!(
        methods::create_from_profile(ctx, &p, Method::A, None, g.views())
            .unwrap()
            .is_none()
    );
    match methods::create_from_profile(ctx, &p, Method::B, None, g.views()) {
        Err(GpuError::Profile(m)) => assert!(m.contains(&slow.name()), "{m}"),
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("a C variant under b was accepted"),
    }
}
