//! A user's own AO method, run beside ours (`--external F`): one compute shader (`F.wgsl`,
//! the fixed interface of [`single`]) or a manifest of several passes (`F.toml`,
//! [`manifest`]) with its own intermediate targets, a sampler and numeric settings. Each pass
//! is checked the way the generated shaders are (naga, SPIR-V for Vulkan 1.3 and the oldest
//! target it runs on, spirv-val) and against the bindings it declares, then bound to a
//! G-buffer as an [`SsdoPass`](crate::SsdoPass): [`ExternalPass`].
//!
//! In a manifest's passes the loader declares every binding, by name, from the pass's
//! `reads`, `writes` and `sampler` (appended to the file, so naga's line numbers stay the
//! file's), in this order in group 0:
//!
//! | name | declaration | holds |
//! |---|---|---|
//! | `params` | `var<uniform> params: SsdoParams` | the frame's uniforms ([`params_wgsl`]) |
//! | `settings` | `var<uniform> settings: ExternalSettings` | `frame_index: u32` (one more each frame), then each `[settings]` entry in name order, `i32` where `integer = true`, else `f32` |
//! | `nd`, `color`, `albedo` | `texture_2d<f32>` | the G-buffer inputs it reads (level 0), as in [`single`] |
//! | a target it reads | `texture_2d<f32>` (`<u32>` for r32uint) | every mip level |
//! | a target it writes | `texture_storage_2d<FORMAT, write>` | named `<target>_mip<k>` per level when it has several |
//! | `out_color`, `out_indirect` | `texture_storage_2d<rgba16float, write>` | rgb = final colour, a = visibility; rgb = indirect bounce |
//! | `linear_clamp` or `point_clamp` | `sampler` | clamp to edge |
//!
//! A pass dispatched per pixel of the frame or of a target runs `ceil(w / wx) x ceil(h / wy) x 1`
//! workgroups of its entry point's constant size; the passes together must write every pixel
//! of both outputs.

pub mod manifest;
mod pass;
pub mod single;

pub use manifest::{Dispatch, Format, Manifest, Sampler, Setting, Target};
pub use pass::ExternalPass;
pub use single::{BINDINGS, BindingKind, interface_wgsl, params_wgsl};

use crate::error::GpuError;
use ssdo_codegen::naga;
use ssdo_codegen::naga::common::wgsl::TypeContext as _;
use ssdo_codegen::spirv::{Validated, parse_and_validate, write_words};
use ssdo_codegen::{SpirvTarget, SpirvVal, code_hash};
use ssdo_core::Quality;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// What one binding of a pass holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bind {
    /// The [`ssdo_core::SsdoParams`] block.
    Params,
    /// The generated `ExternalSettings` block.
    Settings,
    /// A G-buffer input, by index of [`manifest::INPUTS`].
    Input(usize),
    /// A target, every level, by index.
    ReadTarget(usize),
    /// One level of a target: (target, level).
    WriteTarget(usize, u32),
    /// One of [`manifest::OUTPUTS`], by index.
    Output(usize),
    /// A clamp-to-edge sampler.
    Sampler(Sampler),
}

/// One pass of an external method, checked and ready to compile.
#[derive(Debug, Clone)]
pub struct PassSource {
    /// Its name (timer rows, messages).
    pub name: String,
    /// Its WGSL file.
    pub file: PathBuf,
    /// The WGSL that runs: the file's text with the loader's declarations appended.
    pub wgsl: String,
    /// Its compute entry point.
    pub entry: String,
    /// The entry point's workgroup size.
    pub workgroup: [u32; 3],
    /// How it is dispatched.
    pub dispatch: Dispatch,
    /// Binding `i` of group 0 holds `binds[i]`.
    pub binds: Vec<Bind>,
}

