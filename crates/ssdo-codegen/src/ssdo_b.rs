//! SSDO-B: variant -> template context -> WGSL, one module per pass: `prepare`, one `split{j}`
//! per split level, `shade`. The SAT passes between them are the variant's own SAT modules.

use crate::bindings::{Bindings, StorageFormat};
use crate::error::CodegenError;
use crate::render::{Consts, Module, render_template};
use serde::Serialize;
use ssdo_core::image_pass::IMAGE_WORKGROUP;
use ssdo_core::settings::SsdoParams;
use ssdo_core::uniforms::{SatParams, UniformBlock, WgslConst};
use ssdo_core::{BPass, BVariant, Precision};

/// The templates of this method: `(name, text)`.
#[cfg(feature = "generate")]
pub(crate) const TEMPLATES: &[(&str, &str)] = &[
    (
        "ssdo_b_tables.wgsl.tera",
        include_str!("../../../templates/ssdo_b_tables.wgsl.tera"),
    ),
    (
        "ssdo_b_prepare.wgsl.tera",
        include_str!("../../../templates/ssdo_b_prepare.wgsl.tera"),
    ),
    (
        "ssdo_b_split.wgsl.tera",
        include_str!("../../../templates/ssdo_b_split.wgsl.tera"),
    ),
    (
        "ssdo_b_shade.wgsl.tera",
        include_str!("../../../templates/ssdo_b_shade.wgsl.tera"),
    ),
    (
        "ssdo_b_compose.wgsl.tera",
        include_str!("../../../templates/ssdo_b_compose.wgsl.tera"),
    ),
];

/// What split level `level` of a variant binds beyond the root inputs and the masked array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitLayout {
    /// Whether it binds the per-texel layer ids (a `u32` storage buffer of the mip's size,
    /// updated in place): with two split levels or more.
    pub ids: bool,
    /// Whether the split reads the ids (not at level 0: every texel is the root's).
    pub reads_ids: bool,
    /// Whether the split writes the ids (not at the last level: shading needs none).
    pub writes_ids: bool,
    /// Tables the split reads: every table built before it.
    pub tables: u32,
}

/// The layout of split level `level` of a variant.
pub fn split_layout(v: &BVariant, level: u32) -> SplitLayout {
    SplitLayout {
        ids: v.levels() >= 2,
        reads_ids: level > 0,
        writes_ids: level + 1 < v.levels(),
        tables: 1 << level,
    }
}

/// The name of table `t`'s binding (`table{t}`).
pub fn table_name(t: u32) -> String {
    format!("table{t}")
}

/// Adds `tables` tables and the encoding they were built with (`sat`).
fn with_tables(b: Bindings, elem: &str, tables: u32) -> Bindings {
    (0..tables)
        .fold(b, |b, t| b.read(table_name(t), elem))
        .uniform("sat", "SatParams")
        .note("The encoding every table was built with (SatPass::params_buffer).")
}

/// The bindings of one of B's passes.
pub fn bindings(v: &BVariant, pass: BPass) -> Bindings {
    let b = Bindings::new().uniform("params", "SsdoParams");
    let array = true;
    match pass {
        BPass::Prepare => b
            .texture("nd")
            .when(v.color, |b| {
                b.texture("color")
                    .storage_texture("root_color", StorageFormat::Rgba32Float, !array)
            })
            .storage_texture("root_nd", StorageFormat::Rgba32Float, !array)
            .texture("nd0")
            .note("Full resolution: each texel's position is the average of its block's geometry pixels'."),
        BPass::Split(level) => {
            let layout = split_layout(v, level);
            let b = b
                .texture("root_nd")
                .note("The root inputs: position + depth, and colour + 1 (zeros for sky).")
                .when(v.color, |b| b.texture("root_color"))
                .storage_texture("masked", StorageFormat::Rgba32Float, array)
                .note("Slot n: layers 2n, 2n + 1.")
                .when(layout.ids, |b| {
                    b.storage("ids", "u32", layout.writes_ids)
                        .note("Each texel's layer, updated in place.")
                });
            with_tables(b, "TableElem", layout.tables)
        }
        BPass::Shade if v.blur > 0 => {
            let b = b
                .texture("nd0")
                .read_write("raw", "vec4<f32>")
                .note("(blocked share, blocked share x bounce colour) per pixel, row-major, for the blur passes.")
                .texture("nd_mip")
                .note("The root layer's position + depth at MIP (sky = 0): its depth sizes each texel's box.");
            with_tables(b, "TableElem", v.tables())
        }
        BPass::Shade => {
            let b = b
                .texture("nd0")
                .texture("color0")
                .read_write("out_color", "vec2<u32>")
                .read_write("out_indirect", "vec2<u32>")
                .texture("nd_mip")
                .note("The root layer's position + depth at MIP (sky = 0): its depth sizes each texel's box.")
                .texture("albedo0");
            with_tables(b, "TableElem", v.tables())
        }
        BPass::BlurH => b
            .texture("nd")
            .read("src", "vec4<f32>")
            .read_write("dst", "vec4<f32>"),
        BPass::BlurV => b
            .texture("nd")
            .read("src", "vec4<f32>")
            .texture("color")
            .texture("albedo")
            .read_write("out_color", "vec2<u32>")
            .read_write("out_indirect", "vec2<u32>"),
    }
}

/// B's blur: taps `blur_stride(z)` pixels apart over (blocked share, blocked share x bounce
/// colour), shaded by `ssdo_b_compose`.
fn blur(v: &BVariant) -> crate::blur::Blur {
    crate::blur::Blur {
        taps: v.blur,
        strided: true,
        compose: crate::blur::Compose {
            template: "ssdo_b_compose.wgsl.tera",
            call: "compose_blocked(id.xy, v)",
        },
        white: v.white,
    }
}

