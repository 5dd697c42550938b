//! SSDO-C's knobs: blur kernel size, input mip level, the edge fix, the four horizons and their forms.

use crate::error::{NameFields, ParseError, Refusal, strip_flag, strip_number};
use crate::image_pass::MAX_MIP;
use crate::limits::DeviceLimits;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Kernel sizes the space enumerates (taps per direction of the separable Gaussian).
pub const KERNELS: &[u32] = &[3, 5, 7, 9];

/// Points a side the four horizons may take (`CVariant::steps`).
pub const STEPS: &[u32] = &[2, 3];

/// The horizons' points a side unless a name says `-steps{n}`.
const DEFAULT_STEPS: u32 = crate::reference::c::HORIZON_STEPS;

fn default_steps() -> u32 {
    DEFAULT_STEPS
}

fn is_default_steps(steps: &u32) -> bool {
    *steps == DEFAULT_STEPS
}

/// One SSDO-C variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct CVariant {
    /// Taps per direction of the separable depth- and normal-aware Gaussian.
    pub kernel: u32,
    /// G-buffer mip level the blur reads (0 = full resolution).
    pub mip: u32,
    /// Where the mip's depth and the full-resolution depth disagree: cut eq. 2's occlusion;
    /// with the horizons, take a texel's horizon point from its centre pixel instead.
    pub edge_fix: bool,
    /// Blur the colour: each texel's neighbourhood colour for the indirect term. Off, the
    /// frame's mean colour (`params.mean_color`) stands in and the blur carries a third less
    /// (the planner's `weak_indirect` rule).
    #[serde(default = "crate::variant::yes")]
    pub color: bool,
    /// The sun is white: the paper shading's light tint is 1, not computed (the planner's
    /// `white_light` rule).
    #[serde(default)]
    pub white: bool,
    /// Occlusion from four horizons instead of eq. 2's one centroid (a departure from the
    /// paper, as B's `horizons`): the shade pass reads the blurred positions at
    /// [`crate::reference::c::HORIZON_STEPS`] points along each of the four screen axes out to
    /// the radius; per axis the highest elevation of a blurred centroid above the tangent
    /// plane is that direction's horizon, and the blocked share is the mean of their `sin^2`;
    /// the bounce takes the blurred colours where they rise.
    #[serde(default)]
    pub horizons: bool,
    /// With `horizons`: the four horizons once per texel of the blurred mip (at its centre
    /// pixel, in a pass of their own) instead of once per pixel, and the shading interpolates
    /// them with the depth lookup's weights: 4^mip times fewer horizon searches, the cost that
    /// made the per-pixel form dearer than SSDO-A (`docs/presets.md`).
    #[serde(default)]
    pub coarse: bool,
    /// With `horizons`: each horizon point reads the one mip texel it falls in instead of a
    /// bilinear blend of four (`-point`): a quarter of the horizon search's loads. On the
    /// held-out views it was no less accurate (`docs/presets.md`), since a blend of four
    /// blurred centroids lowers the highest elevation an axis finds. Left out of the JSON when
    /// off, so the manifest of every variant before it stays as it was.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub point: bool,
    /// With `horizons`: each axis's points, from the pixel on, are joined into a polyline,
    /// and where it leaves the radius's sphere between two of them its rise counts as a
    /// point's (`-chords`, `crate::chords`). Without them the few points a side miss a surface
    /// seen at a grazing angle inside the radius, which draws one band per point along a
    /// crease; the chords are arithmetic on what the points read, no extra loads. Left out
    /// of the JSON when off.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub chords: bool,
    /// With `horizons`: the points along each screen axis, at `k / steps` of the radius's
    /// size in pixels (`-steps{n}`; [`crate::reference::c::HORIZON_STEPS`], 3, unnamed). Two
    /// read a third fewer texels; the chords, which find a surface between two points, are
    /// what make that few enough. Left out of the JSON at 3.
    #[serde(default = "default_steps", skip_serializing_if = "is_default_steps")]
    pub steps: u32,
    /// With `coarse`: every other mip texel, in a checkerboard, turns its four horizons by 45
    /// degrees onto the screen's diagonals, and the shading reads the horizons through a tent
    /// over the 3x3 texels around its own, in which both kinds of texel weigh exactly half
    /// (`-diag`, `crate::reference::c::tent_weights`): eight directions for the loads of four,
    /// and no checkerboard in the image. Left out of the JSON when off.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub diagonals: bool,
}

impl Default for CVariant {
    /// The per-pixel four horizons, the form C's fitted settings were fitted on (the method's
    /// default is its Medium preset, the same horizons once per mip-1 texel with two one-texel
    /// points a side joined by chords and the turned checkerboard,
    /// `-coarse-point-chords-steps2-diag`:
    /// `crate::quality`, `crate::default_variant`). Four horizons (`docs/accuracy.md`, "SSDO-C: four horizons": fitted, held-out FLIP
    /// below eq. 2's fitted form) over mip 1 with a 5x5 kernel and the edge fix. Mip 1 was
    /// chosen on the training views (unfitted, radius, darkening and bounce at 1: FLIP 0.774 of
    /// none's at mip 1, 0.798 at mip 2); the kernel barely matters there (k3 0.799, k7 0.801 at
    /// mip 2). [`CVariant::paper`] gives the paper's eq. 2 form (its "second mip level": mip 2).
    fn default() -> Self {
        CVariant {
            kernel: 5,
            mip: 1,
            edge_fix: true,
            color: true,
            white: false,
            horizons: true,
            coarse: false,
            point: false,
            chords: false,
            steps: DEFAULT_STEPS,
            diagonals: false,
        }
    }
}

