//! The tuning space: every structural variant a device accepts (refusals kept with their
//! reason) times a grid over the declared numeric settings ([`ssdo_core::tuning::RANGES`]).

use serde::{Deserialize, Serialize};
use ssdo_core::tuning::{SettingRange, range};
use ssdo_core::{DeviceLimits, Method, SsdoSettings, Variant};
use std::collections::BTreeMap;

/// What a candidate runs: one of our methods' variants, the no-occlusion baseline, or a
/// user's external shader.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// `none`, `a`, `b`, `c` or `external`.
    pub method: String,
    /// The variant's name (`none` for the baseline, `external:<stem>` for a user's shader).
    pub variant: String,
    /// The settings that differ from the method's shipped defaults' grid, by name.
    pub settings: BTreeMap<String, f32>,
}

impl Candidate {
    /// A stable identifier: the variant name, then `name=value` per setting in name order.
    pub fn id(&self) -> String {
        let mut s = self.variant.clone();
        for (k, v) in &self.settings {
            s.push_str(&format!(" {k}={v}"));
        }
        s
    }

    /// The candidate's coordinates for the searches: the method, each dash-separated token of
    /// the variant name after its method prefix, then each setting as `name=value`.
    pub fn coords(&self) -> Vec<String> {
        let mut out = vec![self.method.clone()];
        let rest = self
            .variant
            .strip_prefix(&format!("ssdo-{}-", self.method))
            .unwrap_or(&self.variant);
        out.extend(rest.split('-').enumerate().map(|(i, t)| format!("{i}:{t}")));
        out.extend(self.settings.iter().map(|(k, v)| format!("{k}={v}")));
        out
    }

    /// The settings this candidate runs with: `method`'s shipped defaults with `settings`
    /// applied (names come from [`ssdo_core::tuning::RANGES`], so they are known).
    pub fn run_settings(&self) -> SsdoSettings {
        // An external method runs the plain defaults, as `ssdo compare` runs it; its own
        // settings among these are the manifest's, set by the caller.
        let mut s = match self.method.parse::<Method>() {
            Ok(m) => SsdoSettings::for_method(m),
            Err(_) => SsdoSettings::default(),
        };
        for (k, v) in &self.settings {
            // The names were checked when the space was built; a cache or profile entry with
            // an unknown one keeps the default.
            let _ = s.set(k, *v);
        }
        s
    }
}

/// A variant the device refuses, with the reason; never run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Refused {
    /// The variant's name.
    pub variant: String,
    /// Why (the limit it breaks and its value).
    pub reason: String,
}

/// How to build the space.
#[derive(Debug, Clone, PartialEq)]
pub struct SpaceSpec {
    /// The methods to tune (`None` adds the single no-occlusion candidate).
    pub methods: Vec<Method>,
    /// Settings to vary (each must act on at least one of the methods).
    pub settings: Vec<String>,
    /// Values per varied setting, spread over its declared range (log-spaced where declared),
    /// besides the method's shipped value, which is always in.
    pub levels: u32,
    /// Keep only variants whose name contains one of these (empty: all).
    pub filter: Vec<String>,
}

/// An error in the space's description.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpaceError {
    /// A setting name the ranges do not declare.
    #[error(transparent)]
    Setting(#[from] ssdo_core::tuning::SettingError),
    /// A setting that acts on none of the methods tuned.
    #[error("setting `{name}` acts on none of the methods tuned ({methods}); it acts on {acts}")]
    Unused {
        /// The setting.
        name: String,
        /// The methods tuned.
        methods: String,
        /// The methods it acts on.
        acts: String,
    },
    /// Too many values per setting.
    #[error("--levels {0}: at most {max} values per setting", max = MAX_LEVELS)]
    Levels(u32),
    /// Nothing to tune.
    #[error("the space is empty: {0}")]
    Empty(String),
}

/// Largest `levels`: beyond it a grid over two settings is already thousands of candidates.
pub const MAX_LEVELS: u32 = 16;

