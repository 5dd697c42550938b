//! SSDO-A in f64: the reference its GPU passes are tested against, and the tables the shaders
//! bake in (sample kernel, rotation pattern, blur weights), so GPU and CPU use bit-identical
//! f32 values.
//!
//! The method (eq. 5 and 6 after Ritschel et al. 2009, a uniform sky as the environment):
//! - sample pass: N hemisphere samples around each pixel's view-space position; a sample is
//!   occluded when the depth buffer lies in front of it by more than the bias and by less than
//!   the radius. Visibility is the cosine-weighted fraction of unoccluded samples; each
//!   occluded sample's texel sends its direct colour back as a disc of area `pi r^2 / N`;
//! - marched variants (`march > 0`) test each sample's direction in `march` steps out to the
//!   radius instead: the first step behind the depth buffer blocks the direction, which then
//!   brings that texel's colour in place of the sky's (`sum(L w) / sum(w)`), the truth's own
//!   definition of visibility and bounce rather than eq. 5's volume of points;
//! - an optional separable depth- and normal-aware blur of (visibility, irradiance);
//! - compose: `direct = c - albedo * sky * (1 - visibility)`, `indirect = albedo * irradiance`.
//!
//! Bad G-buffer values follow `crate::gbuffer`'s rules (docs/bad-values.md): bad depth is sky,
//! every normal read (the pixel's, a sender's, a blur tap's) is [`texel_normal`], every colour
//! read is `clean_color`ed, and the outputs are clamped to f16's range (`output::storable`).

pub use crate::gbuffer::FALLBACK_NORMAL;
use crate::gbuffer::{GBufferData, clean_color, is_sky};
use crate::output::MethodOutput;
use crate::settings::SsdoParams;
use crate::shading::{OutputWriter, Raw, blur_pass, dot, projection, texel_normal};
use crate::ssdo_a::{AVariant, Rotation};

/// Shortest sample offset, as a fraction of the radius: closer samples sit within a texel of
/// the pixel and would only test the surface against its own depth.
pub const MIN_SAMPLE_LENGTH: f64 = 0.1;

/// Floor of `|d|^2` in eq. 6, as a fraction of `radius^2`: with `A_s = pi r^2 / N`, a sender
/// nearer than `r / sqrt(2)` would subtend more than its share `2 pi / N` of the hemisphere
/// and the bounce would create energy; at the floor eq. 6 equals the solid-angle estimate.
pub const DIST2_FLOOR_FRACTION: f64 = 0.5;

/// The 4x4 Bayer (ordered dither) matrix, `[y][x]`: neighbouring pixels get angles far apart.
pub const BAYER4: [[u32; 4]; 4] = [[0, 8, 2, 10], [12, 4, 14, 6], [3, 11, 1, 9], [15, 7, 13, 5]];

/// Radical inverse of `i` in `base` (van der Corput), in [0, 1).
pub fn radical_inverse(base: u32, mut i: u32) -> f64 {
    let (mut inv, mut f) = (0.0, 1.0 / base as f64);
    while i > 0 {
        inv += (i % base) as f64 * f;
        i /= base;
        f /= base as f64;
    }
    inv
}

/// The tangent-space sample kernel: `xyz` = offset in units of the radius (z along the
/// normal), `w` = the sample direction's cosine to the normal (its weight in eq. 5).
///
/// Directions are Hammersley points mapped uniformly onto the hemisphere (`cos = (i + 0.5)
/// / N`, azimuth from the base-2 radical inverse), so `sum(V cos) / sum(cos)` estimates eq. 5's
/// cosine-weighted integral. Lengths come from the base-3 radical inverse `u` (uncorrelated
/// with both direction coordinates) as `mix(MIN_SAMPLE_LENGTH, 1, u^2)`: samples crowd near
/// P, where occluders matter most for contact shadows and 1/d^2 makes bounces strongest.
pub fn kernel(samples: u32) -> Vec<[f32; 4]> {
    let n = samples.max(1);
    (0..n)
        .map(|i| {
            let cos = (i as f64 + 0.5) / n as f64;
            let sin = (1.0 - cos * cos).sqrt();
            let phi = std::f64::consts::TAU * radical_inverse(2, i);
            let u = radical_inverse(3, i);
            let len = MIN_SAMPLE_LENGTH + (1.0 - MIN_SAMPLE_LENGTH) * u * u;
            [
                (len * sin * phi.cos()) as f32,
                (len * sin * phi.sin()) as f32,
                (len * cos) as f32,
                cos as f32,
            ]
        })
        .collect()
}