/// A user's AO method, checked and ready to bind, with its settings' current values.
#[derive(Debug, Clone)]
pub struct ExternalShader {
    /// The file it came from (the `.wgsl`, or the manifest).
    pub path: PathBuf,
    /// `external:<name>` (the manifest's name or the file stem; `-<quality>` for a preset):
    /// its variant name in tables and JSON.
    pub name: String,
    /// [`ssdo_codegen::code_hash`] of every pass's code and the manifest (comments and layout
    /// aside): a cached measurement of other code is never reused.
    pub code_hash: String,
    /// Its passes in order (one for a single `.wgsl`).
    pub passes: Vec<PassSource>,
    /// Its intermediate targets.
    pub targets: Vec<Target>,
    /// Its declared settings (none for a single `.wgsl`).
    pub settings: Vec<Setting>,
    /// The value of each setting, in [`ExternalShader::settings`] order.
    pub values: Vec<f32>,
    /// Its presets (a manifest's `[presets]`).
    pub presets: Vec<(Quality, Vec<f32>)>,
    /// The preset it runs as, where it runs one.
    pub quality: Option<Quality>,
}

impl ExternalShader {
    /// Loads `path`: a manifest where it ends in `.toml`, else one shader with the fixed
    /// interface of [`single`]. Every error names the file.
    pub fn load(path: &Path) -> Result<ExternalShader, GpuError> {
        if path.extension().is_some_and(|e| e == "toml") {
            load_manifest(path)
        } else {
            single::load(path)
        }
    }

    /// Sets one declared setting (its range and wholeness checked).
    pub fn set(&mut self, key: &str, value: f64) -> Result<(), GpuError> {
        let fail = |reason: String| GpuError::External {
            path: self.path.clone(),
            reason,
        };
        let Some(i) = self.settings.iter().position(|s| s.name == key) else {
            return Err(fail(format!(
                "`{key}` is not one of its settings ({})",
                manifest::names(&self.settings)
            )));
        };
        self.values[i] = self.settings[i].check(value).map_err(fail)?;
        Ok(())
    }

    /// Whether it declares a setting named `key`.
    pub fn declares(&self, key: &str) -> bool {
        self.settings.iter().any(|s| s.name == key)
    }

    /// This method at its preset of class `q` (named `external:<name>-<q>`), where it has one.
    pub fn at_quality(&self, q: Quality) -> Option<ExternalShader> {
        let (_, values) = self.presets.iter().find(|(p, _)| *p == q)?;
        let mut s = self.clone();
        s.values = values.clone();
        s.name = format!("{}-{}", self.name, q.token());
        s.quality = Some(q);
        Some(s)
    }

    /// The settings that differ from the defaults, by name.
    pub fn changed(&self) -> BTreeMap<String, f32> {
        self.settings
            .iter()
            .zip(&self.values)
            .filter(|(s, v)| s.default != **v)
            .map(|(s, v)| (s.name.clone(), *v))
            .collect()
    }

    /// The bytes of the `ExternalSettings` block for frame `frame_index`.
    pub fn settings_bytes(&self, frame_index: u32) -> Vec<u8> {
        let mut words: Vec<[u8; 4]> = vec![frame_index.to_le_bytes()];
        for (s, v) in self.settings.iter().zip(&self.values) {
            words.push(if s.integer {
                (v.round() as i32).to_le_bytes()
            } else {
                v.to_le_bytes()
            });
        }
        while !words.len().is_multiple_of(4) {
            words.push([0; 4]);
        }
        words.concat()
    }
}

/// The generated `ExternalSettings` struct: `frame_index`, each setting, padding to 16 bytes.
pub fn settings_wgsl(settings: &[Setting]) -> String {
    let mut s = String::from("struct ExternalSettings {\n    frame_index: u32,\n");
    for x in settings {
        let ty = if x.integer { "i32" } else { "f32" };
        s.push_str(&format!("    {}: {ty},\n", x.name));
    }
    for i in 0..(4 - (settings.len() + 1) % 4) % 4 {
        s.push_str(&format!("    _pad{i}: u32,\n"));
    }
    s.push_str("}\n");
    s
}

