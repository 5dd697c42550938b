//! StatVO shading shared by SSDO-B and SSDO-C (eq. 2, 7, 8, 9), in f64: the mirror of
//! `templates/ssdo/statvo.wgsl`, line for line.

use crate::settings::SsdoParams;
use crate::shading::dot;

/// Eq. 2 with the depth box `[z - r, z + r]`: `v = (z_B - mu) / (z_B - z_T)`; [`psi`] keeps
/// `v` in [0, 1], clamps negative `v` to 0 and fades to 0 over one more box depth beyond 1; a
/// flat surface has `v = 1/2`, so the occlusion is `saturate(2 psi - 1)`.
pub fn statvo(z: f64, mu: f64, r: f64) -> f64 {
    occlusion_from_share(psi(volume_share(z, mu, r)))
}

/// `v` of eq. 2: the share of the depth box `[z - r, z + r]` below the mean depth `mu`.
pub fn volume_share(z: f64, mu: f64, r: f64) -> f64 {
    (z + r - mu) / (2.0 * r)
}

/// psi of eq. 2: `max(v, 0)` up to 1, then `max(2 - v, 0)` (a linear drop over one box depth,
/// so a foreground object just past the box fades out rather than cutting off).
pub fn psi(v: f64) -> f64 {
    if v <= 1.0 {
        v.max(0.0)
    } else {
        (2.0 - v).max(0.0)
    }
}

/// The light model's irradiance factor on a surface of unit (or zero) normal `n`, per
/// channel: `L_sky + E max(n . L, 0) / pi`; a surface of albedo `a` there has direct colour
/// `a` times it. Mirrored by `templates/ssdo/common.wgsl`'s `irradiance`.
pub fn irradiance(params: &SsdoParams, n: [f64; 3]) -> [f64; 3] {
    let l = [0, 1, 2].map(|k| params.light_dir[k] as f64);
    let sun = dot(n, l).max(0.0) * std::f64::consts::FRAC_1_PI;
    [0, 1, 2].map(|k| params.sky_color[k] as f64 + params.light_color[k] as f64 * sun)
}

/// How far (the sine of the angle) a blocker's normal must turn past edge-on, away from the
/// pixel, before the pixel takes [`far_side`]'s full share of its far side (the horizons of
/// SSDO-B and SSDO-C): the blend grows linearly from edge-on, so the bounce is continuous
/// where a surface turns away.
pub const FAR_SIDE_RAMP: f64 = 0.1;

/// Smallest irradiance factor `L_sky + E max(n . L, 0) / pi` (per channel) that
/// [`relit`] divides a colour by: a black sky on a face turned from the sun.
pub const MIN_IRRADIANCE: f64 = 1e-6;

/// The colour of a face of normal `n_to` on the surface whose face of normal `n_c` has direct
/// colour `c`: `c`'s albedo, `c / (L_sky + E max(n_c . L, 0) / pi)`, under the sky and the sun
/// at `n_to`, `L_sky + E max(n_to . L, 0) / pi` (per channel).
pub fn relit(params: &SsdoParams, c: [f64; 3], n_c: [f64; 3], n_to: [f64; 3]) -> [f64; 3] {
    let (front, back) = (irradiance(params, n_c), irradiance(params, n_to));
    [0, 1, 2].map(|k| c[k] * back[k] / front[k].max(MIN_IRRADIANCE))
}

/// The far side of a thin surface of direct colour `c` and unit (or zero) normal `n` under
/// the light model: [`relit`] at the opposite normal `-n`.
pub fn far_side(params: &SsdoParams, c: [f64; 3], n: [f64; 3]) -> [f64; 3] {
    relit(params, c, n, n.map(|x| -x))
}

