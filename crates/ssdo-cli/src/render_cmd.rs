//! `ssdo render`: rasterise a scene, run the methods on its G-buffer, write PNGs and a
//! labelled contact sheet.

use crate::picture::{INDIRECT_GAIN, Picture, contact_sheet};
use crate::{Failure, parse_size};
use clap::Args;
use glam::Vec3;
use ssdo_core::{DeviceKind, Quality};
use ssdo_core::{
    FrameInfo, Method, MethodOutput, MethodSettings, SsdoParams, SsdoSettings, Variant,
};
use ssdo_scenes::{BUILTIN_NAMES, Scene};
use ssdo_wgpu::{ExternalPass, ExternalShader, GpuContext, methods};
use std::path::{Path, PathBuf};

/// Which scene, seen how: shared by `ssdo render` and `ssdo bench`.
#[derive(Args, Clone)]
pub struct SceneArgs {
    /// A built-in scene (`ssdo scenes` lists them) or the path of an .obj or .toml scene file.
    #[arg(long, default_value = ssdo_scenes::DEFAULT_SCENE)]
    pub scene: String,
    /// A named camera view of a built-in scene (default: its first view).
    #[arg(long)]
    pub view: Option<String>,
    /// Put the scene on a ground plane under its bounds (for a single mesh).
    #[arg(long)]
    pub ground: bool,
    /// Camera eye `x,y,z` (default: the scene's camera, or a framing of its bounds).
    #[arg(long, value_parser = parse_vec3)]
    pub eye: Option<Vec3>,
    /// Camera target `x,y,z`.
    #[arg(long, value_parser = parse_vec3)]
    pub target: Option<Vec3>,
    /// Vertical field of view in degrees.
    #[arg(long)]
    pub fov: Option<f32>,
    /// Direction towards the sun `x,y,z`.
    #[arg(long, value_parser = parse_vec3)]
    pub sun_dir: Option<Vec3>,
    /// Sun colour `r,g,b` (linear).
    #[arg(long, value_parser = parse_vec3)]
    pub sun_color: Option<Vec3>,
    /// Sky colour `r,g,b` (linear).
    #[arg(long, value_parser = parse_vec3)]
    pub sky: Option<Vec3>,
}

/// Which methods, with which variants and settings: shared by `ssdo render` and `ssdo bench`.
#[derive(Args, Clone)]
pub struct MethodArgs {
    /// Methods, comma-separated: none, a, b, c, or all.
    #[arg(long, default_value = "all", value_delimiter = ',')]
    pub method: Vec<String>,
    /// A variant to use instead of its method's default (repeatable), e.g. ssdo-a-s32-rothash-b9;
    /// with `--quality`, run beside the presets.
    #[arg(long)]
    pub variant: Vec<String>,
    /// Quality presets, comma-separated (low, medium, high, ultra, or all): each method runs its
    /// preset of each class, with that preset's settings; a method with no preset at a class
    /// says so and is left out there. Without it each method runs its default: its Medium
    /// preset, or the nearest class it has (`docs/presets.md`).
    #[arg(long, value_delimiter = ',', conflicts_with = "profile")]
    pub quality: Vec<String>,
    /// Shortcut: SSDO-B's layer count (1, 2, 4, 8).
    #[arg(long)]
    pub layers: Option<u32>,
    /// Scalar settings as TOML: top-level keys for every method (`radius = 0.8`), tables
    /// `[a]`, `[b]`, `[c]` for one (as `ssdo fit` writes them); unnamed ones keep their defaults.
    #[arg(long)]
    pub settings: Option<PathBuf>,
    /// World-space radius r of every method and of the truth (overrides the settings file and
    /// the scene's own radius).
    #[arg(long)]
    pub radius: Option<f32>,
    /// Your own AO method (repeatable), run beside ours: one compute shader with the binding
    /// interface of `examples/external/plain-ao.wgsl`, or a manifest of passes with its own
    /// targets and settings (`examples/external/gtao/gtao.toml`). Its settings are the
    /// defaults with the settings file's top-level keys and `[external]` table (a manifest's
    /// own settings there too); with `--quality`, a manifest runs its presets.
    #[arg(long, value_name = "FILE.wgsl|FILE.toml")]
    pub external: Vec<PathBuf>,
    /// A tuned profile (`ssdo tune` writes one): each method runs the most accurate variant
    /// and settings the profile holds for it within `--budget-ms` (a `--variant` or the
    /// settings file still win).
    #[arg(long)]
    pub profile: Option<PathBuf>,
    /// The GPU time (ms, as the profile measured it) a profile's pick must fit.
    #[arg(long, requires = "profile")]
    pub budget_ms: Option<f64>,
}

