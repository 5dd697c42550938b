//! Vocabulary of the SSDO toolkit: the variant space, its constraints, device limits and
//! CPU f64 references. No GPU dependency: everything here runs and tests on any machine.

pub mod cases;
pub mod error;
pub mod features;
pub mod gbuffer;
pub mod image_pass;
pub mod limits;
pub mod method;
pub mod output;
pub mod passes;
pub mod plan;
pub mod profile;
pub mod projection;
pub mod reference;
pub mod reference_a;
pub mod reference_b;
pub mod reference_c;
pub mod references;
pub mod region;
pub mod sat;
pub mod settings;
pub mod space;
pub mod ssdo_a;
pub mod ssdo_b;
pub mod ssdo_c;
pub mod statvo;
pub mod stress;
pub mod truth;
pub mod tuning;
pub mod uniforms;
pub mod variant;

pub use error::{ParseError, Refusal};
pub use limits::DeviceLimits;
pub use method::Method;
pub use output::{Bounds, MethodOutput, OutputError};
pub use passes::{APass, BPass, CPass, SatLines};
pub use profile::{Profile, ProfileEntry};
pub use projection::Projection;
pub use region::Region;
pub use sat::{BankPadding, ColumnPass, InputSet, Precision, SatVariant, ScanAlgorithm, Storage};
pub use settings::{FrameInfo, SsdoParams, SsdoSettings};
pub use ssdo_a::{AVariant, Rotation};
pub use ssdo_b::BVariant;
pub use ssdo_c::CVariant;
pub use tuning::{MethodSettings, RANGES, SettingRange};
pub use variant::Variant;
