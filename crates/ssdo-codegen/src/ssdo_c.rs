//! SSDO-C: variant -> template context -> WGSL, one module per pass: `blur_h` and `blur_v`
//! (the aware Gaussian over mip `m`, along x then y) and `shade` (StatVO at full resolution).

use crate::bindings::Bindings;
use crate::error::CodegenError;
use crate::render::{Consts, Module, f32_literal, render_template};
use serde::Serialize;
use ssdo_core::SsdoParams;
use ssdo_core::image_pass::IMAGE_WORKGROUP;
use ssdo_core::reference::c::{footprint_half_px, spatial_weights};
use ssdo_core::uniforms::{SHADER_CONSTS, UniformBlock, WgslConst};
use ssdo_core::{CPass, CVariant};

/// The templates of this method: `(name, text)`.
#[cfg(feature = "generate")]
pub(crate) const TEMPLATES: &[(&str, &str)] = &[
    (
        "ssdo_c_blur.wgsl.tera",
        include_str!("../../../templates/ssdo_c_blur.wgsl.tera"),
    ),
    (
        "ssdo_c_shade.wgsl.tera",
        include_str!("../../../templates/ssdo_c_shade.wgsl.tera"),
    ),
    (
        "ssdo_c_horizons.wgsl.tera",
        include_str!("../../../templates/ssdo_c_horizons.wgsl.tera"),
    ),
    (
        "ssdo/c_horizons.wgsl",
        include_str!("../../../templates/ssdo/c_horizons.wgsl"),
    ),
    (
        "ssdo/c_edge_keep.wgsl",
        include_str!("../../../templates/ssdo/c_edge_keep.wgsl"),
    ),
];

/// Full-resolution pixels each shading invocation shades, in a column: they share rows of
/// their bilinear footprints (4 rows of blurred depths for 4 pixels at mip 1, instead of 8)
/// and nearest texels (2 instead of 4). Measured on lavapipe at 1280x720: 2x2 blocks and
/// 8-pixel columns are slower, 4 is 11% faster than 2 and 25% faster than 1. A multiple of
/// 2^MAX_MIP, so every column starts on a texel boundary of every mip.
pub const SHADE_ROWS: u32 = 4;

/// Workgroup of the passes whose invocations walk down columns (`blur_v`, `shade`): the 64
/// invocations of [`IMAGE_WORKGROUP`], all along one row, so that a workgroup touches a few
/// image rows (memory pages) at a time instead of 8 times as many; measured on lavapipe, this
/// makes the shading dispatch 20-40% faster. Defined (and checked by `CVariant::check`) in
/// ssdo-core.
pub use ssdo_core::image_pass::ROW_WORKGROUP;

/// The workgroup of a pass: `blur_h`'s invocations walk along rows and keep
/// [`IMAGE_WORKGROUP`] (a row-long workgroup measured no faster there).
pub const fn workgroup(pass: CPass) -> [u32; 2] {
    match pass {
        CPass::BlurH | CPass::Horizons => IMAGE_WORKGROUP,
        CPass::BlurV | CPass::Shade => ROW_WORKGROUP,
    }
}

/// Texels each blur invocation averages along the blur's axis, sliding one window of `kernel`
/// texels: a source texel is loaded `(BLUR_RUN + kernel - 1) / BLUR_RUN` times instead of
/// `kernel` times, and lavapipe pays its per-invocation cost once per run.
pub const BLUR_RUN: u32 = 16;

pub use ssdo_core::image_pass::OUTPUT_ROW_TEXELS;

ssdo_core::wgsl_consts! {
    /// This crate's layout constants that the SSDO-C templates declare.
    const C_LAYOUT_CONSTS = [SHADE_ROWS: u32, BLUR_RUN: i32];
}

/// The first row of the bilinear depth footprint of full-resolution row `y` at mip `mip` (the
/// reference's `floor((y + 0.5) / 2^mip - 0.5)`).
fn footprint_base(y: u32, mip: u32) -> i64 {
    ((y as f64 + 0.5) / (1u32 << mip) as f64 - 0.5).floor() as i64
}

