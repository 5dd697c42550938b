//! SSDO-A: variant -> template context -> WGSL, one module per pass.

use crate::error::CodegenError;
use crate::render::Module;
use ssdo_core::AVariant;

/// The templates of this method: `(name, text)`.
pub(crate) const TEMPLATES: &[(&str, &str)] = &[];

/// Renders every pass of an SSDO-A variant.
pub fn render(v: &AVariant) -> Result<Vec<Module>, CodegenError> {
    Err(CodegenError::Template {
        variant: v.name(),
        template: "ssdo_a",
        message: "SSDO-A templates are not written yet".into(),
    })
}