/// Arguments of `ssdo render`.
#[derive(Args, Clone)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub methods: MethodArgs,
    /// Image size.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Output folder (one subfolder per scene).
    #[arg(long, default_value = "ssdo-out")]
    pub out: PathBuf,
    /// Adapter name (substring).
    #[arg(long)]
    pub adapter: Option<String>,
}

/// Parses `x,y,z` into a finite vector.
pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|t| {
            t.trim()
                .parse::<f32>()
                .map_err(|_| format!("`{t}` in `{s}` is not a number"))
        })
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(x, y, z)),
        [_, _, _] => Err(format!("`{s}` has a non-finite component")),
        _ => Err(format!(
            "`{s}` must be three comma-separated numbers, e.g. 0.5,1,0.3"
        )),
    }
}

/// Loads a scene by built-in name or path, printing the mesh loader's statistics.
pub fn load_scene(spec: &str) -> Result<Scene, Failure> {
    if BUILTIN_NAMES.contains(&spec) {
        return ssdo_scenes::builtin(spec).map_err(Failure::input);
    }
    let path = Path::new(spec);
    if path.extension().is_none() && !path.exists() {
        return Err(Failure::input(format!(
            "unknown scene `{spec}`; valid built-in scenes: {}, or the path of an .obj or .toml file",
            BUILTIN_NAMES.join(", ")
        )));
    }
    let (scene, stats) = ssdo_scenes::load_scene_with_stats(path).map_err(Failure::input)?;
    eprintln!(
        "loaded {}: {} triangles, {} degenerate triangles skipped",
        path.display(),
        scene.triangle_count(),
        stats.degenerate_skipped
    );
    Ok(scene)
}

impl SceneArgs {
    /// The scene with the command line's camera and light overrides applied.
    pub fn load(&self) -> Result<Scene, Failure> {
        let mut scene = load_scene(&self.scene)?;
        if self.ground {
            scene = scene.with_ground();
        }
        if let Some(view) = &self.view {
            if !BUILTIN_NAMES.contains(&self.scene.as_str()) {
                return Err(Failure::input(format!(
                    "--view {view}: only built-in scenes have named views; use --eye and --target for {}",
                    self.scene
                )));
            }
            let views = ssdo_scenes::views(&self.scene).map_err(Failure::input)?;
            let Some(v) = views.iter().find(|v| v.name == *view) else {
                let names: Vec<&str> = views.iter().map(|v| v.name.as_str()).collect();
                return Err(Failure::input(format!(
                    "unknown view `{view}` of {}; its views: {}",
                    self.scene,
                    names.join(", ")
                )));
            };
            scene.camera = v.camera;
        }
        apply_overrides(&mut scene, self)?;
        Ok(scene)
    }
}

/// The radius every method and the truth use, and where it came from.
#[derive(Debug, Clone)]
pub struct Reach {
    /// World units.
    pub radius: f32,
    /// Where it came from, for the console.
    pub source: String,
}