/// The name and WGSL type of binding `b` of a manifest's pass.
fn bind_declaration(b: Bind, targets: &[Target]) -> (String, String) {
    match b {
        Bind::Params => ("params".into(), "var<uniform> params: SsdoParams".into()),
        Bind::Settings => (
            "settings".into(),
            "var<uniform> settings: ExternalSettings".into(),
        ),
        Bind::Input(i) => {
            let n = manifest::INPUTS[i];
            (n.into(), format!("var {n}: texture_2d<f32>"))
        }
        Bind::ReadTarget(t) => {
            let t = &targets[t];
            (
                t.name.clone(),
                format!("var {}: texture_2d<{}>", t.name, t.format.sampled()),
            )
        }
        Bind::WriteTarget(t, mip) => {
            let t = &targets[t];
            let n = t.write_name(mip);
            let d = format!("var {n}: texture_storage_2d<{}, write>", t.format.wgsl());
            (n, d)
        }
        Bind::Output(i) => {
            let n = manifest::OUTPUTS[i];
            (
                n.into(),
                format!("var {n}: texture_storage_2d<rgba16float, write>"),
            )
        }
        Bind::Sampler(s) => {
            let n = match s {
                Sampler::Linear => "linear_clamp",
                Sampler::Point => "point_clamp",
            };
            (n.into(), format!("var {n}: sampler"))
        }
    }
}

/// The bindings of a declared pass, in binding order.
fn pass_binds(p: &manifest::PassDecl, targets: &[Target]) -> Vec<Bind> {
    let mut binds = vec![Bind::Params, Bind::Settings];
    for r in &p.reads {
        binds.push(match *r {
            manifest::Read::Input(i) => Bind::Input(i),
            manifest::Read::Target(t) => Bind::ReadTarget(t),
        });
    }
    for w in &p.writes {
        match *w {
            manifest::Write::Target(t) => {
                binds.extend((0..targets[t].mips).map(|m| Bind::WriteTarget(t, m)));
            }
            manifest::Write::Output(i) => binds.push(Bind::Output(i)),
        }
    }
    binds.extend(p.sampler.map(Bind::Sampler));
    binds
}

/// Every binding name a manifest can give a pass (inputs, outputs, samplers, targets and
/// their level bindings): for saying which one a pass uses without declaring it.
fn manifest_names(m: &Manifest) -> Vec<String> {
    let mut names: Vec<String> = manifest::INPUTS
        .iter()
        .chain(&manifest::OUTPUTS)
        .map(|s| s.to_string())
        .collect();
    names.extend(["linear_clamp".into(), "point_clamp".into()]);
    for t in &m.targets {
        names.push(t.name.clone());
        names.extend((0..t.mips).map(|k| t.write_name(k)));
    }
    names
}

