//! Any method variant's f64 reference, by variant.

use crate::gbuffer::GBufferData;
use crate::{MethodOutput, Refusal, SsdoParams, Variant};

/// Runs the f64 reference of a method variant on a read-back G-buffer with the frame's
/// uniforms. `None` for variants that are not methods (`sat-`); a refusal when the G-buffer
/// cannot hold the variant (e.g. too few mip levels).
pub fn run(
    variant: &Variant,
    data: &GBufferData,
    params: &SsdoParams,
) -> Option<Result<MethodOutput, Refusal>> {
    match variant {
        Variant::A(v) => Some(crate::reference_a::reference(data, params, v)),
        Variant::B(v) => Some(crate::reference_b::reference(data, params, v)),
        Variant::C(v) => Some(crate::reference_c::reference(data, params, v)),
        Variant::Sat(_) => None,
    }
}