/// The candidates and the refusals.
#[derive(Debug, Clone, PartialEq)]
pub struct Space {
    /// Candidates in a fixed order: method, variant, then settings grid.
    pub candidates: Vec<Candidate>,
    /// Variants the device refuses.
    pub refused: Vec<Refused>,
}

/// `levels` values spread over `r` (both ends included when `levels >= 2`; the middle when 1).
pub fn grid(r: &SettingRange, levels: u32) -> Vec<f32> {
    spread(r.lo, r.hi, r.log, levels)
}

/// `levels` values spread over `[lo, hi]`, log-spaced where `log` (both ends included when
/// `levels >= 2`; the middle when 1), each to four significant digits.
pub fn spread(lo: f32, hi: f32, log: bool, levels: u32) -> Vec<f32> {
    let t = |i: u32| {
        if levels == 1 {
            0.5
        } else {
            i as f32 / (levels - 1) as f32
        }
    };
    (0..levels)
        .map(|i| {
            let v = if log {
                (lo.ln() + (hi.ln() - lo.ln()) * t(i)).exp()
            } else {
                lo + (hi - lo) * t(i)
            };
            // Four significant digits: readable ids, and the same value on every machine.
            round4(v)
        })
        .collect()
}

/// `v` to four significant digits.
pub fn round4(v: f32) -> f32 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let digits = 3 - v.abs().log10().floor() as i32;
    let p = 10f64.powi(digits);
    ((v as f64 * p).round() / p) as f32
}

/// Builds the space on a device with `limits`.
pub fn build(spec: &SpaceSpec, limits: &DeviceLimits) -> Result<Space, SpaceError> {
    if spec.levels > MAX_LEVELS {
        return Err(SpaceError::Levels(spec.levels));
    }
    let ranges: Vec<&SettingRange> = spec
        .settings
        .iter()
        .map(|n| range(n))
        .collect::<Result<_, _>>()?;
    for r in &ranges {
        if !spec.methods.iter().any(|m| r.methods.contains(m)) {
            let list = |ms: &[Method]| ms.iter().map(|m| m.token()).collect::<Vec<_>>().join(", ");
            return Err(SpaceError::Unused {
                name: r.name.into(),
                methods: list(&spec.methods),
                acts: list(r.methods),
            });
        }
    }
    let keep = |name: &str| spec.filter.is_empty() || spec.filter.iter().any(|f| name.contains(f));
    let mut candidates = Vec::new();
    let mut refused = Vec::new();
    if spec.methods.contains(&Method::None) && keep("none") {
        candidates.push(Candidate {
            method: "none".into(),
            variant: "none".into(),
            settings: BTreeMap::new(),
        });
    }
    let all = ssdo_core::space::all();
    for method in [Method::A, Method::B, Method::C] {
        if !spec.methods.contains(&method) {
            continue;
        }
        let points = settings_grid(method, &ranges, spec.levels);
        for v in all.iter().filter(|v| method_of(v) == Some(method)) {
            let name = v.name();
            if !keep(&name) {
                continue;
            }
            if let Err(r) = v.check(limits) {
                refused.push(Refused {
                    variant: name,
                    reason: r.to_string(),
                });
                continue;
            }
            for p in &points {
                candidates.push(Candidate {
                    method: method.token().into(),
                    variant: name.clone(),
                    settings: p.clone(),
                });
            }
        }
    }
    if candidates.is_empty() {
        return Err(SpaceError::Empty(if refused.is_empty() {
            format!("no variant matches the filter {:?}", spec.filter)
        } else {
            format!("the device refuses all {} matching variants", refused.len())
        }));
    }
    Ok(Space {
        candidates,
        refused,
    })
}

/// The method of a variant (`None` for SAT variants).
fn method_of(v: &Variant) -> Option<Method> {
    match v {
        Variant::A(_) => Some(Method::A),
        Variant::B(_) => Some(Method::B),
        Variant::C(_) => Some(Method::C),
        Variant::Sat(_) => None,
    }
}