/// The marched variants' directions (`march > 0`): the [`kernel`]'s Hammersley directions at
/// unit length (`xyz`), with the same cosine weight (`w`).
pub fn ray_kernel(samples: u32) -> Vec<[f32; 4]> {
    kernel(samples)
        .into_iter()
        .map(|k| {
            let len = (k[0] as f64).hypot(k[1] as f64).hypot(k[2] as f64);
            [
                (k[0] as f64 / len) as f32,
                (k[1] as f64 / len) as f32,
                (k[2] as f64 / len) as f32,
                k[3],
            ]
        })
        .collect()
}

/// Length of one step of a direction marched in `march` steps, in units of the radius: the
/// steps share the span from [`MIN_SAMPLE_LENGTH`] to 1 evenly.
pub fn ray_step(march: u32) -> f32 {
    ((1.0 - MIN_SAMPLE_LENGTH) / march.max(1) as f64) as f32
}

/// Sine of the angle between a view ray and a texel's tangent plane below which a marched
/// step does not count the texel as an occluder: nearer parallel, the plane's depth on the ray
/// runs off far from the texel, and its centre's depth is no better (the floor at the horizon).
pub const GRAZING: f64 = 0.002;

/// Where each direction's first step lies, in units of the radius: `MIN_SAMPLE_LENGTH` plus
/// a fraction of one step from the base-3 radical inverse (the point kernel's length
/// sequence), so the directions' steps interleave instead of testing the same distances.
pub fn ray_starts(samples: u32, march: u32) -> Vec<f32> {
    (0..samples.max(1))
        .map(|i| (MIN_SAMPLE_LENGTH + radical_inverse(3, i) * ray_step(march) as f64) as f32)
        .collect()
}

/// `1 / sum(w)` over a kernel: turns the occluded weight into `1 - Vc`.
pub fn inverse_weight_sum(kernel: &[[f32; 4]]) -> f64 {
    1.0 / kernel.iter().map(|k| k[3] as f64).sum::<f64>()
}

/// The 16 (cos, sin) pairs of the interleaved rotation, indexed `(y % 4) * 4 + x % 4`:
/// angle `2 pi (bayer + 0.5) / 16`.
pub fn interleaved_rotations() -> [[f32; 2]; 16] {
    std::array::from_fn(|i| {
        let b = BAYER4[i / 4][i % 4];
        let a = std::f64::consts::TAU * (b as f64 + 0.5) / 16.0;
        [a.cos() as f32, a.sin() as f32]
    })
}

/// PCG hash (Jarzynski and Olano 2020, "Hash Functions for GPU Rendering": the best quality
/// per cost of the integer hashes they test), in u32 arithmetic as in WGSL.
pub fn pcg(v: u32) -> u32 {
    let state = v.wrapping_mul(747796405).wrapping_add(2891336453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
    (word >> 22) ^ word
}

/// The per-pixel hash of the `Hash` rotation: `pcg(x + pcg(y))`.
pub fn pixel_hash(x: u32, y: u32) -> u32 {
    pcg(x.wrapping_add(pcg(y)))
}

/// Top 24 bits of the hash as a fraction of a turn (exact in f32), in [0, 2 pi).
pub fn hash_angle(x: u32, y: u32) -> f64 {
    std::f64::consts::TAU * (pixel_hash(x, y) >> 8) as f64 / (1u32 << 24) as f64
}

/// (cos, sin) of pixel `(x, y)`'s kernel rotation about the normal.
pub fn rotation(r: Rotation, x: u32, y: u32) -> [f64; 2] {
    match r {
        Rotation::None => [1.0, 0.0],
        Rotation::Interleaved4 => {
            interleaved_rotations()[((y % 4) * 4 + x % 4) as usize].map(f64::from)
        }
        Rotation::Hash => {
            let a = hash_angle(x, y);
            [a.cos(), a.sin()]
        }
    }
}

/// Duff et al. 2017's branchless orthonormal basis `(t, b)` around unit `n` (the sign is
/// taken as `n.z >= 0`, as the shader's `select` does).
pub fn basis(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let sign = if n[2] >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (sign + n[2]);
    let b = n[0] * n[1] * a;
    (
        [1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]],
        [b, sign + n[1] * n[1] * a, -n[1]],
    )
}

