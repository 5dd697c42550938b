//! Quality presets: for each method a ladder of named (variant, settings) pairs, each the
//! measured point of lowest error under a cost cap, as Bevy's SSAO and XeGTAO name theirs.
//!
//! A class is a cost cap, a ratio to the fixed yardstick [`YARDSTICK`] paired in one
//! interleaved run at 1280x720 ([`Quality::cost_cap`]). Every entry of [`PRESETS`] names the
//! run that measured it (`docs/presets.md`, `cargo xtask measure`); a method that cannot
//! reach a class has no entry there, and [`preset`] says so with `None` rather than ship a
//! point another method beats on both axes (one exception: SSDO-B's Low, beaten on both axes by
//! C's one-texel coarse horizons with chords at mip 2, stays so that `--method b` runs a measured point;
//! the front in `docs/presets.md` shows it off). Each method's default is its Medium preset, or
//! where it has none the nearest class it has ([`default_quality`], [`crate::default_variant`]);
//! a tuned profile, `--variant` or a settings file still win.

use crate::defaults::DeviceKind;
use crate::method::Method;
use crate::settings::SsdoSettings;
use crate::variant::Variant;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The yardstick every preset's cost is a ratio to: SSDO-A's marched form at 128 loads a
/// pixel (the default until the presets, and the row `docs/measurements.md` has always
/// measured against).
pub const YARDSTICK: &str = "ssdo-a-s8-rot4x4-b5-m16";

/// The yardstick as a variant.
pub fn yardstick() -> Variant {
    Variant::parse(YARDSTICK).expect("the yardstick's name parses")
}

/// A preset's class: how much of the yardstick's time it may take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quality {
    /// At most 0.10 of the yardstick.
    Low,
    /// At most 0.20 of the yardstick: the default of every method that has one.
    Medium,
    /// At most 0.50 of the yardstick.
    High,
    /// At most 1.5 of the yardstick.
    Ultra,
}

impl Quality {
    /// Every class, cheapest first.
    pub const ALL: [Quality; 4] = [Quality::Low, Quality::Medium, Quality::High, Quality::Ultra];

    /// The command-line word: `low`, `medium`, `high`, `ultra`.
    pub fn token(self) -> &'static str {
        match self {
            Quality::Low => "low",
            Quality::Medium => "medium",
            Quality::High => "high",
            Quality::Ultra => "ultra",
        }
    }

    /// The most a preset of this class may cost, as a paired ratio to [`YARDSTICK`].
    pub fn cost_cap(self) -> f64 {
        match self {
            Quality::Low => 0.10,
            Quality::Medium => 0.20,
            Quality::High => 0.50,
            Quality::Ultra => 1.5,
        }
    }

    /// The held-out final-colour FLIP this class aims at: the mean over the held-out views at
    /// 320x180 as a ratio to `none`'s mean (`docs/presets.md`; every preset meets it).
    pub fn flip_target(self) -> f64 {
        match self {
            Quality::Low => 0.80,
            Quality::Medium => 0.70,
            Quality::High => 0.62,
            Quality::Ultra => 0.55,
        }
    }

    /// The held-out visibility RMS this class's best preset aims at, as [`Quality::flip_target`]
    /// (Medium's, C's, misses it at 320x180: 0.562, `docs/status.md`).
    pub fn visibility_target(self) -> f64 {
        match self {
            Quality::Low => 0.65,
            Quality::Medium => 0.55,
            Quality::High => 0.50,
            Quality::Ultra => 0.45,
        }
    }
}

impl fmt::Display for Quality {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.token())
    }
}

/// A quality word that is not one of [`Quality::ALL`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown quality `{0}`; valid qualities: low, medium, high, ultra")]
pub struct UnknownQuality(pub String);

impl FromStr for Quality {
    type Err = UnknownQuality;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Quality::ALL
            .into_iter()
            .find(|q| q.token().eq_ignore_ascii_case(s))
            .ok_or_else(|| UnknownQuality(s.to_string()))
    }
}