/// The per-method settings of a run and the radius they share.
#[derive(Debug, Clone)]
pub struct RunSettings {
    /// Each method's settings, radius included.
    pub methods: MethodSettings,
    /// The shared radius.
    pub reach: Reach,
    /// The settings of `--external` shaders, radius included.
    pub external: SsdoSettings,
    /// The `--quality` presets asked for, each with its settings (radius and settings file
    /// applied), under both kinds' forms of its variant.
    pub presets: Vec<(Quality, Variant, SsdoSettings)>,
    /// Whether each method runs its default settings (no profile, no `--quality`): its default
    /// variant is then its Medium preset.
    pub defaults: bool,
}

impl RunSettings {
    /// The uniforms of `method` for `frame`.
    pub fn params(&self, frame: &FrameInfo, method: Method) -> SsdoParams {
        SsdoParams::new(frame, self.methods.get(method))
    }

    /// The settings of `method` running `variant`: its `--quality` preset's where it is one,
    /// else the method's.
    pub fn settings_for(&self, method: Method, variant: Option<&Variant>) -> &SsdoSettings {
        variant
            .and_then(|v| self.presets.iter().find(|(_, p, _)| p == v))
            .map_or(self.methods.get(method), |(_, _, s)| s)
    }

    /// The uniforms of `method` running `variant` for `frame` ([`RunSettings::settings_for`]).
    pub fn params_for(
        &self,
        frame: &FrameInfo,
        method: Method,
        variant: Option<&Variant>,
    ) -> SsdoParams {
        SsdoParams::new(frame, self.settings_for(method, variant))
    }

    /// The preset class `variant` runs as: its `--quality` preset's, or the default's class
    /// (Medium where the method has one) where the method runs its default variant with its
    /// default settings.
    pub fn quality_of(&self, method: Method, variant: Option<&Variant>) -> Option<Quality> {
        let v = variant?;
        if let Some((q, _, _)) = self.presets.iter().find(|(_, p, _)| p == v) {
            return Some(*q);
        }
        let default = DeviceKind::ALL
            .into_iter()
            .any(|k| ssdo_core::default_variant(method, k).as_ref() == Some(v));
        (self.defaults && self.presets.is_empty() && default)
            .then(|| ssdo_core::quality::default_quality(method))
            .flatten()
    }

    /// The uniforms of an `--external` shader for `frame`.
    pub fn external_params(&self, frame: &FrameInfo) -> SsdoParams {
        SsdoParams::new(frame, &self.external)
    }
}

impl MethodArgs {
    /// The methods asked for with their variants (a method's default is the one for `kind`
    /// of device).
    pub fn lineup(&self, kind: DeviceKind) -> Result<Vec<(Method, Option<Variant>)>, Failure> {
        let qualities = self.qualities()?;
        if !qualities.is_empty() {
            return self.preset_lineup(&qualities, kind);
        }
        let mut out = lineup(&self.method, &self.variant, self.layers, kind)?;
        let named: Vec<Method> = self
            .variant
            .iter()
            .filter_map(|n| Variant::parse(n).ok().and_then(|v| methods::method_of(&v)))
            .collect();
        for (m, entry) in self.picks()? {
            if named.contains(&m) || (m == Method::B && self.layers.is_some()) {
                continue;
            }
            let v = Variant::parse(&entry.variant)
                .map_err(|e| Failure::input(format!("--profile: the {m} entry: {e}")))?;
            if let Some(slot) = out.iter_mut().find(|(k, _)| *k == m) {
                eprintln!(
                    "{m}: {} from the profile ({:.3} ms, FLIP {:.4} when tuned)",
                    entry.variant, entry.gpu_ms, entry.final_flip
                );
                slot.1 = Some(v);
            }
        }
        Ok(out)
    }

    /// The `--quality` classes asked for, cheapest first.
    pub fn qualities(&self) -> Result<Vec<Quality>, Failure> {
        let mut out = Vec::new();
        for q in &self.quality {
            if q.eq_ignore_ascii_case("all") {
                out.extend(Quality::ALL);
            } else {
                out.push(
                    q.parse::<Quality>()
                        .map_err(|e| Failure::input(format!("--quality: {e}")))?,
                );
            }
        }
        out.sort();
        out.dedup();
        Ok(out)
    }