/// What the blocking texel `(tx, ty)` of a marched direction radiates towards the pixel at
/// view position `p`: its direct colour `c` where its plane faces the pixel
/// (`n_s . (p - p_s) >= 0`, `p_s` the texel centre's view position) or `far_side` is 0; where
/// it faces away, the pixel sees its far side, which the G-buffer does not hold, and it
/// radiates `mix(c, f, far_side)` with `f = a (L_sky + E max(-n_s . L, 0) / pi)`, a thin
/// surface's far side under the light model (`a` the texel's albedo). The truth's blockers
/// are two-sided: a ray meets the side facing it.
fn sender_color(
    params: &SsdoParams,
    data: &GBufferData,
    p: [f64; 3],
    tx: u32,
    ty: u32,
) -> [f64; 3] {
    let l0 = &data.levels[0];
    let (w, h) = (l0.width, l0.height);
    let i = l0.index(tx, ty);
    let texel = l0.nd[i];
    let c = clean_color(l0.color[i]).map(|x| x as f64);
    let ns = texel_normal(texel);
    let ps = projection(params).pixel_position(tx, ty, texel[3] as f64, w, h);
    let k = params.far_side as f64;
    if k == 0.0 || dot(ns, [p[0] - ps[0], p[1] - ps[1], p[2] - ps[2]]) >= 0.0 {
        return [c[0], c[1], c[2]];
    }
    let a = clean_color(data.albedo[i]).map(|x| x as f64);
    let e = crate::statvo::irradiance(params, ns.map(|x| -x));
    [0, 1, 2].map(|j| c[j] * (1.0 - k) + a[j] * e[j] * k)
}

