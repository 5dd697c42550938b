//! The planner: from a frame's [`SceneFeatures`], the device and a quality target, the cheapest
//! variant of a method that is still right, and each skip with the rule that made it and why.
//! A skipped pass or term costs nothing: it is not in the generated shader.
//!
//! Rules (each a small function below, in the order they are tried):
//! - `sky_tiles`: the passes of B and C cover only the rectangle of tiles that hold geometry,
//!   and what lies outside is cleared to the sky colour (exact where every sky pixel has the
//!   frame's sky colour, which the features check).
//! - `weak_indirect`: no colour tables (B) or colour blur (C) when the indirect term is off
//!   (exact) or, at the balanced target, when the albedo is grey and uniform, so that every
//!   neighbourhood's colour is close to the frame's mean (not for B's four horizons, whose
//!   bounce takes the blockers' own direct colour).
//! - `few_discontinuities`: fewer adaptive layers (B in eq. 2's form) where few pixels meet
//!   a depth step (balanced target only).
//! - `single_pass_scan`: tree-scan SAT variants whose lines fit one tile skip the running sum
//!   between tiles (exact).
//! - `white_light`: a white sun drops the light-colour normalisation (exact).
//!
//! [`Planner`] re-plans frame by frame with hysteresis: approximate rules switch on below
//! their threshold and off only past a wider one, and a variant change waits until the new
//! variant has been asked for on [`Planner::HOLD`] frames in a row.

use crate::features::SceneFeatures;
use crate::limits::DeviceLimits;
use crate::region::Region;
use crate::settings::SsdoParams;
use crate::variant::Variant;
use crate::{BVariant, CVariant, ScanAlgorithm};
use serde::Serialize;

/// How close to the full variant's picture a plan must stay.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Quality {
    /// Only skips that leave the picture as it is (to f32 rounding).
    Exact,
    /// Also skips whose error against the ray-traced truth stays within 2% of the full
    /// variant's (measured by `ssdo bench --plan auto`; see docs/planner.md).
    #[default]
    Balanced,
}

impl Quality {
    /// Parses `exact` or `balanced`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "exact" => Ok(Quality::Exact),
            "balanced" => Ok(Quality::Balanced),
            _ => Err(format!("unknown quality `{s}`; expected exact or balanced")),
        }
    }
}

/// One skip of a plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Skip {
    /// The rule's name.
    pub rule: &'static str,
    /// Why it fired, with the feature values it read.
    pub reason: String,
}

/// A frame's plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// The variant the plan started from.
    pub full: String,
    /// The planned variant's name.
    pub variant: String,
    /// The planned variant.
    #[serde(skip)]
    pub planned: Variant,
    /// The rectangle the passes cover (`None`: the whole frame).
    pub region: Option<Region>,
    /// The skips, in rule order.
    pub skipped: Vec<Skip>,
    /// The quality target.
    pub quality: Quality,
    /// What the plan read.
    pub features: SceneFeatures,
}

impl Plan {
    /// The frame's uniforms with the plan's region and the frame's mean colour (which the
    /// variants without colour tables or colour blur read).
    pub fn params(&self, p: &SsdoParams) -> SsdoParams {
        let mut q = self.features.with_mean_color(p);
        q.region = self
            .region
            .unwrap_or(Region::full(p.width, p.height))
            .to_uniform();
        q
    }
}

/// Largest share of the frame a region may cover for `sky_tiles` to use it: below 95% the
/// skipped sky pays for the window's bookkeeping many times over.
pub const SKY_REGION_SHARE: f64 = 0.95;
/// `weak_indirect` (balanced): the albedo's mean HSV saturation below which it is grey.
pub const GREY_SATURATION: f64 = 0.1;
/// `weak_indirect` (balanced): the albedo's variance below which it is uniform (a spread of
/// about +-0.07 around the mean).
pub const UNIFORM_VARIANCE: f64 = 0.005;
/// `few_discontinuities`: the depth steps' length between geometry (in units of the
/// geometry's size, see `SceneFeatures::depth_steps`) below which one layer is enough. Set
/// from `ssdo bench --plan auto --scene all` (docs/planner.md): one layer kept the FLIP within
/// 2% on the floating scene (0.3), not on the stairs (1.0: +16% on one view) or the rooms
/// (1.5 to 3: +9% to +61%).
pub const ONE_LAYER_EDGES: f64 = 0.5;
/// `few_discontinuities`: below this, two layers are enough (between the two above).
pub const TWO_LAYER_EDGES: f64 = 0.8;
/// How much further than its threshold a balanced rule's feature must move before the
/// [`Planner`] turns the rule off again (a share of the threshold).
pub const HYSTERESIS: f64 = 0.5;

