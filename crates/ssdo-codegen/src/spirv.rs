//! naga: parse and validate generated WGSL, then write SPIR-V for a Vulkan target.

use crate::error::CodegenError;
use crate::render::Module;
use crate::spirv_val::SpirvTarget;
use naga::valid::{
    Capabilities, ModuleInfo, ShaderStages, SubgroupOperationSet, ValidationFlags, Validator,
};

/// A module naga has parsed and validated.
pub struct Validated {
    /// The IR.
    pub module: naga::Module,
    /// naga's analysis.
    pub info: ModuleInfo,
}

/// Parses and validates WGSL; errors carry the variant, the pass and naga's span report.
pub fn validate(m: &Module) -> Result<Validated, CodegenError> {
    let path = format!("{}.wgsl", m.stem());
    parse_and_validate(&m.wgsl, &path, m.subgroups).map_err(|message| CodegenError::Naga {
        variant: m.variant.clone(),
        pass: m.pass.into(),
        message,
    })
}

/// Parses and validates WGSL text with the capabilities every module gets (and subgroup
/// operations in compute when `subgroups`); `Err` is naga's report with its spans shown
/// against `path`. What [`validate`] runs; also for shaders that are not generated (a user's
/// own, `ssdo_wgpu::external`).
pub fn parse_and_validate(wgsl: &str, path: &str, subgroups: bool) -> Result<Validated, String> {
    let module =
        naga::front::wgsl::parse_str(wgsl).map_err(|e| e.emit_to_string_with_path(wgsl, path))?;
    // pack2x16float (the f16 outputs) is WebGPU core; naga gates it for old GL targets only.
    let mut caps = Capabilities::SHADER_FLOAT16_IN_FLOAT32;
    if subgroups {
        caps |= Capabilities::SUBGROUP;
    }
    let mut validator = Validator::new(ValidationFlags::all(), caps);
    if subgroups {
        validator
            .subgroup_stages(ShaderStages::COMPUTE)
            .subgroup_operations(SubgroupOperationSet::BASIC | SubgroupOperationSet::ARITHMETIC);
    }
    let info = validator
        .validate(&module)
        .map_err(|e| e.emit_to_string_with_path(wgsl, path))?;
    Ok(Validated { module, info })
}

/// Writes SPIR-V for a target, with fixed writer flags so the output does not depend on how
/// naga itself was compiled.
pub fn write(m: &Module, v: &Validated, target: SpirvTarget) -> Result<Vec<u32>, CodegenError> {
    // Compute passes are written for their one entry point; the raster module keeps both stages.
    let entry = (m.entry == "main").then_some(m.entry);
    write_words(v, target, entry).map_err(|message| {
        let (a, b) = target.spirv_version();
        CodegenError::Spirv {
            variant: m.variant.clone(),
            pass: m.pass.into(),
            version: format!("{a}.{b}"),
            message,
        }
    })
}

/// SPIR-V of a validated module for a target (what [`write()`] runs): with `entry`, only that
/// compute entry point; without, every entry point. `Err` is naga's message.
pub fn write_words(
    v: &Validated,
    target: SpirvTarget,
    entry: Option<&str>,
) -> Result<Vec<u32>, String> {
    let options = naga::back::spv::Options {
        lang_version: target.spirv_version(),
        flags: naga::back::spv::WriterFlags::empty(),
        ..Default::default()
    };
    let pipeline = entry.map(|e| naga::back::spv::PipelineOptions {
        shader_stage: naga::ShaderStage::Compute,
        entry_point: e.into(),
    });
    naga::back::spv::write_vec(&v.module, &v.info, &options, pipeline.as_ref())
        .map_err(|e| e.to_string())
}
