//! The numeric settings a fit or a sweep may change: each one's name, range and the methods
//! it acts on, declared once; and the per-method defaults that fits produce.

use crate::method::Method;
use crate::settings::SsdoSettings;
use serde::{Deserialize, Serialize};

/// One tunable setting of [`SsdoSettings`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettingRange {
    /// The field's name (as in settings TOML files).
    pub name: &'static str,
    /// Smallest value searched.
    pub lo: f32,
    /// Largest value searched.
    pub hi: f32,
    /// Searched on a log scale (a multiplicative knob).
    pub log: bool,
    /// The methods whose output it changes.
    pub methods: &'static [Method],
    /// Why the range is what it is.
    pub why: &'static str,
}

const A: &[Method] = &[Method::A];
const B: &[Method] = &[Method::B];
const C: &[Method] = &[Method::C];
const AB_C: &[Method] = &[Method::A, Method::B, Method::C];
const BC: &[Method] = &[Method::B, Method::C];
const AB: &[Method] = &[Method::A, Method::B];

/// Every tunable setting. `radius` itself is not here: it belongs to the scene (the truth uses
/// it too); a method's reach is tuned through `radius_scale`.
pub const RANGES: &[SettingRange] = &[
    SettingRange {
        name: "radius_scale",
        lo: 0.25,
        hi: 4.0,
        log: true,
        methods: AB_C,
        why: "a quarter to four times the truth's reach: screen space sees only part of it",
    },
    SettingRange {
        name: "occlusion_strength",
        lo: 0.25,
        hi: 4.0,
        log: true,
        methods: AB_C,
        why: "StatVO's occlusion and A's sample count are estimates whose scale is unknown",
    },
    SettingRange {
        name: "indirect_strength",
        lo: 0.0,
        hi: 4.0,
        log: false,
        methods: AB_C,
        why: "0 (no bounce) to four times the equations' bounce (A's fit reached 2)",
    },
    SettingRange {
        name: "depth_bias",
        lo: 0.0,
        hi: 0.3,
        log: false,
        methods: A,
        why: "no bias up to 30% of the radius, beyond which creases vanish",
    },
    SettingRange {
        name: "thickness",
        lo: 0.05,
        hi: 4.0,
        log: true,
        methods: AB,
        why: "a twentieth of the radius (a slat) up to four radii: A's paper test is one; B's centroids lie within two of the pixel",
    },
    SettingRange {
        name: "far_side",
        lo: 0.0,
        hi: 1.0,
        log: false,
        methods: AB_C,
        why: "a blocker seen from behind radiates its own colour (0) up to a thin surface's far side (1)",
    },
    SettingRange {
        name: "split_margin",
        lo: 0.01,
        hi: 1.0,
        log: true,
        methods: B,
        why: "from just above a plane's rounding noise (1% of the radius) up to the radius, where a layer splits off only what lies a whole reach in front of its mean",
    },
    SettingRange {
        name: "blur_depth_sigma",
        lo: 0.005,
        hi: 0.5,
        log: true,
        methods: AB_C,
        why: "0.5% (cuts every slope) to 50% (crosses every step) of the depth",
    },
    SettingRange {
        name: "blur_reach",
        lo: 0.0,
        hi: 2.0,
        log: false,
        methods: B,
        why: "adjacent taps (0) up to a blur twice as wide as the box (2)",
    },
    SettingRange {
        name: "blur_normal_power",
        lo: 0.0,
        hi: 32.0,
        log: false,
        methods: AB,
        why: "no normal test up to a cut at about 15 degrees",
    },
    SettingRange {
        name: "average_normal_power",
        lo: 0.0,
        hi: 8.0,
        log: false,
        methods: C,
        why: "no normal test up to the blur's own cut",
    },
    SettingRange {
        name: "edge_threshold",
        lo: 0.005,
        hi: 1.0,
        log: true,
        methods: C,
        why: "0.5% (since the horizons' points move to their centre pixels instead of being \
              skipped, 2% was no longer the useful end; fitted 0.8%) to 100% (the edge fix off)",
    },
    SettingRange {
        name: "box_max_texels",
        lo: 4.0,
        hi: 64.0,
        log: true,
        methods: B,
        why: "a few texels up to the SAT's reach near the camera",
    },
    SettingRange {
        name: "paper_shading",
        lo: 0.0,
        hi: 1.0,
        log: false,
        methods: BC,
        why: "the light model (0) to the paper's eq. 8-9 (1)",
    },
    SettingRange {
        name: "normal_frame",
        lo: 0.0,
        hi: 1.0,
        log: false,
        methods: BC,
        why: "eq. 2 along the view ray (0, the paper) to along the normal (1)",
    },
    SettingRange {
        name: "brightness",
        lo: 0.5,
        hi: 8.0,
        log: true,
        methods: BC,
        why: "eq. 8's A: matters only with paper_shading > 0",
    },
    SettingRange {
        name: "directional_power",
        lo: 0.25,
        hi: 8.0,
        log: true,
        methods: BC,
        why: "eq. 7's p, the authors' 5.5 inside: matters only with paper_shading > 0",
    },
];

