//! Vocabulary of the SSDO toolkit: the variant space, its constraints, device limits and
//! CPU f64 references. No GPU dependency: everything here runs and tests on any machine.

pub mod error;
pub mod limits;
pub mod reference;
pub mod sat;
pub mod space;
pub mod uniforms;
pub mod variant;

pub use error::{ParseError, Refusal};
pub use limits::DeviceLimits;
pub use sat::{BankPadding, ColumnPass, InputSet, Precision, SatVariant, ScanAlgorithm, Storage};
pub use variant::Variant;
