//! What the methods' f64 references share: the projection the uniforms describe, the vector
//! helpers, the geometry-aware blur A and B run (over [`Raw`] values), the horizon constants
//! B and C use, and the writer of every method's output. No method's reference imports
//! another's; each imports this.

use crate::gbuffer::{GBufferLevel, is_sky};
use crate::output::{MethodOutput, storable};
use crate::projection::Projection;
use crate::settings::SsdoParams;

/// The projection the uniforms describe.
pub fn projection(params: &SsdoParams) -> Projection {
    Projection {
        p00: params.proj[0],
        p11: params.proj[1],
        near: params.proj[2],
        far: params.proj[3],
    }
}

/// Gaussian sigma of the blur's spatial weights, as a fraction of its half width: the outer
/// taps keep e^-2 = 13.5% of the centre's weight, so every tap counts and none dominates.
pub const BLUR_SIGMA_FRACTION: f64 = 0.5;

/// Spatial weights of a blur of `taps` taps (odd), offsets `-taps/2 ..= taps/2`: Gaussian with
/// sigma `BLUR_SIGMA_FRACTION * taps/2`, centre weight exactly 1.
pub fn blur_weights(taps: u32) -> Vec<f32> {
    let half = (taps / 2) as i32;
    let sigma = BLUR_SIGMA_FRACTION * half.max(1) as f64;
    (-half..=half)
        .map(|o| (-(o * o) as f64 / (2.0 * sigma * sigma)).exp() as f32)
        .collect()
}

/// The unit normal of a normal + depth texel (`crate::gbuffer::unit_normal` of its xyz), or
/// [`crate::gbuffer::FALLBACK_NORMAL`] where it has none.
pub fn texel_normal(t: [f32; 4]) -> [f64; 3] {
    crate::gbuffer::unit_normal([t[0], t[1], t[2]])
}

/// What the sample pass writes per pixel: visibility and the bounce's irradiance factor,
/// `indirect_strength * A_s / pi * sum(L cos_s cos_r / max(d^2, floor))` for point samples
/// and `indirect_strength * sum(L w) / sum(w)` over the blocked directions of marched ones
/// (the albedo is applied when composing, so the blur does not smear texture detail).
/// Sky: `(1, 0, 0, 0)`.
pub type Raw = [f64; 4];

/// One direction of the geometry-aware blur over `src` (sky taps, off-image taps excluded;
/// weights renormalised; sky pixels keep their value).
pub fn blur_pass(
    params: &SsdoParams,
    l0: &GBufferLevel,
    src: &[Raw],
    taps: u32,
    horizontal: bool,
) -> Vec<Raw> {
    blur_pass_strided(params, l0, src, taps, horizontal, |_| 1.0)
}

/// The pixel offset of blur tap `o` (taps from the centre) when taps lie `stride` (>= 1)
/// pixels apart: `sign(o) floor(|o| stride + 1/2)`, in f32 as the shader computes it; `o`
/// itself at stride 1.
pub fn tap_offset(o: i64, stride: f32) -> i64 {
    let k = ((o.unsigned_abs() as f32) * stride + 0.5).floor() as i64;
    if o < 0 { -k } else { k }
}

/// [`blur_pass`] with taps `stride(z)` pixels apart around a pixel of depth `z` ([`tap_offset`]).
pub fn blur_pass_strided(
    params: &SsdoParams,
    l0: &GBufferLevel,
    src: &[Raw],
    taps: u32,
    horizontal: bool,
    stride: impl Fn(f32) -> f32,
) -> Vec<Raw> {
    let (w, h) = (l0.width as i64, l0.height as i64);
    let weights = blur_weights(taps);
    let half = (taps / 2) as i64;
    let sigma = params.blur_depth_sigma as f64;
    let power = params.blur_normal_power as f64;
    let mut out = Vec::with_capacity(src.len());
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let centre = l0.nd[i];
            if is_sky(centre[3]) {
                out.push(src[i]);
                continue;
            }
            let z = centre[3] as f64;
            let nc = texel_normal(centre);
            let s = stride(centre[3]);
            let mut sum = [0.0f64; 4];
            let mut wsum = 0.0;
            for (j, &ws) in weights.iter().enumerate() {
                let o = tap_offset(j as i64 - half, s);
                let (qx, qy) = if horizontal { (x + o, y) } else { (x, y + o) };
                if qx < 0 || qy < 0 || qx >= w || qy >= h {
                    continue;
                }
                let qi = (qy * w + qx) as usize;
                let tap = l0.nd[qi];
                if is_sky(tap[3]) {
                    continue;
                }
                let dz = (tap[3] as f64 - z) / (z * sigma);
                let c = dot(nc, texel_normal(tap));
                let wn = if c > 0.0 { c.powf(power) } else { 0.0 };
                let wt = ws as f64 * (-dz * dz).exp() * wn;
                for k in 0..4 {
                    sum[k] += wt * src[qi][k];
                }
                wsum += wt;
            }
            out.push(if wsum > 0.0 {
                sum.map(|s| s / wsum)
            } else {
                src[i]
            });
        }
    }
    out
}

/// A layer's centroid sets a horizon at full height within one radius of the pixel, fading
/// linearly to none at this many radii (the four-horizon variants), as eq. 2's `psi` fades a
/// layer past its box: every term stays continuous in the tables' sums.
pub const HORIZON_REACH: f64 = 2.0;

/// Below this blocked share (of the four horizons' `sin^2`, summed) the bounce keeps the
/// box's average colour instead of the horizon layers' (nothing blocks, so its weight is ~0).
pub const MIN_BLOCKED: f64 = 1e-6;

/// Dot product.
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Every method's output, written pixel by pixel in row order: sky (and pixels with nothing
/// to shade) keep their colour at visibility 1 without a bounce; shaded pixels are clamped to
/// f16's range (`output::storable`).
pub struct OutputWriter {
    out: MethodOutput,
}

impl OutputWriter {
    /// An empty output of `width` x `height` pixels.
    pub fn new(width: u32, height: u32) -> Self {
        let n = width as usize * height as usize;
        OutputWriter {
            out: MethodOutput {
                width,
                height,
                color: Vec::with_capacity(n),
                indirect: Vec::with_capacity(n),
            },
        }
    }

    /// A pixel left as it is: its (cleaned) colour `c`, visibility 1, no bounce.
    pub fn sky(&mut self, c: [f32; 4]) {
        self.out.color.push([c[0], c[1], c[2], 1.0]);
        self.out.indirect.push([0.0; 4]);
    }

    /// A shaded pixel: final colour, visibility and indirect bounce.
    pub fn shaded(&mut self, color: [f64; 3], visibility: f64, indirect: [f64; 3]) {
        self.out.color.push([
            storable(color[0]),
            storable(color[1]),
            storable(color[2]),
            visibility as f32,
        ]);
        self.out.indirect.push([
            storable(indirect[0]),
            storable(indirect[1]),
            storable(indirect[2]),
            0.0,
        ]);
    }

    /// The written output.
    pub fn finish(self) -> MethodOutput {
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blur_weights_are_symmetric_gaussians_with_unit_centre() {
        for &t in &crate::ssdo_a::BLUR_SIZES[1..] {
            let w = blur_weights(t);
            assert_eq!(w.len(), t as usize);
            assert_eq!(w[t as usize / 2], 1.0);
            assert!((w[0] as f64 - (-2.0f64).exp()).abs() < 1e-6, "{w:?}");
            for j in 0..t as usize {
                assert_eq!(w[j], w[t as usize - 1 - j]);
            }
        }
    }
}
