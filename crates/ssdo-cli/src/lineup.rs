//! The line-up of a run: the `--method`, `--variant`, `--quality`, `--profile` and
//! `--external` flags every command that runs the methods shares, the methods they give
//! (each with its variant), the external shaders, the order they run in and their labels.

use crate::failure::Failure;
use crate::settings::{RunSettings, read_settings, settings};
use clap::Args;
use ssdo_core::{DeviceKind, Quality};
use ssdo_core::{Method, MethodSettings, Variant};
use ssdo_scenes::Scene;
use ssdo_wgpu::{ExternalShader, methods};
use std::path::PathBuf;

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
