//! A user's own AO compute shader, run beside the methods (`--external FILE.wgsl`): loaded,
//! checked the way the generated shaders are (naga, SPIR-V, spirv-val) and against the binding
//! interface below, then bound to a G-buffer as an [`SsdoPass`] of one dispatch.
//!
//! The interface (group 0; `examples/external/plain-ao.wgsl` is a complete shader):
//!
//! | binding | declaration | holds |
//! |---|---|---|
//! | 0 | `var<uniform> params: SsdoParams` | the frame's uniforms, [`ssdo_core::SsdoParams`] exactly ([`params_wgsl`]) |
//! | 1 | `var nd: texture_2d<f32>` | full resolution: view-space unit normal (xyz, facing the eye), linear depth (w, > 0; sky is 0, or any depth that is not in [f32 `MIN_POSITIVE`, 1e10]) |
//! | 2 | `var color: texture_2d<f32>` | full resolution: direct-lit colour, sun plus unoccluded sky (alpha 0 for sky) |
//! | 3 | `var albedo: texture_2d<f32>` | albedo |
//! | 4 | `var out_color: texture_storage_2d<rgba16float, write>` | rgb = final colour, a = visibility |
//! | 5 | `var out_indirect: texture_storage_2d<rgba16float, write>` | rgb = indirect bounce |
//!
//! One `@compute` entry point (any name), with a constant workgroup size `(wx, wy, wz)`; it
//! is dispatched `ceil(width / wx) x ceil(height / wy) x 1` and must write every pixel of both
//! outputs. Every binding must be declared (names are free); no other bindings.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::gbuffer::GBufferViews;
use crate::output::{OUTPUT_FORMAT, Output};
use crate::pass::SsdoPass;
use crate::texture::check_dimensions;
use crate::timer::Timer;
use crate::util::{dispatch, uniform_buffer};
use ssdo_codegen::naga;
use ssdo_codegen::naga::common::wgsl::TypeContext as _;
use ssdo_codegen::spirv::{Validated, parse_and_validate, write_words};
use ssdo_codegen::{SpirvTarget, SpirvVal, code_hash};
use ssdo_core::gbuffer::synthetic_frame;
use ssdo_core::uniforms::UniformBlock;
use ssdo_core::{SsdoParams, SsdoSettings};
use std::path::{Path, PathBuf};

/// What one binding of the interface is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BindingKind {
    /// `var<uniform>` of the [`SsdoParams`] block.
    Params,
    /// `texture_2d<f32>`.
    Texture,
    /// `texture_storage_2d<rgba16float, write>`.
    Output,
}

/// The interface's bindings of group 0: `(binding, usual name, kind)`, in binding order.
pub const BINDINGS: [(u32, &str, BindingKind); 6] = [
    (0, "params", BindingKind::Params),
    (1, "nd", BindingKind::Texture),
    (2, "color", BindingKind::Texture),
    (3, "albedo", BindingKind::Texture),
    (4, "out_color", BindingKind::Output),
    (5, "out_indirect", BindingKind::Output),
];

impl BindingKind {
    /// The declaration the interface expects, with the usual name.
    pub fn declaration(self, name: &str) -> String {
        match self {
            BindingKind::Params => format!("var<uniform> {name}: SsdoParams"),
            BindingKind::Texture => format!("var {name}: texture_2d<f32>"),
            BindingKind::Output => {
                format!("var {name}: texture_storage_2d<rgba16float, write>")
            }
        }
    }
}

/// The WGSL declaration of [`SsdoParams`] an external shader must contain (generated from
/// the Rust definition, so it cannot drift).
pub fn params_wgsl() -> String {
    SsdoParams::wgsl()
}

/// The whole interface as WGSL: the [`SsdoParams`] struct and the six bindings.
pub fn interface_wgsl() -> String {
    let mut s = params_wgsl();
    for (b, name, kind) in BINDINGS {
        s.push_str(&format!(
            "@group(0) @binding({b}) {};\n",
            kind.declaration(name)
        ));
    }
    s
}