/// An unknown setting name, or a value a setting cannot take.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SettingError {
    /// Not a tunable setting.
    #[error("unknown setting `{0}`; tunable settings: {names}", names = names())]
    Unknown(String),
    /// Not finite.
    #[error("setting `{name}` = {value}: must be a finite number")]
    NotFinite {
        /// The setting.
        name: String,
        /// The value.
        value: f32,
    },
}

fn names() -> String {
    RANGES.iter().map(|r| r.name).collect::<Vec<_>>().join(", ")
}

/// The range of setting `name`.
pub fn range(name: &str) -> Result<&'static SettingRange, SettingError> {
    RANGES
        .iter()
        .find(|r| r.name == name)
        .ok_or_else(|| SettingError::Unknown(name.to_string()))
}

/// The ranges that change `method`'s output.
pub fn ranges_for(method: Method) -> Vec<&'static SettingRange> {
    RANGES
        .iter()
        .filter(|r| r.methods.contains(&method))
        .collect()
}

impl SsdoSettings {
    fn field(&mut self, name: &str) -> Result<&mut f32, SettingError> {
        Ok(match name {
            "radius" => &mut self.radius,
            "radius_scale" => &mut self.radius_scale,
            "depth_bias" => &mut self.depth_bias,
            "occlusion_strength" => &mut self.occlusion_strength,
            "brightness" => &mut self.brightness,
            "indirect_strength" => &mut self.indirect_strength,
            "directional_power" => &mut self.directional_power,
            "box_max_texels" => &mut self.box_max_texels,
            "blur_depth_sigma" => &mut self.blur_depth_sigma,
            "blur_normal_power" => &mut self.blur_normal_power,
            "average_normal_power" => &mut self.average_normal_power,
            "edge_threshold" => &mut self.edge_threshold,
            "paper_shading" => &mut self.paper_shading,
            "normal_frame" => &mut self.normal_frame,
            "thickness" => &mut self.thickness,
            "far_side" => &mut self.far_side,
            "split_margin" => &mut self.split_margin,
            "blur_reach" => &mut self.blur_reach,
            _ => return Err(SettingError::Unknown(name.to_string())),
        })
    }

    /// The value of setting `name`.
    pub fn get(&self, name: &str) -> Result<f32, SettingError> {
        let mut copy = *self;
        copy.field(name).map(|v| *v)
    }

    /// Sets setting `name` to `value` (finite).
    pub fn set(&mut self, name: &str, value: f32) -> Result<(), SettingError> {
        if !value.is_finite() {
            return Err(SettingError::NotFinite {
                name: name.to_string(),
                value,
            });
        }
        *self.field(name)? = value;
        Ok(())
    }

    /// The defaults of `method`: [`SsdoSettings::default`] with the fitted values of
    /// [`FITTED`] for that method (none has no settings of its own).
    pub fn for_method(method: Method) -> SsdoSettings {
        let mut s = SsdoSettings::default();
        for (m, name, value) in FITTED {
            if *m == method {
                s.set(name, *value).expect("FITTED names tunable settings");
            }
        }
        s
    }
}

