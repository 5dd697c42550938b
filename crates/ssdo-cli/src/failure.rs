//! The error every command returns, and the exit code it maps to.

use ssdo_wgpu::GpuError;

/// An error and the exit code it maps to.
pub struct Failure {
    pub code: u8,
    pub message: String,
}

impl Failure {
    /// Bad input from the user: exit code 2.
    pub fn input(message: impl ToString) -> Self {
        Failure {
            code: 2,
            message: message.to_string(),
        }
    }
}

impl From<GpuError> for Failure {
    fn from(e: GpuError) -> Self {
        let code = match e {
            GpuError::NoAdapter { .. } => 3,
            GpuError::UnknownAdapter { .. }
            | GpuError::Refused { .. }
            | GpuError::Size { .. }
            | GpuError::External { .. }
            | GpuError::Profile(_) => 2,
            _ => 1,
        };
        Failure {
            code,
            message: e.to_string(),
        }
    }
}