/// What a rule reads: the features, the target, and how far its thresholds stretch (1 plus
/// [`HYSTERESIS`] while the rule is on in a [`Planner`], 1 otherwise).
#[derive(Debug, Clone, Copy)]
pub struct RuleInput<'a> {
    /// The frame's features.
    pub features: &'a SceneFeatures,
    /// The quality target.
    pub quality: Quality,
    /// Threshold factor of the balanced rules.
    pub stretch: f64,
}

/// What a rule changes.
#[derive(Debug, Clone, PartialEq)]
pub struct Change {
    /// The variant after the rule.
    pub variant: Variant,
    /// The region after the rule.
    pub region: Option<Region>,
    /// Why.
    pub skip: Skip,
}

/// A rule: given the variant and region so far, the change it makes, if its condition holds.
pub type Rule = fn(&RuleInput, &Variant, Option<Region>) -> Option<Change>;

/// Every rule, in the order they are tried.
pub const RULES: &[(&str, Rule)] = &[
    ("sky_tiles", sky_tiles),
    ("weak_indirect", weak_indirect),
    ("few_discontinuities", few_discontinuities),
    ("single_pass_scan", single_pass_scan),
    ("white_light", white_light),
];

fn change(variant: Variant, region: Option<Region>, rule: &'static str, reason: String) -> Change {
    Change {
        variant,
        region,
        skip: Skip { rule, reason },
    }
}

/// B and C over the rectangle of tiles holding geometry, when it leaves sky out and the sky
/// is one colour (the passes clear the rest of the frame to it).
pub fn sky_tiles(i: &RuleInput, v: &Variant, region: Option<Region>) -> Option<Change> {
    if !matches!(v, Variant::B(_) | Variant::C(_)) || region.is_some() {
        return None;
    }
    let f = i.features;
    // Outside the region the passes clear to the sky colour: every sky pixel must have it.
    if !f.sky_uniform {
        return None;
    }
    let total = f.tiles_x * f.tiles_y;
    let Some(r) = f.geometry_region else {
        // No geometry at all: one pixel's window (every output pixel is sky).
        let r = Region {
            x0: 0,
            y0: 0,
            x1: 1,
            y1: 1,
        };
        return Some(change(
            *v,
            Some(r),
            "sky_tiles",
            format!("all {total} tiles are sky: nothing is shaded"),
        ));
    };
    if f.region_share >= SKY_REGION_SHARE {
        return None;
    }
    Some(change(
        *v,
        Some(r),
        "sky_tiles",
        format!(
            "{} of {total} tiles are all sky; the passes cover the {}x{} pixels at ({}, {}) that \
             hold geometry ({:.0}% of the frame)",
            total - f.geometry_tiles,
            r.width(),
            r.height(),
            r.x0,
            r.y0,
            100.0 * f.region_share
        ),
    ))
}

