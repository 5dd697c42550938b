//! Variant -> template context -> WGSL, one module per pass.

use crate::bindings::{Bindings, Sample, StorageFormat};
use crate::error::CodegenError;
use serde::Serialize;
use ssdo_core::uniforms::{SHADER_CONSTS, SatParams, UniformBlock, WgslConst};
use ssdo_core::{
    ColumnPass, InputSet, Precision, SatLines, SatVariant, ScanAlgorithm, Storage, Variant,
};
use std::collections::BTreeMap;

/// One generated shader module: one pass of one variant.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Module {
    /// Name of the variant it belongs to (`copy-x1` for the bandwidth floor).
    pub variant: String,
    /// Pass name: `rows`, `columns` or `copy`.
    pub pass: &'static str,
    /// Entry point.
    pub entry: &'static str,
    /// Whether the module uses subgroup operations (SPIR-V 1.3 / Vulkan 1.1 at least).
    pub subgroups: bool,
    /// Its group-0 bindings, as the WGSL declares them (`{{ bindings }}` in the template).
    pub bindings: Bindings,
    /// The WGSL text.
    pub wgsl: String,
}

impl Module {
    /// File stem in `shaders/`: `{variant}.{pass}`.
    pub fn stem(&self) -> String {
        format!("{}.{}", self.variant, self.pass)
    }
}

/// The template context shared by the SAT templates: everything a template may read.
#[derive(Serialize)]
struct SatContext {
    name: String,
    pass: &'static str,
    params: String,
    elem: &'static str,
    precision: &'static str,
    inputs: u32,
    rows: bool,
    texture: bool,
    scan: &'static str,
    single_tile: bool,
    consts: Consts,
}

fn context(v: &SatVariant, pass: &'static str, rows: bool) -> SatContext {
    SatContext {
        name: v.name(),
        pass,
        params: SatParams::wgsl(),
        elem: match v.precision {
            Precision::FixedU32 => "vec4<u32>",
            _ => "vec4<f32>",
        },
        precision: v.precision.token(),
        inputs: v.inputs.count(),
        rows,
        texture: v.storage == Storage::Texture,
        scan: v.scan.token(),
        single_tile: v.single_tile,
        consts: Consts::shader()
            .with(WgslConst::u32("INPUTS", v.inputs.count()))
            .with(WgslConst::u32("WORKGROUP_SIZE", v.workgroup_size()))
            .with(WgslConst::u32("TILE", v.tile))
            .with(WgslConst::u32("PER_INVOCATION", v.per_invocation))
            .with(WgslConst::u32("TREE_LEN", v.tree_len()))
            .with(WgslConst::u32("LOG_BANKS", v.padding.log_banks()))
            .with(WgslConst::u32("SHARED_LEN", v.shared_len()))
            .with(WgslConst::bool("ROWS", rows)),
    }
}

/// The bindings of a SAT pass (`rows`: it reads the input textures; else the row pass's
/// output, in place when that is a buffer) or of the copy kernel (as a row pass).
fn sat_bindings(v: &SatVariant, rows: bool) -> Bindings {
    let texture = v.storage == Storage::Texture;
    let (format, sampled) = match v.precision {
        Precision::FixedU32 => (StorageFormat::Rgba32Uint, Sample::Uint),
        _ => (StorageFormat::Rgba32Float, Sample::Float),
    };
    Bindings::new()
        .uniform("params", "SatParams")
        .when(texture, |b| {
            b.storage_texture("dst", format, true)
                .note("Output: a 2D array texture, one layer per input.")
        })
        .when(!texture, |b| {
            b.read_write("table", "Elem")
                .note("Output: a buffer holding one row-major width x height plane per input.")
        })
        .when(rows, |b| {
            b.texture("src0")
                .note("Inputs: the textures themselves.")
                .when(v.inputs.count() == 2, |b| b.texture("src1"))
        })
        .when(!rows && texture, |b| {
            b.texture_array("mid", sampled)
                .note("Input: the row pass's output.")
        })
}

