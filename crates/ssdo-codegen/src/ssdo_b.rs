//! SSDO-B: variant -> template context -> WGSL, one module per pass: `prepare`, one `split{j}`
//! per split level, `shade`. The SAT passes between them are the variant's own SAT modules.

use crate::error::CodegenError;
use crate::render::{Module, render_template};
use serde::Serialize;
use ssdo_core::image_pass::IMAGE_WORKGROUP;
use ssdo_core::reference_b::{MIN_COUNT, SPLIT_MARGIN};
use ssdo_core::settings::SsdoParams;
use ssdo_core::uniforms::{SatParams, UniformBlock};
use ssdo_core::{BVariant, Precision};

/// The templates of this method: `(name, text)`.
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
];

/// Pass names of the split levels, one per level of the largest layer count.
const SPLIT_PASSES: [&str; 3] = ["split0", "split1", "split2"];
// The names cover every level `LAYER_COUNTS` allows (`check_structure` runs before rendering).
const _: () = assert!(
    SPLIT_PASSES.len() as u32
        == ssdo_core::ssdo_b::LAYER_COUNTS[ssdo_core::ssdo_b::LAYER_COUNTS.len() - 1]
            .trailing_zeros()
);

/// Binding of the shade pass's first table (after the uniforms, nd, colour, the two outputs
/// and the mip's normal + depth).
pub const SHADE_FIRST_TABLE: u32 = 7;

/// Binding of the SAT encoding uniform (`SatParams`), after a pass's tables.
pub fn sat_binding(first_table: u32, tables: u32) -> u32 {
    first_table + tables
}

/// Where a split pass expects its resources: binding 0 = uniforms, 1 = root normal + depth,
/// 2 = root colour + count, 3 = the masked inputs, then the layer ids, then its tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitLayout {
    /// Binding of the per-texel layer ids (a `u32` storage buffer of the mip's size, updated in
    /// place), present with two split levels or more.
    pub ids: Option<u32>,
    /// Whether the split reads the ids (not at level 0: every texel is the root's).
    pub reads_ids: bool,
    /// Whether the split writes the ids (not at the last level: shading needs none).
    pub writes_ids: bool,
    /// Binding of table 0; tables `0..tables` follow in order.
    pub first_table: u32,
    /// Tables the split reads: every table built before it.
    pub tables: u32,
}

/// The layout of split level `level` of a variant.
pub fn split_layout(v: &BVariant, level: u32) -> SplitLayout {
    let ids = (v.levels() >= 2).then_some(4);
    SplitLayout {
        ids,
        reads_ids: level > 0,
        writes_ids: level + 1 < v.levels(),
        first_table: if ids.is_some() { 5 } else { 4 },
        tables: 1 << level,
    }
}

#[derive(Serialize)]
struct TableBinding {
    index: u32,
    binding: u32,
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
    sat_binding: u32,
    tables: Vec<TableBinding>,
    nodes: u32,
    children: Vec<Child>,
    leaves: Vec<u32>,
    other_nodes: Vec<u32>,
    level: u32,
    first_node: u32,
    ids: Option<u32>,
    ids_access: &'static str,
    reads_ids: bool,
    writes_ids: bool,
    split_margin: String,
    min_count: String,
    row_texels: u32,
    color: bool,
    white: bool,
}

/// A WGSL float literal of `v` at the shader's f32 precision.
fn float(v: f64) -> String {
    crate::render::f32_literal(v as f32)
}

fn context(v: &BVariant, tables: u32, first_table: u32) -> BContext {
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
        sat_binding: sat_binding(first_table, tables),
        tables: (0..tables)
            .map(|index| TableBinding {
                index,
                binding: first_table + index,
            })
            .collect(),
        // Tables 0..tables define the heap down to the level below the last table's.
        nodes: (2 * tables).max(1) - 1,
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
        first_node: 0,
        ids: None,
        ids_access: "read",
        reads_ids: false,
        writes_ids: false,
        split_margin: float(SPLIT_MARGIN),
        min_count: float(MIN_COUNT),
        row_texels: ssdo_core::image_pass::OUTPUT_ROW_TEXELS,
        color: v.color,
        white: v.white,
    }
}

/// Renders every pass of an SSDO-B variant that `crate::render` has checked.
pub(crate) fn render(v: &BVariant) -> Result<Vec<Module>, CodegenError> {
    let name = v.name();
    let one =
        |template, ctx: &BContext, pass| render_template(template, ctx, &name, pass, "main", false);
    let mut out = vec![one(
        "ssdo_b_prepare.wgsl.tera",
        &context(v, 0, 0),
        "prepare",
    )?];
    for level in 0..v.levels() {
        let pass = SPLIT_PASSES[level as usize];
        let layout = split_layout(v, level);
        let ctx = BContext {
            level,
            first_node: (1 << level) - 1,
            other_nodes: (1 << level..(2 << level) - 1).collect(),
            ids: layout.ids,
            ids_access: if layout.writes_ids {
                "read_write"
            } else {
                "read"
            },
            reads_ids: layout.reads_ids,
            writes_ids: layout.writes_ids,
            ..context(v, layout.tables, layout.first_table)
        };
        out.push(one("ssdo_b_split.wgsl.tera", &ctx, pass)?);
    }
    out.push(one(
        "ssdo_b_shade.wgsl.tera",
        &context(v, v.tables(), SHADE_FIRST_TABLE),
        "shade",
    )?);
    Ok(out)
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
            assert_eq!(modules.len() as u32, 2 + v.levels(), "{}", v.name());
        }
    }

    #[test]
    fn split_layouts_bind_ids_only_where_they_exist() {
        let v = BVariant {
            layers: 8,
            ..Default::default()
        };
        let layout = |level| split_layout(&v, level);
        assert_eq!(
            layout(0),
            SplitLayout {
                ids: Some(4),
                reads_ids: false,
                writes_ids: true,
                first_table: 5,
                tables: 1
            }
        );
        assert_eq!(
            layout(1),
            SplitLayout {
                ids: Some(4),
                reads_ids: true,
                writes_ids: true,
                first_table: 5,
                tables: 2
            }
        );
        assert_eq!(
            layout(2),
            SplitLayout {
                ids: Some(4),
                reads_ids: true,
                writes_ids: false,
                first_table: 5,
                tables: 4
            }
        );
        let v = BVariant {
            layers: 2,
            ..Default::default()
        };
        let none = SplitLayout {
            ids: None,
            reads_ids: false,
            writes_ids: false,
            first_table: 4,
            tables: 1,
        };
        assert_eq!(split_layout(&v, 0), none);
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