/// No colour tables (B) or colour blur (C) when the indirect term is off, or (balanced) when
/// the albedo is grey and uniform.
pub fn weak_indirect(i: &RuleInput, v: &Variant, region: Option<Region>) -> Option<Change> {
    let f = i.features;
    let reason = if f.indirect_strength == 0.0 {
        "indirect_strength is 0: the neighbourhood colour is never used".to_string()
    } else if i.quality == Quality::Balanced
        // B's four horizons bounce the blocking layers' direct colour, which follows their
        // facing to the sun however grey the albedo: the mean colour cannot stand in for it
        // (floating main at 96x54: +3.2% FLIP without the colour tables).
        // C's four horizons bounce the blurred texels' direct colour where they rise, likewise.
        && !matches!(v, Variant::B(b) if b.horizons)
        && !matches!(v, Variant::C(c) if c.horizons)
        && f.albedo_saturation < GREY_SATURATION * i.stretch
        && f.albedo_variance < UNIFORM_VARIANCE * i.stretch
    {
        format!(
            "grey, uniform albedo (saturation {:.3} < {}, variance {:.4} < {}): the frame's mean \
             colour stands in for each neighbourhood's",
            f.albedo_saturation,
            GREY_SATURATION * i.stretch,
            f.albedo_variance,
            UNIFORM_VARIANCE * i.stretch
        )
    } else {
        return None;
    };
    let planned = match *v {
        Variant::B(b) if b.color => Variant::B(b.without_color()),
        Variant::C(c) if c.color => Variant::C(CVariant { color: false, ..c }),
        _ => return None,
    };
    let what = if matches!(v, Variant::B(_)) {
        "colour tables"
    } else {
        "colour blur"
    };
    Some(change(
        planned,
        region,
        "weak_indirect",
        format!("no {what}: {reason}"),
    ))
}

/// Fewer adaptive layers (B, balanced) where few pixels meet a depth discontinuity.
pub fn few_discontinuities(i: &RuleInput, v: &Variant, region: Option<Region>) -> Option<Change> {
    let Variant::B(b) = *v else { return None };
    // B's four horizons need the layers to tell a blocker from the pixel's own surface: on
    // floating main (320x180) two layers instead of four cost them 7% FLIP, one 19%. The
    // thresholds below were set for eq. 2's form.
    if i.quality != Quality::Balanced || b.horizons {
        return None;
    }
    let e = i.features.depth_steps;
    let (layers, limit) = if e < ONE_LAYER_EDGES * i.stretch {
        (1, ONE_LAYER_EDGES)
    } else if e < TWO_LAYER_EDGES * i.stretch {
        (2, TWO_LAYER_EDGES)
    } else {
        return None;
    };
    if layers >= b.layers {
        return None;
    }
    Some(change(
        Variant::B(BVariant { layers, ..b }),
        region,
        "few_discontinuities",
        format!(
            "depth steps {:.2} geometry sizes long (< {}): {layers} layer{} instead of {}",
            e,
            limit * i.stretch,
            if layers == 1 { "" } else { "s" },
            b.layers
        ),
    ))
}

/// A tree-scan SAT whose lines (at B's mip, over the whole frame) fit one tile scans each
/// line in one tile, with no running sum.
pub fn single_pass_scan(i: &RuleInput, v: &Variant, region: Option<Region>) -> Option<Change> {
    let Variant::B(b) = *v else { return None };
    if b.sat.single_tile || b.sat.scan == ScanAlgorithm::Serial {
        return None;
    }
    let f = i.features;
    // The whole mip, not the region's window: the tables are sized (and the variant checked)
    // for the frame, and a region may grow from frame to frame.
    let w = Region::full(f.width, f.height).at_mip(f.width, f.height, b.mip, 0);
    let longest = match b.sat.columns {
        crate::ColumnPass::Tree => w.width().max(w.height()),
        crate::ColumnPass::Serial => w.width(),
    };
    if longest > b.sat.tile {
        return None;
    }
    Some(change(
        Variant::B(BVariant {
            sat: crate::SatVariant {
                single_tile: true,
                ..b.sat
            },
            ..b
        }),
        region,
        "single_pass_scan",
        format!(
            "the tables' lines ({longest} texels at mip {}) fit one {}-element tile: one pass per \
             line, no running sum",
            b.mip, b.sat.tile
        ),
    ))
}

/// A white sun: the paper shading's light tint is 1.
pub fn white_light(i: &RuleInput, v: &Variant, region: Option<Region>) -> Option<Change> {
    if !i.features.light_white {
        return None;
    }
    let planned = match *v {
        Variant::B(b) if !b.white => Variant::B(BVariant { white: true, ..b }),
        Variant::C(c) if !c.white => Variant::C(CVariant { white: true, ..c }),
        _ => return None,
    };
    let l = i.features.light_color;
    Some(change(
        planned,
        region,
        "white_light",
        format!(
            "the sun ({:.3}, {:.3}, {:.3}) is white: its colour needs no normalising",
            l[0], l[1], l[2]
        ),
    ))
}