/// A user's compute shader, checked and ready to bind.
#[derive(Debug, Clone)]
pub struct ExternalShader {
    /// The file it came from.
    pub path: PathBuf,
    /// `external:<file stem>`: its variant name in tables and JSON.
    pub name: String,
    /// The WGSL that runs: the file's text, with [`params_wgsl`] appended when the file does
    /// not declare `SsdoParams` itself (appended, so naga's line numbers stay the file's).
    pub wgsl: String,
    /// [`ssdo_codegen::code_hash`] of the text (comments and layout aside).
    pub code_hash: String,
    /// The compute entry point's workgroup size.
    pub workgroup: [u32; 3],
    /// The compute entry point's name.
    pub entry: String,
}

impl ExternalShader {
    /// Reads, parses and validates `path` (naga), writes SPIR-V for Vulkan 1.3 and the oldest
    /// target it can run on and runs spirv-val on both (as `cargo xtask validate` checks the
    /// generated shaders; spirv-val must be installed), and checks the binding interface and
    /// the one compute entry point. Every error names the file.
    pub fn load(path: &Path) -> Result<ExternalShader, GpuError> {
        let fail = |reason: String| GpuError::External {
            path: path.to_path_buf(),
            reason,
        };
        let mut wgsl =
            std::fs::read_to_string(path).map_err(|e| fail(format!("cannot read: {e}")))?;
        // The uniform block comes from its Rust definition unless the shader spells it out
        // (then it must match exactly: `check_interface`).
        if !declares_params(&wgsl) {
            wgsl.push('\n');
            wgsl.push_str(&params_wgsl());
        }
        let shown = path.display().to_string();
        // A shader with subgroup operations validates only with them allowed; one without
        // is written and checked for the oldest target, Vulkan 1.0.
        let (validated, subgroups) = match parse_and_validate(&wgsl, &shown, false) {
            Ok(v) => (v, false),
            Err(plain) => match parse_and_validate(&wgsl, &shown, true) {
                Ok(v) => (v, true),
                Err(_) => return Err(fail(format!("naga rejected it:\n{plain}"))),
            },
        };
        let entry = compute_entry(&validated.module).map_err(&fail)?;
        check_interface(&validated.module).map_err(&fail)?;
        spirv_check(&validated, &entry.name, subgroups).map_err(&fail)?;
        let stem = path
            .file_stem()
            .map_or_else(|| "shader".into(), |s| s.to_string_lossy().into_owned());
        Ok(ExternalShader {
            path: path.to_path_buf(),
            name: format!("external:{stem}"),
            code_hash: code_hash(&wgsl),
            wgsl,
            workgroup: entry.workgroup_size,
            entry: entry.name.clone(),
        })
    }
}

/// Whether `wgsl` declares `struct SsdoParams` (outside comments).
fn declares_params(wgsl: &str) -> bool {
    wgsl.lines().any(|l| {
        let code = l.find("//").map_or(l, |i| &l[..i]);
        let mut words = code.split(|c: char| !(c.is_alphanumeric() || c == '_'));
        let mut prev = "";
        words.any(|w| {
            let hit = prev == "struct" && w == "SsdoParams";
            if !w.is_empty() {
                prev = w;
            }
            hit
        })
    })
}

/// The module's one compute entry point, with a constant workgroup size.
fn compute_entry(module: &naga::Module) -> Result<&naga::EntryPoint, String> {
    let compute: Vec<&naga::EntryPoint> = module
        .entry_points
        .iter()
        .filter(|e| e.stage == naga::ShaderStage::Compute)
        .collect();
    let entry = match compute[..] {
        [e] => e,
        [] => {
            return Err(
                "no @compute entry point; expected exactly one (`@compute @workgroup_size(8, 8) fn main(...)`)"
                    .into(),
            );
        }
        _ => {
            let names: Vec<&str> = compute.iter().map(|e| e.name.as_str()).collect();
            return Err(format!(
                "{} @compute entry points ({}); expected exactly one",
                names.len(),
                names.join(", ")
            ));
        }
    };
    if entry.workgroup_size_overrides.is_some() {
        return Err(format!(
            "entry point `{}`: the workgroup size must be constant, not set by an override",
            entry.name
        ));
    }
    Ok(entry)
}

/// A global's declaration as WGSL, for messages.
fn declaration(module: &naga::Module, var: &naga::GlobalVariable) -> String {
    let space = match var.space {
        naga::AddressSpace::Handle => String::new(),
        naga::AddressSpace::Uniform => "<uniform>".into(),
        naga::AddressSpace::Storage { access } if access.contains(naga::StorageAccess::STORE) => {
            "<storage, read_write>".into()
        }
        naga::AddressSpace::Storage { .. } => "<storage>".into(),
        other => format!("<{other:?}>"),
    };
    format!(
        "var{space} {}: {}",
        var.name.as_deref().unwrap_or("_"),
        module.types.type_to_string(var.ty)
    )
}

