//! The geometry-aware separable blur SSDO-A and SSDO-B share (`templates/ssdo_a_blur.wgsl.tera`,
//! mirrored by `ssdo_core::shading::blur_pass_strided`): one context for both methods, which
//! differ only in what the context says (strided taps, the compose that ends the vertical pass).

use crate::bindings::Bindings;
use crate::error::CodegenError;
use crate::render::{Consts, Module, f32_literal, render_template};
use serde::Serialize;
use ssdo_core::image_pass::IMAGE_WORKGROUP;
use ssdo_core::settings::SsdoParams;
use ssdo_core::shading::blur_weights;
use ssdo_core::uniforms::{UniformBlock, WgslConst};

/// How the vertical pass turns the blurred value `v` into the output.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Compose {
    /// The snippet that defines the compose (and the sky's store).
    pub template: &'static str,
    /// Its call on the blurred value `v` of pixel `id.xy`.
    pub call: &'static str,
}

/// One method's blur: its taps and how it ends.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Blur {
    /// Taps (odd; 0: no blur).
    pub taps: u32,
    /// Taps lie `blur_stride(z)` pixels apart (`ssdo_core::reference::b::blur_stride`)
    /// instead of side by side.
    pub strided: bool,
    /// The vertical pass's compose.
    pub compose: Compose,
    /// The white-sun knob, which a compose that shades reads.
    pub white: bool,
}

/// What the blur template reads.
#[derive(Serialize)]
struct BlurContext {
    name: String,
    pass: &'static str,
    params: String,
    wg_x: u32,
    wg_y: u32,
    blur: u32,
    horizontal: bool,
    weights: Vec<String>,
    white: bool,
    strided: bool,
    /// The vertical pass's compose snippet, rendered; empty in the horizontal pass.
    compose: String,
    compose_call: &'static str,
    consts: Consts,
}

/// Renders one pass of `blur` (`horizontal`: along rows) for variant `name`.
pub(crate) fn render(
    blur: Blur,
    name: &str,
    pass: &'static str,
    horizontal: bool,
    bindings: Bindings,
) -> Result<Module, CodegenError> {
    let mut ctx = BlurContext {
        name: name.into(),
        pass,
        params: SsdoParams::wgsl(),
        wg_x: IMAGE_WORKGROUP[0],
        wg_y: IMAGE_WORKGROUP[1],
        blur: blur.taps,
        horizontal,
        weights: blur_weights(blur.taps)
            .into_iter()
            .map(f32_literal)
            .collect(),
        white: blur.white,
        strided: blur.strided,
        compose: String::new(),
        compose_call: blur.compose.call,
        consts: Consts::shader().with(WgslConst::int("BLUR", blur.taps.into())),
    };
    if !horizontal {
        ctx.compose = crate::render::snippet(blur.compose.template, &ctx, name)?;
    }
    render_template(
        "ssdo_a_blur.wgsl.tera",
        &ctx,
        name,
        pass,
        "main",
        false,
        bindings,
    )
}