/// What a pixel sees of a blocker of direct colour `c` and unit normal `n_t` that faces away
/// from it (`f = n_t . d_hat > 0`, `d_hat` the unit offset from the pixel to the blocker): the
/// faces of a box turned to the pixel, its back (normal `-n_t`, [`far_side`]) and the side
/// face between (normal `u = -(d_hat - f n_t) / |d_hat - f n_t|`, the direction back to the
/// pixel across `n_t`), weighted by the areas they show it, `f` and `sqrt(1 - f^2)`. A plate
/// seen from straight behind shows its back; a rail above the pixel, seen from below its front
/// face's plane, shows its underside.
pub fn hidden_side(params: &SsdoParams, c: [f64; 3], n_t: [f64; 3], d_hat: [f64; 3]) -> [f64; 3] {
    let f = dot(n_t, d_hat);
    let w: [f64; 3] = std::array::from_fn(|k| d_hat[k] - f * n_t[k]);
    let wl = dot(w, w).sqrt();
    let u = w.map(|x| -x / wl.max(MIN_SIDE));
    let (back, side) = (far_side(params, c, n_t), relit(params, c, n_t, u));
    [0, 1, 2].map(|k| (f * back[k] + wl * side[k]) / (f + wl).max(MIN_SIDE))
}

/// Below this length the side direction of [`hidden_side`] is undefined (its weight is ~0).
pub const MIN_SIDE: f64 = 1e-6;

/// The colour a blocker of direct colour `c` and unit (or zero) normal `n_t` shows a pixel it
/// lies at offset `d` (length `len > 0`) from: `c` where it faces the pixel; where it faces
/// away (`n_t . d > 0`) the pixel sees faces the G-buffer does not hold, [`hidden_side`]:
/// `mix(c, hidden_side(c, n_t, d / len), far_side * min(n_t . d / (len FAR_SIDE_RAMP), 1))`
/// (the horizons of SSDO-B and SSDO-C; `params.far_side` the share).
pub fn seen_color(
    params: &SsdoParams,
    c: [f64; 3],
    n_t: [f64; 3],
    d: [f64; 3],
    len: f64,
) -> [f64; 3] {
    let k = params.far_side as f64 * (dot(n_t, d) / (len * FAR_SIDE_RAMP)).clamp(0.0, 1.0);
    if k <= 0.0 {
        return c;
    }
    let h = hidden_side(params, c, n_t, d.map(|x| x / len));
    [0, 1, 2].map(|j| c[j] * (1.0 - k) + h[j] * k)
}

/// Occlusion from a volume share: a half-space (flat surface) fills 1/2 of the box.
pub fn occlusion_from_share(v: f64) -> f64 {
    (2.0 * v - 1.0).clamp(0.0, 1.0)
}

/// Eq. 7: `D = saturate((1 - max(n_avg . L, 0))^p)`.
pub fn directional(n_avg: [f64; 3], light: [f64; 3], p: f64) -> f64 {
    (1.0 - dot(n_avg, light).max(0.0)).powf(p).clamp(0.0, 1.0)
}

/// rho of eq. 9: hue turned by 180 degrees, `max + min - x` per channel.
pub fn hue_flip(c: [f64; 3]) -> [f64; 3] {
    let hi = c[0].max(c[1]).max(c[2]);
    let lo = c[0].min(c[1]).min(c[2]);
    c.map(|x| hi + lo - x)
}

/// One shaded pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shaded {
    /// Final colour.
    pub color: [f64; 3],
    /// Visibility in [0, 1].
    pub visibility: f64,
    /// Indirect bounce.
    pub indirect: [f64; 3],
}

