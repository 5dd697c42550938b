//! CPU f64 references: the summed-area table and box queries over it, and the error of a
//! GPU table measured the way a consuming shader would read it.

use crate::sat::{FIXED_SCALE, Precision};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::Serialize;

/// An inclusive box `[x0, x1] x [y0, y1]` in texels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Rect {
    /// Left column.
    pub x0: u32,
    /// Top row.
    pub y0: u32,
    /// Right column (inclusive).
    pub x1: u32,
    /// Bottom row (inclusive).
    pub y1: u32,
}

impl Rect {
    /// Texels inside.
    pub fn area(&self) -> u64 {
        (self.x1 - self.x0 + 1) as u64 * (self.y1 - self.y0 + 1) as u64
    }
}

/// `count` random boxes inside a `width x height` image, half of them small (up to 32 texels a
/// side, as SSDO reads) and half of any size up to `max_area` texels; deterministic for a seed.
pub fn random_rects(width: u32, height: u32, count: usize, seed: u64, max_area: u64) -> Vec<Rect> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    (0..count)
        .map(|i| {
            let span = |rng: &mut Pcg64Mcg, n: u32, cap: u64| {
                let max = if i % 2 == 0 { n.min(32) } else { n };
                let max = (max as u64).min(cap.max(1)) as u32;
                let len = rng.random_range(1..=max);
                let a = rng.random_range(0..=n - len);
                (a, a + len - 1)
            };
            let (x0, x1) = span(&mut rng, width, max_area);
            let (y0, y1) = span(&mut rng, height, max_area / (x1 - x0 + 1) as u64);
            Rect { x0, y0, x1, y1 }
        })
        .collect()
}

/// The largest box the given precision mode sums exactly (u32: 65,536 texels of 16-bit values
/// stay below 2^32); unbounded for f32 modes, whose error grows with the table instead.
pub fn max_box_texels(precision: Precision) -> u64 {
    match precision {
        Precision::FixedU32 => crate::sat::MAX_EXACT_BOX_TEXELS,
        _ => u64::MAX,
    }
}

/// Seeded random RGBA texels in [0, 1): a smooth ramp plus noise, so that both the sums and
/// their low bits matter.
pub fn random_texels(width: u32, height: u32, seed: u64) -> Vec<[f32; 4]> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut out = Vec::with_capacity(width as usize * height as usize);
    for y in 0..height {
        for x in 0..width {
            let ramp = 0.5 * (x as f32 / width as f32 + y as f32 / height as f32);
            let mut t = [0.0f32; 4];
            for (c, v) in t.iter_mut().enumerate() {
                let noise: f32 = rng.random();
                *v = if c == 3 {
                    (0.25 + 0.5 * ramp + 0.25 * noise).min(0.999)
                } else {
                    noise
                };
            }
            out.push(t);
        }
    }
    out
}

/// An inclusive summed-area table in f64, with a zero row and column in front so box sums
/// need no bounds checks.
pub struct SatF64 {
    width: usize,
    table: Vec<[f64; 4]>,
}

impl SatF64 {
    /// Builds the table of `f(texel)` over a row-major image.
    pub fn build(width: u32, height: u32, texels: &[[f32; 4]], f: impl Fn(f32) -> f64) -> Self {
        let (w, h) = (width as usize, height as usize);
        assert_eq!(texels.len(), w * h, "texel count must be width * height");
        let stride = w + 1;
        let mut table = vec![[0.0f64; 4]; stride * (h + 1)];
        for y in 0..h {
            let mut row = [0.0f64; 4];
            for x in 0..w {
                let t = texels[y * w + x];
                for c in 0..4 {
                    row[c] += f(t[c]);
                    table[(y + 1) * stride + x + 1][c] = table[y * stride + x + 1][c] + row[c];
                }
            }
        }
        SatF64 { width: w, table }
    }

    /// The sum over a box.
    pub fn box_sum(&self, r: Rect) -> [f64; 4] {
        let s = self.width + 1;
        let at = |x: u32, y: u32| self.table[y as usize * s + x as usize];
        let (a, b, c, d) = (
            at(r.x0, r.y0),
            at(r.x1 + 1, r.y0),
            at(r.x0, r.y1 + 1),
            at(r.x1 + 1, r.y1 + 1),
        );
        std::array::from_fn(|i| d[i] - b[i] - c[i] + a[i])
    }

    /// The table entry at `(x, y)` (inclusive sum from the origin).
    pub fn at(&self, x: u32, y: u32) -> [f64; 4] {
        self.table[(y as usize + 1) * (self.width + 1) + x as usize + 1]
    }
}

