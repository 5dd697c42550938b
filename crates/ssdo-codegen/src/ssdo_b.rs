//! SSDO-B: variant -> template context -> WGSL, one module per pass.

use crate::error::CodegenError;
use crate::render::Module;
use ssdo_core::BVariant;

/// The templates of this method: `(name, text)`.
pub(crate) const TEMPLATES: &[(&str, &str)] = &[];

/// Renders every pass of an SSDO-B variant.
pub fn render(v: &BVariant) -> Result<Vec<Module>, CodegenError> {
    Err(CodegenError::Template {
        variant: v.name(),
        template: "ssdo_b",
        message: "SSDO-B templates are not written yet".into(),
    })
}
