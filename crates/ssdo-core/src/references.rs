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
        Variant::A(v) => Some(Ok(crate::reference_a::reference(params, data, v))),
        Variant::B(v) => Some(crate::reference_b::ssdo_b(data, params, v)),
        Variant::C(v) => Some(crate::reference_c::ssdo_c(data, params, v)),
        Variant::Sat(_) => None,
    }
}
