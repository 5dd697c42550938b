//! The scalar knobs every method reads at run time (uniforms, not template parameters), with
//! the reason for each default, and the uniform block they become.

use crate::uniform_block;
use serde::{Deserialize, Serialize};

/// Scalar parameters of the methods. Each default carries its reason.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SsdoSettings {
    /// World-space radius r of the occlusion every method and the ground truth reach: A's
    /// hemisphere, B's box half extent, the cap on C's depth box. Front ends set it from the
    /// scene ([`SsdoSettings::with_scene_radius`]).
    pub radius: f32,
    /// The method's reach as a multiple of `radius` (fitted per method): a screen-space method
    /// that sees only part of the neighbourhood may match the truth best at another scale.
    pub radius_scale: f32,
    /// A sample is occluded only if it lies this fraction of the radius behind the depth
    /// buffer: keeps a plane from occluding itself through depth quantisation.
    pub depth_bias: f32,
    /// Scale of SSDO-A's sky occlusion (1 - visibility).
    pub occlusion_strength: f32,
    /// Brightness factor `A` of eq. 8: the darkening weight of SSDO-B and SSDO-C.
    pub brightness: f32,
    /// Scale of the indirect bounce (A_s of eq. 6 for A; the factor of eq. 9 for B, C).
    pub indirect_strength: f32,
    /// Exponent `p` of eq. 7 (the directional factor).
    pub directional_power: f32,
    /// Largest box half size, in texels of the table's mip level (B).
    pub box_max_texels: f32,
    /// Relative depth difference at which an aware-blur tap's weight falls to 1/e.
    pub blur_depth_sigma: f32,
    /// Exponent of the normal weight `max(n . n', 0)^k` of SSDO-A's denoising blur.
    pub blur_normal_power: f32,
    /// Exponent of the normal weight of SSDO-C's averaging blur (0 = depth-aware only).
    pub average_normal_power: f32,
    /// Relative depth difference between the mip and full resolution beyond which C's edge
    /// fix drops occlusion (ramped in from 0.75 times it, `reference::c::edge_keep`).
    pub edge_threshold: f32,
    /// B's and C's shading: 0 = the light model (the sky term scaled by StatVO's visibility,
    /// the bounce radiating the neighbourhood's colour, as A does); 1 = the paper's eq. 8-9
    /// (light-weighted darkening, hue-flipped bleeding); between: a blend of the two.
    pub paper_shading: f32,
    /// The frame SSDO-C measures eq. 2 in: 0 = along the view ray (the paper: the box
    /// `[z - r, z + r]` around the pixel's depth); 1 = along the pixel's normal (the height of
    /// the neighbourhood's centroid above the tangent plane), where a tilted plane's mean lies
    /// on the plane and so never occludes itself; between: a blend.
    pub normal_frame: f32,
    /// How far behind the depth buffer, as a fraction of the radius, an A sample still counts
    /// as occluded: screen space cannot see how thick a surface is, and a thin slat seen from
    /// the front must not block the rays that pass behind it. SSDO-B's four horizons: how far
    /// from the depth buffer where it projects (in front or behind) a layer centroid still
    /// blocks (`ssdo_core::reference::b::support`): a centroid floating far in front of what the
    /// camera sees averages surfaces that lie apart.
    pub thickness: f32,
    /// How much of a blocker's far side SSDO-A's marched bounce and the four horizons of
    /// SSDO-B and SSDO-C take where the blocker faces away from the pixel: the pixel then sees
    /// the blocker's other side, which the G-buffer does not hold. 0 = the blocker's own
    /// direct colour; 1 = a thin surface's far side under the light model (its albedo under
    /// the sky and the sun at the opposite normal); between: a blend.
    pub far_side: f32,
    /// SSDO-B's layer split, as a fraction of the radius: a texel joins its layer's first
    /// (nearer) child only when its depth lies this far in front of the layer's mean over its
    /// box (`ssdo_core::reference::b`'s split). Small: a plane seen at an angle (whose texels lie
    /// on both sides of their box means) scatters over both children, and a thin rod's layer
    /// takes in the near half of the wall behind it. Below 0.01, rounding noise alone splits a
    /// plane (and f32 and f64 split it differently).
    pub split_margin: f32,
    /// SSDO-B's blur: its half width as a fraction of the method radius on screen at the
    /// pixel's depth, so that it covers the same share of a box at every resolution. Its taps
    /// lie `clamp(r_px * blur_reach / half, 1, reference::b::MAX_BLUR_STRIDE)` pixels apart
    /// (`half` = taps / 2); 0 keeps them one pixel apart, as SSDO-A's.
    pub blur_reach: f32,
}

