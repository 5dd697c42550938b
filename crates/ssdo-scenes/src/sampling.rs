//! Deterministic sampling: seeded hashing, a rotated Hammersley set, cosine hemispheres.

use glam::Vec3;

/// SplitMix64 finaliser: a well-mixed 64-bit hash of `x`.
pub fn mix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// A uniform float in `[0, 1)` from the top 24 bits of `bits`.
pub fn unit_f32(bits: u64) -> f32 {
    (bits >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
}

/// Van der Corput radical inverse in base 2, in `[0, 1)`.
pub fn radical_inverse2(i: u32) -> f32 {
    unit_f32((i.reverse_bits() as u64) << 32)
}

/// `n` stratified 2D points in `[0, 1)^2`: a Hammersley set shifted by a toroidal rotation
/// derived from `(seed, stream)` (Cranley-Patterson), so each stream gets its own pattern.
#[derive(Debug, Clone, Copy)]
pub struct RotatedHammersley {
    n: u32,
    shift: (f32, f32),
}

impl RotatedHammersley {
    /// The point set for `stream` (e.g. a pixel index) under `seed`.
    pub fn new(n: u32, seed: u64, stream: u64) -> Self {
        let h = mix64(seed ^ mix64(stream));
        RotatedHammersley {
            n: n.max(1),
            shift: (unit_f32(h), unit_f32(mix64(h))),
        }
    }

    /// Point `i` of the set.
    pub fn get(&self, i: u32) -> (f32, f32) {
        let u = (i as f32 + 0.5) / self.n as f32 + self.shift.0;
        let v = radical_inverse2(i) + self.shift.1;
        (wrap(u), wrap(v))
    }
}

fn wrap(x: f32) -> f32 {
    let f = x - x.floor();
    if f >= 1.0 { 0.0 } else { f }
}

/// A cosine-distributed direction about +z in local coordinates from `(u1, u2)` in `[0, 1)^2`.
pub fn cosine_hemisphere(u1: f32, u2: f32) -> Vec3 {
    let r = u1.sqrt();
    let phi = std::f32::consts::TAU * u2;
    Vec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt())
}

/// Two unit tangents `(t, b)` completing unit `n` to a right-handed orthonormal basis
/// (Duff et al. 2017, branchless).
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}