/// One row of [`PRESETS`]: a method's variant at a class, the settings it changes from the
/// method's fitted ones ([`crate::tuning::FITTED`]), and the measured reason.
#[derive(Debug, Clone, Copy)]
pub struct PresetRow {
    /// The method.
    pub method: Method,
    /// The class.
    pub quality: Quality,
    /// The variant on a CPU driver; on a GPU, SSDO-B's SAT builder becomes
    /// [`crate::SatVariant::coalesced`] (`crate::defaults` says why), all else as named.
    pub variant: &'static str,
    /// Settings that differ from the method's fitted ones (a method's default preset has none:
    /// the fitted settings are its).
    pub settings: &'static [(&'static str, f32)],
    /// Why this point: its measured cost and error (`docs/presets.md`).
    pub why: &'static str,
}

/// A method's preset on a kind of device: the variant and the settings to run it with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Preset {
    /// The method.
    pub method: Method,
    /// The class.
    pub quality: Quality,
    /// The variant for the device kind.
    pub variant: Variant,
    /// The settings (radius still the default: set the scene's with
    /// [`SsdoSettings::with_scene_radius`]).
    pub settings: SsdoSettings,
}

/// Every preset. Costs are paired ratios to [`YARDSTICK`] on cornell at 1280x720 and FLIP
/// ratios are to `none`'s mean over the held-out views at 320x180, both on llvmpipe
/// (`docs/presets.md` has the runs and the front); FLIP and RMSE against the truth on the
/// G-buffer's stored colour (since 2026-12-24, `docs/accuracy.md`).
pub const PRESETS: &[PresetRow] = &[
    // SSDO-A has no Low preset: its cheapest marched form costs about 0.2 (a fixed cost of
    // about 0.14 reading the G-buffer and the bounce's texels), and its point samples
    // (`ssdo-a-s4-rot4x4-b0`, 0.065) are worse than none (training FLIP 1.15). Nor a Medium
    // since 2026-12-24: its Medium until then, `ssdo-a-s4-rot4x4-b0-m4` (4 directions of 4
    // steps, 0.17-0.26 over the runs, training FLIP 0.654), is beaten on both axes by C's
    // Medium with the turned checkerboard (`-diag`: 0.168-0.188 against 0.193-0.206 in five
    // interleaved runs, cheaper in each, training FLIP 0.621; since its texels across a
    // silhouette stand at their centre pixels, 0.177 against 0.206 in the presets run, training
    // FLIP 0.606), and lower in held-out FLIP since (0.737 against 0.755; RMSE 0.732 against
    // 0.841, visibility 0.562 against 0.741).
    // A's default is its High.
    PresetRow {
        method: Method::A,
        quality: Quality::High,
        variant: "ssdo-a-s4-rot4x4-b5-m8",
        settings: &[],
        why: "4 directions of 8 steps and a 5-tap blur: 0.39-0.47 over six runs at 1280x720 \
              (1.15x the 3-tap form's time in one interleaved run), training FLIP 0.528 of \
              none's (held-out 0.548, RMSE 0.61, visibility 0.50; 0.47 at 640x360, 0.46 at \
              1280x720); the 3-tap form (A's High until 2026-12-24) left the rotations' dither \
              in: visibility 0.58, RMSE 0.69; without the blur (0.28) it misses slats main in \
              RMSE",
    },
    PresetRow {
        method: Method::A,
        quality: Quality::Ultra,
        variant: "ssdo-a-s8-rot4x4-b5-m16",
        settings: &[],
        why: "the yardstick: 8 directions of 16 steps and a 5-tap blur, training FLIP 0.465 \
              (held-out 0.462, visibility 0.43); the most accurate point measured: 12 \
              directions (about 1.4x by its sample pass's share, not timed) and a 7-tap blur \
              gained nothing (held-out FLIP 0.589 and 0.595 against 0.590, against the truth as \
              traced)",
    },
    // SSDO-B has only a Low preset (its default). Since its horizons read bands (`-bands2`) its
    // Low is the most accurate point under 0.10 on the held-out views, but not in training
    // FLIP: C's Low costs the same and C's three-tap form (`ssdo-c-k3-m2-edge-horizons-coarse-
    // point-chords`) less, both lower in training FLIP, so no B point is on the front. Every B form
    // measured above 0.10 (two and four layers at mip 2, four at mip 1 with three bands) is
    // beaten by C's Low, C's Medium or A's former Medium and High. The halves (B's Low until
    // 2026-12-23) cost 0.07-0.10 at training FLIP 0.91 and were above none on five held-out
    // views.
    PresetRow {
        method: Method::B,
        quality: Quality::Low,
        variant: "ssdo-b-l1-m2-sat-t256-e2-serial-nopad-x2-f32-colserial-buf-horizons-bands2",
        settings: &[],
        why: "one layer of tables at mip 2, four horizons of two bands each: 0.074 to 0.096 over \
              eleven runs at 1280x720 (0.093-0.102 at 640x360), training FLIP 0.76 of none's, \
              held-out 0.77 (RMSE 0.79, visibility 0.73), below none on every held-out view at \
              320x180 and 640x360 since its far side was refitted (0.875; at 1.0 the louvres of \
              slats main at 640x360 were 1.045 of none's RMSE); C's Low, as cheap, is lower in \
              training FLIP (0.65) and in held-out FLIP (0.72; RMSE 0.79, visibility 0.62); its \
              chords (-chords) reach 0.741 at 0.103",
    },
    // SSDO-C has no High or Ultra preset: its one-texel horizons once per pixel
    // (`ssdo-c-k5-m1-edge-horizons-point`, 0.40, training FLIP 0.66) are beaten on both axes by
    // A's High. Its horizon points read one mip texel each (`-point`): the bilinear forms
    // measured beside them in one run cost 1.5x (mip 2) and 2.2x (mip 1) as much and were less
    // accurate (held-out FLIP 0.853 and 0.799 against 0.839 and 0.791).
    PresetRow {
        method: Method::C,
        quality: Quality::Low,
        variant: "ssdo-c-k3-m2-edge-horizons-coarse-point-chords-steps2-diag",
        settings: &[],
        why: "four horizons once per mip-2 texel, two one-texel points a side joined by chords, \
              every other texel's turned onto the diagonals and read through a 3x3 tent, a 3-tap \
              blur, a texel across a silhouette standing at its centre pixel: 0.076-0.092 over \
              nine runs at 1280x720 (0.088-0.094 at 640x360), training FLIP 0.649 of none's \
              (held-out 0.72, RMSE 0.79, visibility 0.62; at 640x360 0.70, 0.72 and 0.55), \
              below none on every held-out view, the crease without bands. With the texels \
              across a silhouette skipped and the shading's edge cut (until 2026-12-24, against \
              the truth as traced) it was 0.684 in training (held-out 0.82, visibility 0.69) \
              and equal to none on ground low at 320x180; without the checkerboard too, 0.697 \
              (the 5-tap form, C's Low until then)",
    },
    PresetRow {
        method: Method::C,
        quality: Quality::Medium,
        variant: "ssdo-c-k3-m1-edge-horizons-coarse-point-chords-steps2-diag",
        settings: &[],
        why: "four horizons once per mip-1 texel, two one-texel points a side joined by chords, \
              every other texel's turned onto the diagonals and read through a 3x3 tent, a 3-tap \
              blur, a texel across a silhouette standing at its centre pixel: 0.154-0.210 over \
              ten runs at 1280x720 (0.178-0.191 at 640x360), training FLIP 0.601 of none's \
              (held-out 0.66, RMSE 0.72, visibility 0.56; 0.54 at 640x360, 0.53 at 1280x720), \
              below none on every held-out view, the crease without bands. With the texels \
              across a silhouette skipped (until 2026-12-24, against the truth as traced) it \
              was 0.621 (held-out 0.76, visibility 0.61), without the checkerboard too 0.659 \
              (C's Medium until then); A's former Medium cost 0.166-0.207 in eight runs at \
              0.654, more than this form in each run that measured both",
    },
];