/// The sample pass over level 0 (eq. 5 and 6, before composing).
pub fn sample_pass(params: &SsdoParams, data: &GBufferData, v: &AVariant) -> Vec<Raw> {
    let l0 = &data.levels[0];
    let (w, h) = (l0.width, l0.height);
    let proj = projection(params);
    let marched = v.march > 0;
    let k = if marched {
        ray_kernel(v.samples)
    } else {
        kernel(v.samples)
    };
    let starts = ray_starts(v.samples, v.march);
    let step = ray_step(v.march) as f64;
    let inv_wsum = inverse_weight_sum(&k);
    let r = params.radius as f64;
    let near = params.proj[2] as f64;
    let bias = params.depth_bias as f64 * r;
    let thickness = params.thickness as f64 * r;
    let floor = DIST2_FLOOR_FRACTION * r * r;
    // Points: A_s / pi per sender; rays: each direction's share of the cosine weight.
    let scale = params.indirect_strength as f64
        * if marched {
            inv_wsum
        } else {
            r * r / k.len() as f64
        };
    // The texel a point at `q` lands on, and whether the surface there lies in front of it by
    // more than the bias and less than the thickness (None: off the image or the near plane).
    let occluder = |q: [f64; 3]| -> Option<(u32, u32, bool)> {
        let qz = -q[2];
        if qz <= near {
            return None;
        }
        let sp = proj.project(q, w, h)?;
        if !(sp[0] >= 0.0 && sp[1] >= 0.0 && sp[0] < w as f64 && sp[1] < h as f64) {
            return None;
        }
        let (tx, ty) = (sp[0] as u32, sp[1] as u32);
        let texel = l0.nd[l0.index(tx, ty)];
        let zs = texel[3] as f64;
        // Marched: in front of q both where q's view ray meets the texel's tangent plane and
        // at the texel's centre (the centre alone is off on a plane at a grazing angle, the
        // plane alone on a curved surface near its silhouette); a texel whose plane the ray
        // meets within GRAZING is no occluder. Points: the centre's depth.
        let z = if marched {
            let s = proj.pixel_position(tx, ty, zs, w, h);
            let ns = texel_normal(texel);
            let along = dot(q, ns);
            if along >= -(GRAZING as f32 as f64) * dot(q, q).sqrt() {
                return Some((tx, ty, false));
            }
            qz * dot(s, ns) / along
        } else {
            zs
        };
        Some((
            tx,
            ty,
            !is_sky(texel[3]) && z < qz - bias && zs < qz - bias && qz - z < thickness,
        ))
    };
    let mut out = Vec::with_capacity(l0.nd.len());
    for y in 0..h {
        for x in 0..w {
            let centre = l0.nd[l0.index(x, y)];
            if is_sky(centre[3]) {
                out.push([1.0, 0.0, 0.0, 0.0]);
                continue;
            }
            let p = proj.pixel_position(x, y, centre[3] as f64, w, h);
            let n = texel_normal(centre);
            let (t0, b0) = basis(n);
            let [c, s] = rotation(v.rotation, x, y);
            let t = [0, 1, 2].map(|i| c * t0[i] + s * b0[i]);
            let b = [0, 1, 2].map(|i| c * b0[i] - s * t0[i]);
            let mut occ = 0.0;
            let mut bounce = [0.0f64; 3];
            for (kk, &start) in k.iter().zip(&starts) {
                let dir = [0, 1, 2]
                    .map(|i| r * (t[i] * kk[0] as f64 + b[i] * kk[1] as f64 + n[i] * kk[2] as f64));
                if marched {
                    for j in 0..v.march {
                        let len = start as f64 + j as f64 * step;
                        match occluder([0, 1, 2].map(|i| p[i] + dir[i] * len)) {
                            None => break,
                            Some((_, _, false)) => continue,
                            Some((tx, ty, true)) => {
                                occ += kk[3] as f64;
                                let l = sender_color(params, data, p, tx, ty);
                                for i in 0..3 {
                                    bounce[i] += l[i] * kk[3] as f64;
                                }
                                break;
                            }
                        }
                    }
                    continue;
                }
                let Some((tx, ty, true)) = occluder([0, 1, 2].map(|i| p[i] + dir[i])) else {
                    continue;
                };
                occ += kk[3] as f64;
                let sender = l0.nd[l0.index(tx, ty)];
                let sp = proj.pixel_position(tx, ty, sender[3] as f64, w, h);
                let d = [0, 1, 2].map(|i| sp[i] - p[i]);
                let d2 = dot(d, d);
                let inv_len = if d2 > 0.0 { 1.0 / d2.sqrt() } else { 0.0 };
                let ns = texel_normal(sender);
                let cos_r = positive(dot(n, d) * inv_len);
                let cos_s = positive(-dot(ns, d) * inv_len);
                let f = cos_r * cos_s / d2.max(floor);
                let l = clean_color(l0.color[l0.index(tx, ty)]);
                for i in 0..3 {
                    bounce[i] += l[i] as f64 * f;
                }
            }
            let vis = (1.0 - params.occlusion_strength as f64 * occ * inv_wsum).clamp(0.0, 1.0);
            out.push([vis, scale * bounce[0], scale * bounce[1], scale * bounce[2]]);
        }
    }
    out
}

/// Steps 5-7: the final colour, visibility and indirect bounce from (blurred) raw values.
pub fn compose(params: &SsdoParams, data: &GBufferData, raw: &[Raw]) -> MethodOutput {
    let l0 = &data.levels[0];
    let sky = [0, 1, 2].map(|k| params.sky_color[k] as f64);
    let mut out = OutputWriter::new(l0.width, l0.height);
    for (i, r) in raw.iter().enumerate() {
        let c = clean_color(l0.color[i]);
        if is_sky(l0.nd[i][3]) {
            out.sky(c);
            continue;
        }
        let a = data.albedo[i];
        let vis = r[0].clamp(0.0, 1.0);
        let ind = [0, 1, 2].map(|k| a[k] as f64 * r[k + 1]);
        let col = [0, 1, 2].map(|k| c[k] as f64 - a[k] as f64 * sky[k] * (1.0 - vis) + ind[k]);
        out.shaded(col, vis, ind);
    }
    out.finish()
}

