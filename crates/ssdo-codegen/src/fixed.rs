//! The passes every method shares and that have no knobs: the G-buffer raster pass and the
//! mip pass.

use crate::error::CodegenError;
use crate::render::{Module, render_template};
use serde::Serialize;
use ssdo_core::image_pass::IMAGE_WORKGROUP;
use ssdo_core::uniforms::{RasterParams, UniformBlock};

#[derive(Serialize)]
struct FixedContext {
    name: String,
    params: String,
    wg_x: u32,
    wg_y: u32,
    pi: String,
}

fn context(name: &str) -> FixedContext {
    FixedContext {
        name: name.into(),
        params: RasterParams::wgsl(),
        wg_x: IMAGE_WORKGROUP[0],
        wg_y: IMAGE_WORKGROUP[1],
        pi: format!("{:.9}", std::f32::consts::PI),
    }
}

/// The G-buffer raster pass (entry points `vs_main`, `fs_main`).
pub fn render_gbuffer() -> Result<Module, CodegenError> {
    render_template(
        "gbuffer.wgsl.tera",
        &context("gbuffer"),
        "gbuffer",
        "raster",
        "vs_main",
        false,
    )
}

/// The mip pass (level k to k+1 of normal+depth and colour).
pub fn render_mip() -> Result<Module, CodegenError> {
    render_template(
        "mip.wgsl.tera",
        &context("gbuffer"),
        "gbuffer",
        "mip",
        "main",
        false,
    )
}