    /// The methods asked for, each as its preset of every class in `qualities` (`none` once),
    /// then the `--variant`s beside them.
    fn preset_lineup(
        &self,
        qualities: &[Quality],
        kind: DeviceKind,
    ) -> Result<Vec<(Method, Option<Variant>)>, Failure> {
        if self.layers.is_some() {
            return Err(Failure::input(
                "--layers with --quality: a preset names its layer count; use --variant instead",
            ));
        }
        let mut out = Vec::new();
        for (m, _) in lineup(&self.method, &[], None, kind)? {
            if m == Method::None {
                out.push((m, None));
                continue;
            }
            for q in qualities {
                match ssdo_core::preset(m, *q, kind) {
                    Some(p) => out.push((m, Some(p.variant))),
                    None => eprintln!("note: {}", ssdo_core::quality::missing(m, *q)),
                }
            }
        }
        for name in &self.variant {
            for (m, v) in lineup(&[], std::slice::from_ref(name), None, kind)? {
                out.push((m, v));
            }
        }
        Ok(out)
    }

    /// The profile's pick for each requested method (a, b, c) that has one within the budget.
    fn picks(&self) -> Result<Vec<(Method, ssdo_core::ProfileEntry)>, Failure> {
        let Some(path) = &self.profile else {
            return Ok(vec![]);
        };
        if let Some(b) = self.budget_ms.filter(|b| !(b.is_finite() && *b >= 0.0)) {
            return Err(Failure::input(format!(
                "--budget-ms {b}: must be a finite number >= 0"
            )));
        }
        let p = ssdo_core::Profile::load(path).map_err(Failure::input)?;
        let wanted = lineup(&self.method, &[], None, DeviceKind::Cpu)?;
        let mut out = Vec::new();
        for (m, _) in wanted.into_iter().filter(|(m, _)| *m != Method::None) {
            match p.pick(m.token(), self.budget_ms) {
                Some(e) => out.push((m, e.clone())),
                None => eprintln!(
                    "note: {} has no {m} entry{}; {m} keeps its default",
                    path.display(),
                    self.budget_ms
                        .map_or(String::new(), |b| format!(" within {b} ms"))
                ),
            }
        }
        Ok(out)
    }

    /// The `--external` methods, loaded and checked (a bad file is exit code 2, named): each
    /// at its preset of every `--quality` class it has (at its defaults where it has none),
    /// then with the settings file's `[external]` keys that its manifest declares.
    pub fn externals(&self) -> Result<Vec<ExternalShader>, Failure> {
        let loaded = self
            .external
            .iter()
            .map(|p| ExternalShader::load(p))
            .collect::<Result<Vec<_>, _>>()?;
        let qualities = self.qualities()?;
        let mut shaders = Vec::new();
        for s in loaded {
            if qualities.is_empty() || s.presets.is_empty() {
                shaders.push(s);
                continue;
            }
            for q in &qualities {
                match s.at_quality(*q) {
                    Some(p) => shaders.push(p),
                    None => eprintln!("note: {} has no {q} preset", s.name),
                }
            }
        }
        if let Some(path) = &self.settings {
            let (_, _, _, knobs) = read_settings(path, MethodSettings::default())?;
            for (k, v) in knobs {
                let mut used = false;
                for s in shaders.iter_mut().filter(|s| s.declares(&k)) {
                    s.set(&k, v).map_err(|e| {
                        Failure::input(format!("{}: [external] {e}", path.display()))
                    })?;
                    used = true;
                }
                if !used {
                    let declared: Vec<String> = shaders
                        .iter()
                        .filter(|s| !s.settings.is_empty())
                        .map(|s| {
                            format!(
                                "{} has {}",
                                s.name,
                                ssdo_wgpu::external::manifest::names(&s.settings)
                            )
                        })
                        .collect();
                    return Err(Failure::input(format!(
                        "{}: [external] `{k}` is neither a setting of the methods ({}) nor one that an --external manifest declares ({})",
                        path.display(),
                        ssdo_core::tuning::RANGES
                            .iter()
                            .map(|r| r.name)
                            .collect::<Vec<_>>()
                            .join(", "),
                        if declared.is_empty() {
                            "none is loaded".to_string()
                        } else {
                            declared.join("; ")
                        }
                    )));
                }
            }
        }
        for (i, s) in shaders.iter().enumerate() {
            if shaders[..i].iter().any(|t| t.name == s.name) {
                return Err(Failure::input(format!(
                    "--external {}: another method is named {} too (file stems, or manifest names, must differ)",
                    s.path.display(),
                    s.name
                )));
            }
        }
        Ok(shaders)
    }

