//! The manifest of a multi-pass external method (`F.toml`): its passes in order, its
//! intermediate targets, its numeric settings and their presets, read and checked before any
//! shader is parsed. Every error names the key and what is wrong with it.
//!
//! ```toml
//! name = "gtao"                        # optional: the file stem
//! common = ["common.wgsl"]             # optional: WGSL appended to every pass (shared helpers)
//! [settings]                           # a uniform block `settings` (members in name order)
//! slices = { default = 3, range = [1, 9], integer = true }   # i32 in WGSL
//! radius_multiplier = { default = 1.457, range = [0.5, 3.0] } # f32
//! [presets]                            # optional: low, medium, high, ultra
//! low = { slices = 1 }
//! [targets]                            # intermediate textures
//! depth = { format = "r32float", size = "full", mips = 5 }
//! [[pass]]                             # in order
//! name = "prefilter"                   # optional: the file stem
//! file = "prefilter.wgsl"              # relative to the manifest
//! entry = "main"                       # optional: the one @compute entry point
//! dispatch = "depth"                   # per texel of a target's level 0; "frame"; [x, y, z] workgroups;
//!                                      # or { target = "depth", level = 1 }: per 2x2 block of level 0
//! reads = ["nd"]                       # G-buffer inputs and earlier passes' targets
//! writes = ["depth"]                   # targets, out_color, out_indirect
//! sampler = "point"                    # optional: "linear" or "point" (clamp to edge)
//! ```

use serde::Deserialize;
use ssdo_core::Quality;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Formats a target may have: each is a storage format of WebGPU core.
pub const FORMATS: [(&str, Format); 6] = [
    ("r32float", Format::R32Float),
    ("rg32float", Format::Rg32Float),
    ("rgba16float", Format::Rgba16Float),
    ("rgba32float", Format::Rgba32Float),
    ("rgba8unorm", Format::Rgba8Unorm),
    ("r32uint", Format::R32Uint),
];

/// The G-buffer inputs a pass may read (level 0, full resolution).
pub const INPUTS: [&str; 3] = ["nd", "color", "albedo"];

/// The method's outputs (full resolution, `rgba16float`, write-only): what every method writes.
pub const OUTPUTS: [&str; 2] = ["out_color", "out_indirect"];

/// Names the loader declares in every pass, so no setting or target may take them.
pub const RESERVED: [&str; 6] = [
    "params",
    "settings",
    "linear_clamp",
    "point_clamp",
    "frame_index",
    "ExternalSettings",
];

/// Most settings a manifest may declare (the uniform block stays under 256 bytes).
pub const MAX_SETTINGS: usize = 48;

/// Most mip levels of a target.
pub const MAX_MIPS: u32 = 12;

/// A target's texel format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// One f32.
    R32Float,
    /// Two f32.
    Rg32Float,
    /// Four f16.
    Rgba16Float,
    /// Four f32.
    Rgba32Float,
    /// Four unorm8.
    Rgba8Unorm,
    /// One u32.
    R32Uint,
}

impl Format {
    /// The WGSL storage format name.
    pub fn wgsl(self) -> &'static str {
        FORMATS
            .iter()
            .find(|(_, f)| *f == self)
            .map_or("r32float", |(n, _)| n)
    }

    /// The wgpu format.
    pub fn wgpu(self) -> wgpu::TextureFormat {
        use wgpu::TextureFormat as T;
        match self {
            Format::R32Float => T::R32Float,
            Format::Rg32Float => T::Rg32Float,
            Format::Rgba16Float => T::Rgba16Float,
            Format::Rgba32Float => T::Rgba32Float,
            Format::Rgba8Unorm => T::Rgba8Unorm,
            Format::R32Uint => T::R32Uint,
        }
    }

    /// The sampled type's scalar in WGSL (`f32` or `u32`).
    pub fn sampled(self) -> &'static str {
        match self {
            Format::R32Uint => "u32",
            _ => "f32",
        }
    }

    /// Whether a linear sampler may filter it without optional features.
    pub fn filterable(self) -> bool {
        matches!(self, Format::Rgba16Float | Format::Rgba8Unorm)
    }
}