impl CVariant {
    /// Stable name, e.g. `ssdo-c-k5-m1-edge`, then `-nocolor` without the colour blur,
    /// `-white` for a white sun, `-horizons` for the four-horizon occlusion, `-coarse` for
    /// its once-per-texel form, `-point` for its nearest-texel points, `-chords` for its
    /// polylines, `-steps{n}` for its points a side other than 3 and `-diag` for its turned
    /// checkerboard.
    pub fn name(&self) -> String {
        let steps = if self.steps == DEFAULT_STEPS {
            String::new()
        } else {
            format!("-steps{}", self.steps)
        };
        format!(
            "ssdo-c-k{}-m{}-{}{}{}{}{}{}{}{}{}",
            self.kernel,
            self.mip,
            if self.edge_fix { "edge" } else { "noedge" },
            if self.color { "" } else { "-nocolor" },
            if self.white { "-white" } else { "" },
            if self.horizons { "-horizons" } else { "" },
            if self.coarse { "-coarse" } else { "" },
            if self.point { "-point" } else { "" },
            if self.chords { "-chords" } else { "" },
            steps,
            if self.diagonals { "-diag" } else { "" },
        )
    }

    /// This variant with eq. 2's one centroid, as the paper has it.
    pub fn paper(self) -> CVariant {
        CVariant {
            horizons: false,
            coarse: false,
            point: false,
            chords: false,
            steps: DEFAULT_STEPS,
            diagonals: false,
            ..self
        }
    }

    /// The paper's configuration: eq. 2 over its "second mip level" (mip 2; the authors' code
    /// takes the edge fix from mip 2 as well) with a 5x5 kernel and the edge fix.
    pub fn paper_default() -> CVariant {
        CVariant {
            kernel: 5,
            mip: 2,
            ..CVariant::default().paper()
        }
    }

    /// Compute dispatches per frame: horizontal blur, vertical blur, (with `coarse`) the
    /// horizons, shading.
    pub fn dispatches(&self) -> u32 {
        3 + self.coarse as u32
    }

    /// Checks the knobs against the space's rules.
    pub fn check_structure(&self) -> Result<(), Refusal> {
        if !KERNELS.contains(&self.kernel) {
            return Err(Refusal::new(
                "kernel",
                self.kernel,
                format!("one of {KERNELS:?}"),
            ));
        }
        if self.mip > MAX_MIP {
            return Err(Refusal::new("mip", self.mip, format!("0..={MAX_MIP}")));
        }
        if self.coarse && !self.horizons {
            return Err(Refusal::new(
                "coarse",
                "-coarse",
                "-horizons before it: it is a form of the four horizons",
            ));
        }
        if self.point && !self.horizons {
            return Err(Refusal::new(
                "point",
                "-point",
                "-horizons before it: it is a form of the four horizons",
            ));
        }
        if self.chords && !self.horizons {
            return Err(Refusal::new(
                "chords",
                "-chords",
                "-horizons before it: it is a form of the four horizons",
            ));
        }
        if self.diagonals && !self.coarse {
            return Err(Refusal::new(
                "diagonals",
                "-diag",
                "-coarse before it: the shading's tent over the mip texels evens out the turned ones",
            ));
        }
        if !STEPS.contains(&self.steps) {
            return Err(Refusal::new(
                "steps",
                self.steps,
                format!("one of {STEPS:?}"),
            ));
        }
        if self.steps != DEFAULT_STEPS && !self.horizons {
            return Err(Refusal::new(
                "steps",
                format!("-steps{}", self.steps),
                "-horizons before it: it is a form of the four horizons",
            ));
        }
        Ok(())
    }

    /// Checks against a device: the 8x8 image and 64x1 row workgroups (both fit every
    /// WebGPU device).
    pub fn check(&self, limits: &DeviceLimits) -> Result<(), Refusal> {
        self.check_structure()?;
        crate::image_pass::check_image_workgroup(limits)?;
        crate::image_pass::check_workgroup(
            limits,
            "row workgroup",
            crate::image_pass::ROW_WORKGROUP,
        )
    }

