//! SSDO-B's knobs: adaptive layer count, input mip level, and the SAT variant that builds
//! every table.

use crate::error::{NameFields, ParseError, Refusal, strip_flag, strip_number};
use crate::image_pass::MAX_MIP;
use crate::limits::DeviceLimits;
use crate::sat::{ColumnPass, Encoding, InputSet, Precision, SatVariant, ScanAlgorithm, Storage};
use crate::settings::SsdoParams;
use crate::ssdo_a::BLUR_SIZES;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Largest box half size in the u32 mode: a (2 * 127 + 1)^2 box is 65,025 texels, within the
/// 65,536 whose 16-bit sums fit a u32.
pub const U32_MAX_BOX_HALF: u32 = 127;

/// Storage buffers the shade pass binds besides the tables: the final colour and the
/// indirect term, packed f16 rows copied into the output textures.
pub const SHADE_OUTPUT_BUFFERS: u32 = 2;

/// Layer counts the space enumerates: 1 (plain StatVO), 2, 4 (the paper) and 8.
pub const LAYER_COUNTS: &[u32] = &[1, 2, 4, 8];

/// Bands per horizon direction (`BVariant::bands`): 1 is the box's half, as before.
pub const BAND_COUNTS: &[u32] = &[1, 2, 3];

/// The default's blur taps: 9, the widest of SSDO-A's sizes, the one B's settings were fitted
/// with; with those settings 5, 7 and 9 taps measured training FLIP 0.03306, 0.03295 and
/// 0.03296 at 320x180 (`docs/accuracy.md`, "A blur before shading").
pub const DEFAULT_BLUR: u32 = 9;

/// Storage buffers a blur pass binds: its source and destination, or its source and the two
/// outputs.
pub const BLUR_BUFFERS: u32 = 3;

/// One SSDO-B variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct BVariant {
    /// Adaptive depth layers (a power of two: each split level doubles them).
    pub layers: u32,
    /// G-buffer mip level the tables are built from (the paper: 1).
    pub mip: u32,
    /// The SAT builder of every table (two inputs: position+depth and colour+count; one,
    /// position+count+depth, without the colour tables).
    pub sat: SatVariant,
    /// Build the colour tables: each texel's neighbourhood colour for the indirect term. Off,
    /// the frame's mean colour (`params.mean_color`) stands in, and half the tables' texels
    /// are never scanned (the planner's `weak_indirect` rule).
    #[serde(default = "crate::variant::yes")]
    pub color: bool,
    /// The sun is white: the paper shading's light tint is 1, not computed (the planner's
    /// `white_light` rule).
    #[serde(default)]
    pub white: bool,
    /// Occlusion from four horizons instead of eq. 2's one box (a departure from the paper):
    /// the box's left, right, upper and lower halves each give the highest elevation of a
    /// layer's centroid above the tangent plane, and the blocked share is the mean of their
    /// `sin^2` (the cosine-weighted share of directions below such a horizon); the bounce
    /// takes the colours of the layers that rise. The shade pass reads five boxes' corners
    /// instead of one.
    #[serde(default)]
    pub horizons: bool,
    /// With `horizons`: each half of the box is cut along its direction into this many bands
    /// beyond the centre row or column (`-bands{n}`; 1 is the half itself), and every band's
    /// layer centroids compete for that direction's horizon. A half's one centroid averages
    /// the floor next to the pixel with the wall beyond it and sits low; a band's lies on what
    /// it holds (`docs/methods.md`; measured in `docs/presets.md`). Left out of the JSON at 1,
    /// so the manifest of every
    /// variant before it stays as it was.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub bands: u32,
    /// With `horizons`: each layer's centroids, band by band from the pixel out, are the
    /// vertices of a polyline, and where it leaves the radius's sphere its rise counts as a
    /// centroid's (`-chords`, `crate::chords`: a floor seen from the wall above it lies
    /// between the bands' centroids, inside the radius; arithmetic on what the bands read, no
    /// extra load). Left out of the JSON when off.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub chords: bool,
    /// Taps per direction of a separable geometry-aware blur (SSDO-A's, with B's own
    /// `blur_depth_sigma` and `blur_normal_power`) over each pixel's blocked share and bounce
    /// colour before they are shaded; 0 turns it off. A box of a few texels split across
    /// layers gives a noisy horizon from pixel to pixel, which the blur averages. Named
    /// `-blur{n}` at the end, only when not 0.
    #[serde(default)]
    pub blur: u32,
}