/// The 16-bit fixed-point value the u32 mode stores for a texel value (ties to even, as
/// WGSL `round` does).
pub fn quantise(v: f32) -> u32 {
    (v.clamp(0.0, 1.0) * FIXED_SCALE).round_ties_even() as u32
}

/// A table read back from the GPU, one plane, row-major.
pub enum GpuTable<'a> {
    /// f32 table (plain or offset).
    F32(&'a [[f32; 4]]),
    /// Wrapping u32 fixed-point table.
    U32(&'a [[u32; 4]]),
}

impl GpuTable<'_> {
    /// The four corner entries a box query reads.
    pub fn corners(&self, width: u32, r: Rect) -> Corners {
        match self {
            GpuTable::F32(t) => Corners::F32(corners(t, width, r)),
            GpuTable::U32(t) => Corners::U32(corners(t, width, r)),
        }
    }

    /// Box average as a consuming shader computes it: four corner reads and f32 (or
    /// wrapping u32) arithmetic, then the offset added back or the fixed point scaled.
    pub fn box_average(&self, width: u32, r: Rect, offset: f32) -> [f64; 4] {
        self.corners(width, r).average(r.area(), offset)
    }

    /// The raw box sum of a u32 table (wrapping arithmetic), `None` for f32 tables.
    pub fn box_sum_u32(&self, width: u32, r: Rect) -> Option<[u32; 4]> {
        self.corners(width, r).sum_u32()
    }
}

/// The four table entries of one box query, in the order `corners` reads them:
/// above-left, above-right, below-left and the box's own bottom-right corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Corners {
    /// Entries of an f32 table (plain or offset).
    F32([[f32; 4]; 4]),
    /// Entries of a wrapping u32 fixed-point table.
    U32([[u32; 4]; 4]),
}

impl Corners {
    /// Corners from raw 32-bit table entries (as read back), interpreted for `precision`.
    pub fn from_bits(bits: [[u32; 4]; 4], precision: Precision) -> Self {
        match precision {
            Precision::FixedU32 => Corners::U32(bits),
            _ => Corners::F32(bits.map(|e| e.map(f32::from_bits))),
        }
    }

    /// The box average over `area` texels, in the consumer's own arithmetic.
    pub fn average(&self, area: u64, offset: f32) -> [f64; 4] {
        match self {
            Corners::F32([a, b, c, d]) => std::array::from_fn(|i| {
                ((d[i] - b[i]) - (c[i] - a[i])) as f64 / area as f64 + offset as f64
            }),
            Corners::U32(_) => {
                let sum = self.sum_u32().expect("u32 corners");
                std::array::from_fn(|i| sum[i] as f64 / FIXED_SCALE as f64 / area as f64)
            }
        }
    }

    /// The box sum of u32 corners in wrapping arithmetic, `None` for f32 corners.
    pub fn sum_u32(&self) -> Option<[u32; 4]> {
        let Corners::U32([a, b, c, d]) = self else {
            return None;
        };
        Some(std::array::from_fn(|i| {
            d[i].wrapping_sub(b[i])
                .wrapping_sub(c[i])
                .wrapping_add(a[i])
        }))
    }

    /// True when every entry is finite (u32 entries always are).
    pub fn finite(&self) -> bool {
        match self {
            Corners::F32(e) => e.iter().flatten().all(|v| v.is_finite()),
            Corners::U32(_) => true,
        }
    }
}

/// The four table coordinates a box query reads, in [`Corners`] order; `None` left of or
/// above the table (those entries are zero).
pub fn corner_coords(r: Rect) -> [Option<(u32, u32)>; 4] {
    let (x0, y0, x1, y1) = (r.x0 as i64 - 1, r.y0 as i64 - 1, r.x1 as i64, r.y1 as i64);
    [(x0, y0), (x1, y0), (x0, y1), (x1, y1)]
        .map(|(x, y)| (x >= 0 && y >= 0).then_some((x as u32, y as u32)))
}

/// The four table entries a box query reads ([`corner_coords`]); zero outside the table.
fn corners<T: Copy + Default>(t: &[[T; 4]], width: u32, r: Rect) -> [[T; 4]; 4] {
    corner_coords(r).map(|c| match c {
        Some((x, y)) => t[y as usize * width as usize + x as usize],
        None => [T::default(); 4],
    })
}

/// Error of box averages against the f64 reference of the original (unquantised) input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoxError {
    /// Largest absolute error over all boxes and channels.
    pub max_abs: f64,
    /// Root mean square error over all boxes and channels.
    pub rms: f64,
    /// Boxes measured.
    pub boxes: usize,
    /// Largest error over its box's tolerance ([`box_tolerance`]); at most 1 when every box
    /// is within it (infinite for a NaN).
    pub max_over_tolerance: f64,
}