/// One pixel of a shading column: its row in the column, the first row of its footprint in
/// the column's rows of depths, and which of the column's nearest texels it uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ColumnPixel {
    /// Row below the column's first pixel.
    pub row: u32,
    /// First footprint row, in rows below the first pixel's first footprint row.
    pub start: i64,
    /// Index into the column's nearest texels.
    pub nearest: u32,
    /// First footprint row, in rows of the horizons' tent (`-diag`: the first pixel's nearest
    /// texel row minus one first).
    pub tent: i64,
}

/// The pixels of a shading column at mip `mip`. The same for every column, since columns start
/// at multiples of [`SHADE_ROWS`] (the unit test checks a few texels of each mip).
pub fn column_pixels(mip: u32) -> Vec<ColumnPixel> {
    (0..SHADE_ROWS)
        .map(|row| ColumnPixel {
            row,
            start: footprint_base(row, mip) - footprint_base(0, mip),
            nearest: row >> mip,
            tent: footprint_base(row, mip) + 1,
        })
        .collect()
}

/// Rows below the column's first pixel of the column's nearest texels (one per texel row).
fn column_nearest(mip: u32) -> Vec<u32> {
    (0..SHADE_ROWS.div_ceil(1 << mip))
        .map(|k| k << mip)
        .collect()
}

/// One tap of the blur's window: its variable's index, its offset from the centre, its
/// spatial weight as a WGSL literal.
#[derive(Serialize)]
struct Tap {
    index: usize,
    offset: i64,
    weight: String,
}

/// Everything the SSDO-C templates read.
#[derive(Serialize)]
struct CContext {
    name: String,
    pass: &'static str,
    params: String,
    wg_x: u32,
    wg_y: u32,
    mip: u32,
    horizontal: bool,
    axis: &'static str,
    taps: Vec<Tap>,
    edge_fix: bool,
    rows: Vec<i64>,
    nearest: Vec<u32>,
    pixels: Vec<ColumnPixel>,
    color: bool,
    white: bool,
    horizons: bool,
    coarse: bool,
    point: bool,
    chords: bool,
    /// `CVariant::steps`, and whether it differs from its default (then its name says it).
    steps: u32,
    steps_named: bool,
    /// `CVariant::diagonals`, and the shading column's rows of the horizons' tent (its nearest
    /// texels' rows and one more on each side).
    diagonals: bool,
    tent_rows: Vec<i64>,
    consts: Consts,
}

/// The bindings of one pass: the G-buffer mip and the buffers between the passes; the
/// shading adds the full-resolution G-buffer and the two padded output rows. With `horizons`
/// the vertical blur also writes, and the shading reads, each texel's average normal; with
/// `coarse` the horizons pass reads it instead and writes each texel's horizons, which the
/// shading reads.
pub fn bindings(v: &CVariant, pass: CPass) -> Bindings {
    let b = Bindings::new().uniform("params", "SsdoParams");
    match pass {
        CPass::BlurH => b
            .texture("src_nd")
            .texture("src_color")
            .read_write("dst", "Avg"),
        CPass::BlurV => {
            let b = b
                .read("src", "Avg")
                .read_write("dst_color", "vec4<f32>")
                .read_write("dst_depth", "vec4<f32>")
                .texture("stride_nd")
                .note("The G-buffer's normal + depth at the mip: its depth sets the tap stride, as in the x pass.");
            if v.horizons {
                b.read_write("dst_normal", "vec4<f32>")
            } else {
                b
            }
        }
        CPass::Horizons => b
            .texture("nd0")
            .note("The full-resolution normal + depth: each texel's centre pixel, and the edge fix.")
            .read("blurred_color", "vec4<f32>")
            .read("blurred_depth", "vec4<f32>")
            .read("blurred_normal", "vec4<f32>")
            .read_write("mip_horizons", "vec4<f32>")
            .note("Per texel: its horizons' bounce colour times the blocked share (rgb) and the blocked share (w)."),
        CPass::Shade => {
            let b = b
                .texture("nd0")
                .texture("color0")
                .read("blurred_color", "vec4<f32>")
                .read("blurred_depth", "vec4<f32>")
                .note("Per texel: the average view-space x, y, the average depth mu and the texel's coverage.")
                .read_write("out_color", "vec2<u32>")
                .note("The outputs, row by row with rows of `pitch()` texels, copied into the output textures.")
                .read_write("out_indirect", "vec2<u32>")
                .texture("albedo0");
            if v.coarse {
                b.read("mip_horizons", "vec4<f32>")
                    .note("Per texel: the horizons pass's (bounce x blocked, blocked).")
            } else if v.horizons {
                b.read("blurred_normal", "vec4<f32>")
                    .note("Per texel: the average normal (xyz, unit or zero), for the far side of a blocker.")
            } else {
                b
            }
        }
    }
}