fn render_one(
    template: &'static str,
    ctx: &SatContext,
    pass: &'static str,
    subgroups: bool,
    bindings: Bindings,
) -> Result<Module, CodegenError> {
    render_template(template, ctx, &ctx.name, pass, "main", subgroups, bindings)
}

/// The WGSL constants a template places by name, `{{ consts.NAME }}`: each one's whole
/// declaration, written from its Rust value by `ssdo_core::uniforms` (the shared tables, e.g.
/// [`SHADER_CONSTS`], and the variant's own values), so no template declares a constant from a
/// context field.
#[derive(Debug, Clone, Default, Serialize)]
#[serde(transparent)]
pub struct Consts(BTreeMap<&'static str, String>);

impl Consts {
    /// The constants of `tables`, later ones replacing earlier ones of the same name.
    pub fn of(tables: &[&[WgslConst]]) -> Self {
        tables
            .iter()
            .flat_map(|t| t.iter())
            .fold(Consts::default(), |c, &k| c.with(k))
    }

    /// The SAT and method passes' fixed constants ([`SHADER_CONSTS`]).
    pub fn shader() -> Self {
        Consts::of(&[SHADER_CONSTS])
    }

    /// These constants and `c` (replacing one of its name).
    pub fn with(mut self, c: WgslConst) -> Self {
        self.0.insert(c.name, c.wgsl());
        self
    }
}

/// A WGSL `f32` literal of `v` rounded to f32, that parses back to exactly that f32
/// (`ssdo_core::uniforms::f32_literal`: Rust's shortest round-trip digits; naga parses
/// `f`-suffixed literals with `str::parse::<f32>`). The one float-literal helper of every
/// template context.
pub fn f32_literal(v: impl Into<f64>) -> String {
    ssdo_core::uniforms::f32_literal(v.into() as f32)
}

/// Renders one template with a serialisable context into a module of `variant`; the template
/// declares its bindings with `{{ bindings }}`, written from `bindings`.
pub fn render_template(
    template: &'static str,
    ctx: &impl Serialize,
    variant: &str,
    pass: &'static str,
    entry: &'static str,
    subgroups: bool,
    bindings: Bindings,
) -> Result<Module, CodegenError> {
    let wgsl = text(template, ctx, variant, pass, &bindings)?;
    Ok(Module {
        variant: variant.into(),
        pass,
        entry,
        subgroups,
        bindings,
        wgsl,
    })
}

/// The module's WGSL: the template rendered by tera.
#[cfg(feature = "generate")]
fn text(
    template: &'static str,
    ctx: &impl Serialize,
    variant: &str,
    _pass: &'static str,
    bindings: &Bindings,
) -> Result<String, CodegenError> {
    let mut c =
        tera::Context::from_serialize(ctx).map_err(|e| template_error(variant, template, &e))?;
    c.insert("bindings", &bindings.wgsl());
    crate::templates::tera()
        .render(template, &c)
        .map_err(|e| template_error(variant, template, &e))
}

/// A shared snippet rendered on its own with `ctx`, for a template that takes it as a value
/// (the blur's compose).
#[cfg(feature = "generate")]
pub(crate) fn snippet(
    template: &'static str,
    ctx: &impl Serialize,
    variant: &str,
) -> Result<String, CodegenError> {
    let c =
        tera::Context::from_serialize(ctx).map_err(|e| template_error(variant, template, &e))?;
    crate::templates::tera()
        .render(template, &c)
        .map_err(|e| template_error(variant, template, &e))
}

/// Without tera the modules are prebuilt and no snippet is rendered.
#[cfg(not(feature = "generate"))]
pub(crate) fn snippet(
    _template: &'static str,
    _ctx: &impl Serialize,
    _variant: &str,
) -> Result<String, CodegenError> {
    Ok(String::new())
}

/// The module's WGSL: the prebuilt one (no tera in this build).
#[cfg(not(feature = "generate"))]
fn text(
    template: &'static str,
    _ctx: &impl Serialize,
    variant: &str,
    pass: &'static str,
    _bindings: &Bindings,
) -> Result<String, CodegenError> {
    let stem = format!("{variant}.{pass}");
    crate::prebuilt::wgsl(&stem)
        .map(str::to_owned)
        .ok_or_else(|| CodegenError::NotPrebuilt {
            variant: variant.into(),
            pass,
            template,
        })
}

#[cfg(feature = "generate")]
pub(crate) fn template_error(
    variant: &str,
    template: &'static str,
    e: &tera::Error,
) -> CodegenError {
    use std::error::Error as _;
    let mut message = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        message.push_str(&format!(": {s}"));
        source = s.source();
    }
    CodegenError::Template {
        variant: variant.into(),
        template,
        message,
    }
}