impl BoxError {
    /// Every box within its tolerance.
    pub fn within_tolerance(&self) -> bool {
        self.max_over_tolerance <= 1.0
    }
}

/// What a box average of inputs in [0, 1] may be off by in a precision mode, at a table size:
/// u32, half a quantisation step plus the f32 rounding of `value * scale` before it is
/// rounded (half an ulp of 65535: 2^-9 of a step; the sums are exact, so nothing else adds;
/// found by `gpu_sat_props` on a constant 0.68463415, off by 0.501 steps); f32 modes, the a priori rounding bound
/// of a sequential table ([`crate::stress::f32_box_average_bound`], which tree scans stay
/// inside), with `|value - offset|` at most `max(offset, 1 - offset)`.
pub fn box_tolerance(precision: Precision, offset: f32, width: u32, height: u32, r: Rect) -> f64 {
    match precision {
        Precision::FixedU32 => (0.5 + 2f64.powi(-9)) / FIXED_SCALE as f64 + 1e-9,
        _ => {
            let m = (offset as f64).max(1.0 - offset as f64);
            crate::stress::f32_box_average_bound(width, height, r.area(), m)
        }
    }
}

/// Measures a GPU table's box averages against the f64 reference over `rects`, each against
/// its `tolerance`.
pub fn box_error(
    reference: &SatF64,
    table: &GpuTable<'_>,
    width: u32,
    rects: &[Rect],
    offset: f32,
    tolerance: impl Fn(Rect) -> f64,
) -> BoxError {
    let mut max_abs = 0.0f64;
    let mut sq = 0.0f64;
    let mut over = 0.0f64;
    for &r in rects {
        let want = reference.box_sum(r);
        let got = table.box_average(width, r, offset);
        let tol = tolerance(r);
        for c in 0..4 {
            let e = got[c] - want[c] / r.area() as f64;
            // A NaN must count as the worst error, not vanish in `max`.
            let e = if e.is_finite() {
                e.abs()
            } else {
                f64::INFINITY
            };
            max_abs = max_abs.max(e);
            over = over.max(e / tol);
            sq += e * e;
        }
    }
    let n = (rects.len() * 4).max(1) as f64;
    BoxError {
        max_abs,
        rms: (sq / n).sqrt(),
        boxes: rects.len(),
        max_over_tolerance: over,
    }
}

/// The offset the given precision mode subtracts on the GPU (0 where it subtracts none).
pub fn offset_for(precision: Precision, offset: f32) -> f32 {
    if precision == Precision::F32Offset {
        offset
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f64_box_sums_match_brute_force() {
        let (w, h) = (37, 23);
        let t = random_texels(w, h, 7);
        let sat = SatF64::build(w, h, &t, |v| v as f64);
        for r in random_rects(w, h, 200, 3, u64::MAX) {
            let mut want = [0.0f64; 4];
            for y in r.y0..=r.y1 {
                for x in r.x0..=r.x1 {
                    for c in 0..4 {
                        want[c] += t[(y * w + x) as usize][c] as f64;
                    }
                }
            }
            let got = sat.box_sum(r);
            for c in 0..4 {
                assert!((got[c] - want[c]).abs() < 1e-9, "{r:?} {c}");
            }
        }
    }

    #[test]
    fn an_exact_f32_table_has_only_rounding_error() {
        let (w, h) = (64, 16);
        let t = random_texels(w, h, 11);
        let sat = SatF64::build(w, h, &t, |v| v as f64);
        let gpu: Vec<[f32; 4]> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| sat.at(x, y).map(|v| v as f32))
            .collect();
        let e = box_error(
            &sat,
            &GpuTable::F32(&gpu),
            w,
            &random_rects(w, h, 300, 5, u64::MAX),
            0.0,
            |r| box_tolerance(Precision::F32, 0.0, w, h, r),
        );
        assert!(e.max_abs < 1e-3 && e.max_abs > 0.0, "{e:?}");
        assert!(e.within_tolerance(), "{e:?}");
    }

    #[test]
    fn nan_in_a_table_is_infinite_error() {
        let (w, h) = (8, 8);
        let t = random_texels(w, h, 1);
        let sat = SatF64::build(w, h, &t, |v| v as f64);
        let gpu = vec![[f32::NAN; 4]; 64];
        let e = box_error(
            &sat,
            &GpuTable::F32(&gpu),
            w,
            &random_rects(w, h, 10, 2, u64::MAX),
            0.0,
            |r| box_tolerance(Precision::F32, 0.0, w, h, r),
        );
        assert!(e.max_abs.is_infinite() && !e.within_tolerance());
    }
}