/// Checks that group 0 binds exactly [`BINDINGS`], each with the expected type.
fn check_interface(module: &naga::Module) -> Result<(), String> {
    let mut found: [Option<&naga::GlobalVariable>; 6] = [None; 6];
    for (_, var) in module.global_variables.iter() {
        let Some(rb) = &var.binding else { continue };
        match found.get_mut(rb.binding as usize) {
            Some(slot) if rb.group == 0 => *slot = Some(var),
            _ => {
                return Err(format!(
                    "@group({}) @binding({}) `{}` is not part of the interface (group 0, bindings 0-5)",
                    rb.group,
                    rb.binding,
                    declaration(module, var)
                ));
            }
        }
    }
    for ((b, name, kind), var) in BINDINGS.into_iter().zip(found) {
        let expected = kind.declaration(name);
        let Some(var) = var else {
            return Err(format!(
                "@group(0) @binding({b}) is missing: expected `{expected}`"
            ));
        };
        check_binding(module, var, kind).map_err(|detail| match detail {
            None => format!(
                "@group(0) @binding({b}) is `{}`: expected `{expected}`",
                declaration(module, var)
            ),
            Some(detail) => format!(
                "@group(0) @binding({b}) `{}` is not the SsdoParams block: {detail}; declare it as\n{}",
                declaration(module, var),
                params_wgsl()
            ),
        })?;
    }
    Ok(())
}

/// `Err(None)`: another type than the interface's; `Err(Some(why))`: a uniform struct that is
/// not [`SsdoParams`].
fn check_binding(
    module: &naga::Module,
    var: &naga::GlobalVariable,
    kind: BindingKind,
) -> Result<(), Option<String>> {
    let inner = &module.types[var.ty].inner;
    match kind {
        BindingKind::Params => {
            if var.space != naga::AddressSpace::Uniform {
                return Err(None);
            }
            check_params(module, inner)
        }
        BindingKind::Texture => match inner {
            naga::TypeInner::Image {
                dim: naga::ImageDimension::D2,
                arrayed: false,
                class:
                    naga::ImageClass::Sampled {
                        kind: naga::ScalarKind::Float,
                        multi: false,
                    },
            } => Ok(()),
            _ => Err(None),
        },
        BindingKind::Output => match inner {
            naga::TypeInner::Image {
                dim: naga::ImageDimension::D2,
                arrayed: false,
                class:
                    naga::ImageClass::Storage {
                        format: naga::StorageFormat::Rgba16Float,
                        access,
                    },
            } if *access == naga::StorageAccess::STORE => Ok(()),
            _ => Err(None),
        },
    }
}

/// Checks a uniform's struct against [`SsdoParams`]: every member's name, type and offset.
fn check_params(module: &naga::Module, inner: &naga::TypeInner) -> Result<(), Option<String>> {
    let naga::TypeInner::Struct { members, span } = inner else {
        return Err(Some("not a struct".into()));
    };
    let fields = SsdoParams::FIELDS;
    for (i, &(name, ty, offset)) in fields.iter().enumerate() {
        let Some(m) = members.get(i) else {
            return Err(Some(format!("member {i} `{name}: {ty}` is missing")));
        };
        let got_name = m.name.as_deref().unwrap_or("_");
        let got_ty = module.types.type_to_string(m.ty);
        if got_name != name || got_ty != ty || m.offset as usize != offset {
            return Err(Some(format!(
                "member {i} is `{got_name}: {got_ty}` at offset {}, expected `{name}: {ty}` at offset {offset}",
                m.offset
            )));
        }
    }
    let size = size_of::<SsdoParams>();
    if members.len() != fields.len() || *span as usize != size {
        return Err(Some(format!(
            "{} members in {span} bytes, expected {} in {size}",
            members.len(),
            fields.len(),
        )));
    }
    Ok(())
}