impl Default for SsdoSettings {
    fn default() -> Self {
        SsdoSettings {
            // About a tenth of the built-in rooms and the size of their small objects:
            // contact creases, not room-scale darkening.
            radius: 0.6,
            // 1: every method reaches the truth's radius until a fit says otherwise.
            radius_scale: 1.0,
            // 5% of the radius: above f32 depth noise at the far plane of the built-in scenes.
            depth_bias: 0.05,
            // 1 = eq. 5 as written.
            occlusion_strength: 1.0,
            // Eq. 8 darkens by A * D * occ^2; at A = 1 a half-occluded crease on a sunlit
            // floor loses 5% of its light. 3 makes creases read as in the paper's figures
            // (20-50%) and still saturates only in fully enclosed corners.
            brightness: 3.0,
            // 1 = the equations as written.
            indirect_strength: 1.0,
            // The authors' 5.5 hides StatVO on every lit surface; 1 keeps the coupling to
            // the light direction (D = 1 - n.L) while creases on lit floors stay visible.
            directional_power: 1.0,
            // 32 texels of mip 1 = 64 pixels: bounds the box near the camera, where the
            // world radius covers most of the screen.
            box_max_texels: 32.0,
            // 5%: a step between objects is cut, the depth slope of a tilted plane is not.
            blur_depth_sigma: 0.05,
            // 8: taps across a 45 degree crease keep 6% of their weight.
            blur_normal_power: 8.0,
            // 0: C's averages must reach across creases (a normal weight would cut exactly
            // the neighbours whose depth makes the occlusion); the authors' code loads the
            // normal there but does not use it.
            average_normal_power: 0.0,
            // 10%: the jagged mip-1 outline of a near object over a far wall differs by
            // far more; a tilted plane by far less.
            edge_threshold: 0.1,
            // 0: the light model the truth evaluates; eq. 8 darkens lit faces by a weight that
            // depends on the light, which the sky's occlusion does not.
            paper_shading: 0.0,
            // 1: the view ray's box darkens every plane seen at an angle (its depths are not
            // linear in the screen) and misses creases whose far side lies behind the pixel.
            normal_frame: 1.0,
            // 1: anything within the radius behind the depth buffer (eq. 5 as the paper
            // tests it) until a fit says otherwise.
            thickness: 1.0,
            // 0: the G-buffer's own colour, as the paper's eq. 6 sends it, until a fit says
            // otherwise.
            far_side: 0.0,
            // 1% of the radius: above the rounding noise of a plane's box mean, below any
            // depth step, until a fit says otherwise.
            split_margin: 0.01,
            // 0: adjacent taps, as A's blur, until a fit says otherwise.
            blur_reach: 0.0,
        }
    }
}

impl SsdoSettings {
    /// These settings with the world radius `r` (a scene's reach).
    pub fn with_scene_radius(self, r: f32) -> Self {
        SsdoSettings { radius: r, ..self }
    }

    /// The radius the methods use: `radius * radius_scale`.
    pub fn method_radius(&self) -> f32 {
        self.radius * self.radius_scale
    }
}

