//! Typed codegen errors; each names the variant and pass it came from.

/// What went wrong while generating or checking a shader.
#[derive(Debug, thiserror::Error)]
pub enum CodegenError {
    /// The variant breaks a constraint (nothing was generated).
    #[error("variant {variant} refused: {refusal}")]
    Refused {
        /// Variant name.
        variant: String,
        /// The constraint it breaks.
        refusal: ssdo_core::Refusal,
    },
    /// A case file under `tests/cases/` does not parse (it names the file and row).
    #[error("case file: {0}")]
    Cases(String),
    /// A template failed to render.
    #[error("template {template} failed for {variant}: {message}")]
    Template {
        /// Variant name.
        variant: String,
        /// Template file.
        template: &'static str,
        /// tera's message, with its cause chain.
        message: String,
    },
    /// This build has no template engine (`generate` feature off) and the module is not
    /// among the prebuilt ones (the curated set in `shaders/`).
    #[error(
        "{variant} ({pass} pass, template {template}) is not prebuilt: only the curated \
         variants in shaders/ are compiled in; enable the `generate` feature (ssdo-wgpu's or \
         ssdo-codegen's) to generate other variants at run time"
    )]
    NotPrebuilt {
        /// Variant name.
        variant: String,
        /// Pass name.
        pass: &'static str,
        /// The template that would render it.
        template: &'static str,
    },
    /// naga rejected the generated WGSL (parse or validation); the message shows the span.
    #[error("naga rejected {variant} ({pass} pass):\n{message}")]
    Naga {
        /// Variant name.
        variant: String,
        /// Pass name.
        pass: String,
        /// naga's report with the source span.
        message: String,
    },
    /// naga could not write SPIR-V.
    #[error("SPIR-V output failed for {variant} ({pass} pass, SPIR-V {version}): {message}")]
    Spirv {
        /// Variant name.
        variant: String,
        /// Pass name.
        pass: String,
        /// SPIR-V version, e.g. `1.6`.
        version: String,
        /// naga's message.
        message: String,
    },
    /// `spirv-val` rejected the SPIR-V naga wrote.
    #[error("spirv-val rejected {variant} ({pass} pass): {message}")]
    SpirvValRejected {
        /// Variant name.
        variant: String,
        /// Pass name.
        pass: String,
        /// spirv-val's report for each target.
        message: String,
    },
    /// `spirv-val` is not installed.
    #[error("spirv-val not found: {hint}")]
    SpirvValMissing {
        /// How to get it.
        hint: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}
