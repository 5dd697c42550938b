//! Any method's pass from a `Variant`, and the `none` baseline, behind one type.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::gbuffer::GBufferViews;
use crate::pass::SsdoPass;
use crate::{ssdo_a::SsdoA, ssdo_b::SsdoB, ssdo_c::SsdoC};
use ssdo_core::{Method, Profile, Quality, Refusal, SsdoSettings, Variant};

/// A method's default variant on this context's kind of device (`None` for the baseline,
/// which has no passes); `ssdo_core::defaults` says why each kind gets what it gets.
pub fn default_variant(ctx: &GpuContext, method: Method) -> Option<Variant> {
    ssdo_core::default_variant(method, ctx.kind())
}

/// The method a variant belongs to, or `None` for a variant that is not a method (`sat-`).
pub fn method_of(variant: &Variant) -> Option<Method> {
    variant.ssdo_method()
}

/// Compiles and binds a method variant over a G-buffer.
pub fn create(
    ctx: &GpuContext,
    variant: &Variant,
    gbuffer: &GBufferViews,
) -> Result<Box<dyn SsdoPass>, GpuError> {
    Ok(match variant {
        Variant::A(v) => Box::new(SsdoA::new(ctx, *v, gbuffer)?),
        Variant::B(v) => Box::new(SsdoB::new(ctx, *v, gbuffer)?),
        Variant::C(v) => Box::new(SsdoC::new(ctx, *v, gbuffer)?),
        Variant::Sat(_) => {
            return Err(ctx.refused(
                variant,
                Refusal::new(
                    "method",
                    "sat",
                    "an SSDO method variant (ssdo-a-, ssdo-b-, ssdo-c-); SAT variants run with `ssdo sat`",
                ),
            ));
        }
    })
}

/// A pass and the settings to run it with.
pub type PassWithSettings = (Box<dyn SsdoPass>, SsdoSettings);

/// `method`'s quality preset on this context's kind of device, compiled and bound, with its
/// settings (`ssdo_core::quality`); `Ok(None)` where the method has no preset of that class
/// (`ssdo_core::quality::missing` says why). The settings' radius is the default: set the
/// scene's with [`SsdoSettings::with_scene_radius`].
pub fn create_preset(
    ctx: &GpuContext,
    method: Method,
    quality: Quality,
    gbuffer: &GBufferViews,
) -> Result<Option<PassWithSettings>, GpuError> {
    let Some(p) = ssdo_core::preset(method, quality, ctx.kind()) else {
        return Ok(None);
    };
    Ok(Some((create(ctx, &p.variant, gbuffer)?, p.settings)))
}

/// The pass and settings a tuned profile picks for `method` within `budget_ms` (the most
/// accurate entry when `None`); `Ok(None)` when the profile holds no entry of that method
/// within the budget. The settings' radius is the method default's: set the scene's with
/// [`SsdoSettings::with_scene_radius`].
pub fn create_from_profile(
    ctx: &GpuContext,
    profile: &Profile,
    method: Method,
    budget_ms: Option<f64>,
    gbuffer: &GBufferViews,
) -> Result<Option<PassWithSettings>, GpuError> {
    let Some(entry) = profile.pick(method.token(), budget_ms) else {
        return Ok(None);
    };
    let variant = Variant::parse(&entry.variant).map_err(|e| GpuError::Profile(e.to_string()))?;
    if method_of(&variant) != Some(method) {
        return Err(GpuError::Profile(format!(
            "the {method} entry names {}, not an SSDO-{} variant",
            entry.variant,
            method.token().to_uppercase()
        )));
    }
    let settings = entry.settings().map_err(GpuError::Profile)?;
    Ok(Some((create(ctx, &variant, gbuffer)?, settings)))
}