fn context(v: &CVariant, pass: CPass) -> CContext {
    let half = v.kernel / 2;
    let [wg_x, wg_y] = workgroup(pass);
    let horizontal = pass == CPass::BlurH;
    CContext {
        name: v.name(),
        pass: pass.name(),
        params: SsdoParams::wgsl(),
        wg_x,
        wg_y,
        mip: v.mip,
        horizontal,
        axis: if horizontal { "1, 0" } else { "0, 1" },
        taps: spatial_weights(v.kernel)
            .into_iter()
            .enumerate()
            .map(|(index, g)| Tap {
                index,
                offset: index as i64 - half as i64,
                weight: f32_literal(g),
            })
            .collect(),
        edge_fix: v.edge_fix,
        rows: (0..column_pixels(v.mip).last().map_or(0, |p| p.start) + 2).collect(),
        nearest: column_nearest(v.mip),
        pixels: column_pixels(v.mip),
        color: v.color,
        white: v.white,
        horizons: v.horizons,
        coarse: v.coarse,
        point: v.point,
        chords: v.chords,
        steps: v.steps,
        steps_named: v.steps != ssdo_core::reference::c::HORIZON_STEPS,
        diagonals: v.diagonals,
        tent_rows: (0..column_nearest(v.mip).len() as i64 + 2).collect(),
        consts: Consts::of(&[SHADER_CONSTS, C_LAYOUT_CONSTS])
            .with(WgslConst::u32("MIP", v.mip))
            .with(WgslConst::u32("HORIZON_STEPS", v.steps))
            .with(WgslConst::i32("KERNEL", v.kernel as i32))
            .with(WgslConst::i32("HALF_KERNEL", half as i32))
            .with(WgslConst::f32(
                "FOOTPRINT_HALF_PX",
                footprint_half_px(v) as f32,
            )),
    }
}