/// Eq. 7-9, or the light model, for one pixel (see the WGSL for the formulas): `c` the
/// direct colour, `a` the albedo.
pub fn shade(
    params: &SsdoParams,
    c: [f64; 3],
    a: [f64; 3],
    occ: f64,
    d: f64,
    c_avg: [f64; 3],
) -> Shaded {
    let f = |x: f32| x as f64;
    let v = 1.0 - (f(params.occlusion_strength) * occ).clamp(0.0, 1.0);
    let sky = [0, 1, 2].map(|k| f(params.sky_color[k]));
    let model_direct = [0, 1, 2].map(|k| c[k] - a[k] * sky[k] * (1.0 - v));
    let model_indirect =
        [0, 1, 2].map(|k| f(params.indirect_strength) * a[k] * (1.0 - v) * c_avg[k]);
    let lc = [0, 1, 2].map(|k| f(params.light_color[k]));
    let len = dot(lc, lc).sqrt();
    let tint = if len > 0.0 {
        lc.map(|x| x / len * 1.7320508f32 as f64)
    } else {
        [1.0; 3]
    };
    let w = (f(params.brightness) * d * (1.0 - v)).clamp(0.0, 1.0);
    let paper_direct = [0, 1, 2].map(|k| c[k] + (c[k] * v * tint[k] - c[k]) * w);
    let bleed = hue_flip([0, 1, 2].map(|k| (c[k] - c_avg[k]).clamp(0.0, 1.0)));
    let s = f(params.indirect_strength) * (1.0 - d) * v;
    // L_c / pi: the light's radiance scale in the G-buffer's convention (direct = albedo E / pi).
    let paper_indirect =
        [0, 1, 2].map(|k| s * bleed[k] * c_avg[k] * (lc[k] * std::f32::consts::FRAC_1_PI as f64));
    let t = f(params.paper_shading);
    let mix = |x: f64, y: f64| x + (y - x) * t;
    let indirect = [0, 1, 2].map(|k| mix(model_indirect[k], paper_indirect[k]));
    Shaded {
        color: [0, 1, 2].map(|k| mix(model_direct[k], paper_direct[k]) + indirect[k]),
        visibility: v,
        indirect,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_is_unoccluded_creases_are_and_far_foreground_is_not() {
        assert_eq!(statvo(5.0, 5.0, 0.5), 0.0);
        assert!((statvo(5.0, 4.8, 0.5) - 0.4).abs() < 1e-12);
        assert_eq!(statvo(5.0, 3.0, 0.5), 0.0);
        // just past the box the foreground fades: v = 1.2 -> psi = 0.8 -> occlusion 0.6
        assert!((statvo(5.0, 4.3, 0.5) - 0.6).abs() < 1e-12);
        assert_eq!(statvo(5.0, 5.4, 0.5), 0.0);
    }

    #[test]
    fn hue_flip_turns_red_to_cyan_and_keeps_grey() {
        assert_eq!(hue_flip([1.0, 0.0, 0.0]), [0.0, 1.0, 1.0]);
        assert_eq!(hue_flip([0.3, 0.3, 0.3]), [0.3, 0.3, 0.3]);
    }

    #[test]
    fn paper_shading_leaves_the_colour_alone_without_occlusion_under_white_light() {
        let p = SsdoParams {
            light_color: [2.0, 2.0, 2.0, 0.0],
            brightness: 1.0,
            indirect_strength: 1.0,
            occlusion_strength: 1.0,
            paper_shading: 1.0,
            ..Default::default()
        };
        let a = [0.5; 3];
        let s = shade(&p, [0.5, 0.4, 0.3], a, 0.0, 1.0, [0.5, 0.4, 0.3]);
        assert!((s.color[0] - 0.5).abs() < 1e-12 && s.visibility == 1.0);
        let dark = shade(&p, [0.5, 0.4, 0.3], a, 0.8, 1.0, [0.5, 0.4, 0.3]);
        assert!(dark.color[0] < 0.2 && (dark.visibility - 0.2).abs() < 1e-12);
    }

    #[test]
    fn the_light_model_removes_the_occluded_sky_and_adds_the_bounce() {
        let p = SsdoParams {
            light_color: [2.0, 1.0, 0.5, 0.0],
            sky_color: [0.2, 0.3, 0.4, 0.0],
            brightness: 3.0,
            indirect_strength: 0.5,
            occlusion_strength: 2.0,
            paper_shading: 0.0,
            ..Default::default()
        };
        let (c, a, c_avg) = ([0.6, 0.5, 0.4], [0.5, 0.25, 0.8], [0.3, 0.2, 0.1]);
        // occ 0.2 at strength 2: V = 0.6, whatever D and the light are.
        for d in [0.0, 0.5, 1.0] {
            let s = shade(&p, c, a, 0.2, d, c_avg);
            assert!((s.visibility - 0.6).abs() < 1e-12);
            for k in 0..3 {
                let sky = p.sky_color[k] as f64;
                let ind = 0.5 * a[k] * 0.4 * c_avg[k];
                assert!((s.indirect[k] - ind).abs() < 1e-12);
                assert!((s.color[k] - (c[k] - a[k] * sky * 0.4 + ind)).abs() < 1e-12);
            }
        }
        // Saturated occlusion: visibility 0, never negative.
        assert_eq!(shade(&p, c, a, 0.9, 0.5, c_avg).visibility, 0.0);
    }

    #[test]
    fn a_blocker_seen_from_behind_shows_its_back_head_on_and_its_side_edge_on() {
        // The sun above and in front (+y, +z); a rail of albedo 1/2 whose front face (+z,
        // towards the camera) the G-buffer holds.
        let p = SsdoParams {
            light_color: [3.0, 3.0, 3.0, 0.0],
            light_dir: [0.0, 0.8, 0.6, 0.0],
            sky_color: [0.2, 0.3, 0.4, 0.0],
            far_side: 1.0,
            ..Default::default()
        };
        let lit = |n: [f64; 3]| irradiance(&p, n).map(|e| 0.5 * e);
        let n_t = [0.0, 0.0, 1.0];
        let (c, top, bottom) = (lit(n_t), lit([0.0, 1.0, 0.0]), lit([0.0, -1.0, 0.0]));
        let near = |a: [f64; 3], b: [f64; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-6);
        // Straight behind: the back face, lit by the sky alone, as far_side says.
        let back = hidden_side(&p, c, n_t, [0.0, 0.0, 1.0]);
        assert!(
            near(back, far_side(&p, c, n_t)) && near(back, bottom) && !near(back, c),
            "{back:?}"
        );
        // A pixel just behind the front's plane, below the rail: the underside (sky only);
        // above it, the sunlit top.
        let s = 0.05f64;
        let below = [0.0, (1.0 - s * s).sqrt(), s];
        let under = hidden_side(&p, c, n_t, below);
        // (back and underside are both lit by the sky alone)
        assert!(near(under, bottom), "{under:?} {bottom:?}");
        let over = hidden_side(&p, c, n_t, [0.0, -(1.0 - s * s).sqrt(), s]);
        assert!(
            (0..3).all(|k| over[k] > under[k] + 0.1),
            "{over:?} {under:?}"
        );
        // The two faces blend by the areas they show: half way round, half and half.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let mid = hidden_side(&p, c, n_t, [0.0, -h, h]);
        assert!(
            near(mid, [0, 1, 2].map(|k| 0.5 * (bottom[k] + top[k]))),
            "{mid:?}"
        );
        // seen_color: its own colour where the blocker faces the pixel, and the hidden side
        // blended in over FAR_SIDE_RAMP as it turns away, by the far_side share.
        let d = [0.0, -1.0, 0.0];
        assert_eq!(seen_color(&p, c, n_t, d, 1.0), c);
        let turned = [0.0, -(1.0 - 0.05f64.powi(2)).sqrt(), 0.05];
        let half = seen_color(&p, c, n_t, turned, 1.0);
        let full = hidden_side(&p, c, n_t, turned);
        assert!(
            near(half, [0, 1, 2].map(|k| 0.5 * (c[k] + full[k]))),
            "{half:?}"
        );
        let p0 = SsdoParams { far_side: 0.0, ..p };
        assert_eq!(seen_color(&p0, c, n_t, [0.0, 0.0, 1.0], 1.0), c);
    }
}