/// Renders every pass of a variant. Refuses structurally invalid variants before rendering.
pub fn render(variant: &Variant) -> Result<Vec<Module>, CodegenError> {
    variant
        .check_structure()
        .map_err(|refusal| CodegenError::Refused {
            variant: variant.name(),
            refusal,
        })?;
    match variant {
        Variant::Sat(v) => render_sat(v),
        Variant::A(v) => crate::ssdo_a::render(v),
        Variant::B(v) => crate::ssdo_b::render(v),
        Variant::C(v) => crate::ssdo_c::render(v),
    }
}

/// Every module a variant runs: its own passes and, for SSDO-B, the modules of the SAT variant
/// that builds its tables.
pub fn render_with_tables(variant: &Variant) -> Result<Vec<Module>, CodegenError> {
    let mut mods = render(variant)?;
    if let Variant::B(b) = variant {
        mods.extend(render(&Variant::Sat(b.sat))?);
    }
    Ok(mods)
}

/// `pass:hash` of each module, by [`crate::code_hash`].
pub fn module_hashes(modules: &[Module]) -> Vec<String> {
    modules
        .iter()
        .map(|m| format!("{}:{}", m.pass, crate::code_hash(&m.wgsl)))
        .collect()
}

/// One hash of everything a variant runs ([`render_with_tables`]): two variants share it
/// exactly when every module they run has the same code.
pub fn variant_code_hash(variant: &Variant) -> Result<String, CodegenError> {
    Ok(crate::code_hash(
        &module_hashes(&render_with_tables(variant)?).join("\n"),
    ))
}

fn render_sat(v: &SatVariant) -> Result<Vec<Module>, CodegenError> {
    SatLines::ALL
        .iter()
        .map(|&pass| {
            let rows = pass == SatLines::Rows;
            // The serial column pass walks columns one invocation each, with no scan.
            let (template, subgroups) = match (pass, v.columns) {
                (SatLines::Columns, ColumnPass::Serial) => ("sat_columns_serial.wgsl.tera", false),
                _ => ("sat_lines.wgsl.tera", v.scan == ScanAlgorithm::Subgroup),
            };
            let ctx = context(v, pass.name(), rows);
            render_one(
                template,
                &ctx,
                pass.name(),
                subgroups,
                sat_bindings(v, rows),
            )
        })
        .collect()
}

/// Renders the copy kernel (the bandwidth floor) for one or two inputs and an output kind.
pub fn render_copy(inputs: InputSet, storage: Storage) -> Result<Module, CodegenError> {
    let v = SatVariant {
        inputs,
        storage,
        precision: Precision::F32,
        ..SatVariant::default()
    };
    let mut ctx = context(&v, "copy", true);
    ctx.name = copy_name(inputs, storage);
    render_one(
        "copy.wgsl.tera",
        &ctx,
        "copy",
        false,
        sat_bindings(&v, true),
    )
}

/// Name of the copy kernel for an input set and output kind, e.g. `copy-x1-buf`.
pub fn copy_name(inputs: InputSet, storage: Storage) -> String {
    let s = if storage == Storage::Buffer {
        "buf"
    } else {
        "tex"
    };
    format!("copy-x{}-{s}", inputs.count())
}