    /// The per-method settings and the radius for `scene` (printed).
    pub fn settings(&self, scene: &Scene) -> Result<RunSettings, Failure> {
        let mut base = MethodSettings::default();
        for (m, e) in self.picks()? {
            *base.get_mut(m) = e.settings().map_err(Failure::input)?;
        }
        let defaults = self.profile.is_none();
        let mut s = settings(self.settings.as_deref(), self.radius, scene, base)?;
        s.defaults &= defaults;
        // Each preset: its own settings, then the settings file and the radius as above.
        for q in self.qualities()? {
            for m in [Method::A, Method::B, Method::C] {
                let Some(p) = ssdo_core::preset(m, q, DeviceKind::Cpu) else {
                    continue;
                };
                let mut base = MethodSettings::default();
                *base.get_mut(m) = p.settings;
                let ps = settings(self.settings.as_deref(), self.radius, scene, base)?;
                for kind in DeviceKind::ALL {
                    if let Some(k) = ssdo_core::preset(m, q, kind) {
                        s.presets.push((q, k.variant, *ps.methods.get(m)));
                    }
                }
            }
        }
        eprintln!("radius {} ({})", s.reach.radius, s.reach.source);
        Ok(s)
    }
}

/// Applies the command line's camera and light overrides.
pub fn apply_overrides(scene: &mut Scene, a: &SceneArgs) -> Result<(), Failure> {
    if let Some(e) = a.eye {
        scene.camera.eye = e;
    }
    if let Some(t) = a.target {
        scene.camera.target = t;
    }
    if let Some(f) = a.fov {
        if !(f > 1.0 && f < 170.0) {
            return Err(Failure::input(format!(
                "--fov {f}: must be in (1, 170) degrees"
            )));
        }
        scene.camera.fov_y_radians = f.to_radians();
    }
    if let Some(d) = a.sun_dir {
        scene.sun = ssdo_scenes::DirectionalLight::new(d, scene.sun.color);
    }
    if let Some(c) = a.sun_color {
        scene.sun.color = c;
    }
    if let Some(s) = a.sky {
        scene.sky = s;
    }
    scene.camera.validate(&scene.name).map_err(Failure::input)
}