fn one() -> u32 {
    1
}

fn is_one(n: &u32) -> bool {
    *n == 1
}

impl Default for BVariant {
    /// The most accurate form, fitted before the presets (the method's default is its Low
    /// preset, one layer at mip 2: `crate::quality`, `crate::default_variant`). Four horizons (`docs/accuracy.md`, "SSDO-B: four horizons": fitted, below eq. 2's fitted
    /// form in FLIP on 15 of the 18 training views) over the paper's 4 layers from mip 0: a
    /// slat or a lath is one texel wide at mip 1, where the layers mix it with what lies
    /// behind (with mip 1's fitted settings, mip 0 measured training FLIP 0.0390 against mip
    /// 1's 0.0410 at 320x180; `docs/accuracy.md`, "SSDO-B at full resolution"), with the SAT
    /// variant that was fastest on lavapipe
    /// (serial rows and columns, no barriers) in the u32 mode: `ssdo stress` measured it the
    /// most accurate against f64 tables (1920x1080: largest difference 4.9e-4, against 7.9e-3
    /// for f32off and 1.5e-3 for f32; equal at 640x360 and below) and `ssdo bench` no slower
    /// (0.94x f32off at 1280x720 on lavapipe). Its colour tables clamp at the brightest
    /// direct light (sun / pi + sky): for HDR G-buffers beyond that, pick f32. Blurred
    /// ([`DEFAULT_BLUR`] taps) before shading.
    fn default() -> Self {
        BVariant {
            layers: 4,
            mip: 0,
            sat: SatVariant {
                tile: 256,
                per_invocation: 2,
                scan: ScanAlgorithm::Serial,
                inputs: InputSet::Two,
                precision: Precision::FixedU32,
                columns: ColumnPass::Serial,
                storage: Storage::Buffer,
                ..SatVariant::default()
            },
            color: true,
            white: false,
            horizons: true,
            bands: 1,
            chords: false,
            blur: DEFAULT_BLUR,
        }
    }
}

impl BVariant {
    /// This variant without the colour tables: one SAT input (position, count, depth), the
    /// frame's mean colour standing in (the planner's `weak_indirect` form).
    pub fn without_color(self) -> BVariant {
        BVariant {
            color: false,
            sat: SatVariant {
                inputs: InputSet::One,
                ..self.sat
            },
            ..self
        }
    }

    /// Stable name, e.g. `ssdo-b-l4-m1-sat-t256-e2-serial-nopad-x2-u32fix-colserial-buf`,
    /// then `-nocolor` without the colour tables, `-white` for a white sun, `-horizons`
    /// for the four-horizon occlusion, `-bands{n}` for its banded halves, `-chords` for their
    /// polylines and `-blur{n}` for an n-tap blur.
    pub fn name(&self) -> String {
        format!(
            "ssdo-b-l{}-m{}-{}{}{}{}{}{}{}",
            self.layers,
            self.mip,
            self.sat.name(),
            if self.color { "" } else { "-nocolor" },
            if self.white { "-white" } else { "" },
            if self.horizons { "-horizons" } else { "" },
            match self.bands {
                1 => String::new(),
                n => format!("-bands{n}"),
            },
            if self.chords { "-chords" } else { "" },
            match self.blur {
                0 => String::new(),
                n => format!("-blur{n}"),
            }
        )
    }

    /// This variant without the blur.
    pub fn unblurred(self) -> BVariant {
        BVariant { blur: 0, ..self }
    }

    /// This variant with eq. 2's one centred box, as the paper has it.
    pub fn paper(self) -> BVariant {
        BVariant {
            horizons: false,
            bands: 1,
            chords: false,
            ..self
        }
    }

    /// SAT inputs per table: position + depth, and colour + count with the colour tables.
    pub fn table_inputs(&self) -> InputSet {
        if self.color {
            InputSet::Two
        } else {
            InputSet::One
        }
    }

    /// The frame's uniforms as this variant runs them: in the u32 mode the box half size is
    /// capped at [`U32_MAX_BOX_HALF`] texels, so that every box sums exactly.
    pub fn frame_params(&self, params: &SsdoParams) -> SsdoParams {
        let mut p = *params;
        if self.sat.precision == Precision::FixedU32 {
            p.box_max_texels = p.box_max_texels.min(U32_MAX_BOX_HALF as f32);
        }
        p
    }