/// Reads, checks and validates a manifest and each of its passes.
fn load_manifest(path: &Path) -> Result<ExternalShader, GpuError> {
    let fail = |reason: String| GpuError::External {
        path: path.to_path_buf(),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let stem = path
        .file_stem()
        .map_or_else(|| "external".into(), |s| s.to_string_lossy().into_owned());
    let m = Manifest::parse(&text, dir, &stem).map_err(&fail)?;
    let known = manifest_names(&m);
    let mut common = String::new();
    for c in &m.common {
        let t = std::fs::read_to_string(c)
            .map_err(|e| fail(format!("common = {}: cannot read: {e}", c.display())))?;
        common.push_str(&format!("\n// ---- {} ----\n{t}", c.display()));
    }
    let mut passes = Vec::new();
    let mut hashed = code_hash(&text);
    for p in &m.passes {
        let shown = p.file.display().to_string();
        let pfail = |reason: String| fail(format!("pass `{}` ({shown}): {reason}", p.name));
        let mut wgsl =
            std::fs::read_to_string(&p.file).map_err(|e| pfail(format!("cannot read: {e}")))?;
        let binds = pass_binds(p, &m.targets);
        wgsl.push_str(&common);
        wgsl.push_str("\n// ---- declared by the manifest loader (ssdo_wgpu::external) ----\n");
        if !single::declares_params(&wgsl) {
            wgsl.push_str(&params_wgsl());
        }
        wgsl.push_str(&settings_wgsl(&m.settings));
        let declared: Vec<(String, String)> = binds
            .iter()
            .map(|b| bind_declaration(*b, &m.targets))
            .collect();
        for (i, (_, d)) in declared.iter().enumerate() {
            wgsl.push_str(&format!("@group(0) @binding({i}) {d};\n"));
        }
        let (validated, subgroups) = validate(&wgsl, &shown)
            .map_err(|e| pfail(explain_unknown(&e, &known, &declared).unwrap_or(e)))?;
        let entry = compute_entry(&validated.module, p.entry.as_deref()).map_err(&pfail)?;
        for (_, var) in validated.module.global_variables.iter() {
            let Some(rb) = &var.binding else { continue };
            let ours = declared
                .get(rb.binding as usize)
                .filter(|_| rb.group == 0)
                .is_some_and(|(n, _)| var.name.as_deref() == Some(n.as_str()));
            if !ours {
                return Err(pfail(format!(
                    "`{}` at @group({}) @binding({}) is not declared by the manifest: the loader declares a pass's bindings from its `reads`, `writes` and `sampler` (this pass has {}); remove the declaration and name the resource there",
                    declaration(&validated.module, var),
                    rb.group,
                    rb.binding,
                    declared
                        .iter()
                        .map(|(n, _)| n.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
        if let Some((_, var)) = validated
            .module
            .global_variables
            .iter()
            .find(|(_, v)| v.binding.as_ref().is_some_and(|b| b.binding == 0))
        {
            single::check_params(&validated.module, &validated.module.types[var.ty].inner)
                .map_err(|d| {
                    pfail(format!(
                        "its `struct SsdoParams` is not the block: {}",
                        d.unwrap_or_default()
                    ))
                })?;
        }
        spirv_check(&validated, &entry.name, subgroups).map_err(&pfail)?;
        hashed.push_str(&code_hash(&wgsl));
        passes.push(PassSource {
            name: p.name.clone(),
            file: p.file.clone(),
            entry: entry.name.clone(),
            workgroup: entry.workgroup_size,
            dispatch: p.dispatch.clone(),
            binds,
            wgsl,
        });
    }
    Ok(ExternalShader {
        path: path.to_path_buf(),
        name: format!("external:{}", m.name),
        code_hash: code_hash(&hashed),
        passes,
        targets: m.targets.clone(),
        values: m.settings.iter().map(|s| s.default).collect(),
        settings: m.settings,
        presets: m.presets,
        quality: None,
    })
}

/// naga's parse and validation, with subgroup operations allowed only where the shader
/// needs them (then it targets Vulkan 1.1, else 1.0).
fn validate(wgsl: &str, shown: &str) -> Result<(Validated, bool), String> {
    match parse_and_validate(wgsl, shown, false) {
        Ok(v) => Ok((v, false)),
        Err(plain) => match parse_and_validate(wgsl, shown, true) {
            Ok(v) => Ok((v, true)),
            Err(_) => Err(format!("naga rejected it:\n{plain}")),
        },
    }
}

/// Where naga found an identifier that the manifest declares elsewhere but this pass does
/// not bind: says so, with naga's report.
fn explain_unknown(
    report: &str,
    known: &[String],
    declared: &[(String, String)],
) -> Option<String> {
    let tail = report
        .split("no definition in scope for identifier: `")
        .nth(1)?;
    let ident = &tail[..tail.find('`')?];
    if !known.iter().any(|k| k == ident) || declared.iter().any(|(n, _)| n == ident) {
        return None;
    }
    let field = if ident.starts_with("out_") || ident.contains("_mip") {
        "writes"
    } else if ident.ends_with("_clamp") {
        "sampler"
    } else {
        "reads (or writes)"
    };
    Some(format!(
        "it uses `{ident}`, a binding the manifest does not declare for this pass: add it to the pass's `{field}`\n{report}"
    ))
}

/// The module's compute entry point: the one named, or the only one.
fn compute_entry<'m>(
    module: &'m naga::Module,
    named: Option<&str>,
) -> Result<&'m naga::EntryPoint, String> {
    let compute: Vec<&naga::EntryPoint> = module
        .entry_points
        .iter()
        .filter(|e| e.stage == naga::ShaderStage::Compute)
        .collect();
    let names: Vec<&str> = compute.iter().map(|e| e.name.as_str()).collect();
    let entry = match (named, &compute[..]) {
        (Some(n), _) => *compute.iter().find(|e| e.name == n).ok_or_else(|| {
            format!(
                "no @compute entry point `{n}`; it has {}",
                if names.is_empty() {
                    "none".into()
                } else {
                    names.join(", ")
                }
            )
        })?,
        (None, [e]) => *e,
        (None, []) => {
            return Err(
                "no @compute entry point; expected exactly one (`@compute @workgroup_size(8, 8) fn main(...)`)"
                    .into(),
            );
        }
        (None, _) => {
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

/// SPIR-V of the entry point for Vulkan 1.3 and the baseline, each through spirv-val. Where
/// spirv-val is not installed, naga's validation stands alone, with a one-line warning (once).
fn spirv_check(v: &Validated, entry: &str, subgroups: bool) -> Result<(), String> {
    let spirv_val = match SpirvVal::locate() {
        Ok(s) => Some(s),
        Err(e) => {
            static WARNED: Once = Once::new();
            WARNED.call_once(|| {
                eprintln!("warning: external shaders are checked by naga only, not spirv-val: {e}")
            });
            None
        }
    };
    for target in [SpirvTarget::Vulkan1_3, SpirvTarget::baseline(subgroups)] {
        let (a, b) = target.spirv_version();
        let words = write_words(v, target, Some(entry))
            .map_err(|e| format!("naga could not write SPIR-V {a}.{b}: {e}"))?;
        if let Some(s) = &spirv_val {
            s.validate(&words, target)
                .map_err(|e| format!("spirv-val rejected its SPIR-V for {}: {e}", target.env()))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gtao() -> ExternalShader {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/external/gtao/gtao.toml");
        ExternalShader::load(&path).expect("the GTAO example loads")
    }

    #[test]
    fn the_gtao_example_loads_with_its_passes_bindings_and_presets() {
        let g = gtao();
        assert_eq!(g.name, "external:gtao");
        let names: Vec<&str> = g.passes.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["prefilter", "main", "denoise"]);
        // The prefilter writes five levels of `depth` (targets are in name order: ao, depth,
        // edges), each its own binding after params, settings and nd.
        let pre = &g.passes[0];
        assert_eq!(
            pre.binds[..3],
            [Bind::Params, Bind::Settings, Bind::Input(0)]
        );
        assert_eq!(
            pre.binds[3..],
            (0..5).map(|m| Bind::WriteTarget(1, m)).collect::<Vec<_>>()
        );
        assert!(pre.wgsl.contains(
            "@group(0) @binding(7) var depth_mip4: texture_storage_2d<r32float, write>;"
        ));
        let high = g.at_quality(Quality::High).unwrap();
        assert_eq!(high.name, "external:gtao-high");
        assert_eq!(
            high.changed(),
            BTreeMap::from([("slices".to_string(), 3.0), ("steps".to_string(), 3.0)])
        );
    }

    #[test]
    fn the_settings_block_matches_its_wgsl_layout() {
        let mut g = gtao();
        g.set("slices", 7.0).unwrap();
        let bytes = g.settings_bytes(5);
        // frame_index, then the settings in name order, padded to 16 bytes.
        assert_eq!(bytes.len() % 16, 0);
        assert_eq!(bytes.len(), 4 * (1 + g.settings.len()).next_multiple_of(4));
        assert_eq!(u32::from_le_bytes(bytes[0..4].try_into().unwrap()), 5);
        let wgsl = settings_wgsl(&g.settings);
        let members: Vec<&str> = wgsl
            .lines()
            .filter_map(|l| l.trim().split(':').next())
            .filter(|n| !n.starts_with("struct") && !n.starts_with('}'))
            .collect();
        let i = members.iter().position(|m| *m == "slices").unwrap();
        assert_eq!(
            i32::from_le_bytes(bytes[4 * i..4 * i + 4].try_into().unwrap()),
            7,
            "{wgsl}"
        );
        let p = members.iter().position(|m| *m == "power").unwrap();
        assert_eq!(
            f32::from_le_bytes(bytes[4 * p..4 * p + 4].try_into().unwrap()),
            2.2
        );
        // Out of range and not whole: refused, naming the file.
        let e = g.set("slices", 10.0).unwrap_err().to_string();
        assert!(e.contains("gtao.toml") && e.contains("[1, 9]"), "{e}");
        assert!(
            g.set("slices", 2.5)
                .unwrap_err()
                .to_string()
                .contains("whole number")
        );
        assert!(
            g.set("slicez", 2.0)
                .unwrap_err()
                .to_string()
                .contains("not one of its settings")
        );
    }
}