/// The settings: `base` (each method's defaults, or a profile's picks), then the settings file (top-level keys for every
/// method, `[a]`/`[b]`/`[c]` tables for one), then `--radius`; the radius, where neither names
/// it, is the scene's ([`Scene::reach`]).
pub fn settings(
    path: Option<&Path>,
    radius: Option<f32>,
    scene: &Scene,
    base: MethodSettings,
) -> Result<RunSettings, Failure> {
    let (ms, external, mut reach) = match path {
        Some(p) => {
            let (ms, external, reach, _) = read_settings(p, base)?;
            (ms, external, reach)
        }
        None => (base, SsdoSettings::default(), None),
    };
    if let Some(r) = radius {
        reach = Some(Reach {
            radius: r,
            source: "--radius".into(),
        });
    }
    let reach = reach.unwrap_or_else(|| {
        let (r, source) = scene.reach();
        let source = match source {
            ssdo_scenes::ReachSource::Scene => format!("the scene {}'s own", scene.name),
            ssdo_scenes::ReachSource::BoundsDiagonal => format!(
                "{} of the scene's bounding-box diagonal",
                ssdo_scenes::DEFAULT_RADIUS_FRACTION
            ),
        };
        Reach { radius: r, source }
    });
    if !(reach.radius.is_finite() && reach.radius > 0.0) {
        return Err(Failure::input(format!(
            "radius = {} ({}): must be a finite number > 0",
            reach.radius, reach.source
        )));
    }
    Ok(RunSettings {
        methods: ms.with_scene_radius(reach.radius),
        external: external.with_scene_radius(reach.radius),
        reach,
        presets: Vec::new(),
        defaults: path.is_none(),
    })
}

/// A settings file (top-level keys for every method, `[a]`/`[b]`/`[c]` tables for one,
/// `[external]` for external methods) applied to `base`: each method's settings, the
/// external methods' [`SsdoSettings`], the radius where the file names one, and the
/// `[external]` keys that are not [`SsdoSettings`] names (a manifest's own settings, applied
/// by [`MethodArgs::externals`]).
pub fn read_settings(
    p: &Path,
    base: MethodSettings,
) -> Result<
    (
        MethodSettings,
        SsdoSettings,
        Option<Reach>,
        Vec<(String, f64)>,
    ),
    Failure,
> {
    let mut ms = base;
    let mut external = SsdoSettings::default();
    let mut knobs = Vec::new();
    let mut reach = None;
    let bad = |e: String| Failure::input(format!("{}: {e}", p.display()));
    let text = std::fs::read_to_string(p).map_err(|e| bad(e.to_string()))?;
    let table: toml::Table = toml::from_str(&text).map_err(|e| bad(e.to_string()))?;
    let number = |key: &str, v: &toml::Value| match v {
        toml::Value::Float(f) => Ok(*f as f32),
        toml::Value::Integer(i) => Ok(*i as f32),
        other => Err(bad(format!("`{key}` = {other:?}: must be a number"))),
    };
    for (key, value) in &table {
        match (key.as_str(), value) {
            (m @ ("a" | "b" | "c"), toml::Value::Table(t)) => {
                let method: Method = m.parse().map_err(Failure::input)?;
                for (k, v) in t {
                    let x = number(k, v)?;
                    ms.get_mut(method)
                        .set(k, x)
                        .map_err(|e| bad(format!("[{m}] {e}")))?;
                }
            }
            ("external", toml::Value::Table(t)) => {
                for (k, v) in t {
                    let x = number(k, v)?;
                    if ssdo_core::tuning::range(k).is_err() && external.get(k).is_err() {
                        let exact = match v {
                            toml::Value::Integer(i) => *i as f64,
                            toml::Value::Float(f) => *f,
                            _ => x as f64,
                        };
                        knobs.push((k.clone(), exact));
                        continue;
                    }
                    external
                        .set(k, x)
                        .map_err(|e| bad(format!("[external] {e}")))?;
                }
            }
            ("radius", v) => {
                reach = Some(Reach {
                    radius: number(key, v)?,
                    source: format!("from {}", p.display()),
                })
            }
            (k, v) => {
                let x = number(k, v)?;
                for m in [Method::A, Method::B, Method::C] {
                    ms.get_mut(m).set(k, x).map_err(|e| bad(e.to_string()))?;
                }
                external.set(k, x).map_err(|e| bad(e.to_string()))?;
            }
        }
    }
    Ok((ms, external, reach, knobs))
}