/// Every combination of the grids of the ranges acting on `method`, each grid holding the
/// method's shipped value too.
fn settings_grid(
    method: Method,
    ranges: &[&SettingRange],
    levels: u32,
) -> Vec<BTreeMap<String, f32>> {
    let shipped = SsdoSettings::for_method(method);
    let mut points = vec![BTreeMap::new()];
    for r in ranges.iter().filter(|r| r.methods.contains(&method)) {
        let mut values = grid(r, levels);
        values.push(round4(shipped.get(r.name).expect("a declared range")));
        values.sort_by(f32::total_cmp);
        values.dedup();
        points = points
            .into_iter()
            .flat_map(|p| {
                values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.insert(r.name.to_string(), *v);
                    q
                })
            })
            .collect();
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(methods: &[Method], settings: &[&str], levels: u32) -> SpaceSpec {
        SpaceSpec {
            methods: methods.to_vec(),
            settings: settings.iter().map(|s| s.to_string()).collect(),
            levels,
            filter: vec![],
        }
    }

    #[test]
    fn space_is_variants_times_grid_and_keeps_refusals() {
        let webgpu = DeviceLimits::preset("webgpu").unwrap();
        let plain = build(&spec(&Method::ALL, &[], 0), &webgpu).unwrap();
        let n_methods = ssdo_core::space::all()
            .iter()
            .filter(|v| method_of(v).is_some())
            .count();
        assert_eq!(plain.candidates.len() + plain.refused.len(), n_methods + 1);
        assert!(!plain.refused.is_empty(), "webgpu refuses some variants");
        assert!(plain.refused.iter().all(|r| !r.reason.is_empty()));
        let grid = build(&spec(&[Method::C], &["radius_scale"], 2), &webgpu).unwrap();
        let c = plain.candidates.iter().filter(|c| c.method == "c").count();
        // Two grid ends plus the shipped value.
        assert_eq!(grid.candidates.len(), 3 * c);
        let ids: std::collections::HashSet<String> =
            grid.candidates.iter().map(|c| c.id()).collect();
        assert_eq!(ids.len(), grid.candidates.len(), "ids are unique");
        let shipped = round4(SsdoSettings::for_method(Method::C).radius_scale);
        assert!(
            grid.candidates
                .iter()
                .any(|c| c.settings["radius_scale"] == shipped)
        );
    }

    #[test]
    fn bad_specs_name_what_is_wrong() {
        let l = DeviceLimits::preset("desktop").unwrap();
        let e = build(&spec(&[Method::A], &["radious"], 2), &l).unwrap_err();
        assert!(e.to_string().contains("radious"), "{e}");
        let e = build(&spec(&[Method::B], &["depth_bias"], 2), &l).unwrap_err();
        assert!(
            e.to_string().contains("depth_bias") && e.to_string().contains("b"),
            "{e}"
        );
        let e = build(&spec(&[Method::A], &[], 99), &l).unwrap_err();
        assert!(e.to_string().contains("99"), "{e}");
        let mut s = spec(&[Method::A], &[], 0);
        s.filter = vec!["no-such-variant".into()];
        assert!(matches!(build(&s, &l), Err(SpaceError::Empty(_))));
    }

    #[test]
    fn grids_span_the_range_and_round() {
        let r = range("radius_scale").unwrap();
        assert_eq!(grid(r, 3), vec![0.25, 1.0, 4.0]);
        assert_eq!(grid(r, 1), vec![1.0]);
        assert_eq!(round4(0.123456), 0.1235);
        assert_eq!(round4(1234.56), 1235.0);
    }

    #[test]
    fn coords_split_the_name_and_settings_apply() {
        let mut c = Candidate {
            method: "a".into(),
            variant: ssdo_core::AVariant::default().name(),
            settings: BTreeMap::new(),
        };
        c.settings.insert("radius_scale".into(), 2.0);
        let k = c.coords();
        assert_eq!(k[0], "a");
        assert!(k.last().unwrap() == "radius_scale=2");
        assert_eq!(c.run_settings().radius_scale, 2.0);
        assert_eq!(
            c.run_settings().depth_bias,
            SsdoSettings::for_method(Method::A).depth_bias
        );
    }
}