/// Table `table` (>= 1) sums heap node `first`; its sibling `second` is `parent` minus it.
#[derive(Serialize)]
struct Child {
    table: u32,
    first: u32,
    second: u32,
    parent: u32,
}

#[derive(Serialize)]
struct BContext {
    name: String,
    params: String,
    wg_x: u32,
    wg_y: u32,
    mip: u32,
    precision: &'static str,
    table_elem: &'static str,
    sat_params: String,
    tables: Vec<u32>,
    children: Vec<Child>,
    leaves: Vec<u32>,
    other_nodes: Vec<u32>,
    level: u32,
    ids: bool,
    reads_ids: bool,
    writes_ids: bool,
    color: bool,
    white: bool,
    horizons: bool,
    /// Bands per horizon direction.
    bands: u32,
    chords: bool,
    blur: bool,
    consts: Consts,
}

fn context(v: &BVariant, tables: u32) -> BContext {
    BContext {
        name: v.name(),
        params: SsdoParams::wgsl(),
        wg_x: IMAGE_WORKGROUP[0],
        wg_y: IMAGE_WORKGROUP[1],
        mip: v.mip,
        precision: v.sat.precision.token(),
        table_elem: if v.sat.precision == Precision::FixedU32 {
            "vec4<u32>"
        } else {
            "vec4<f32>"
        },
        sat_params: SatParams::wgsl(),
        tables: (0..tables).collect(),
        children: (1..tables)
            .map(|t| Child {
                table: t,
                first: 2 * t - 1,
                second: 2 * t,
                parent: t - 1,
            })
            .collect(),
        leaves: (tables.max(1) - 1..(2 * tables).max(1) - 1).collect(),
        other_nodes: Vec::new(),
        level: 0,
        ids: false,
        reads_ids: false,
        writes_ids: false,
        color: v.color,
        white: v.white,
        horizons: v.horizons,
        bands: v.bands,
        chords: v.chords,
        blur: v.blur > 0,
        // Tables 0..tables define the heap down to the level below the last table's.
        consts: Consts::shader()
            .with(WgslConst::u32("MIP", v.mip))
            .with(WgslConst::u32("NODES", (2 * tables).max(1) - 1))
            .with(WgslConst::u32("FIRST_NODE", 0)),
    }
}

/// Renders every pass of an SSDO-B variant that `crate::render` has checked.
pub(crate) fn render(v: &BVariant) -> Result<Vec<Module>, CodegenError> {
    let name = v.name();
    BPass::of(v)
        .into_iter()
        .map(|pass| {
            let bindings = bindings(v, pass);
            let (template, ctx) = match pass {
                // The blur A and B share.
                BPass::BlurH | BPass::BlurV => {
                    return crate::blur::render(
                        blur(v),
                        &name,
                        pass.name(),
                        pass == BPass::BlurH,
                        bindings,
                    );
                }
                BPass::Prepare => ("ssdo_b_prepare.wgsl.tera", context(v, 0)),
                BPass::Split(level) => {
                    let layout = split_layout(v, level);
                    let base = context(v, layout.tables);
                    let ctx = BContext {
                        level,
                        other_nodes: (1 << level..(2 << level) - 1).collect(),
                        ids: layout.ids,
                        reads_ids: layout.reads_ids,
                        writes_ids: layout.writes_ids,
                        consts: base
                            .consts
                            .clone()
                            .with(WgslConst::u32("FIRST_NODE", (1 << level) - 1)),
                        ..base
                    };
                    ("ssdo_b_split.wgsl.tera", ctx)
                }
                BPass::Shade => ("ssdo_b_shade.wgsl.tera", context(v, v.tables())),
            };
            render_template(template, &ctx, &name, pass.name(), "main", false, bindings)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check_variant;
    use ssdo_core::Variant;

    #[test]
    fn every_variant_renders_and_passes_naga() {
        for v in BVariant::space() {
            let report = check_variant(&Variant::B(v), None);
            assert!(report.naga_passed(), "{}: {:?}", v.name(), report.modules);
            let modules = render(&v).unwrap();
            let blur = if v.blur > 0 { 2 } else { 0 };
            assert_eq!(modules.len() as u32, 2 + v.levels() + blur, "{}", v.name());
        }
    }

    #[test]
    fn split_layouts_bind_ids_only_where_they_exist() {
        let v = BVariant {
            layers: 8,
            ..Default::default()
        };
        let layout = |level| split_layout(&v, level);
        let at = |reads_ids, writes_ids, tables| SplitLayout {
            ids: true,
            reads_ids,
            writes_ids,
            tables,
        };
        assert_eq!(layout(0), at(false, true, 1));
        assert_eq!(layout(1), at(true, true, 2));
        assert_eq!(layout(2), at(true, false, 4));
        let split = bindings(&v, BPass::Split(2));
        assert_eq!(split.index("ids"), Some(4));
        assert_eq!(split.index("table3"), Some(8));
        assert_eq!(split.index("sat"), Some(9));
        let v = BVariant {
            layers: 2,
            ..Default::default()
        };
        let none = SplitLayout {
            ids: false,
            reads_ids: false,
            writes_ids: false,
            tables: 1,
        };
        assert_eq!(split_layout(&v, 0), none);
        assert_eq!(bindings(&v, BPass::Split(0)).index("ids"), None);
    }

    #[test]
    fn refused_variants_render_nothing() {
        let v = BVariant {
            layers: 16,
            ..Default::default()
        };
        assert!(matches!(
            crate::render(&ssdo_core::Variant::B(v)),
            Err(CodegenError::Refused { .. })
        ));
    }
}
