//! The run-time side: a wgpu context with the adapter's own limits, the SAT passes an engine
//! can embed, the copy kernel (the bandwidth floor), GPU timers and readback.

pub mod context;
pub mod copy;
pub mod error;
pub mod measure;
pub mod readback;
pub mod sat;
pub mod texture;
pub mod timer;

pub use context::GpuContext;
pub use copy::CopyPass;
pub use error::GpuError;
pub use sat::SatPass;
pub use timer::Timer;
