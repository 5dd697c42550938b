//! The single-file interface of an external shader (`--external FILE.wgsl`): the user's file
//! declares these bindings of group 0 itself (`examples/external/plain-ao.wgsl` is a complete
//! shader):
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

use super::{Bind, ExternalShader, PassSource, compute_entry, declaration, spirv_check, validate};
use crate::error::GpuError;
use ssdo_codegen::code_hash;
use ssdo_codegen::naga;
use ssdo_codegen::naga::common::wgsl::TypeContext as _;
use ssdo_core::SsdoParams;
use ssdo_core::uniforms::UniformBlock;
use std::path::Path;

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

/// Reads, parses and validates `path` (naga), writes SPIR-V for Vulkan 1.3 and the oldest
/// target it can run on and runs spirv-val on both (as `cargo xtask validate` checks the
/// generated shaders), and checks the binding interface and the one compute entry point.
/// Every error names the file.
pub(super) fn load(path: &Path) -> Result<ExternalShader, GpuError> {
    let fail = |reason: String| GpuError::External {
        path: path.to_path_buf(),
        reason,
    };
    let mut wgsl = std::fs::read_to_string(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    // The uniform block comes from its Rust definition unless the shader spells it out
    // (then it must match exactly: `check_interface`); appended, so naga's line numbers stay
    // the file's.
    if !declares_params(&wgsl) {
        wgsl.push('\n');
        wgsl.push_str(&params_wgsl());
    }
    let shown = path.display().to_string();
    let (validated, subgroups) = validate(&wgsl, &shown).map_err(&fail)?;
    let entry = compute_entry(&validated.module, None).map_err(&fail)?;
    check_interface(&validated.module).map_err(&fail)?;
    spirv_check(&validated, &entry.name, subgroups).map_err(&fail)?;
    let stem = path
        .file_stem()
        .map_or_else(|| "shader".into(), |s| s.to_string_lossy().into_owned());
    let binds = vec![
        Bind::Params,
        Bind::Input(0),
        Bind::Input(1),
        Bind::Input(2),
        Bind::Output(0),
        Bind::Output(1),
    ];
    Ok(ExternalShader {
        path: path.to_path_buf(),
        name: format!("external:{stem}"),
        code_hash: code_hash(&wgsl),
        passes: vec![PassSource {
            name: "external".into(),
            file: path.to_path_buf(),
            entry: entry.name.clone(),
            workgroup: entry.workgroup_size,
            dispatch: super::Dispatch::Frame,
            binds,
            wgsl,
        }],
        targets: Vec::new(),
        settings: Vec::new(),
        values: Vec::new(),
        presets: Vec::new(),
        quality: None,
    })
}

/// Whether `wgsl` declares `struct SsdoParams` (outside comments).
pub(super) fn declares_params(wgsl: &str) -> bool {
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
pub(super) fn check_params(
    module: &naga::Module,
    inner: &naga::TypeInner,
) -> Result<(), Option<String>> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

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
        assert_eq!(s.passes[0].workgroup, [8, 4, 1]);
        assert_eq!(s.passes[0].entry, "main");
        assert!(s.name.starts_with("external:ssdo-external-"), "{}", s.name);
        assert_eq!(s.code_hash, code_hash(&s.passes[0].wgsl));
    }

    #[test]
    fn the_example_loads() {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/external/plain-ao.wgsl");
        let s = ExternalShader::load(&path).unwrap();
        assert_eq!(s.name, "external:plain-ao");
        assert_eq!(s.passes[0].workgroup, [8, 8, 1]);
        // It leaves the block to the loader, which appends the Rust definition's WGSL.
        assert!(!declares_params(&std::fs::read_to_string(&path).unwrap()));
        assert!(s.passes[0].wgsl.contains(&params_wgsl()));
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