/// SPIR-V of the entry point for Vulkan 1.3 and the baseline, each through spirv-val.
fn spirv_check(v: &Validated, entry: &str, subgroups: bool) -> Result<(), String> {
    let spirv_val = SpirvVal::locate().map_err(|e| e.to_string())?;
    for target in [SpirvTarget::Vulkan1_3, SpirvTarget::baseline(subgroups)] {
        let (a, b) = target.spirv_version();
        let words = write_words(v, target, Some(entry))
            .map_err(|e| format!("naga could not write SPIR-V {a}.{b}: {e}"))?;
        spirv_val
            .validate(&words, target)
            .map_err(|e| format!("spirv-val rejected its SPIR-V for {}: {e}", target.env()))?;
    }
    Ok(())
}

/// An [`ExternalShader`] compiled for a device and bound to a G-buffer: one dispatch.
pub struct ExternalPass {
    name: String,
    workgroup: [u32; 3],
    params: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    bound: Bound,
}

/// What depends on the G-buffer.
struct Bound {
    width: u32,
    height: u32,
    bind: wgpu::BindGroup,
    output: Output,
}

/// The interface's bind group layout (explicit, so a binding the entry point does not use is
/// still bound).
fn layout_entries() -> Vec<wgpu::BindGroupLayoutEntry> {
    BINDINGS
        .iter()
        .map(|&(binding, _, kind)| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: match kind {
                BindingKind::Params => wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(size_of::<SsdoParams>() as u64),
                },
                BindingKind::Texture => wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                BindingKind::Output => wgpu::BindingType::StorageTexture {
                    access: wgpu::StorageTextureAccess::WriteOnly,
                    format: OUTPUT_FORMAT,
                    view_dimension: wgpu::TextureViewDimension::D2,
                },
            },
            count: None,
        })
        .collect()
}

impl ExternalPass {
    /// Compiles `shader` for this device and binds it to `gbuffer`; the device's refusal
    /// (a workgroup beyond its limits, a feature it lacks) is an error, not a panic. The
    /// uniforms hold a placeholder frame until [`SsdoPass::set_frame`] is called.
    pub fn new(
        ctx: &GpuContext,
        shader: &ExternalShader,
        gbuffer: &GBufferViews,
    ) -> Result<ExternalPass, GpuError> {
        check_views(ctx, gbuffer)?;
        let name = &shader.name;
        let placeholder = SsdoParams::new(
            &synthetic_frame(gbuffer.width, gbuffer.height),
            &SsdoSettings::default(),
        );
        let (params, layout, pipeline) = ctx.scoped(&format!("creating {name}"), || {
            let params = uniform_buffer(ctx, &format!("{name} params"), &placeholder);
            let module = ctx
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(name),
                    source: wgpu::ShaderSource::Wgsl(shader.wgsl.as_str().into()),
                });
            let layout = ctx
                .device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(name),
                    entries: &layout_entries(),
                });
            let pipeline_layout =
                ctx.device
                    .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some(name),
                        bind_group_layouts: &[Some(&layout)],
                        immediate_size: 0,
                    });
            let pipeline = ctx
                .device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(name),
                    layout: Some(&pipeline_layout),
                    module: &module,
                    entry_point: Some(&shader.entry),
                    compilation_options: Default::default(),
                    cache: None,
                });
            (params, layout, pipeline)
        })?;
        let bound = bind(ctx, name, shader.workgroup, &params, &layout, gbuffer)?;
        Ok(ExternalPass {
            name: name.clone(),
            workgroup: shader.workgroup,
            params,
            layout,
            pipeline,
            bound,
        })
    }

    /// Workgroups of the dispatch over a `width x height` frame.
    fn groups(workgroup: [u32; 3], width: u32, height: u32) -> [u32; 2] {
        [width.div_ceil(workgroup[0]), height.div_ceil(workgroup[1])]
    }
}

/// Refuses views without level 0 and sizes beyond the device's texture limit.
fn check_views(ctx: &GpuContext, g: &GBufferViews) -> Result<(), GpuError> {
    check_dimensions(&ctx.limits, g.width, g.height)?;
    if g.nd.is_empty() || g.color.is_empty() {
        return Err(GpuError::Size {
            what: "G-buffer levels",
            value: format!("{} nd, {} colour", g.nd.len(), g.color.len()),
            limit: "at least level 0 of each".into(),
        });
    }
    Ok(())
}