/// The methods asked for, in table order, each with its variant.
pub fn lineup(
    methods: &[String],
    variants: &[String],
    layers: Option<u32>,
    kind: DeviceKind,
) -> Result<Vec<(Method, Option<Variant>)>, Failure> {
    let mut wanted: Vec<Method> = Vec::new();
    for m in methods {
        if m.eq_ignore_ascii_case("all") {
            wanted.extend(Method::ALL);
        } else {
            wanted.push(m.parse().map_err(Failure::input)?);
        }
    }
    let mut out: Vec<(Method, Option<Variant>)> = Method::ALL
        .into_iter()
        .filter(|m| wanted.contains(m))
        .map(|m| (m, ssdo_core::default_variant(m, kind)))
        .collect();
    // The first --variant of a method replaces its default; further ones are added beside it.
    let mut replaced: Vec<Method> = Vec::new();
    for name in variants {
        let v = Variant::parse(name).map_err(Failure::input)?;
        let m = methods::method_of(&v).ok_or_else(|| {
            Failure::input(format!(
                "`{name}` is a SAT variant; --variant takes ssdo-a-, ssdo-b- or ssdo-c- variants"
            ))
        })?;
        match out.iter().position(|(k, _)| *k == m) {
            Some(i) if !replaced.contains(&m) => out[i].1 = Some(v),
            Some(i) => {
                let last = out.iter().rposition(|(k, _)| *k == m).unwrap_or(i);
                out.insert(last + 1, (m, Some(v)));
            }
            None => out.push((m, Some(v))),
        }
        replaced.push(m);
    }
    if let Some(l) = layers {
        for (_, v) in out.iter_mut() {
            if let Some(Variant::B(b)) = v {
                b.layers = l;
            }
        }
    }
    for (_, v) in &out {
        if let Some(v) = v {
            v.check_structure()
                .map_err(|r| Failure::input(format!("{v}: {r}")))?;
        }
    }
    Ok(out)
}

/// The `none` output: the G-buffer's colour, visibility 1, no bounce.
pub fn none_output(data: &ssdo_core::gbuffer::GBufferData) -> MethodOutput {
    let l0 = &data.levels[0];
    MethodOutput {
        width: l0.width,
        height: l0.height,
        color: l0.color.iter().map(|c| [c[0], c[1], c[2], 1.0]).collect(),
        indirect: vec![[0.0; 4]; l0.color.len()],
    }
}

/// One frame of `variant` (or of `none`) on `gbuffer`, read back.
pub fn run_method(
    ctx: &GpuContext,
    gbuffer: &ssdo_wgpu::GBuffer,
    data: &ssdo_core::gbuffer::GBufferData,
    params: &SsdoParams,
    variant: Option<&Variant>,
) -> Result<MethodOutput, Failure> {
    let Some(v) = variant else {
        return Ok(none_output(data));
    };
    let pass = methods::create(ctx, v, gbuffer.views())?;
    // A colour-free variant (`-nocolor`) reads the frame's mean colour.
    let params = if v.reads_mean_color() {
        ssdo_core::features::SceneFeatures::of_gbuffer(data, params).with_mean_color(params)
    } else {
        *params
    };
    Ok(ssdo_wgpu::run_frame(ctx, pass.as_ref(), &params)?)
}

/// One entry of a command's line-up: a method with its variant, or an `--external` shader.
pub enum Run<'a> {
    /// A method (`none`, A, B, C) and its variant.
    Method(&'a Method, &'a Option<Variant>),
    /// A user's shader.
    External(&'a ExternalShader),
}

/// The methods in table order, then the `--external` shaders.
pub fn runs<'a>(
    lineup: &'a [(Method, Option<Variant>)],
    externals: &'a [ExternalShader],
) -> impl Iterator<Item = Run<'a>> {
    lineup
        .iter()
        .map(|(m, v)| Run::Method(m, v))
        .chain(externals.iter().map(Run::External))
}