/// Renders every pass of an SSDO-C variant that `crate::render` has checked, in dispatch order:
/// `blur_h`, `blur_v`, (with `coarse`) `horizons`, `shade`.
pub(crate) fn render(v: &CVariant) -> Result<Vec<Module>, CodegenError> {
    let name = v.name();
    CPass::of(v)
        .iter()
        .map(|&pass| {
            let template = match pass {
                CPass::BlurH | CPass::BlurV => "ssdo_c_blur.wgsl.tera",
                CPass::Horizons => "ssdo_c_horizons.wgsl.tera",
                CPass::Shade => "ssdo_c_shade.wgsl.tera",
            };
            let ctx = context(v, pass);
            render_template(
                template,
                &ctx,
                &name,
                pass.name(),
                "main",
                false,
                bindings(v, pass),
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::check_variant;
    use ssdo_core::Variant;

    #[test]
    fn ssdo_c_every_variant_renders_and_passes_naga() {
        for v in CVariant::space() {
            let report = check_variant(&Variant::C(v), None);
            assert!(report.naga_passed(), "{v}: {:?}", report.modules);
            let modules = render(&v).unwrap();
            let passes: Vec<&str> = modules.iter().map(|m| m.pass).collect();
            let expected: &[&str] = if v.coarse {
                &["blur_h", "blur_v", "horizons", "shade"]
            } else {
                &["blur_h", "blur_v", "shade"]
            };
            assert_eq!(passes, expected, "{v}");
            assert_eq!(modules.len() as u32, v.dispatches());
            assert!(
                modules
                    .iter()
                    .all(|m| !m.wgsl.contains("{{") && !m.wgsl.contains("{%"))
            );
        }
    }

    #[test]
    fn ssdo_c_column_pixels_are_the_same_in_every_column() {
        assert_eq!(SHADE_ROWS % (1 << ssdo_core::image_pass::MAX_MIP), 0);
        for mip in 0..=ssdo_core::image_pass::MAX_MIP {
            let column = column_pixels(mip);
            let nearest = column_nearest(mip);
            for first in (0..64).step_by(SHADE_ROWS as usize) {
                for px in &column {
                    let y = first + px.row;
                    let start = footprint_base(y, mip) - footprint_base(first, mip);
                    assert_eq!(start, px.start, "mip {mip}, row {y}");
                    // The pixel's nearest texel row is the one its shared load reads.
                    let shared = first + nearest[px.nearest as usize];
                    assert_eq!(y >> mip, shared >> mip, "mip {mip}, row {y}");
                }
            }
        }
        let starts = |mip| {
            column_pixels(mip)
                .iter()
                .map(|p| p.start)
                .collect::<Vec<_>>()
        };
        assert_eq!(starts(1), [0, 1, 1, 2]);
        assert_eq!(starts(2), [0, 0, 1, 1]);
        assert_eq!(column_nearest(1), [0, 2]);
    }

    #[test]
    fn ssdo_c_knobs_reach_the_wgsl() {
        let v = CVariant {
            kernel: 7,
            mip: 2,
            edge_fix: true,
            ..CVariant::default()
        };
        let m = render(&v).unwrap();
        assert!(
            m[0].wgsl.contains("const KERNEL: i32 = 7;"),
            "{}",
            m[0].wgsl
        );
        // The x pass reads the G-buffer; the y pass reads only the stride's depth from it.
        assert!(m[0].wgsl.contains("textureLoad(src_nd") && !m[1].wgsl.contains("src_nd"));
        assert!(m[1].wgsl.contains("textureLoad(stride_nd"));
        // Seven taps: offsets -3..=3 with their weights split between texels.
        assert!(
            m[0].wgsl
                .contains("add_split_tap(&acc, centre, inv_scale, c, 3, stride")
        );
        assert!(!m[0].wgsl.contains("c, 4, stride") && !m[0].wgsl.contains("c, 0, stride"));
        assert!(m[2].wgsl.contains("const MIP: u32 = 2u;"));
        assert!(m[2].wgsl.contains("const FOOTPRINT_HALF_PX: f32 = 14.0f;"));
        // Mip 2: footprint rows 0..3, one nearest texel per column of 4.
        assert!(m[2].wgsl.contains("let r2 = ") && !m[2].wgsl.contains("let r3 = "));
        assert!(m[2].wgsl.contains("let a0 = ") && !m[2].wgsl.contains("let a1 = "));
        assert!(m[2].wgsl.contains("@workgroup_size(64, 1)"));
        assert!(m[2].wgsl.contains("params.edge_threshold"));
        let off = render(&CVariant {
            edge_fix: false,
            ..v
        })
        .unwrap();
        assert!(!off[2].wgsl.contains("params.edge_threshold"));
        // The weights are the f64 reference's, symmetric, and the centre is no tap.
        let w = spatial_weights(7);
        for (offset, g) in [(-1, w[2]), (1, w[4])] {
            let tap = format!("c, {offset}, stride, {}, bounds);", f32_literal(g));
            assert!(m[0].wgsl.contains(&tap), "{tap}");
        }
        // The planner's forms: no colour accumulated, the tint a constant.
        assert!(m[0].wgsl.contains("(*acc).sum.color += "));
        let plain = render(&CVariant {
            color: false,
            white: true,
            ..v
        })
        .unwrap();
        assert!(!plain[0].wgsl.contains("(*acc).sum.color += "));
        assert!(plain[1].wgsl.contains("params.mean_color"));
        assert!(plain[2].wgsl.contains("let tint = vec3(1.0);"));
        assert!(!m[2].wgsl.contains("let tint = vec3(1.0);"));
    }
}