/// Plans one frame from scratch: every rule whose condition holds, in order. A planned variant
/// the device refuses falls back to `full` (and says so).
pub fn plan(
    full: &Variant,
    features: &SceneFeatures,
    limits: &DeviceLimits,
    quality: Quality,
) -> Plan {
    plan_with(full, features, limits, quality, &|_| 1.0)
}

/// [`plan`] with a threshold factor per rule (the [`Planner`]'s hysteresis).
fn plan_with(
    full: &Variant,
    features: &SceneFeatures,
    limits: &DeviceLimits,
    quality: Quality,
    stretch: &dyn Fn(&str) -> f64,
) -> Plan {
    let mut variant = *full;
    let mut region = None;
    let mut skipped = Vec::new();
    for (name, rule) in RULES {
        let input = RuleInput {
            features,
            quality,
            stretch: stretch(name),
        };
        if let Some(c) = rule(&input, &variant, region) {
            variant = c.variant;
            region = c.region;
            skipped.push(c.skip);
        }
    }
    if let Err(r) = variant.check(limits) {
        skipped.retain(|s| s.rule == "sky_tiles");
        skipped.push(Skip {
            rule: "device",
            reason: format!("the planned {variant} is refused ({r}): running the full variant"),
        });
        variant = *full;
    }
    Plan {
        full: full.name(),
        variant: variant.name(),
        planned: variant,
        region,
        skipped,
        quality,
        features: features.clone(),
    }
}

/// Re-plans every frame, with hysteresis so that a moving camera does not flip variants.
#[derive(Debug, Clone)]
pub struct Planner {
    full: Variant,
    limits: DeviceLimits,
    quality: Quality,
    current: Option<Plan>,
    /// The variant asked for on the last frames, and on how many in a row.
    pending: Option<(Variant, u32)>,
    /// Rules on in the current plan (their thresholds stretched).
    active: Vec<&'static str>,
    frames: u64,
    switches: u64,
}

impl Planner {
    /// Frames in a row a new variant must be asked for before the planner switches to it.
    pub const HOLD: u32 = 4;

    /// A planner of `full`'s method on a device.
    pub fn new(full: Variant, limits: DeviceLimits, quality: Quality) -> Self {
        Planner {
            full,
            limits,
            quality,
            current: None,
            pending: None,
            active: Vec::new(),
            frames: 0,
            switches: 0,
        }
    }

    /// Plans a frame. The region always follows the frame (it is a uniform, and must cover its
    /// geometry); the variant changes only after [`Planner::HOLD`] frames of asking, except
    /// when the current one is no longer exact for this frame (a sun that stopped being white,
    /// lines that no longer fit one tile, indirect turned back on), which switches at once.
    /// Returns the plan and whether its variant changed.
    pub fn update(&mut self, features: &SceneFeatures) -> (&Plan, bool) {
        self.frames += 1;
        let active = self.active.clone();
        let stretch = move |rule: &str| {
            if active.contains(&rule) {
                1.0 + HYSTERESIS
            } else {
                1.0
            }
        };
        let fresh = plan_with(&self.full, features, &self.limits, self.quality, &stretch);
        let Some(current) = &self.current else {
            self.active = fresh.skipped.iter().map(|s| s.rule).collect();
            self.current = Some(fresh);
            return (self.current.as_ref().expect("just set"), false);
        };
        let unsafe_now = !still_exact(&current.planned, &fresh.planned, features, self.quality);
        let wanted = fresh.planned;
        let switch = if wanted == current.planned {
            self.pending = None;
            false
        } else if unsafe_now {
            true
        } else {
            let n = match self.pending {
                Some((v, n)) if v == wanted => n + 1,
                _ => 1,
            };
            self.pending = Some((wanted, n));
            n >= Self::HOLD
        };
        let next = if switch {
            self.pending = None;
            self.switches += 1;
            self.active = fresh.skipped.iter().map(|s| s.rule).collect();
            fresh
        } else {
            // Keep the variant (and its skips); take this frame's region, its sky_tiles skip
            // and its features.
            let mut kept = current.clone();
            kept.region = fresh.region;
            let sky: Vec<Skip> = fresh
                .skipped
                .iter()
                .filter(|s| s.rule == "sky_tiles")
                .cloned()
                .collect();
            kept.skipped.retain(|s| s.rule != "sky_tiles");
            kept.skipped.splice(0..0, sky);
            kept.features = fresh.features;
            kept
        };
        self.current = Some(next);
        (self.current.as_ref().expect("just set"), switch)
    }

