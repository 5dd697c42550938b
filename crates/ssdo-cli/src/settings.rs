//! The settings of a run: each method's scalar settings (defaults, a profile's picks, a
//! settings file, `--radius`), the `--quality` presets' and the external shaders', and the
//! radius they share.

use crate::failure::Failure;
use ssdo_core::{DeviceKind, Quality};
use ssdo_core::{FrameInfo, Method, MethodSettings, SsdoParams, SsdoSettings, Variant};
use ssdo_scenes::Scene;
use std::path::Path;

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
    /// variant is then its Medium preset, or its nearest class (`ssdo_core::default_quality`).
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

/// What [`read_settings`] gives: each method's settings, the external methods', the radius
/// where the file names one, and the `[external]` keys that are not settings names.
pub type ReadSettings = (
    MethodSettings,
    SsdoSettings,
    Option<Reach>,
    Vec<(String, f64)>,
);

/// A settings file (top-level keys for every method, `[a]`/`[b]`/`[c]` tables for one,
/// `[external]` for external methods) applied to `base`: each method's settings, the
/// external methods' [`SsdoSettings`], the radius where the file names one, and the
/// `[external]` keys that are not [`SsdoSettings`] names (a manifest's own settings, applied
/// by [`crate::lineup::MethodArgs::externals`]).
pub fn read_settings(p: &Path, base: MethodSettings) -> Result<ReadSettings, Failure> {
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