    /// How the tables' two inputs are encoded for a frame. u32 mode: positions over the view
    /// frustum to the far plane (`|x| <= far / P[0][0]`, `|y| <= far / P[1][1]`, depth in
    /// `[0, far]`), colour over `[0, sun / pi + sky]` per channel (the largest direct colour
    /// an albedo <= 1 can have), the member count over `[0, 1]`; values outside clamp. f32
    /// modes: the SAT's default. A far plane that is not finite and positive (an infinite
    /// projection) counts as `gbuffer::MAX_DEPTH`, the farthest geometry there is: defined, but
    /// one step is then 1.5e5 units, so such a frame wants an f32 variant.
    pub fn table_encoding(&self, params: &SsdoParams) -> [Encoding; 2] {
        if self.sat.precision != Precision::FixedU32 {
            return [Encoding::default_for(self.sat.precision); 2];
        }
        let far = params.proj[3];
        let far = if far > 0.0 && far <= crate::gbuffer::MAX_DEPTH {
            far
        } else {
            crate::gbuffer::MAX_DEPTH
        };
        // A degenerate projection scale gives a range of MAX_DEPTH, not an infinity.
        let span = |p: f32| (far / p).abs().min(crate::gbuffer::MAX_DEPTH);
        let (x, y) = (span(params.proj[0]), span(params.proj[1]));
        let c = |k: usize| params.light_color[k] / std::f32::consts::PI + params.sky_color[k];
        [
            Encoding::for_range([-x, -y, 0.0, 0.0], [x, y, 1.0, far]),
            Encoding::for_range([0.0; 4], [c(0), c(1), c(2), 1.0]),
        ]
    }

    /// Storage buffers of the pass that binds the most: the shade pass's tables and its two
    /// outputs (a split binds at most half the tables and the layer ids, a blur pass
    /// [`BLUR_BUFFERS`]).
    pub fn storage_buffers(&self) -> u32 {
        (self.tables() + SHADE_OUTPUT_BUFFERS).max(if self.blur > 0 { BLUR_BUFFERS } else { 0 })
    }

    /// Split levels: log2 of the layer count.
    pub fn levels(&self) -> u32 {
        self.layers.trailing_zeros()
    }

    /// Tables built per frame: the root, then one per sibling pair at every level (the
    /// second sibling is the parent minus the first): as many as there are layers.
    pub fn tables(&self) -> u32 {
        self.layers
    }

    /// Compute dispatches per frame: prepare, two per table, one split per level, shade, and
    /// two blur passes when on.
    pub fn dispatches(&self) -> u32 {
        1 + 2 * self.tables() + self.levels() + 1 + if self.blur > 0 { 2 } else { 0 }
    }

    /// Checks the knobs against the space's rules.
    pub fn check_structure(&self) -> Result<(), Refusal> {
        if !LAYER_COUNTS.contains(&self.layers) {
            return Err(Refusal::new(
                "layers",
                self.layers,
                format!("one of {LAYER_COUNTS:?}"),
            ));
        }
        if self.mip > MAX_MIP {
            return Err(Refusal::new("mip", self.mip, format!("0..={MAX_MIP}")));
        }
        if !BAND_COUNTS.contains(&self.bands) {
            return Err(Refusal::new(
                "bands",
                self.bands,
                format!("one of {BAND_COUNTS:?}"),
            ));
        }
        if self.bands > 1 && !self.horizons {
            return Err(Refusal::new(
                "bands",
                format!("-bands{}", self.bands),
                "-horizons too (the bands cut the horizons' halves)",
            ));
        }
        if self.chords && !self.horizons {
            return Err(Refusal::new(
                "chords",
                "-chords",
                "-horizons too (the chords join the horizons' centroids)",
            ));
        }
        if !BLUR_SIZES.contains(&self.blur) {
            return Err(Refusal::new(
                "blur",
                self.blur,
                format!("one of {BLUR_SIZES:?} (0 = off)"),
            ));
        }
        if self.sat.inputs != self.table_inputs() {
            return Err(Refusal::new(
                "sat inputs",
                self.sat.inputs.count(),
                if self.color {
                    "2 (position+depth and colour+count are scanned together)"
                } else {
                    "1 (without the colour tables only position+count+depth is scanned)"
                },
            ));
        }
        if self.sat.storage != Storage::Buffer {
            return Err(Refusal::new(
                "sat storage",
                "tex",
                "buf (the shading pass reads tables as storage buffers)",
            ));
        }
        self.sat.check_structure()
    }