/// SSDO-A of one variant over a G-buffer (level 0 and the albedo; mips are not read) with
/// the frame's uniforms: the same shape as every method's reference. Refuses variants that
/// break the space's rules.
pub fn reference(
    data: &GBufferData,
    params: &SsdoParams,
    v: &AVariant,
) -> Result<MethodOutput, crate::Refusal> {
    v.check_structure()?;
    let l0 = &data.levels[0];
    let mut raw = sample_pass(params, data, v);
    if v.blur > 0 {
        raw = blur_pass(params, l0, &raw, v.blur, true);
        raw = blur_pass(params, l0, &raw, v.blur, false);
    }
    Ok(compose(params, data, &raw))
}

fn positive(v: f64) -> f64 {
    if v > 0.0 { v } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gbuffer::{GBufferLevel, synthetic, synthetic_frame};
    use crate::settings::SsdoSettings;

    fn params(w: u32, h: u32) -> SsdoParams {
        SsdoParams::new(&synthetic_frame(w, h), &SsdoSettings::default())
    }

    #[test]
    fn hostile_input_gives_finite_output_and_bad_depth_is_sky() {
        for (w, h, seed) in [(64, 48, 1), (45, 31, 2)] {
            let data = crate::gbuffer::hostile(w, h, seed);
            let p = params(w, h);
            for v in [
                AVariant::default(),
                AVariant {
                    samples: 32,
                    rotation: Rotation::Hash,
                    blur: 9,
                    march: 0,
                },
                AVariant {
                    samples: 4,
                    rotation: Rotation::None,
                    blur: 0,
                    march: 0,
                },
            ] {
                let out = reference(&data, &p, &v).unwrap();
                crate::gbuffer::assert_hostile_output(&out, &data, &format!("{w}x{h} {v}"));
            }
        }
    }

    /// A flat G-buffer facing the camera at depth `z`, grey albedo, colour = albedo * (sky + 1).
    fn flat(w: u32, h: u32, z: f32) -> GBufferData {
        let n = (w * h) as usize;
        GBufferData {
            albedo: vec![[0.5, 0.5, 0.5, 1.0]; n],
            levels: vec![GBufferLevel {
                width: w,
                height: h,
                nd: vec![[0.0, 0.0, 1.0, z]; n],
                color: vec![[0.8, 0.8, 0.8, 1.0]; n],
            }],
        }
    }

    #[test]
    fn kernel_lies_in_the_unit_hemisphere_with_cosine_weights() {
        for &n in crate::ssdo_a::SAMPLE_COUNTS {
            let k = kernel(n);
            assert_eq!(k.len(), n as usize);
            for s in &k {
                let len = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt() as f64;
                assert!(
                    s[2] > 0.0 && (MIN_SAMPLE_LENGTH - 1e-6..=1.0 + 1e-6).contains(&len),
                    "{s:?}"
                );
                // w is the cosine of the offset's direction
                assert!((s[2] as f64 / len - s[3] as f64).abs() < 1e-5, "{s:?}");
            }
            // uniform directions: the mean cosine is 1/2
            let mean = k.iter().map(|s| s[3] as f64).sum::<f64>() / n as f64;
            assert!((mean - 0.5).abs() < 1e-6, "{mean}");
            assert_eq!(kernel(n), k, "deterministic");
        }
    }

    #[test]
    fn basis_is_orthonormal_for_any_normal() {
        for n in [
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [0.6, 0.0, 0.8],
            [0.0, -1.0, 0.0],
            [0.48, -0.6, -0.64],
        ] {
            let (t, b) = basis(n);
            for (u, v, want) in [
                (t, t, 1.0),
                (b, b, 1.0),
                (n, n, 1.0),
                (t, b, 0.0),
                (t, n, 0.0),
                (b, n, 0.0),
            ] {
                assert!((dot(u, v) - want).abs() < 1e-12, "{n:?}");
            }
        }
    }

    #[test]
    fn rotations_cover_the_circle() {
        let r = interleaved_rotations();
        let mut angles: Vec<f64> = r
            .iter()
            .map(|c| {
                (c[1] as f64)
                    .atan2(c[0] as f64)
                    .rem_euclid(std::f64::consts::TAU)
            })
            .collect();
        angles.sort_by(f64::total_cmp);
        for (i, a) in angles.iter().enumerate() {
            let want = std::f64::consts::TAU * (i as f64 + 0.5) / 16.0;
            assert!((a - want).abs() < 1e-6, "{i}: {a}");
        }
        // the hash spreads over the circle: every sixteenth of a turn is hit in a 32x32 block
        let mut bins = [0u32; 16];
        for y in 0..32 {
            for x in 0..32 {
                let a = hash_angle(x, y);
                assert!((0.0..std::f64::consts::TAU).contains(&a));
                bins[(a / std::f64::consts::TAU * 16.0) as usize] += 1;
            }
        }
        assert!(bins.iter().all(|&b| b > 32), "{bins:?}");
        assert_eq!(pcg(0), pcg(0));
        assert_ne!(pixel_hash(1, 0), pixel_hash(0, 1));
    }

    #[test]
    fn a_flat_plane_facing_the_camera_is_unoccluded_and_unchanged() {
        let data = flat(24, 16, 4.0);
        let p = params(24, 16);
        for rotation in Rotation::ALL {
            for blur in [0, 5] {
                let v = AVariant {
                    samples: 16,
                    rotation,
                    blur,
                    march: 0,
                };
                let out = reference(&data, &p, &v).unwrap();
                for (c, i) in out.color.iter().zip(&out.indirect) {
                    assert_eq!(c[3], 1.0, "{v}");
                    assert!((c[0] - 0.8).abs() < 1e-6 && i[0] == 0.0, "{v}: {c:?} {i:?}");
                }
            }
        }
    }

    #[test]
    fn a_wall_in_front_occludes_and_bounces_its_colour() {
        // left half a far floor at z = 4, right half a red wall 0.3 nearer, facing left
        let (w, h) = (64, 32);
        let data = crate::gbuffer::floor_beside_wall(w, h);
        let p = params(w, h);
        let v = AVariant {
            samples: 32,
            rotation: Rotation::Interleaved4,
            blur: 0,
            march: 0,
        };
        let out = reference(&data, &p, &v).unwrap();
        let at = |x: u32, y: u32| (y * w + x) as usize;
        let near_wall = out.color[at(w / 2 - 1, h / 2)];
        let far = out.color[at(1, h / 2)];
        assert!(near_wall[3] < 0.95, "{near_wall:?}");
        assert!(far[3] > near_wall[3], "{far:?} {near_wall:?}");
        let ind = out.indirect[at(w / 2 - 1, h / 2)];
        assert!(ind[0] > 0.0 && ind[1] == 0.0 && ind[2] == 0.0, "{ind:?}");
        for c in &out.color {
            assert!(c.iter().all(|v| v.is_finite()) && (0.0..=1.0).contains(&c[3]));
        }
    }

    /// A floor (view-space plane y = -1, normal +y) seen level, so its rows run from under the
    /// camera to the horizon at mid-height; above it sky.
    fn grazing_floor(w: u32, h: u32, p: &SsdoParams) -> GBufferData {
        let proj = projection(p);
        let mut data = flat(w, h, 4.0);
        let l = &mut data.levels[0];
        for y in 0..h {
            for x in 0..w {
                let i = l.index(x, y);
                // the view ray through the pixel, at depth 1
                let d = proj.position(x as f64 + 0.5, y as f64 + 0.5, 1.0, w, h);
                l.nd[i] = if d[1] < -1e-3 {
                    [0.0, 1.0, 0.0, (-1.0 / d[1]) as f32]
                } else {
                    [0.0, 0.0, 0.0, f32::INFINITY]
                };
            }
        }
        data
    }

    #[test]
    fn marched_directions_leave_a_grazing_floor_unoccluded_without_a_bias() {
        // The texel centre's depth on a floor near the horizon lies metres in front of a step
        // that lands off the centre: only the tangent-plane test keeps the floor open.
        let (w, h) = (48, 64);
        let mut p = params(w, h);
        p.depth_bias = 0.0;
        let data = grazing_floor(w, h, &p);
        for rotation in Rotation::ALL {
            let v = AVariant {
                samples: 8,
                rotation,
                blur: 0,
                march: 16,
            };
            let raw = sample_pass(&p, &data, &v);
            for (i, r) in raw.iter().enumerate() {
                assert!(r[0] > 1.0 - 1e-9 && r[1] == 0.0, "{v} pixel {i}: {r:?}");
            }
        }
        // the depth test of point samples does see the floor occlude itself there
        let points = AVariant {
            samples: 8,
            rotation: Rotation::None,
            blur: 0,
            march: 0,
        };
        let raw = sample_pass(&p, &data, &points);
        assert!(
            raw.iter().any(|r| r[0] < 0.9),
            "points: no self-occlusion to fix"
        );
    }

    #[test]
    fn a_marched_direction_brings_its_blockers_colour_in_the_skys_place() {
        // The wall of `a_wall_in_front_occludes_and_bounces_its_colour`: every direction the
        // floor sees blocked hits red (1, 0, 0), so with unit strengths its bounce is exactly
        // the blocked share: irradiance = (1 - V) in red, 0 in green and blue.
        let (w, h) = (64, 32);
        let data = crate::gbuffer::floor_beside_wall(w, h);
        let p = params(w, h);
        for march in [4, 8, 16] {
            let v = AVariant {
                samples: 12,
                rotation: Rotation::Interleaved4,
                blur: 0,
                march,
            };
            let raw = sample_pass(&p, &data, &v);
            let near = raw[(h / 2 * w + w / 2 - 1) as usize];
            assert!(near[0] < 0.95, "{v}: the wall's foot is open: {near:?}");
            // the floor's pixels (the wall's own rays may pass behind the floor, which is grey)
            for (i, r) in raw
                .iter()
                .enumerate()
                .filter(|(i, _)| (*i as u32 % w) < w / 2)
            {
                assert!((r[1] - (1.0 - r[0])).abs() < 1e-12, "{v} pixel {i}: {r:?}");
                assert!(r[2] == 0.0 && r[3] == 0.0, "{v} pixel {i}: {r:?}");
            }
        }
    }

    #[test]
    fn a_blocker_seen_from_behind_brings_its_far_side_by_far_side() {
        // The red wall beside the floor, turned to face the camera and away from the floor
        // (normal (0.6, 0, 0.8)): the floor sees its far side, which the G-buffer does not
        // hold. At far_side 0 the bounce is the wall's own red; at 1 a thin surface's far side,
        // a (sky + E max(-n . L, 0) / pi), grey albedo 0.5; at 0.5 the mean of the two.
        let (w, h) = (64, 32);
        let mut data = crate::gbuffer::floor_beside_wall(w, h);
        let l0 = &mut data.levels[0];
        for y in 0..h {
            for x in w / 2..w {
                let i = l0.index(x, y);
                l0.nd[i] = [0.6, 0.0, 0.8, 3.7];
            }
        }
        let v = AVariant {
            samples: 12,
            rotation: Rotation::Interleaved4,
            blur: 0,
            march: 8,
        };
        let far = |p: &SsdoParams| {
            let n = [0.6, 0.0, 0.8];
            let light = [0, 1, 2].map(|k| p.light_dir[k] as f64);
            let sun = (-dot(n, light)).max(0.0) / std::f64::consts::PI;
            [0, 1, 2].map(|k| 0.5 * (p.sky_color[k] as f64 + p.light_color[k] as f64 * sun))
        };
        let mut blocked = 0;
        for k in [0.0, 0.5, 1.0] {
            let p = SsdoParams::new(
                &synthetic_frame(w, h),
                &SsdoSettings {
                    far_side: k,
                    ..SsdoSettings::default()
                },
            );
            let f = far(&p);
            let want = [0, 1, 2].map(|j| [1.0, 0.0, 0.0][j] * (1.0 - k as f64) + f[j] * k as f64);
            let raw = sample_pass(&p, &data, &v);
            for (i, r) in raw
                .iter()
                .enumerate()
                .filter(|(i, _)| (*i as u32 % w) < w / 2)
            {
                let share = 1.0 - r[0];
                blocked += (share > 0.0) as u32;
                for j in 0..3 {
                    assert!(
                        (r[1 + j] - share * want[j]).abs() < 1e-9,
                        "far_side {k}, pixel {i}: {r:?}, want {want:?} x {share}"
                    );
                }
            }
        }
        assert!(blocked > 30, "only {blocked} floor pixels see the wall");
    }

    #[test]
    fn a_thin_slat_blocks_only_the_directions_that_meet_it() {
        // A 2-texel band 0.3 in front of a floor facing the camera: with a thickness of the
        // whole radius every step behind the band counts as blocked; at a tenth of it, the
        // rays pass behind it and the floor beside the band is more open.
        let (w, h) = (48, 32);
        let mut data = flat(w, h, 4.0);
        let l = &mut data.levels[0];
        for y in 0..h {
            for x in 20..22 {
                let i = l.index(x, y);
                l.nd[i][3] = 3.7;
            }
        }
        let v = AVariant {
            samples: 8,
            rotation: Rotation::None,
            blur: 0,
            march: 16,
        };
        let mut p = params(w, h);
        let thick = sample_pass(&p, &data, &v);
        p.thickness = 0.1;
        let thin = sample_pass(&p, &data, &v);
        let i = (h / 2 * w + 24) as usize;
        assert!(thin[i][0] > thick[i][0], "{:?} vs {:?}", thin[i], thick[i]);
    }

    #[test]
    fn sky_and_nan_depth_follow_the_sky_convention() {
        let mut data = synthetic(40, 30, 5);
        let l = &mut data.levels[0];
        for (i, d) in [
            (l.index(20, 20), f32::NAN),
            (l.index(21, 20), f32::INFINITY),
            (l.index(22, 20), -1.0),
        ] {
            l.nd[i] = [f32::NAN, f32::NAN, f32::NAN, d];
        }
        let p = params(40, 30);
        for blur in [0, 9] {
            let v = AVariant {
                blur,
                ..Default::default()
            };
            let out = reference(&data, &p, &v).unwrap();
            let l = &data.levels[0];
            for i in 0..out.color.len() {
                assert!(
                    out.color[i]
                        .iter()
                        .chain(&out.indirect[i])
                        .all(|v| v.is_finite()),
                    "pixel {i}"
                );
                if is_sky(l.nd[i][3]) {
                    let c = l.color[i];
                    assert_eq!(out.color[i], [c[0], c[1], c[2], 1.0]);
                    assert_eq!(out.indirect[i], [0.0; 4]);
                }
            }
        }
    }

    #[test]
    fn the_blur_keeps_edges_and_smooths_noise() {
        let data = synthetic(48, 32, 9);
        let p = params(48, 32);
        let l0 = &data.levels[0];
        let noisy = sample_pass(
            &p,
            &data,
            &AVariant {
                samples: 8,
                rotation: Rotation::Hash,
                blur: 0,
                march: 0,
            },
        );
        let smooth = blur_pass(&p, l0, &blur_pass(&p, l0, &noisy, 9, true), 9, false);
        let var = |r: &[Raw]| {
            let vals: Vec<f64> = r
                .iter()
                .zip(&l0.nd)
                .filter(|(_, t)| !is_sky(t[3]))
                .map(|(v, _)| v[0])
                .collect();
            let m = vals.iter().sum::<f64>() / vals.len() as f64;
            vals.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / vals.len() as f64
        };
        // neighbour differences shrink: the blur removes per-pixel noise
        let rough = |r: &[Raw]| {
            let mut s = 0.0;
            for y in 0..32 {
                for x in 0..47 {
                    let (i, j) = (y * 48 + x, y * 48 + x + 1);
                    if !is_sky(l0.nd[i][3]) && !is_sky(l0.nd[j][3]) {
                        s += (r[i][0] - r[j][0]).abs();
                    }
                }
            }
            s
        };
        assert!(
            rough(&smooth) < 0.7 * rough(&noisy),
            "{} {}",
            rough(&smooth),
            rough(&noisy)
        );
        assert!(var(&smooth) > 0.0);
        for v in &smooth {
            assert!((0.0..=1.0).contains(&v[0]));
        }
    }
}