/// The shipped per-method values that `ssdo fit` found, each with the figure behind it
/// (`docs/accuracy.md` has the runs: `ssdo fit --method M --seed 1 --size 320x180` on
/// llvmpipe; train FLIP is the mean final-colour FLIP over the training views, none 0.0490).
pub const FITTED: &[(Method, &str, f32)] = &[
    // A (the marched default ssdo-a-s8-rot4x4-b5-m16), every setting searched, trellis among the
    // training scenes (docs/fit/fit-a.md): train FLIP 0.0329 (unfitted) -> 0.0232 (held-out
    // 0.0295, none 0.0500). The reach, darkening and bounce stay exactly as the light model has
    // them (1, 1, 1): marched directions estimate the truth's own integrals.
    (Method::A, "radius_scale", 1.0),
    (Method::A, "occlusion_strength", 1.0),
    (Method::A, "indirect_strength", 1.0),
    // No bias: the tangent-plane and centre-depth tests keep planes from occluding themselves.
    (Method::A, "depth_bias", 0.0),
    // 0.29 of the radius: the trellis's laths must not block the rays passing behind them.
    (Method::A, "thickness", 0.2885),
    // A blocker seen from behind radiates 43% of a thin surface's far side: slats are thin,
    // the cluster's and the colonnade's solids are not.
    (Method::A, "far_side", 0.43),
    // The denoiser crosses depth steps up to 40% and keeps to about 30 degree normals.
    (Method::A, "blur_depth_sigma", 0.3972),
    (Method::A, "blur_normal_power", 6.0),
    // B: its reach, bounce, box cap, split margin and blur as fitted for four horizons at mip
    // 0 with the 9-tap blur (the default until 2026-12-23; docs/history/fit/fit-b-blur9.md:
    // train FLIP 0.0404 unfitted -> 0.0334, a reach of 0.71 r capped at 39 pixels, 1.1 of the
    // bounce); its blocked share, support and far side fitted since for its Low preset, two
    // bands a half at mip 2, at 320x180 and 640x360 (docs/fit/fit-b.md: 0.03725 -> 0.03667);
    // its box cap, thickness and far side refitted against the truth on the stored colour
    // (docs/fit/fit-b-low-stored-colour.md: 0.03619 -> 0.03612, adopted 2026-12-24 because
    // it also took `slats main` at 640x360 below none in RMSE: 1.045 -> 0.992).
    (Method::B, "radius_scale", 0.7091),
    // A band's centroid rises only where something stands in the band, so its elevation
    // counts double.
    (Method::B, "occlusion_strength", 2.177),
    (Method::B, "indirect_strength", 1.096),
    (Method::B, "box_max_texels", 24.87),
    // A layer centroid blocks in full within 0.23 r of the depth buffer under it, not past
    // 0.45 r: a band's centroid lies on the surface it holds, so one further off floats in a gap
    // between surfaces (2.0 r for the halves' centroids, which average a crease's faces).
    (Method::B, "thickness", 0.4545),
    // A blocker seen from behind shows 88% of its hidden faces (back and side; A 43% of a
    // back alone, C 55%); all of them (1.0, until 2026-12-24) lit the louvres of `slats main`
    // too brightly.
    (Method::B, "far_side", 0.875),
    // A texel joins the nearer layer only 0.12 r in front of its box's mean (0.01 r before
    // the margin was fitted: train 0.0354 against 0.0349): a wall seen at an angle stays in
    // one layer instead of lending its near half to the rod before it.
    (Method::B, "split_margin", 0.1202),
    // The blur (in no preset) crosses depth steps up to 3% and hardly tests normals (a weight
    // of cos^1.3): a crease's two faces share one horizon's noise, a step between objects does
    // not.
    (Method::B, "blur_depth_sigma", 0.03013),
    (Method::B, "blur_normal_power", 1.308),
    // The blur reaches 0.6 of the method radius on screen, wherever that exceeds its 4 taps a
    // side one pixel apart (MAX_BLUR_STRIDE caps the spacing at 4 pixels): with the
    // fit's other values, 0, 0.3, 0.6, 0.9 and 1.2 gave training FLIP 0.0334, 0.0332, 0.0330,
    // 0.0334 and 0.0338 at 320x180 and 0.0336, 0.0329, 0.0328, 0.0330 and 0.0331 at
    // 640x360 (the fit's size and `ssdo compare`'s). A fit that searched it with the rest
    // (docs/history/fit/fit-b-blur-reach.md) reached 0.0327 at 320x180 but 0.0351 at
    // 640x360: its box cap (24 texels) and thickness (4 r, the range's top) fit one size.
    (Method::B, "blur_reach", 0.6),
    // C (fitted for the four horizons over mip 1, the default until 2026-12-23; since then the
    // settings of its Low and Medium presets, the horizons once per mip texel with one-texel
    // points, joined by chords and two points a side since 2026-12-24, every other texel's
    // turned onto the diagonals later that day (`-coarse-point-chords-steps2-diag`: training
    // FLIP 0.68 and 0.62 of none's there, docs/presets.md; two refits at 320x180 and 640x360
    // on the Medium's chords found nothing better, docs/fit/fit-c-chords-two-sizes.md, nor
    // one on its two points a side, docs/fit/fit-c-steps2-two-sizes.md; occlusion_strength
    // 1.6 and 2.1 on the turned Medium were worse, docs/history/runs.md),
    // fitted with the bounce's light model searched too (`--only`), refined from the fit before
    // a blocker seen from behind showed its side faces (docs/fit/fit-c.md: `--from
    // docs/history/fit/fit-c-far-side-back-only.toml`):
    // train FLIP 0.0424 (unfitted) -> 0.0344 (that fit) -> 0.0340 (its values with the side
    // faces) -> 0.0327 (held-out 0.0396, none 0.0500; eq. 2's fitted form at mip 2: 0.0477 and
    // 0.0495). A reach of 0.76 r, 1.84 times the blocked share (the mean of four sin^2 misses
    // what lies between the axes), the bounce as is, a tight depth blur whose normal weight
    // halves at about 24 degrees (the range's top, 8), and an edge fix at 2.2% of the depth
    // (0.84% since, below).
    (Method::C, "radius_scale", 0.7579),
    (Method::C, "occlusion_strength", 1.841),
    (Method::C, "indirect_strength", 1.0),
    (Method::C, "blur_depth_sigma", 0.00574),
    (Method::C, "average_normal_power", 8.0),
    // The edge fix at 0.84% of the depth since 2026-12-24, when the horizons stopped skipping
    // the texels across a silhouette (their points stand at the texels' centre pixels, ramped
    // in by this threshold) and the shading stopped cutting their occlusion: fits of it alone
    // at 320x180 and 640x360 moved it from 0.0216 to 0.0084 on the Medium (0.02956 -> 0.02951)
    // and to 0.0085 on the Low (0.03126 -> 0.03095; docs/fit/fit-c-edge-two-sizes.md), once
    // its range reached below 2%.
    (Method::C, "edge_threshold", 0.008427),
    // A blocker seen from behind shows 55% of its hidden faces (as B's 57%).
    (Method::C, "far_side", 0.5525),
];

