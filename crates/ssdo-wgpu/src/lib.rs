//! The run-time side: a wgpu context with the adapter's own limits, the SAT passes an engine
//! can embed, the copy kernel (the bandwidth floor), GPU timers and readback.
//!
//! Features: without `generate` (the default) the passes are built from the shipped modules
//! compiled into `ssdo-codegen` (every default on every kind of device and the planner's forms
//! of them; no template engine in the build), and any other variant is refused by name; with
//! `generate`, any variant of the space is rendered from the templates at run time. The crate
//! does not depend on `ssdo-scenes`: the raster pass takes `ssdo_core::{MeshData, SceneFrame}`.

pub mod blur;
pub mod context;
pub mod copy;
pub mod error;
pub mod external;
pub mod features;
pub mod gbuffer;
pub mod measure;
pub mod method_measure;
pub mod methods;
pub mod output;
pub mod pass;
pub mod planned;
pub mod raster;
pub mod readback;
pub mod sat;
pub mod ssdo_a;
pub mod ssdo_b;
pub mod ssdo_c;
pub mod stress;
pub mod texture;
pub mod timer;
pub mod util;

pub use context::{GpuContext, ShaderPath};
pub use copy::CopyPass;
pub use error::GpuError;
pub use external::{ExternalPass, ExternalShader};
pub use features::FeaturesPass;
pub use gbuffer::{GBuffer, GBufferViews};
pub use output::Output;
pub use pass::{SsdoPass, run_frame};
pub use planned::{PlannedFrame, PlannedPass};
pub use raster::{SceneRaster, rasterise};
pub use sat::SatPass;
pub use ssdo_core::{MeshData, SceneFrame};
pub use timer::Timer;
/// The wgpu this crate is built on, for callers that hold its textures.
pub use wgpu;
