//! What runs is what was validated: on a Vulkan device with passthrough, every generated
//! compute module the pass API builds is handed to the driver as the exact SPIR-V words that
//! `cargo xtask validate` runs spirv-val on (`ssdo_codegen::check::spirv_for` at the module's
//! baseline target), and spirv-val accepts those words. Elsewhere the pass API compiles the
//! WGSL through wgpu and says so (`ssdo adapters`).

use crate::harness::GpuTest;
use ssdo_codegen::check::spirv_for;
use ssdo_codegen::{SpirvTarget, SpirvVal};
use ssdo_core::cases::{self, Family};
use ssdo_tests::REQUIRE;
use ssdo_wgpu::GpuContext;
use ssdo_wgpu::ShaderPath;
use ssdo_wgpu::util::Pipeline;

/// This module's GPU tests (`harness.rs`).
pub fn tests() -> Vec<GpuTest> {
    vec![crate::gpu_test!(
        the_pass_api_hands_the_device_the_validated_spirv
    )]
}

fn the_pass_api_hands_the_device_the_validated_spirv(ctx: &GpuContext) {
    let required = std::env::var_os(REQUIRE).is_some();
    eprintln!("{}: shaders: {}", ctx.name(), ctx.shaders.describe());
    if ctx.info.backend == wgpu::Backend::Vulkan && required {
        assert_eq!(
            ctx.shaders,
            ShaderPath::ValidatedSpirv,
            "Vulkan passes through"
        );
    }
    let spirv_val = match SpirvVal::locate() {
        Ok(v) => Some(v),
        Err(e) if required => panic!("{REQUIRE} is set but: {e}"),
        Err(e) => {
            eprintln!("not checking with spirv-val: {e}");
            None
        }
    };
    let mut modules = vec![
        ssdo_codegen::render_mip().unwrap(),
        ssdo_codegen::render_features().unwrap(),
    ];
    // The first case of every family (the default variant), B's SAT modules with it.
    for f in Family::ALL {
        let case = &cases::load(f).unwrap()[0];
        if case.variant.check(&ctx.limits).is_ok() {
            modules.extend(ssdo_codegen::render_with_tables(&case.variant).unwrap());
        }
    }
    for m in &modules {
        let p = Pipeline::new(ctx, &m.stem(), m);
        match ctx.shaders {
            ShaderPath::ValidatedSpirv => {
                let handed = p
                    .spirv()
                    .unwrap_or_else(|| panic!("{}: no SPIR-V", m.stem()));
                let target = SpirvTarget::baseline(m.subgroups);
                let validated = spirv_for(m, target).unwrap();
                assert_eq!(handed, validated.as_slice(), "{}", m.stem());
                if let Some(sv) = &spirv_val {
                    sv.validate(handed, target)
                        .unwrap_or_else(|e| panic!("{}: spirv-val: {e}", m.stem()));
                }
            }
            ShaderPath::Wgsl => assert!(p.spirv().is_none(), "{}", m.stem()),
        }
    }
    assert!(modules.len() >= 10, "only {} modules", modules.len());
}