/// The row of `method` at `quality`, if the method reaches that class.
pub fn preset_row(method: Method, quality: Quality) -> Option<&'static PresetRow> {
    PRESETS
        .iter()
        .find(|r| r.method == method && r.quality == quality)
}

/// `method`'s preset at `quality` on a kind of device; `None` where the method has no
/// point under the class's cap that another method does not beat (or for `none`).
pub fn preset(method: Method, quality: Quality, kind: DeviceKind) -> Option<Preset> {
    let row = preset_row(method, quality)?;
    let mut variant = Variant::parse(row.variant).expect("PRESETS names parse (tested)");
    if let (Variant::B(b), DeviceKind::Gpu) = (&mut variant, kind) {
        b.sat = b.sat.coalesced();
    }
    let mut settings = SsdoSettings::for_method(method);
    for (name, value) in row.settings {
        settings
            .set(name, *value)
            .expect("PRESETS set tunable settings in range (tested)");
    }
    Some(Preset {
        method,
        quality,
        variant,
        settings,
    })
}

/// The class a method's default runs: Medium where the method has a Medium preset, else the
/// nearest class it has (High, then Low, then Ultra); `None` for `none`.
pub fn default_quality(method: Method) -> Option<Quality> {
    [Quality::Medium, Quality::High, Quality::Low, Quality::Ultra]
        .into_iter()
        .find(|q| preset_row(method, *q).is_some())
}

