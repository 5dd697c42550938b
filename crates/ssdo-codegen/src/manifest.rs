//! The shipped shader set: every curated variant's WGSL and SPIR-V, and `manifest.json`.

use crate::check::{check_module, short_hash, spirv_for};
use crate::error::CodegenError;
use crate::fixed::{FEATURES_WORKGROUP, render_features, render_gbuffer, render_mip};
use crate::render::{Module, render, render_copy};
use crate::spirv::validate;
use crate::spirv_val::{SpirvTarget, SpirvVal, bytemuck_words};
use serde::Serialize;
use ssdo_core::image_pass::IMAGE_WORKGROUP;
use ssdo_core::{InputSet, Storage, Variant};

/// The manifest written beside the shaders.
#[derive(Debug, Serialize)]
pub struct Manifest {
    /// What wrote it.
    pub generator: &'static str,
    /// One entry per curated variant, plus the copy kernels.
    pub variants: Vec<Entry>,
}

/// One variant in the manifest.
#[derive(Debug, Serialize)]
pub struct Entry {
    /// Stable name.
    pub name: String,
    /// Every knob (absent for the copy kernels).
    pub knobs: Option<Variant>,
    /// What a device must offer.
    pub requires: Requires,
    /// One file pair per pass.
    pub modules: Vec<FileEntry>,
}

/// Device requirements of a variant.
#[derive(Debug, Serialize)]
pub struct Requires {
    /// Invocations per workgroup.
    pub invocations_per_workgroup: u32,
    /// Bytes of workgroup memory.
    pub workgroup_storage_bytes: u32,
    /// Subgroup operations.
    pub subgroups: bool,
}

/// The files of one pass and how they validated.
#[derive(Debug, Serialize)]
pub struct FileEntry {
    /// Pass name.
    pub pass: &'static str,
    /// WGSL file name.
    pub wgsl: String,
    /// SPIR-V file name (written for `spirv_target`).
    pub spirv: String,
    /// Target environment of the SPIR-V file.
    pub spirv_target: &'static str,
    /// SHA-256 prefix of the WGSL.
    pub wgsl_hash: String,
    /// naga parse and validation passed.
    pub naga: bool,
    /// spirv-val passed for Vulkan 1.3 (SPIR-V 1.6).
    pub spirv_val_vulkan1_3: bool,
    /// spirv-val passed for the baseline target (`spirv_target`).
    pub spirv_val_baseline: bool,
}

/// A file of the shader set: its name inside `shaders/` and its bytes.
pub struct GeneratedFile {
    /// File name, relative to `shaders/`.
    pub name: String,
    /// Contents.
    pub bytes: Vec<u8>,
}

/// What a device must offer for a variant: the largest workgroup among its passes.
pub fn requires(v: &Variant) -> Requires {
    let image = IMAGE_WORKGROUP[0] * IMAGE_WORKGROUP[1];
    let sat = |s: &ssdo_core::SatVariant, at_least: u32| Requires {
        invocations_per_workgroup: s.workgroup_size().max(at_least),
        workgroup_storage_bytes: s.workgroup_bytes(),
        subgroups: s.scan == ssdo_core::ScanAlgorithm::Subgroup,
    };
    match v {
        Variant::Sat(s) => sat(s, 0),
        Variant::B(b) => sat(&b.sat, image),
        Variant::A(_) | Variant::C(_) => Requires {
            invocations_per_workgroup: image,
            workgroup_storage_bytes: 0,
            subgroups: false,
        },
    }
}

/// One entry of the shipped set: its name, its variant (none for the fixed passes), what it
/// requires of a device, and its modules.
struct Shipped {
    name: String,
    knobs: Option<Variant>,
    requires: Requires,
    modules: Vec<Module>,
}