/// The output and the bind group for `g`, after checking the dispatch fits the device.
fn bind(
    ctx: &GpuContext,
    name: &str,
    workgroup: [u32; 3],
    params: &wgpu::Buffer,
    layout: &wgpu::BindGroupLayout,
    g: &GBufferViews,
) -> Result<Bound, GpuError> {
    let max = ctx.device.limits().max_compute_workgroups_per_dimension;
    let groups = ExternalPass::groups(workgroup, g.width, g.height);
    if groups[0].max(groups[1]) > max {
        return Err(GpuError::Size {
            what: "external dispatch",
            value: format!(
                "{}x{} workgroups of {}x{} for {}x{}",
                groups[0], groups[1], workgroup[0], workgroup[1], g.width, g.height
            ),
            limit: format!("at most {max} per dimension (max_compute_workgroups_per_dimension)"),
        });
    }
    ctx.scoped(
        &format!("binding {name} to a {}x{} G-buffer", g.width, g.height),
        || {
            let output = Output::new(ctx, g.width, g.height);
            use wgpu::BindingResource::TextureView as T;
            let resources = [
                params.as_entire_binding(),
                T(&g.nd[0]),
                T(&g.color[0]),
                T(&g.albedo),
                T(&output.color_view),
                T(&output.indirect_view),
            ];
            let entries: Vec<wgpu::BindGroupEntry<'_>> = resources
                .into_iter()
                .enumerate()
                .map(|(i, resource)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource,
                })
                .collect();
            let bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(name),
                layout,
                entries: &entries,
            });
            Bound {
                width: g.width,
                height: g.height,
                bind,
                output,
            }
        },
    )
}

impl SsdoPass for ExternalPass {
    fn variant_name(&self) -> String {
        self.name.clone()
    }

    fn pass_names(&self) -> Vec<String> {
        vec!["external".into()]
    }