/// Settings per method, as front ends hand them to the passes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MethodSettings {
    /// SSDO-A's.
    pub a: SsdoSettings,
    /// SSDO-B's.
    pub b: SsdoSettings,
    /// SSDO-C's.
    pub c: SsdoSettings,
}

impl Default for MethodSettings {
    fn default() -> Self {
        MethodSettings {
            a: SsdoSettings::for_method(Method::A),
            b: SsdoSettings::for_method(Method::B),
            c: SsdoSettings::for_method(Method::C),
        }
    }
}

impl MethodSettings {
    /// The settings of `method` (none uses A's, which it ignores).
    pub fn get(&self, method: Method) -> &SsdoSettings {
        match method {
            Method::None | Method::A => &self.a,
            Method::B => &self.b,
            Method::C => &self.c,
        }
    }

    /// The settings of `method`, to change.
    pub fn get_mut(&mut self, method: Method) -> &mut SsdoSettings {
        match method {
            Method::None | Method::A => &mut self.a,
            Method::B => &mut self.b,
            Method::C => &mut self.c,
        }
    }

    /// Every method's settings with the world radius `r`.
    pub fn with_scene_radius(mut self, r: f32) -> Self {
        for m in [Method::A, Method::B, Method::C] {
            self.get_mut(m).radius = r;
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_range_names_a_field_and_holds_its_default() {
        for r in RANGES {
            assert!(r.lo < r.hi, "{}", r.name);
            assert!(!r.log || r.lo > 0.0, "{}: log range through 0", r.name);
            assert!(!r.methods.is_empty() && !r.why.is_empty());
            for m in r.methods {
                let v = SsdoSettings::for_method(*m).get(r.name).unwrap();
                assert!(
                    (r.lo..=r.hi).contains(&v),
                    "{}: {m}'s default {v} outside {}..{}",
                    r.name,
                    r.lo,
                    r.hi
                );
            }
        }
        for (m, name, _) in FITTED {
            assert!(range(name).unwrap().methods.contains(m), "{m} {name}");
        }
    }

    #[test]
    fn set_and_get_round_trip_and_refuse_bad_names_and_values() {
        let mut s = SsdoSettings::default();
        for (i, r) in RANGES.iter().enumerate() {
            let v = r.lo + (r.hi - r.lo) * (i as f32 + 1.0) / 20.0;
            s.set(r.name, v).unwrap();
            assert_eq!(s.get(r.name).unwrap(), v);
        }
        let msg = s.set("radious", 1.0).unwrap_err().to_string();
        assert!(
            msg.contains("radious") && msg.contains("radius_scale"),
            "{msg}"
        );
        assert!(matches!(
            s.set("depth_bias", f32::NAN),
            Err(SettingError::NotFinite { .. })
        ));
        assert!(ranges_for(Method::A).iter().any(|r| r.name == "depth_bias"));
        assert!(!ranges_for(Method::C).iter().any(|r| r.name == "depth_bias"));
        assert!(ranges_for(Method::None).is_empty());
    }

    #[test]
    fn method_settings_carry_one_radius_to_every_method() {
        let m = MethodSettings::default().with_scene_radius(2.5);
        for k in [Method::A, Method::B, Method::C] {
            assert_eq!(m.get(k).radius, 2.5);
        }
    }
}