    /// Checks against a device (the SAT variant's workgroup limits).
    pub fn check(&self, limits: &DeviceLimits) -> Result<(), Refusal> {
        self.check_structure()?;
        let max = limits.max_storage_buffers_per_shader_stage;
        if self.storage_buffers() > max {
            return Err(Refusal::new(
                "layers",
                self.layers,
                format!(
                    "at most {} (the shade pass binds {} storage buffers: one per table and its \
                     two outputs; max_storage_buffers_per_shader_stage of {} is {max})",
                    max.saturating_sub(SHADE_OUTPUT_BUFFERS),
                    self.storage_buffers(),
                    limits.source
                ),
            ));
        }
        crate::image_pass::check_image_workgroup(limits)?;
        self.sat.check(limits)
    }

    /// Parses a name written by [`BVariant::name`].
    pub fn parse(name: &str) -> Result<Self, ParseError> {
        let (rest, blur) = strip_number(name, name, "blur", "blur", "")?;
        let (rest, chords) = strip_flag(rest, "chords");
        let (rest, bands) = strip_number(name, rest, "bands", "bands", "")?;
        let (rest, horizons) = strip_flag(rest, "horizons");
        let (rest, white) = strip_flag(rest, "white");
        let (rest, nocolor) = strip_flag(rest, "nocolor");
        let n = NameFields::split(
            rest,
            "ssdo-b-",
            3,
            "ssdo-b-l{layers}-m{mip}-{sat variant name}[-nocolor][-white][-horizons[-bands{n}][-chords]][-blur{taps}]",
        )?;
        let sat = SatVariant::parse(n.fields[2]).map_err(|e| n.bad(&e.reason))?;
        Ok(BVariant {
            layers: n.number(0, "l", "layers")?,
            mip: n.number(1, "m", "mip")?,
            sat,
            color: !nocolor,
            white,
            horizons,
            bands: bands.unwrap_or(1),
            chords,
            blur: blur.unwrap_or(0),
        })
    }

    /// Every SSDO-B variant over a few SAT shapes (the SAT space itself is swept by `sat`).
    pub fn space() -> Vec<BVariant> {
        let base = BVariant::default();
        let sats = [
            base.sat,
            SatVariant {
                precision: Precision::F32,
                ..base.sat
            },
            SatVariant {
                precision: Precision::F32Offset,
                ..base.sat
            },
            SatVariant {
                tile: 512,
                scan: ScanAlgorithm::Blelloch,
                padding: crate::sat::BankPadding::Gems { log_banks: 4 },
                columns: ColumnPass::Tree,
                ..base.sat
            },
        ];
        let mut out = Vec::new();
        for &layers in LAYER_COUNTS {
            for mip in 0..=MAX_MIP {
                for sat in sats {
                    for horizons in [false, true] {
                        for blur in [0, base.blur] {
                            out.push(BVariant {
                                layers,
                                mip,
                                sat,
                                horizons,
                                blur,
                                ..base
                            });
                        }
                    }
                    // The banded horizons unblurred, with the default and the f32 tables,
                    // without and with their chords.
                    if sat == base.sat || sat == sats[1] {
                        for chords in [false, true] {
                            out.push(BVariant {
                                layers,
                                mip,
                                sat,
                                bands: 2,
                                chords,
                                blur: 0,
                                ..base
                            });
                        }
                    }
                }
            }
        }
        out
    }
}