    /// Parses a name written by [`CVariant::name`].
    pub fn parse(name: &str) -> Result<Self, ParseError> {
        let (rest, diagonals) = strip_flag(name, "diag");
        let (rest, steps) = strip_number(name, rest, "steps", "steps", "")?;
        let (rest, chords) = strip_flag(rest, "chords");
        let (rest, point) = strip_flag(rest, "point");
        let (rest, coarse) = strip_flag(rest, "coarse");
        let (rest, horizons) = strip_flag(rest, "horizons");
        let (rest, white) = strip_flag(rest, "white");
        let (rest, nocolor) = strip_flag(rest, "nocolor");
        let n = NameFields::split(
            rest,
            "ssdo-c-",
            3,
            "ssdo-c-k{kernel}-m{mip}-{edge|noedge}[-nocolor][-white][-horizons[-coarse][-point][-chords][-steps{n}][-diag]]",
        )?;
        let edge_fix = match n.fields[2] {
            "edge" => true,
            "noedge" => false,
            e => return Err(n.bad(&format!("bad edge field `{e}`"))),
        };
        Ok(CVariant {
            kernel: n.number(0, "k", "kernel")?,
            mip: n.number(1, "m", "mip")?,
            edge_fix,
            color: !nocolor,
            white,
            horizons,
            coarse,
            point,
            chords,
            steps: steps.unwrap_or(DEFAULT_STEPS),
            diagonals,
        })
    }

    /// Every SSDO-C variant.
    pub fn space() -> Vec<CVariant> {
        let mut out = Vec::new();
        for &kernel in KERNELS {
            for mip in 0..=MAX_MIP {
                for edge_fix in [false, true] {
                    // The chords in the coarse forms only, the presets', and two steps and the
                    // turned checkerboard in their one-texel form only (each one more variant
                    // for every test that builds the space).
                    for (horizons, coarse, point, chords, steps, diagonals) in [
                        (false, false, false, false, DEFAULT_STEPS, false),
                        (true, false, false, false, DEFAULT_STEPS, false),
                        (true, true, false, false, DEFAULT_STEPS, false),
                        (true, false, true, false, DEFAULT_STEPS, false),
                        (true, true, true, false, DEFAULT_STEPS, false),
                        (true, true, false, true, DEFAULT_STEPS, false),
                        (true, true, true, true, DEFAULT_STEPS, false),
                        (true, true, true, true, 2, false),
                        (true, true, true, true, 2, true),
                    ] {
                        out.push(CVariant {
                            kernel,
                            mip,
                            edge_fix,
                            horizons,
                            coarse,
                            point,
                            chords,
                            steps,
                            diagonals,
                            ..CVariant::default()
                        });
                    }
                }
            }
        }
        out
    }
}

impl fmt::Display for CVariant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_bad_knobs_are_named() {
        for v in CVariant::space() {
            assert_eq!(CVariant::parse(&v.name()).unwrap(), v);
        }
        let r = CVariant {
            kernel: 4,
            ..Default::default()
        }
        .check_structure()
        .unwrap_err();
        assert_eq!(r.knob, "kernel");
        let r = CVariant {
            mip: 3,
            ..Default::default()
        }
        .check_structure()
        .unwrap_err();
        assert_eq!(r.knob, "mip");
        let r = CVariant::parse("ssdo-c-k5-m2-edge-coarse")
            .unwrap()
            .check_structure()
            .unwrap_err();
        assert_eq!(r.knob, "coarse");
        let v = CVariant::parse("ssdo-c-k5-m2-edge-horizons-coarse").unwrap();
        assert!(v.horizons && v.coarse && !v.point && v.dispatches() == 4);
        let r = CVariant::parse("ssdo-c-k5-m2-edge-point")
            .unwrap()
            .check_structure()
            .unwrap_err();
        assert_eq!(r.knob, "point");
        let v = CVariant::parse("ssdo-c-k5-m2-edge-horizons-coarse-point").unwrap();
        assert!(v.horizons && v.coarse && v.point && v.dispatches() == 4);
        let v = CVariant::parse("ssdo-c-k5-m1-edge-horizons-point").unwrap();
        assert!(v.horizons && !v.coarse && v.point && v.dispatches() == 3);
        let v = CVariant::parse("ssdo-c-k3-m1-edge-horizons-coarse-point-chords").unwrap();
        assert!(v.horizons && v.coarse && v.point && v.chords && v.dispatches() == 4);
        let r = CVariant::parse("ssdo-c-k5-m2-edge-chords")
            .unwrap()
            .check_structure()
            .unwrap_err();
        assert_eq!(r.knob, "chords");
        let v = CVariant::parse("ssdo-c-k3-m1-edge-horizons-coarse-point-chords-steps2").unwrap();
        assert!(v.chords && v.steps == 2 && v.check_structure().is_ok());
        let v =
            CVariant::parse("ssdo-c-k3-m1-edge-horizons-coarse-point-chords-steps2-diag").unwrap();
        assert!(v.diagonals && v.steps == 2 && v.check_structure().is_ok());
        assert!(!v.paper().diagonals);
        let r = CVariant::parse("ssdo-c-k5-m1-edge-horizons-point-diag")
            .unwrap()
            .check_structure()
            .unwrap_err();
        assert_eq!(r.knob, "diagonals");
        for bad in [
            "ssdo-c-k5-m2-edge-steps2",
            "ssdo-c-k5-m2-edge-horizons-steps4",
        ] {
            let r = CVariant::parse(bad).unwrap().check_structure().unwrap_err();
            assert_eq!(r.knob, "steps", "{bad}");
        }
    }
}