    /// Variant changes so far (the first plan is not one).
    pub fn switches(&self) -> u64 {
        self.switches
    }
}

/// Whether the variant in use is still right for this frame where its exact skips are
/// concerned: a white-light variant needs a white sun; a single-tile one lines that fit one
/// tile (the fresh plan tells); at the exact target a colour-free one needs the indirect term
/// off.
fn still_exact(current: &Variant, fresh: &Variant, f: &SceneFeatures, quality: Quality) -> bool {
    let (white, color, single) = knobs(current);
    let (_, _, fresh_single) = knobs(fresh);
    let white_ok = !white || f.light_white;
    let single_ok = !single || fresh_single;
    let color_ok = color || quality == Quality::Balanced || f.indirect_strength == 0.0;
    white_ok && single_ok && color_ok
}

/// (white, colour, single-tile) of a B or C variant.
fn knobs(v: &Variant) -> (bool, bool, bool) {
    match v {
        Variant::B(b) => (b.white, b.color, b.sat.single_tile),
        Variant::C(c) => (c.white, c.color, false),
        _ => (false, true, false),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sat::{BankPadding, ColumnPass, SatVariant};

    /// Features of a 640x360 frame with geometry everywhere, coloured albedo, many depth
    /// steps and a warm sun: no rule fires on them.
    fn busy() -> SceneFeatures {
        SceneFeatures {
            width: 640,
            height: 360,
            tiles_x: 40,
            tiles_y: 23,
            geometry_tiles: 920,
            sky_share: 0.0,
            geometry_region: Some(Region::full(640, 360)),
            region_share: 1.0,
            depth_steps: 20.0,
            albedo_saturation: 0.5,
            albedo_variance: 0.05,
            albedo_mean: [0.5; 3],
            mean_color: [0.4, 0.3, 0.2],
            depth_range: Some([1.0, 10.0]),
            light_color: [2.6, 2.5, 2.3],
            light_white: false,
            sky_uniform: true,
            indirect_strength: 1.0,
            tile_geometry: vec![256; 920],
        }
    }

    fn fired(full: Variant, f: &SceneFeatures, q: Quality) -> Vec<&'static str> {
        plan(&full, f, &DeviceLimits::lavapipe(), q)
            .skipped
            .iter()
            .map(|s| s.rule)
            .collect()
    }

    fn b() -> Variant {
        Variant::B(BVariant::default())
    }

    fn c() -> Variant {
        Variant::C(CVariant::default())
    }

    #[test]
    fn no_rule_fires_on_a_busy_frame_and_a_is_never_planned() {
        let f = busy();
        for v in [b(), c()] {
            let p = plan(&v, &f, &DeviceLimits::lavapipe(), Quality::Balanced);
            assert!(p.skipped.is_empty(), "{:?}", p.skipped);
            assert_eq!(p.planned, v);
            assert_eq!(p.region, None);
        }
        let a = Variant::A(crate::AVariant::default());
        let mut sky = busy();
        sky.geometry_region = Some(Region {
            x0: 0,
            y0: 0,
            x1: 16,
            y1: 16,
        });
        sky.region_share = 0.001;
        sky.light_white = true;
        assert!(fired(a, &sky, Quality::Balanced).is_empty());
    }

    #[test]
    fn sky_tiles_fires_only_with_sky_around_the_geometry_and_a_one_colour_sky() {
        let mut f = busy();
        let r = Region {
            x0: 160,
            y0: 80,
            x1: 480,
            y1: 304,
        };
        f.geometry_region = Some(r);
        f.region_share = r.area() as f64 / (640.0 * 360.0);
        for v in [b(), c()] {
            let p = plan(&v, &f, &DeviceLimits::lavapipe(), Quality::Exact);
            assert_eq!(p.region, Some(r));
            assert_eq!(p.skipped[0].rule, "sky_tiles");
            // The uniforms carry the region and the mean colour.
            let q = p.params(&SsdoParams {
                width: 640,
                height: 360,
                ..Default::default()
            });
            assert_eq!(q.region, r.to_uniform());
            assert_eq!(q.mean_color[0], 0.4);
        }
        // A window of 95% or more is not worth it, and a sky of many colours cannot be cleared.
        f.region_share = 0.96;
        assert!(!fired(b(), &f, Quality::Exact).contains(&"sky_tiles"));
        f.region_share = 0.3;
        f.sky_uniform = false;
        assert!(!fired(b(), &f, Quality::Exact).contains(&"sky_tiles"));
        // No geometry at all: a one-pixel window.
        let mut empty = busy();
        empty.geometry_region = None;
        let p = plan(&c(), &empty, &DeviceLimits::lavapipe(), Quality::Exact);
        assert_eq!(p.region.map(|r| r.area()), Some(1));
    }

    #[test]
    fn weak_indirect_fires_when_the_bounce_is_off_or_the_albedo_grey_and_uniform() {
        let mut f = busy();
        f.indirect_strength = 0.0;
        for q in [Quality::Exact, Quality::Balanced] {
            let p = plan(&b(), &f, &DeviceLimits::lavapipe(), q);
            let Variant::B(v) = p.planned else { panic!() };
            assert!(!v.color && v.sat.inputs == crate::InputSet::One, "{p:?}");
            assert_eq!(p.skipped[0].rule, "weak_indirect");
            let Variant::C(v) = plan(&c(), &f, &DeviceLimits::lavapipe(), q).planned else {
                panic!()
            };
            assert!(!v.color);
        }
        let mut grey = busy();
        grey.albedo_saturation = 0.05;
        grey.albedo_variance = 0.001;
        // The four horizons of B and C keep their colour for a grey albedo; eq. 2's forms
        // drop it.
        assert!(!fired(c(), &grey, Quality::Balanced).contains(&"weak_indirect"));
        let c = || Variant::C(CVariant::paper_default());
        assert!(fired(c(), &grey, Quality::Balanced).contains(&"weak_indirect"));
        assert!(!fired(b(), &grey, Quality::Balanced).contains(&"weak_indirect"));
        let paper = Variant::B(BVariant::default().paper());
        assert!(fired(paper, &grey, Quality::Balanced).contains(&"weak_indirect"));
        // Not at the exact target, and not with saturated or varied albedo.
        assert!(!fired(c(), &grey, Quality::Exact).contains(&"weak_indirect"));
        grey.albedo_saturation = GREY_SATURATION;
        assert!(!fired(c(), &grey, Quality::Balanced).contains(&"weak_indirect"));
        grey.albedo_saturation = 0.05;
        grey.albedo_variance = UNIFORM_VARIANCE * 1.01;
        assert!(!fired(c(), &grey, Quality::Balanced).contains(&"weak_indirect"));
    }

    #[test]
    fn few_discontinuities_lowers_the_layers_of_b_only_below_its_thresholds() {
        let mut f = busy();
        let paper = Variant::B(BVariant::default().paper());
        let layers =
            |f: &SceneFeatures, q| match plan(&paper, f, &DeviceLimits::lavapipe(), q).planned {
                Variant::B(v) => v.layers,
                _ => unreachable!(),
            };
        assert_eq!(layers(&f, Quality::Balanced), 4);
        f.depth_steps = TWO_LAYER_EDGES * 0.99;
        assert_eq!(layers(&f, Quality::Balanced), 2);
        f.depth_steps = ONE_LAYER_EDGES * 0.99;
        assert_eq!(layers(&f, Quality::Balanced), 1);
        assert_eq!(layers(&f, Quality::Exact), 4);
        assert!(!fired(c(), &f, Quality::Balanced).contains(&"few_discontinuities"));
        // B's four horizons keep their layers.
        assert!(!fired(b(), &f, Quality::Balanced).contains(&"few_discontinuities"));
        // Never more layers than the full variant has.
        let one = Variant::B(BVariant {
            layers: 1,
            ..BVariant::default().paper()
        });
        f.depth_steps = TWO_LAYER_EDGES * 0.5;
        assert!(!fired(one, &f, Quality::Balanced).contains(&"few_discontinuities"));
    }

    #[test]
    fn single_pass_scan_fires_for_tree_scans_whose_lines_fit_one_tile() {
        let tree = |tile| {
            Variant::B(BVariant {
                sat: SatVariant {
                    tile,
                    per_invocation: 2,
                    scan: ScanAlgorithm::Blelloch,
                    padding: BankPadding::None,
                    columns: ColumnPass::Tree,
                    ..BVariant::default().sat
                },
                mip: 1,
                ..BVariant::default()
            })
        };
        let f = busy();
        // Mip 1 of 640x360 is 320x180: lines fit 512, not 256; the serial default has no tiles.
        let p = plan(&tree(512), &f, &DeviceLimits::lavapipe(), Quality::Exact);
        let Variant::B(v) = p.planned else { panic!() };
        assert!(v.sat.single_tile, "{p:?}");
        assert!(v.check(&DeviceLimits::lavapipe()).is_ok());
        assert!(!fired(tree(256), &f, Quality::Exact).contains(&"single_pass_scan"));
        assert!(!fired(b(), &f, Quality::Exact).contains(&"single_pass_scan"));
    }

    #[test]
    fn white_light_fires_only_for_a_white_sun() {
        let mut f = busy();
        assert!(!fired(c(), &f, Quality::Exact).contains(&"white_light"));
        f.light_white = true;
        for v in [b(), c()] {
            let p = plan(&v, &f, &DeviceLimits::lavapipe(), Quality::Exact);
            assert_eq!(p.skipped.last().map(|s| s.rule), Some("white_light"));
            assert!(p.variant.contains("-white"), "{}", p.variant);
            assert_eq!(Variant::parse(&p.variant).unwrap(), p.planned);
        }
    }

    #[test]
    fn the_planner_holds_a_variant_and_switches_at_once_when_it_stops_being_exact() {
        // Eq. 2's form, whose layers the depth steps lower.
        let paper = Variant::B(BVariant::default().paper());
        let mut planner = Planner::new(paper, DeviceLimits::lavapipe(), Quality::Balanced);
        let mut f = busy();
        let (_, s) = planner.update(&f);
        assert!(!s);
        // Depth steps drop: the fewer-layer variant waits HOLD frames.
        f.depth_steps = ONE_LAYER_EDGES * 0.5;
        let mut switched_at = None;
        for frame in 1..=Planner::HOLD + 2 {
            if planner.update(&f).1 {
                switched_at.get_or_insert(frame);
            }
        }
        assert_eq!(switched_at, Some(Planner::HOLD));
        // Just past the threshold, the stretched one keeps the rule on: no flip back.
        f.depth_steps = ONE_LAYER_EDGES * 1.2;
        for _ in 0..10 {
            assert!(!planner.update(&f).1);
        }
        // A white sun's variant is dropped on the first frame the sun is coloured.
        f.light_white = true;
        for _ in 0..Planner::HOLD {
            planner.update(&f);
        }
        assert!(planner.update(&f).0.variant.contains("-white"));
        f.light_white = false;
        let (p, s) = planner.update(&f);
        assert!(s && !p.variant.contains("-white"), "{}", p.variant);
        // The region follows every frame without a switch.
        f.geometry_region = Some(Region {
            x0: 0,
            y0: 0,
            x1: 64,
            y1: 64,
        });
        f.region_share = 0.02;
        let (p, s) = planner.update(&f);
        assert!(!s);
        assert_eq!(p.region, f.geometry_region);
    }
}