/// A target's size relative to the frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// The frame's size.
    Full,
    /// Half of it, rounded up.
    Half,
    /// A quarter of it, rounded up.
    Quarter,
}

impl Scale {
    /// The level-0 size of a target of this scale on a `width x height` frame.
    pub fn of(self, width: u32, height: u32) -> (u32, u32) {
        let d = match self {
            Scale::Full => 1,
            Scale::Half => 2,
            Scale::Quarter => 4,
        };
        (width.div_ceil(d), height.div_ceil(d))
    }
}

/// An intermediate texture.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Its name: the binding's name in WGSL.
    pub name: String,
    /// Its format.
    pub format: Format,
    /// Its size.
    pub scale: Scale,
    /// Its mip levels (1: none).
    pub mips: u32,
}

impl Target {
    /// The name of the write binding of level `mip`: the target's name when it has one
    /// level, `<name>_mip<k>` otherwise.
    pub fn write_name(&self, mip: u32) -> String {
        if self.mips == 1 {
            self.name.clone()
        } else {
            format!("{}_mip{mip}", self.name)
        }
    }
}

/// A numeric setting, written into the generated uniform block.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// Its name: the member of `settings` in WGSL, and the key of `[external]` in a settings file.
    pub name: String,
    /// Its default.
    pub default: f32,
    /// The closed range it must lie in.
    pub range: [f32; 2],
    /// `i32` in WGSL, and whole numbers only.
    pub integer: bool,
}

impl Setting {
    /// Checks `value` against the range (and wholeness): the reason when it breaks one.
    pub fn check(&self, value: f64) -> Result<f32, String> {
        let [lo, hi] = self.range;
        if !value.is_finite() || value < lo as f64 || value > hi as f64 {
            return Err(format!(
                "`{}` = {value} is outside its range [{lo}, {hi}]",
                self.name
            ));
        }
        if self.integer && value.fract() != 0.0 {
            return Err(format!(
                "`{}` = {value} must be a whole number (integer = true)",
                self.name
            ));
        }
        Ok(value as f32)
    }
}

/// How a pass is dispatched.
#[derive(Debug, Clone, PartialEq)]
pub enum Dispatch {
    /// One invocation per pixel of the frame.
    Frame,
    /// One invocation per `2^level x 2^level` block of a target's level 0 (rounded up): per
    /// texel at level 0.
    Target(usize, u32),
    /// A fixed grid of workgroups.
    Grid([u32; 3]),
}

/// What a pass reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Read {
    /// A G-buffer input, by index of [`INPUTS`].
    Input(usize),
    /// A target (every mip level), by index.
    Target(usize),
}

/// What a pass writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Write {
    /// A target (each mip level its own binding), by index.
    Target(usize),
    /// One of [`OUTPUTS`], by index.
    Output(usize),
}

/// A sampler, clamped to the edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampler {
    /// Bilinear, `linear_clamp` in WGSL.
    Linear,
    /// Nearest, `point_clamp` in WGSL.
    Point,
}

/// One pass as declared.
#[derive(Debug, Clone, PartialEq)]
pub struct PassDecl {
    /// Its name (timers, tables, messages).
    pub name: String,
    /// Its WGSL file, resolved against the manifest's folder.
    pub file: PathBuf,
    /// Its entry point, where named.
    pub entry: Option<String>,
    /// How it is dispatched.
    pub dispatch: Dispatch,
    /// What it reads.
    pub reads: Vec<Read>,
    /// What it writes.
    pub writes: Vec<Write>,
    /// Its sampler, where asked for.
    pub sampler: Option<Sampler>,
}

