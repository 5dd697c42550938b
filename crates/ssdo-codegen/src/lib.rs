//! Code generation: tera templates to WGSL for each variant's passes, naga parsing and
//! validation, SPIR-V output, `spirv-val`, and the manifest of the shipped shader set.
//!
//! Without the `generate` feature (on by default) there is no tera: `render` hands out the
//! shipped modules compiled into the library ([`prebuilt`]) and refuses any other variant.

pub mod bindings;
mod blur;
pub mod check;
pub mod error;
pub mod fixed;
pub mod manifest;
pub mod prebuilt;
pub mod render;
pub mod spirv;
pub mod spirv_val;
pub mod ssdo_a;
pub mod ssdo_b;
pub mod ssdo_c;
#[cfg(feature = "generate")]
mod templates;

pub use bindings::{Binding, Bindings, Resource, Sample, StorageFormat};
pub use check::{ModuleReport, VariantReport, check_all, check_variant, code_hash};
pub use error::CodegenError;
pub use fixed::{FEATURES_WORKGROUP, render_features, render_gbuffer, render_mip};
/// The naga this crate parses and validates with, for callers that read its IR.
pub use naga;
pub use render::{
    Module, module_hashes, render, render_copy, render_template, render_with_tables,
    variant_code_hash,
};
pub use spirv_val::{SpirvTarget, SpirvVal};
