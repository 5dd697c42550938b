//! Typed run-time errors.

/// What went wrong on the GPU side.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter at all.
    #[error("no GPU adapter found; {hint}")]
    NoAdapter {
        /// How to get one.
        hint: String,
    },
    /// `--adapter NAME` matched nothing.
    #[error("no adapter matches `{name}`; available: {available}")]
    UnknownAdapter {
        /// What was asked for.
        name: String,
        /// The adapters that exist.
        available: String,
    },
    /// The device could not be created.
    #[error("request_device failed on {adapter}: {message}")]
    RequestDevice {
        /// Adapter name.
        adapter: String,
        /// wgpu's message.
        message: String,
    },
    /// The variant does not fit this device.
    #[error("variant {variant} refused on {adapter}: {refusal}")]
    Refused {
        /// Variant name.
        variant: String,
        /// Adapter name.
        adapter: String,
        /// The broken constraint.
        refusal: ssdo_core::Refusal,
    },
    /// A size is zero or beyond a device limit.
    #[error("{what} = {value} is out of range: {limit}")]
    Size {
        /// Which size.
        what: &'static str,
        /// Its value.
        value: String,
        /// The limit it breaks.
        limit: String,
    },
    /// Shader generation failed.
    #[error(transparent)]
    Codegen(#[from] ssdo_codegen::CodegenError),
    /// wgpu reported a validation or out-of-memory error.
    #[error("wgpu error while {doing}: {message}")]
    Wgpu {
        /// What was being done.
        doing: String,
        /// wgpu's message.
        message: String,
    },
    /// A user's own shader (`--external FILE.wgsl`) could not be read, was rejected by naga or
    /// spirv-val, or breaks the binding interface of [`crate::external`].
    #[error("external shader {}: {reason}", path.display())]
    External {
        /// The shader file.
        path: std::path::PathBuf,
        /// What is wrong, with naga's or spirv-val's report where one of them refused it.
        reason: String,
    },
    /// A readback failed.
    /// A tuned profile that names something this build cannot run.
    #[error("profile: {0}")]
    Profile(String),
    #[error("reading back {what} failed: {message}")]
    Readback {
        /// What was read.
        what: &'static str,
        /// The cause.
        message: String,
    },
}
