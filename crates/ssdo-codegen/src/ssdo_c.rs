//! SSDO-C: variant -> template context -> WGSL, one module per pass.

use crate::error::CodegenError;
use crate::render::Module;
use ssdo_core::CVariant;

/// The templates of this method: `(name, text)`.
pub(crate) const TEMPLATES: &[(&str, &str)] = &[];

/// Renders every pass of an SSDO-C variant.
pub fn render(v: &CVariant) -> Result<Vec<Module>, CodegenError> {
    Err(CodegenError::Template {
        variant: v.name(),
        template: "ssdo_c",
        message: "SSDO-C templates are not written yet".into(),
    })
}