/// The class whose preset of `variant`'s method on `kind` is `variant`, if any.
pub fn quality_of(method: Method, variant: &Variant, kind: DeviceKind) -> Option<Quality> {
    Quality::ALL
        .into_iter()
        .find(|q| preset(method, *q, kind).is_some_and(|p| p.variant == *variant))
}

/// Why `method` has no preset at `quality`, for the console.
pub fn missing(method: Method, quality: Quality) -> String {
    let reached: Vec<&str> = Quality::ALL
        .into_iter()
        .filter(|q| preset_row(method, *q).is_some())
        .map(Quality::token)
        .collect();
    format!(
        "{} has no {quality} preset: no variant of it measured at most {:.2}x {YARDSTICK} \
         without another method's being faster and more accurate (docs/presets.md); it has {}",
        method.label(),
        quality.cost_cap(),
        if reached.is_empty() {
            "none".to_string()
        } else {
            reached.join(", ")
        }
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::DeviceLimits;

    #[test]
    fn every_preset_parses_fits_webgpu_and_names_its_method() {
        let webgpu = DeviceLimits::preset("webgpu").expect("the preset");
        for row in PRESETS {
            assert!(!row.why.is_empty(), "{}", row.variant);
            for kind in DeviceKind::ALL {
                let p = preset(row.method, row.quality, kind).expect("a row");
                assert_eq!(p.variant.ssdo_method(), Some(row.method));
                assert_eq!(p.variant.check(&webgpu), Ok(()), "{}", p.variant.name());
            }
        }
    }

    #[test]
    fn presets_are_unique_and_every_method_defaults_to_one_with_the_fitted_settings() {
        for m in [Method::A, Method::B, Method::C] {
            let q = default_quality(m).expect("every method has a preset");
            let row = preset_row(m, q).unwrap();
            assert!(
                row.settings.is_empty(),
                "{m}: FITTED is its default preset's"
            );
            if preset_row(m, Quality::Medium).is_some() {
                assert_eq!(q, Quality::Medium);
            }
            for kind in DeviceKind::ALL {
                let p = preset(m, q, kind).unwrap();
                assert_eq!(Some(p.variant), crate::default_variant(m, kind));
                assert_eq!(p.settings, SsdoSettings::for_method(m));
                let variants: Vec<Variant> = Quality::ALL
                    .into_iter()
                    .filter_map(|q| preset(m, q, kind))
                    .map(|p| p.variant)
                    .collect();
                for (i, v) in variants.iter().enumerate() {
                    assert!(!variants[..i].contains(v), "{m}: {v} twice");
                    assert!(quality_of(m, v, kind).is_some());
                }
            }
        }
        let mut seen = Vec::new();
        for r in PRESETS {
            assert!(!seen.contains(&(r.method, r.quality)), "{r:?}");
            seen.push((r.method, r.quality));
        }
        assert!(preset(Method::None, Quality::Medium, DeviceKind::Cpu).is_none());
        assert_eq!(default_quality(Method::None), None);
    }

    #[test]
    fn quality_words_round_trip_and_a_bad_one_is_named() {
        for q in Quality::ALL {
            assert_eq!(q.token().parse::<Quality>(), Ok(q));
        }
        assert_eq!("HIGH".parse::<Quality>(), Ok(Quality::High));
        let e = "fast".parse::<Quality>().unwrap_err().to_string();
        assert!(e.contains("fast") && e.contains("ultra"), "{e}");
        assert!(
            Quality::ALL
                .windows(2)
                .all(|w| w[0].cost_cap() < w[1].cost_cap())
        );
    }
}
