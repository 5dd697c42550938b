//! SSDO-C: variant -> template context -> WGSL, one module per pass: `blur_h` and `blur_v`
//! (the aware Gaussian over mip `m`, along x then y) and `shade` (StatVO at full resolution).

use crate::error::CodegenError;
use crate::render::{Module, render_template};
use serde::Serialize;
use ssdo_core::CVariant;
use ssdo_core::SsdoParams;
use ssdo_core::image_pass::IMAGE_WORKGROUP;
use ssdo_core::reference_c::{
    MIN_DEPTH_SCALE, MIN_NORMAL_LENGTH, footprint_half_px, spatial_weights,
};
use ssdo_core::uniforms::UniformBlock;

/// The templates of this method: `(name, text)`.
pub(crate) const TEMPLATES: &[(&str, &str)] = &[
    (
        "ssdo_c_mip.wgsl.tera",
        include_str!("../../../templates/ssdo_c_mip.wgsl.tera"),
    ),
    (
        "ssdo_c_blur.wgsl.tera",
        include_str!("../../../templates/ssdo_c_blur.wgsl.tera"),
    ),
    (
        "ssdo_c_shade.wgsl.tera",
        include_str!("../../../templates/ssdo_c_shade.wgsl.tera"),
    ),
];

/// Full-resolution pixels per shading invocation along each axis: a 2x2 block shares one
/// mip-1 texel (its nearest (c_avg, D) and a 3x3 window of blurred depths, 9 loads instead of
/// 16), and a quarter of the invocations pays lavapipe's per-invocation cost. The shading
/// template is written for exactly this block.
pub const SHADE_BLOCK: u32 = 2;

/// Texels each blur invocation averages along the blur's axis, sliding one window of `kernel`
/// texels: a source texel is loaded `(BLUR_RUN + kernel - 1) / BLUR_RUN` times instead of
/// `kernel` times, and lavapipe pays its per-invocation cost once per run.
pub const BLUR_RUN: u32 = 8;

/// Texels per row of the shading pass's output buffers are padded to a multiple of this:
/// 256 bytes (WebGPU's `bytes_per_row` alignment of buffer-to-texture copies) of 16-byte
/// `rgba32float` texels.
pub const OUTPUT_ROW_TEXELS: u32 = 16;

/// The first texel of the bilinear depth footprint of full-resolution coordinate `x` at mip
/// `mip` (the reference's `floor((x + 0.5) / 2^mip - 0.5)`).
fn footprint_base(x: u32, mip: u32) -> i64 {
    ((x as f64 + 0.5) / (1u32 << mip) as f64 - 0.5).floor() as i64
}

/// Where the footprint of a block's second pixel starts, in texels from its first pixel's,
/// along one axis: the same for every block, since blocks start at even coordinates (the unit
/// test checks every block over a few texels of each mip).
pub fn second_footprint_start(mip: u32) -> i64 {
    footprint_base(1, mip) - footprint_base(0, mip)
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
    kernel: u32,
    half: u32,
    horizontal: bool,
    axis: &'static str,
    run: u32,
    taps: Vec<Tap>,
    footprint_half_px: String,
    edge_fix: bool,
    second: i64,
    row_texels: u32,
    min_depth_scale: String,
    min_normal_length: String,
}

/// An f32 WGSL literal of `x`: the shortest text that reads back as the same f32.
fn literal(x: f64) -> String {
    format!("{:?}", x as f32)
}

fn context(v: &CVariant, pass: &'static str, horizontal: bool) -> CContext {
    let half = v.kernel / 2;
    CContext {
        name: v.name(),
        pass,
        params: SsdoParams::wgsl(),
        wg_x: IMAGE_WORKGROUP[0],
        wg_y: IMAGE_WORKGROUP[1],
        mip: v.mip,
        kernel: v.kernel,
        half,
        horizontal,
        axis: if horizontal { "1, 0" } else { "0, 1" },
        run: BLUR_RUN,
        taps: spatial_weights(v.kernel)
            .into_iter()
            .enumerate()
            .map(|(index, g)| Tap {
                index,
                offset: index as i64 - half as i64,
                weight: literal(g),
            })
            .collect(),
        footprint_half_px: literal(footprint_half_px(v)),
        edge_fix: v.edge_fix,
        second: second_footprint_start(v.mip),
        row_texels: OUTPUT_ROW_TEXELS,
        min_depth_scale: literal(MIN_DEPTH_SCALE),
        min_normal_length: literal(MIN_NORMAL_LENGTH),
    }
}

/// Renders every pass of an SSDO-C variant, in dispatch order: `blur_h`, `blur_v`, `shade`.
pub fn render(v: &CVariant) -> Result<Vec<Module>, CodegenError> {
    let name = v.name();
    let blur = |pass: &'static str, horizontal: bool| {
        render_template(
            "ssdo_c_blur.wgsl.tera",
            &context(v, pass, horizontal),
            &name,
            pass,
            "main",
            false,
        )
    };
    let shade = render_template(
        "ssdo_c_shade.wgsl.tera",
        &context(v, "shade", false),
        &name,
        "shade",
        "main",
        false,
    )?;
    Ok(vec![blur("blur_h", true)?, blur("blur_v", false)?, shade])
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
            assert_eq!(passes, ["blur_h", "blur_v", "shade"], "{v}");
            assert_eq!(modules.len() as u32, v.dispatches());
            assert!(
                modules
                    .iter()
                    .all(|m| !m.wgsl.contains("{{") && !m.wgsl.contains("{%"))
            );
        }
    }

    #[test]
    fn ssdo_c_block_footprints_start_where_the_window_says() {
        for mip in 0..=ssdo_core::image_pass::MAX_MIP {
            let second = second_footprint_start(mip);
            for first in (0..64).step_by(SHADE_BLOCK as usize) {
                let start = footprint_base(first + 1, mip) - footprint_base(first, mip);
                assert_eq!(start, second, "mip {mip}, block at {first}");
            }
        }
        assert_eq!((0..3).map(second_footprint_start).collect::<Vec<_>>(), [1, 1, 0]);
    }

    #[test]
    fn ssdo_c_knobs_reach_the_wgsl() {
        let v = CVariant {
            kernel: 7,
            mip: 2,
            edge_fix: true,
        };
        let m = render(&v).unwrap();
        assert!(m[0].wgsl.contains("const TAPS: i32 = 7;"), "{}", m[0].wgsl);
        assert!(m[0].wgsl.contains("textureLoad") && !m[1].wgsl.contains("textureLoad"));
        assert!(m[0].wgsl.contains("var t6 = fetch(") && !m[0].wgsl.contains("var t7"));
        assert!(m[2].wgsl.contains("const MIP: u32 = 2u;"));
        assert!(m[2].wgsl.contains("const FOOTPRINT_HALF_PX: f32 = 14.0;"));
        assert!(m[2].wgsl.contains("const SECOND: i32 = 0;"));
        assert!(m[2].wgsl.contains("params.edge_threshold"));
        let off = render(&CVariant {
            edge_fix: false,
            ..v
        })
        .unwrap();
        assert!(!off[2].wgsl.contains("params.edge_threshold"));
        // The weights are the f64 reference's, symmetric, and the centre is no tap.
        let w = spatial_weights(7);
        for (k, g) in [(2, w[2]), (4, w[4])] {
            let tap = format!("add_tap(&acc, centre, inv_scale, t{k}, {});", literal(g));
            assert!(m[0].wgsl.contains(&tap), "{tap}");
        }
        assert!(!m[0].wgsl.contains("t3, "));
    }
}
