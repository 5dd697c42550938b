//! The f64 references: the summed-area table's ([`sat`]) and each method's ([`a`], [`b`],
//! [`c`]), and [`run`], any method variant's reference by variant. What the methods share lives
//! in `crate::shading` (and the horizons' chords in `crate::chords`); no method's reference imports another's.

pub mod a;
pub mod b;
pub mod c;
pub mod sat;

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
        Variant::A(v) => Some(a::reference(data, params, v)),
        Variant::B(v) => Some(b::reference(data, params, v)),
        Variant::C(v) => Some(c::reference(data, params, v)),
        Variant::Sat(_) => None,
    }
}