/// A checked manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct Manifest {
    /// The method's name (`external:<name>`).
    pub name: String,
    /// WGSL files appended to every pass, resolved against the manifest's folder.
    pub common: Vec<PathBuf>,
    /// Settings in name order.
    pub settings: Vec<Setting>,
    /// Presets: each a value per setting, in [`Manifest::settings`] order.
    pub presets: Vec<(Quality, Vec<f32>)>,
    /// Targets in name order.
    pub targets: Vec<Target>,
    /// Passes in order.
    pub passes: Vec<PassDecl>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawManifest {
    name: Option<String>,
    #[serde(default)]
    common: Vec<PathBuf>,
    #[serde(default)]
    settings: BTreeMap<String, RawSetting>,
    #[serde(default)]
    presets: BTreeMap<String, BTreeMap<String, f64>>,
    #[serde(default)]
    targets: BTreeMap<String, RawTarget>,
    #[serde(default, rename = "pass")]
    passes: Vec<RawPass>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSetting {
    default: f64,
    range: [f64; 2],
    #[serde(default)]
    integer: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTarget {
    format: String,
    #[serde(default = "full")]
    size: String,
    #[serde(default = "one")]
    mips: u32,
}

fn full() -> String {
    "full".into()
}

fn one() -> u32 {
    1
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPass {
    name: Option<String>,
    file: PathBuf,
    entry: Option<String>,
    dispatch: RawDispatch,
    #[serde(default)]
    reads: Vec<String>,
    #[serde(default)]
    writes: Vec<String>,
    sampler: Option<String>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum RawDispatch {
    Named(String),
    Grid([u32; 3]),
    Level { target: String, level: u32 },
}

/// Whether `s` is a WGSL identifier of the plain kind (`[A-Za-z_][A-Za-z0-9_]*`, not `_` or `__x`).
fn identifier(s: &str) -> bool {
    let mut c = s.chars();
    c.next()
        .is_some_and(|f| f.is_ascii_alphabetic() || f == '_')
        && c.all(|x| x.is_ascii_alphanumeric() || x == '_')
        && s != "_"
        && !s.starts_with("__")
}

/// Refuses a name that is not an identifier or that the loader declares itself.
fn check_name(key: &str, name: &str) -> Result<(), String> {
    if !identifier(name) {
        return Err(format!(
            "{key} `{name}`: must be a WGSL identifier (letters, digits, _; not starting with a digit)"
        ));
    }
    if RESERVED.contains(&name)
        || INPUTS.contains(&name)
        || OUTPUTS.contains(&name)
        || name.starts_with("_pad")
    {
        return Err(format!(
            "{key} `{name}`: the loader declares that name itself; choose another"
        ));
    }
    Ok(())
}

impl Manifest {
    /// Parses and checks manifest text; `dir` is the folder pass files are relative to and
    /// `stem` the name when the manifest gives none.
    pub fn parse(text: &str, dir: &Path, stem: &str) -> Result<Manifest, String> {
        let raw: RawManifest = toml::from_str(text).map_err(|e| e.to_string())?;
        let name = raw.name.unwrap_or_else(|| stem.to_string());
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_".contains(c))
        {
            return Err(format!(
                "name `{name}`: must be letters, digits, - and _ (it names the method: external:{name})"
            ));
        }
        if raw.settings.len() > MAX_SETTINGS {
            return Err(format!(
                "[settings]: {} settings, at most {MAX_SETTINGS}",
                raw.settings.len()
            ));
        }
        let mut settings = Vec::new();
        for (k, s) in &raw.settings {
            check_name("[settings]", k)?;
            let [lo, hi] = s.range;
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(format!(
                    "[settings] {k}: range = [{lo}, {hi}] must be two finite numbers, low first"
                ));
            }
            if s.integer && (lo.fract() != 0.0 || hi.fract() != 0.0) {
                return Err(format!(
                    "[settings] {k}: range = [{lo}, {hi}] must be whole numbers (integer = true)"
                ));
            }
            let setting = Setting {
                name: k.clone(),
                default: s.default as f32,
                range: [lo as f32, hi as f32],
                integer: s.integer,
            };
            setting
                .check(s.default)
                .map_err(|e| format!("[settings] {k}: default {e}"))?;
            settings.push(setting);
        }
        let mut presets = Vec::new();
        for (q, values) in &raw.presets {
            let quality: Quality = q.parse().map_err(|e| format!("[presets] {e}"))?;
            let mut v: Vec<f32> = settings.iter().map(|s| s.default).collect();
            for (k, x) in values {
                let i = settings.iter().position(|s| s.name == *k).ok_or_else(|| {
                    format!(
                        "[presets] {q}: `{k}` is not one of [settings] ({})",
                        names(&settings)
                    )
                })?;
                v[i] = settings[i]
                    .check(*x)
                    .map_err(|e| format!("[presets] {q}: {e}"))?;
            }
            presets.push((quality, v));
        }
        presets.sort_by_key(|(q, _)| *q);
        let mut targets = Vec::new();
        for (k, t) in &raw.targets {
            check_name("[targets]", k)?;
            if raw.settings.contains_key(k) {
                return Err(format!("[targets] {k}: a setting has that name too"));
            }
            let format = FORMATS
                .iter()
                .find(|(n, _)| *n == t.format)
                .map(|(_, f)| *f)
                .ok_or_else(|| {
                    let list: Vec<&str> = FORMATS.iter().map(|(n, _)| *n).collect();
                    format!(
                        "[targets] {k}: format `{}` is not one of {}",
                        t.format,
                        list.join(", ")
                    )
                })?;
            let scale = match t.size.as_str() {
                "full" => Scale::Full,
                "half" => Scale::Half,
                "quarter" => Scale::Quarter,
                other => {
                    return Err(format!(
                        "[targets] {k}: size `{other}` is not one of full, half, quarter"
                    ));
                }
            };
            if !(1..=MAX_MIPS).contains(&t.mips) {
                return Err(format!(
                    "[targets] {k}: mips = {} must be in 1..={MAX_MIPS}",
                    t.mips
                ));
            }
            targets.push(Target {
                name: k.clone(),
                format,
                scale,
                mips: t.mips,
            });
        }
        // A level's binding `<target>_mip<k>` must not be another target's name.
        for t in targets.iter().filter(|t| t.mips > 1) {
            if let Some(o) = targets
                .iter()
                .find(|o| (0..t.mips).any(|k| o.name == t.write_name(k)))
            {
                return Err(format!(
                    "[targets] {}: the name of a level of `{}` (mips = {}); choose another",
                    o.name, t.name, t.mips
                ));
            }
        }
        let passes = Self::passes(&raw.passes, &targets, dir)?;
        Ok(Manifest {
            name,
            common: raw.common.iter().map(|c| dir.join(c)).collect(),
            settings,
            presets,
            targets,
            passes,
        })
    }

    /// The passes, each read after its target's writer and every output written.
    fn passes(raw: &[RawPass], targets: &[Target], dir: &Path) -> Result<Vec<PassDecl>, String> {
        if raw.is_empty() {
            return Err("no [[pass]]: a manifest runs at least one pass".into());
        }
        let target = |n: &str| targets.iter().position(|t| t.name == n);
        let mut written = vec![false; targets.len()];
        let mut outputs = [false; 2];
        let mut out: Vec<PassDecl> = Vec::new();
        for (i, p) in raw.iter().enumerate() {
            let name = p.name.clone().unwrap_or_else(|| {
                p.file
                    .file_stem()
                    .map_or_else(|| format!("pass{i}"), |s| s.to_string_lossy().into_owned())
            });
            let key = format!("[[pass]] {} (`{name}`)", i + 1);
            if out.iter().any(|q| q.name == name) {
                return Err(format!("{key}: another pass is named `{name}` too"));
            }
            let dispatch = match &p.dispatch {
                RawDispatch::Grid(g) if g.iter().all(|&x| x > 0) => Dispatch::Grid(*g),
                RawDispatch::Grid(g) => {
                    return Err(format!("{key}: dispatch = {g:?} must be positive"));
                }
                RawDispatch::Named(n) if n == "frame" => Dispatch::Frame,
                RawDispatch::Named(n) | RawDispatch::Level { target: n, .. } => {
                    let t = target(n).ok_or_else(|| {
                        format!(
                            "{key}: dispatch = \"{n}\" is neither \"frame\" nor a target ({})",
                            list(targets.iter().map(|t| t.name.as_str()))
                        )
                    })?;
                    let level = match &p.dispatch {
                        RawDispatch::Level { level, .. } => *level,
                        _ => 0,
                    };
                    if level >= MAX_MIPS {
                        return Err(format!(
                            "{key}: dispatch level {level} of `{n}`: at most {}",
                            MAX_MIPS - 1
                        ));
                    }
                    Dispatch::Target(t, level)
                }
            };
            let mut reads = Vec::new();
            for r in &p.reads {
                let read = if let Some(k) = INPUTS.iter().position(|x| x == r) {
                    Read::Input(k)
                } else if let Some(t) = target(r) {
                    if !written[t] {
                        return Err(format!("{key}: reads `{r}` before any pass writes it"));
                    }
                    Read::Target(t)
                } else {
                    return Err(format!(
                        "{key}: reads `{r}`, which is neither a G-buffer input ({}) nor a target ({})",
                        INPUTS.join(", "),
                        list(targets.iter().map(|t| t.name.as_str()))
                    ));
                };
                if reads.contains(&read) {
                    return Err(format!("{key}: reads `{r}` twice"));
                }
                reads.push(read);
            }
            let mut writes = Vec::new();
            for w in &p.writes {
                let write = if let Some(k) = OUTPUTS.iter().position(|x| x == w) {
                    outputs[k] = true;
                    Write::Output(k)
                } else if let Some(t) = target(w) {
                    if p.reads.contains(w) {
                        return Err(format!(
                            "{key}: reads and writes `{w}`; a pass writes a target that it does not read"
                        ));
                    }
                    written[t] = true;
                    Write::Target(t)
                } else {
                    return Err(format!(
                        "{key}: writes `{w}`, which is neither an output ({}) nor a target ({})",
                        OUTPUTS.join(", "),
                        list(targets.iter().map(|t| t.name.as_str()))
                    ));
                };
                if writes.contains(&write) {
                    return Err(format!("{key}: writes `{w}` twice"));
                }
                writes.push(write);
            }
            if writes.is_empty() {
                return Err(format!("{key}: writes nothing"));
            }
            let sampler = match p.sampler.as_deref() {
                None => None,
                Some("linear") => Some(Sampler::Linear),
                Some("point") => Some(Sampler::Point),
                Some(other) => {
                    return Err(format!(
                        "{key}: sampler = \"{other}\" is not \"linear\" or \"point\""
                    ));
                }
            };
            out.push(PassDecl {
                name,
                file: dir.join(&p.file),
                entry: p.entry.clone(),
                dispatch,
                reads,
                writes,
                sampler,
            });
        }
        if let Some(t) = written.iter().position(|w| !w) {
            return Err(format!("[targets] {}: no pass writes it", targets[t].name));
        }
        for (k, done) in outputs.iter().enumerate() {
            if !done {
                return Err(format!(
                    "no pass writes `{}`: the last passes must write both out_color and out_indirect",
                    OUTPUTS[k]
                ));
            }
        }
        Ok(out)
    }

    /// The values of quality `q`'s preset, where the manifest has one.
    pub fn preset(&self, q: Quality) -> Option<&[f32]> {
        self.presets
            .iter()
            .find(|(p, _)| *p == q)
            .map(|(_, v)| v.as_slice())
    }
}

/// The settings' names, comma-separated (or "none").
pub fn names(settings: &[Setting]) -> String {
    list(settings.iter().map(|s| s.name.as_str()))
}

fn list<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let v: Vec<&str> = names.collect();
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
name = "two"
common = ["shared.wgsl"]
[settings]
gain = { default = 0.5, range = [0.0, 2.0] }
taps = { default = 2, range = [1, 4], integer = true }
[presets]
low = { taps = 1 }
[targets]
half = { format = "r32float", size = "half" }
[[pass]]
file = "down.wgsl"
dispatch = "half"
reads = ["nd"]
writes = ["half"]
[[pass]]
file = "up.wgsl"
dispatch = "frame"
reads = ["half", "color"]
writes = ["out_color", "out_indirect"]
sampler = "point"
"#;

    fn parse(text: &str) -> Result<Manifest, String> {
        Manifest::parse(text, Path::new("dir"), "stem")
    }

    #[test]
    fn a_good_manifest_parses_in_order() {
        let m = parse(GOOD).unwrap();
        assert_eq!(m.name, "two");
        assert_eq!(m.common, [Path::new("dir/shared.wgsl")]);
        assert_eq!(
            m.settings
                .iter()
                .map(|s| s.name.as_str())
                .collect::<Vec<_>>(),
            ["gain", "taps"]
        );
        assert_eq!(m.preset(Quality::Low), Some(&[0.5, 1.0][..]));
        assert_eq!(m.preset(Quality::High), None);
        assert_eq!(m.targets[0].scale.of(45, 31), (23, 16));
        assert_eq!(m.passes[0].name, "down");
        assert_eq!(m.passes[0].file, Path::new("dir/down.wgsl"));
        assert_eq!(m.passes[0].dispatch, Dispatch::Target(0, 0));
        assert_eq!(m.passes[1].reads, [Read::Target(0), Read::Input(1)]);
        assert_eq!(m.passes[1].writes, [Write::Output(0), Write::Output(1)]);
        assert_eq!(m.passes[1].sampler, Some(Sampler::Point));
    }

    /// Each broken manifest names the key and what is wrong.
    #[test]
    fn bad_manifests_name_the_key() {
        for (from, to, says) in [
            (
                "r32float",
                "r16snorm",
                "format `r16snorm` is not one of r32float",
            ),
            (
                "size = \"half\"",
                "size = \"third\"",
                "size `third` is not one of",
            ),
            (
                "taps = 1",
                "taps = 7",
                "`taps` = 7 is outside its range [1, 4]",
            ),
            ("low = {", "lowest = {", "lowest"),
            (
                "reads = [\"half\", \"color\"]",
                "reads = [\"halves\"]",
                "reads `halves`",
            ),
            (
                "reads = [\"nd\"]",
                "reads = [\"half\"]",
                "reads `half` before any pass writes it",
            ),
            ("\"out_color\", ", "", "no pass writes `out_color`"),
            (
                "sampler = \"point\"",
                "sampler = \"cubic\"",
                "sampler = \"cubic\"",
            ),
            (
                "dispatch = \"half\"",
                "dispatch = \"whole\"",
                "dispatch = \"whole\"",
            ),
            ("default = 2,", "default = 2.5,", "must be a whole number"),
            ("gain =", "params =", "the loader declares that name itself"),
            ("file = \"down.wgsl\"", "fille = \"down.wgsl\"", "fille"),
            ("gain =", "_pad0 =", "the loader declares that name itself"),
            (
                "half = { format = \"r32float\", size = \"half\" }",
                "half = { format = \"r32float\", size = \"half\", mips = 2 }\nhalf_mip1 = { format = \"r32float\" }",
                "[targets] half_mip1: the name of a level of `half`",
            ),
        ] {
            let text = GOOD.replacen(from, to, 1);
            assert_ne!(text, GOOD, "{from}");
            let e = parse(&text).expect_err(from);
            assert!(e.contains(says), "{from} -> {to}: {e}");
        }
    }
}
