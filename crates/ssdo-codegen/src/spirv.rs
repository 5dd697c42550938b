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
    let fail = |message: String| CodegenError::Naga {
        variant: m.variant.clone(),
        pass: m.pass.into(),
        message,
    };
    let module = naga::front::wgsl::parse_str(&m.wgsl)
        .map_err(|e| fail(e.emit_to_string_with_path(&m.wgsl, &path)))?;
    // pack2x16float (the f16 outputs) is WebGPU core; naga gates it for old GL targets only.
    let mut caps = Capabilities::SHADER_FLOAT16_IN_FLOAT32;
    if m.subgroups {
        caps |= Capabilities::SUBGROUP;
    }
    let mut validator = Validator::new(ValidationFlags::all(), caps);
    if m.subgroups {
        validator
            .subgroup_stages(ShaderStages::COMPUTE)
            .subgroup_operations(SubgroupOperationSet::BASIC | SubgroupOperationSet::ARITHMETIC);
    }
    let info = validator
        .validate(&module)
        .map_err(|e| fail(e.emit_to_string_with_path(&m.wgsl, &path)))?;
    Ok(Validated { module, info })
}

/// Writes SPIR-V for a target, with fixed writer flags so the output does not depend on how
/// naga itself was compiled.
pub fn write(m: &Module, v: &Validated, target: SpirvTarget) -> Result<Vec<u32>, CodegenError> {
    let options = naga::back::spv::Options {
        lang_version: target.spirv_version(),
        flags: naga::back::spv::WriterFlags::empty(),
        ..Default::default()
    };
    let pipeline = naga::back::spv::PipelineOptions {
        shader_stage: naga::ShaderStage::Compute,
        entry_point: m.entry.into(),
    };
    // Compute passes are written for their one entry point; the raster module keeps both stages.
    let pipeline = (m.entry == "main").then_some(&pipeline);
    naga::back::spv::write_vec(&v.module, &v.info, &options, pipeline).map_err(|e| {
        let (a, b) = target.spirv_version();
        CodegenError::Spirv {
            variant: m.variant.clone(),
            pass: m.pass.into(),
            version: format!("{a}.{b}"),
            message: e.to_string(),
        }
    })
}