uniform_block! {
    /// Per-frame uniforms of every method pass, built by [`SsdoParams::new`].
    pub struct SsdoParams {
        /// Full-resolution width.
        pub width: u32,
        /// Full-resolution height.
        pub height: u32,
        /// Unused; keeps the vectors aligned.
        pub _pad0: u32,
        /// Unused; keeps the vectors aligned.
        pub _pad1: u32,
        /// The pixels that hold geometry, `(x0, y0, x1, y1)` with `x1`, `y1` exclusive (a
        /// [`crate::Region`]): passes skip what lies outside, which must be sky of colour
        /// `sky_color` (they clear it to that colour, visibility 1, no bounce). An empty region
        /// (the default's zero size) is the whole frame.
        pub region: [u32; 4],
        /// The frame's mean direct colour over its geometry (rgb; w = 0): the neighbourhood
        /// colour of the variants that drop their colour tables or colour blur.
        pub mean_color: [f32; 4],
        /// Projection: (`P[0][0]`, `P[1][1]`, near, far) of a symmetric perspective.
        pub proj: [f32; 4],
        /// Unit view-space direction towards the sun (w = 0).
        pub light_dir: [f32; 4],
        /// Sun colour (irradiance at normal incidence; w = 0).
        pub light_color: [f32; 4],
        /// Sky colour (uniform radiance; w = 0).
        pub sky_color: [f32; 4],
        /// [`SsdoSettings::method_radius`].
        pub radius: f32,
        /// [`SsdoSettings::depth_bias`].
        pub depth_bias: f32,
        /// [`SsdoSettings::occlusion_strength`].
        pub occlusion_strength: f32,
        /// [`SsdoSettings::indirect_strength`].
        pub indirect_strength: f32,
        /// [`SsdoSettings::directional_power`].
        pub directional_power: f32,
        /// [`SsdoSettings::box_max_texels`].
        pub box_max_texels: f32,
        /// [`SsdoSettings::blur_depth_sigma`].
        pub blur_depth_sigma: f32,
        /// [`SsdoSettings::blur_normal_power`].
        pub blur_normal_power: f32,
        /// [`SsdoSettings::edge_threshold`].
        pub edge_threshold: f32,
        /// [`SsdoSettings::average_normal_power`].
        pub average_normal_power: f32,
        /// [`SsdoSettings::brightness`].
        pub brightness: f32,
        /// [`SsdoSettings::paper_shading`].
        pub paper_shading: f32,
        /// [`SsdoSettings::normal_frame`].
        pub normal_frame: f32,
        /// [`SsdoSettings::thickness`].
        pub thickness: f32,
        /// [`SsdoSettings::far_side`].
        pub far_side: f32,
        /// [`SsdoSettings::split_margin`].
        pub split_margin: f32,
        /// [`SsdoSettings::blur_reach`].
        pub blur_reach: f32,
        /// Unused; pads the block to 16 bytes.
        pub _pad2: u32,
        /// Unused; pads the block to 16 bytes.
        pub _pad3: u32,
        /// Unused; pads the block to 16 bytes.
        pub _pad4: u32,
    }
}

/// What the methods need to know about the camera and lights of a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameInfo {
    /// Full-resolution width.
    pub width: u32,
    /// Full-resolution height.
    pub height: u32,
    /// The projection.
    pub projection: crate::projection::Projection,
    /// Unit view-space direction towards the sun.
    pub light_dir: [f32; 3],
    /// Sun colour.
    pub light_color: [f32; 3],
    /// Sky colour.
    pub sky_color: [f32; 3],
}

impl SsdoParams {
    /// The uniform block of one frame.
    pub fn new(frame: &FrameInfo, s: &SsdoSettings) -> Self {
        let v4 = |v: [f32; 3]| [v[0], v[1], v[2], 0.0];
        let p = frame.projection;
        SsdoParams {
            width: frame.width,
            height: frame.height,
            region: [0, 0, frame.width, frame.height],
            proj: [p.p00, p.p11, p.near, p.far],
            light_dir: v4(frame.light_dir),
            light_color: v4(frame.light_color),
            sky_color: v4(frame.sky_color),
            radius: s.method_radius(),
            depth_bias: s.depth_bias,
            occlusion_strength: s.occlusion_strength,
            indirect_strength: s.indirect_strength,
            directional_power: s.directional_power,
            box_max_texels: s.box_max_texels,
            blur_depth_sigma: s.blur_depth_sigma,
            blur_normal_power: s.blur_normal_power,
            edge_threshold: s.edge_threshold,
            average_normal_power: s.average_normal_power,
            brightness: s.brightness,
            paper_shading: s.paper_shading,
            normal_frame: s.normal_frame,
            thickness: s.thickness,
            far_side: s.far_side,
            split_margin: s.split_margin,
            blur_reach: s.blur_reach,
            ..Default::default()
        }
    }
}
