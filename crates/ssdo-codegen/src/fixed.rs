//! The passes every method shares and that have no knobs: the G-buffer raster pass, the mip
//! pass and the scene-features reduction.

use crate::bindings::{Bindings, StorageFormat};
use crate::error::CodegenError;
use crate::render::{Consts, Module, f32_literal, render_template};
use serde::Serialize;
use ssdo_core::image_pass::IMAGE_WORKGROUP;
use ssdo_core::uniforms::{FEATURES_CONSTS, WgslConst};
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
        pi: f32_literal(std::f32::consts::PI),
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
        Bindings::new().uniform("frame", "RasterParams"),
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
        Bindings::new()
            .texture("src_nd")
            .texture("src_color")
            .storage_texture("dst_nd", StorageFormat::Rgba32Float, false)
            .storage_texture("dst_color", StorageFormat::Rgba16Float, false),
    )
}

/// Invocations per side of the features pass's workgroup: each adds a
/// `TILE / FEATURES_WORKGROUP` square of its tile.
pub const FEATURES_WORKGROUP: u32 = 8;

#[derive(Serialize)]
struct FeaturesContext {
    wg: u32,
    params: String,
    consts: Consts,
}

/// The scene-features reduction (one workgroup per `ssdo_core::features::TILE` tile).
pub fn render_features() -> Result<Module, CodegenError> {
    use ssdo_core::features as f;
    let ctx = FeaturesContext {
        wg: FEATURES_WORKGROUP,
        params: ssdo_core::settings::SsdoParams::wgsl(),
        consts: Consts::of(&[FEATURES_CONSTS])
            .with(WgslConst::u32("SPAN", f::TILE / FEATURES_WORKGROUP)),
    };
    render_template(
        "features.wgsl.tera",
        &ctx,
        "features",
        "features",
        "main",
        false,
        Bindings::new()
            .texture("nd")
            .texture("albedo")
            .texture("color")
            .read_write("records", "u32")
            .uniform("params", "SsdoParams"),
    )
}