/// The shipped set, in the order `shaders/` and the manifest list it: the `shaders` rows of
/// tests/cases/*.toml (and the SAT variant each B row builds with), the G-buffer passes,
/// the features pass and the copy kernels.
fn shipped() -> Result<Vec<Shipped>, CodegenError> {
    let mut out = Vec::new();
    let curated = ssdo_core::cases::curated().map_err(|e| CodegenError::Cases(e.to_string()))?;
    for v in curated {
        out.push(Shipped {
            name: v.name(),
            knobs: Some(v),
            requires: requires(&v),
            modules: render(&v)?,
        });
    }
    out.push(Shipped {
        name: "gbuffer".into(),
        knobs: None,
        requires: Requires {
            invocations_per_workgroup: IMAGE_WORKGROUP[0] * IMAGE_WORKGROUP[1],
            workgroup_storage_bytes: 0,
            subgroups: false,
        },
        modules: vec![render_gbuffer()?, render_mip()?],
    });
    out.push(Shipped {
        name: "features".into(),
        knobs: None,
        requires: Requires {
            invocations_per_workgroup: FEATURES_WORKGROUP * FEATURES_WORKGROUP,
            workgroup_storage_bytes: 4 * ssdo_core::features::TILE_WORDS as u32,
            subgroups: false,
        },
        modules: vec![render_features()?],
    });
    // The copy kernels: every input count and output kind.
    for storage in [Storage::Buffer, Storage::Texture] {
        for inputs in [InputSet::One, InputSet::Two] {
            let m = render_copy(inputs, storage)?;
            out.push(Shipped {
                name: m.variant.clone(),
                knobs: None,
                requires: Requires {
                    invocations_per_workgroup: 64,
                    workgroup_storage_bytes: 0,
                    subgroups: false,
                },
                modules: vec![m],
            });
        }
    }
    Ok(out)
}

/// Every module `shaders/` holds, in the order [`generate`] writes them. The snapshot test
/// compares their WGSL with the files.
pub fn shipped_modules() -> Result<Vec<Module>, CodegenError> {
    Ok(shipped()?.into_iter().flat_map(|s| s.modules).collect())
}

/// Generates the curated set in memory: WGSL, SPIR-V and the manifest. Fails on the first
/// module that does not validate.
pub fn generate(spirv_val: &SpirvVal) -> Result<Vec<GeneratedFile>, CodegenError> {
    let mut files = Vec::new();
    let mut entries = Vec::new();
    for Shipped {
        name,
        knobs,
        requires,
        modules,
    } in shipped()?
    {
        let mut out = Vec::new();
        for m in &modules {
            let report = check_module(m, Some(spirv_val));
            if !report.passed() {
                validate(m)?; // surfaces naga's own error when that is the cause
                return Err(CodegenError::SpirvValRejected {
                    variant: m.variant.clone(),
                    pass: m.pass.into(),
                    message: format!(
                        "vulkan1.3: {:?}; baseline: {:?}",
                        report.vulkan1_3, report.baseline
                    ),
                });
            }
            let target = SpirvTarget::baseline(m.subgroups);
            let words = spirv_for(m, target)?;
            let wgsl = format!("{}.wgsl", m.stem());
            let spirv = format!("{}.spv", m.stem());
            files.push(GeneratedFile {
                name: wgsl.clone(),
                bytes: m.wgsl.clone().into_bytes(),
            });
            files.push(GeneratedFile {
                name: spirv.clone(),
                bytes: bytemuck_words(&words),
            });
            out.push(FileEntry {
                pass: m.pass,
                wgsl,
                spirv,
                spirv_target: target.env(),
                wgsl_hash: short_hash(&m.wgsl),
                naga: true,
                spirv_val_vulkan1_3: true,
                spirv_val_baseline: true,
            });
        }
        entries.push(Entry {
            name,
            knobs,
            requires,
            modules: out,
        });
    }
    let manifest = Manifest {
        generator: "cargo xtask codegen (ssdo-codegen)",
        variants: entries,
    };
    let mut json = serde_json::to_string_pretty(&manifest).expect("manifest serialises");
    json.push('\n');
    files.push(GeneratedFile {
        name: "manifest.json".into(),
        bytes: json.into_bytes(),
    });
    Ok(files)
}