impl fmt::Display for BVariant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shade_pass_storage_buffers_are_checked_with_its_outputs() {
        let webgpu = DeviceLimits::webgpu();
        let l8 = BVariant {
            layers: 8,
            ..BVariant::default()
        };
        assert_eq!(l8.storage_buffers(), 10);
        let r = l8.check(&webgpu).unwrap_err().to_string();
        assert!(
            r.contains("layers = 8") && r.contains("max_storage_buffers_per_shader_stage"),
            "{r}"
        );
        // Four layers bind six: within WebGPU's eight.
        assert!(BVariant::default().check(&webgpu).is_ok());
        assert!(l8.check(&DeviceLimits::lavapipe()).is_ok());
    }

    #[test]
    fn u32_encoding_covers_the_frustum_and_survives_an_infinite_far_plane() {
        let v = BVariant::default();
        assert_eq!(v.sat.precision, Precision::FixedU32);
        let frame = crate::gbuffer::synthetic_frame(64, 48);
        let p = SsdoParams::new(&frame, &crate::SsdoSettings::default());
        let [nd, colour] = v.table_encoding(&p);
        let far = p.proj[3];
        // A point on the far plane's corner and the nearest depth encode inside the range.
        let x = far / p.proj[0];
        assert!(nd.quantise(x, 0) <= 65535 && nd.quantise(-x, 0) == 0);
        assert_eq!(nd.quantise(far, 3), 65535);
        assert_eq!((nd.zero_point(0), nd.zero_point(3)), (32767, 0));
        assert_eq!(colour.quantise(1.0, 3), 65535);
        let brightest = p.light_color[0] / std::f32::consts::PI + p.sky_color[0];
        assert_eq!(colour.quantise(brightest, 0), 65535);
        assert!(colour.quantise(brightest * 0.5, 0).abs_diff(32768) <= 1);
        // An infinite far plane (an infinite projection) and a zero scale stay finite.
        for (far, p00) in [
            (f32::INFINITY, p.proj[0]),
            (far, 0.0),
            (f32::NAN, p.proj[0]),
        ] {
            let mut q = p;
            q.proj[3] = far;
            q.proj[0] = p00;
            for e in v.table_encoding(&q) {
                assert!(
                    e.offset.iter().chain(&e.scale).all(|x| x.is_finite()),
                    "{e:?}"
                );
                assert!(e.scale.iter().all(|&s| s > 0.0), "{e:?}");
            }
        }
        // The box cap applies to the u32 mode only.
        let mut wide = p;
        wide.box_max_texels = 500.0;
        assert_eq!(
            v.frame_params(&wide).box_max_texels,
            U32_MAX_BOX_HALF as f32
        );
        let f32off = BVariant {
            sat: SatVariant {
                precision: Precision::F32Offset,
                ..v.sat
            },
            ..v
        };
        assert_eq!(f32off.frame_params(&wide).box_max_texels, 500.0);
        assert_eq!(
            f32off.table_encoding(&p)[0].offset,
            [crate::sat::DEFAULT_OFFSET; 4]
        );
    }

    #[test]
    fn names_round_trip_and_bad_knobs_are_named() {
        for v in BVariant::space() {
            assert_eq!(BVariant::parse(&v.name()).unwrap(), v);
            v.check_structure().unwrap();
        }
        assert_eq!(BVariant::default().dispatches(), 14);
        assert_eq!(BVariant::default().unblurred().dispatches(), 12);
        let banded = BVariant::parse(
            "ssdo-b-l1-m2-sat-t256-e2-serial-nopad-x2-f32-colserial-buf-horizons-bands2",
        )
        .unwrap();
        assert!(banded.horizons && banded.bands == 2 && banded.blur == 0);
        assert_eq!(banded.paper().bands, 1);
        // Bands without horizons, or a count outside BAND_COUNTS, name the knob.
        for (bands, horizons) in [(2, false), (4, true), (0, true)] {
            let r = BVariant {
                bands,
                horizons,
                ..banded
            }
            .check_structure()
            .unwrap_err();
            assert_eq!(r.knob, "bands", "{bands} {horizons}");
        }
        // Chords join the horizons' centroids: named after the bands, refused without horizons.
        let chorded = BVariant::parse(
            "ssdo-b-l1-m2-sat-t256-e2-serial-nopad-x2-f32-colserial-buf-horizons-bands2-chords",
        )
        .unwrap();
        assert!(chorded.chords && chorded.bands == 2 && !banded.chords);
        assert!(!chorded.paper().chords);
        let r = BVariant {
            bands: 1,
            horizons: false,
            ..chorded
        }
        .check_structure()
        .unwrap_err();
        assert_eq!(r.knob, "chords");
        let r = BVariant {
            blur: 4,
            ..Default::default()
        }
        .check_structure()
        .unwrap_err();
        assert_eq!(r.knob, "blur");
        let r = BVariant {
            layers: 3,
            ..Default::default()
        }
        .check_structure()
        .unwrap_err();
        assert_eq!(r.knob, "layers");
        let mut v = BVariant::default();
        v.sat.inputs = InputSet::One;
        assert_eq!(v.check_structure().unwrap_err().knob, "sat inputs");
    }
}