    fn set_frame(&self, queue: &wgpu::Queue, params: &SsdoParams) {
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(params));
    }

    fn encode_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        index: u32,
        timer: Option<(&Timer, u32)>,
    ) {
        if index != 0 {
            return;
        }
        let b = &self.bound;
        let groups = ExternalPass::groups(self.workgroup, b.width, b.height);
        let label = format!("{} external", self.name);
        dispatch(encoder, &label, &self.pipeline, &b.bind, groups, timer);
    }

    fn output(&self) -> &Output {
        &self.bound.output
    }

    /// Keeps the pipeline and the uniforms; call `set_frame` with the new size's frame.
    fn resize(&mut self, ctx: &GpuContext, gbuffer: &GBufferViews) -> Result<(), GpuError> {
        check_views(ctx, gbuffer)?;
        self.bound = bind(
            ctx,
            &self.name,
            self.workgroup,
            &self.params,
            &self.layout,
            gbuffer,
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A shader body that reads `color` and writes `out_color` only, so the other bindings
    /// can be dropped or changed and naga still accepts the code.
    const MAIN: &str = "
@compute @workgroup_size(8, 4, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    textureStore(out_color, id.xy, textureLoad(color, id.xy, 0) * params.radius);
}
";

    /// Writes `wgsl` to a fresh file named after the test and loads it.
    fn load_text(test: &str, wgsl: &str) -> (PathBuf, Result<ExternalShader, GpuError>) {
        let path =
            std::env::temp_dir().join(format!("ssdo-external-{}-{test}.wgsl", std::process::id()));
        std::fs::write(&path, wgsl).unwrap();
        let r = ExternalShader::load(&path);
        let _ = std::fs::remove_file(&path);
        (path, r)
    }

    /// The error's message, which must name the file.
    fn error(test: &str, wgsl: &str) -> String {
        let (path, r) = load_text(test, wgsl);
        let e = r.expect_err("a bad shader must be refused");
        assert!(matches!(e, GpuError::External { .. }), "{e:?}");
        let msg = e.to_string();
        assert!(
            msg.contains(&path.display().to_string()),
            "the message names the file: {msg}"
        );
        msg
    }

    #[test]
    fn the_interface_with_a_trivial_main_loads() {
        let (_, r) = load_text("good", &(interface_wgsl() + MAIN));
        let s = r.unwrap();
        assert_eq!(s.workgroup, [8, 4, 1]);
        assert_eq!(s.entry, "main");
        assert!(s.name.starts_with("external:ssdo-external-"), "{}", s.name);
        assert_eq!(s.code_hash, code_hash(&s.wgsl));
    }

    #[test]
    fn the_example_loads() {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/external/plain-ao.wgsl");
        let s = ExternalShader::load(&path).unwrap();
        assert_eq!(s.name, "external:plain-ao");
        assert_eq!(s.workgroup, [8, 8, 1]);
        // It leaves the block to the loader, which appends the Rust definition's WGSL.
        assert!(!declares_params(&std::fs::read_to_string(&path).unwrap()));
        assert!(s.wgsl.contains(&params_wgsl()));
    }

    #[test]
    fn a_missing_file_is_named() {
        let path = Path::new("no/such/dir/shader.wgsl");
        let e = ExternalShader::load(path).unwrap_err().to_string();
        assert!(
            e.contains("no/such/dir/shader.wgsl") && e.contains("cannot read"),
            "{e}"
        );
    }

    #[test]
    fn a_missing_binding_is_named_with_its_declaration() {
        let wgsl =
            interface_wgsl().replace("@group(0) @binding(3) var albedo: texture_2d<f32>;\n", "");
        let e = error("missing", &(wgsl + MAIN));
        assert!(
            e.contains("@group(0) @binding(3) is missing")
                && e.contains("expected `var albedo: texture_2d<f32>`"),
            "{e}"
        );
    }

    #[test]
    fn a_wrong_binding_type_names_both_types() {
        let wgsl = interface_wgsl().replace(
            "var out_indirect: texture_storage_2d<rgba16float, write>",
            "var out_indirect: texture_2d<f32>",
        );
        let e = error("mistyped", &(wgsl + MAIN));
        assert!(
            e.contains("@group(0) @binding(5) is `var out_indirect: texture_2d<f32>`")
                && e.contains("texture_storage_2d<rgba16float, write>"),
            "{e}"
        );
        // The wrong format, and read_write access, are refused too.
        for (test, from, to) in [
            (
                "format",
                "rgba16float, write>;\n@group(0) @binding(5)",
                "rgba32float, write>;\n@group(0) @binding(5)",
            ),
            (
                "access",
                "var out_indirect: texture_storage_2d<rgba16float, write>",
                "var out_indirect: texture_storage_2d<rgba16float, read_write>",
            ),
            ("space", "var<uniform> params", "var<storage> params"),
        ] {
            let wgsl = interface_wgsl().replace(from, to);
            assert_ne!(wgsl, interface_wgsl(), "{test}");
            let e = error(test, &(wgsl + MAIN));
            assert!(e.contains("expected `var"), "{test}: {e}");
        }
    }

    #[test]
    fn a_params_block_unlike_ours_names_the_member() {
        let wgsl = interface_wgsl().replace("    depth_bias: f32,\n", "    bias: f32,\n");
        let e = error("params", &(wgsl + MAIN));
        assert!(
            e.contains(
                "member 11 is `bias: f32` at offset 116, expected `depth_bias: f32` at offset 116"
            ) && e.contains("struct SsdoParams {"),
            "{e}"
        );
        // The block's last member: dropping it leaves nothing after it to take its place.
        let wgsl = interface_wgsl().replace("    _pad4: u32,\n", "");
        let e = error("short", &(wgsl + MAIN));
        assert!(e.contains("member 29 `_pad4: u32` is missing"), "{e}");
    }

    #[test]
    fn a_syntax_error_shows_nagas_report() {
        let wgsl = interface_wgsl() + MAIN.replace("id.xy, 0)", "id.xy 0)").as_str();
        let e = error("syntax", &wgsl);
        assert!(
            e.contains("naga rejected it") && e.contains("expected"),
            "{e}"
        );
    }

    #[test]
    fn no_compute_entry_point_is_refused() {
        let wgsl = interface_wgsl() + "fn main() {}\n";
        let e = error("entry", &wgsl);
        assert!(e.contains("no @compute entry point"), "{e}");
        let two = interface_wgsl() + MAIN + "@compute @workgroup_size(1) fn other() {}\n";
        let e = error("entries", &two);
        assert!(e.contains("2 @compute entry points (main, other)"), "{e}");
    }

    #[test]
    fn a_binding_outside_the_interface_is_refused() {
        let wgsl = interface_wgsl() + "@group(1) @binding(0) var extra: texture_2d<f32>;\n" + MAIN;
        let e = error("extra", &wgsl);
        assert!(
            e.contains(
                "@group(1) @binding(0) `var extra: texture_2d<f32>` is not part of the interface"
            ),
            "{e}"
        );
    }
}