/// One frame of an `--external` shader on `gbuffer`, read back.
pub fn run_external(
    ctx: &GpuContext,
    gbuffer: &ssdo_wgpu::GBuffer,
    params: &SsdoParams,
    shader: &ExternalShader,
) -> Result<MethodOutput, Failure> {
    let pass = ExternalPass::new(ctx, shader, gbuffer.views())?;
    Ok(ssdo_wgpu::run_frame(ctx, &pass, params)?)
}

/// A method's label in pictures and tables: with its `--quality` class where it runs one, B
/// with its layer count, A and C with their variant where the lineup holds the method more
/// than once and no class tells them apart.
pub fn label(
    lineup: &[(Method, Option<Variant>)],
    method: Method,
    variant: Option<&Variant>,
    quality: Option<Quality>,
) -> String {
    let repeated = lineup.iter().filter(|(m, _)| *m == method).count() > 1;
    let name = match quality {
        Some(q) => format!("{} {q}", method.label()),
        None => method.label().to_string(),
    };
    match variant {
        Some(Variant::B(b)) => format!(
            "{name} ({} layer{})",
            b.layers,
            if b.layers == 1 { "" } else { "s" }
        ),
        Some(v @ (Variant::A(_) | Variant::C(_))) if repeated && quality.is_none() => {
            format!("{name} ({})", &v.name()["ssdo-a-".len()..])
        }
        _ => name,
    }
}

/// Runs `ssdo render`.
pub fn run(a: &RenderArgs) -> Result<(), Failure> {
    let ctx = GpuContext::new(a.adapter.as_deref())?;
    let lineup = a.methods.lineup(ctx.kind())?;
    let externals = a.methods.externals()?;
    let scene = a.scene.load()?;
    let settings = a.methods.settings(&scene)?;
    let (w, h) = a.size;
    eprintln!("rendering {} at {w}x{h} on {}", scene.name, ctx.name());
    let frame = scene.frame(w, h);
    let gbuffer = ssdo_wgpu::rasterise(&ctx, &scene.mesh_data(), &frame)?;
    let data = gbuffer.read(&ctx)?;
    let dir = a.out.join(&scene.name);
    let mut finals = Vec::new();
    let mut vis = Vec::new();
    let mut ind = Vec::new();
    for run in runs(&lineup, &externals) {
        let (out, label, tag) = match run {
            Run::Method(method, variant) => {
                let params = settings.params_for(&frame.info, *method, variant.as_ref());
                let out = run_method(&ctx, &gbuffer, &data, &params, variant.as_ref())?;
                // Files are named by method, or by variant where a method appears more than once.
                let tag = match variant {
                    Some(v) if lineup.iter().filter(|(m, _)| m == method).count() > 1 => v.name(),
                    _ => method.token().to_string(),
                };
                let q = (!settings.presets.is_empty())
                    .then(|| settings.quality_of(*method, variant.as_ref()))
                    .flatten();
                (out, label(&lineup, *method, variant.as_ref(), q), tag)
            }
            Run::External(shader) => {
                let params = settings.external_params(&frame.info);
                let out = run_external(&ctx, &gbuffer, &params, shader)?;
                (out, shader.name.clone(), shader.name.replace(':', "-"))
            }
        };
        let pics = [
            ("final", Picture::from_linear(w, h, &out.color, 1.0)),
            ("visibility", Picture::grey(w, h, &out.color, 3)),
            (
                "indirect",
                Picture::from_linear(w, h, &out.indirect, INDIRECT_GAIN),
            ),
        ];
        for (kind, p) in &pics {
            let path = dir.join(format!("{tag}-{kind}.png"));
            p.save(&path)?;
            println!("wrote {}", path.display());
        }
        let [f, v, i] = pics.map(|(_, p)| p);
        finals.push((label.clone(), f));
        vis.push((format!("{label} visibility"), v));
        ind.push((format!("{label} indirect x{INDIRECT_GAIN}"), i));
    }
    let sheet = contact_sheet(&[finals, vis, ind]);
    let path = dir.join("contact-sheet.png");
    sheet.save(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
