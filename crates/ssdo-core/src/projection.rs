//! Pixel <-> view-space conversions shared (in f64 here, in f32 in the shaders) by every method.
//!
//! Conventions: view space looks down -z; linear depth `z > 0` is the distance along -z; pixel
//! `(x, y)` has its centre at `(x + 0.5, y + 0.5)`, row 0 at the top.

use serde::{Deserialize, Serialize};

/// A symmetric perspective projection.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Projection {
    /// `P[0][0] = 1 / (aspect * tan(fov_y / 2))`.
    pub p00: f32,
    /// `P[1][1] = 1 / tan(fov_y / 2)`.
    pub p11: f32,
    /// Near plane distance.
    pub near: f32,
    /// Far plane distance.
    pub far: f32,
}

impl Projection {
    /// The projection of a vertical field of view at an aspect ratio.
    pub fn perspective(fov_y_radians: f32, aspect: f32, near: f32, far: f32) -> Self {
        let t = (fov_y_radians * 0.5).tan();
        Projection {
            p00: 1.0 / (aspect * t),
            p11: 1.0 / t,
            near,
            far,
        }
    }

    /// View-space position of the surface seen through continuous pixel coordinate
    /// `(px, py)` at linear depth `z` in a `width x height` image.
    pub fn position(&self, px: f64, py: f64, z: f64, width: u32, height: u32) -> [f64; 3] {
        let nx = 2.0 * px / width as f64 - 1.0;
        let ny = 1.0 - 2.0 * py / height as f64;
        [nx * z / self.p00 as f64, ny * z / self.p11 as f64, -z]
    }

    /// View-space position of the centre of texel `(tx, ty)` of mip `mip` of a
    /// `width x height` image at depth `z`.
    pub fn texel_position(
        &self,
        tx: u32,
        ty: u32,
        mip: u32,
        z: f64,
        width: u32,
        height: u32,
    ) -> [f64; 3] {
        let scale = (1u32 << mip) as f64;
        self.position(
            (tx as f64 + 0.5) * scale,
            (ty as f64 + 0.5) * scale,
            z,
            width,
            height,
        )
    }

    /// View-space position of the centre of pixel `(x, y)` at depth `z`.
    pub fn pixel_position(&self, x: u32, y: u32, z: f64, width: u32, height: u32) -> [f64; 3] {
        self.position(x as f64 + 0.5, y as f64 + 0.5, z, width, height)
    }

    /// Continuous pixel coordinate of a view-space point in front of the camera, or `None`
    /// when it is not in front (`-z <= 0`).
    pub fn project(&self, p: [f64; 3], width: u32, height: u32) -> Option<[f64; 2]> {
        let z = -p[2];
        if z <= 0.0 {
            return None;
        }
        let nx = self.p00 as f64 * p[0] / z;
        let ny = self.p11 as f64 * p[1] / z;
        Some([
            (nx + 1.0) * 0.5 * width as f64,
            (1.0 - ny) * 0.5 * height as f64,
        ])
    }

    /// Pixels per world unit at depth `z` (vertically) in an image `height` pixels tall.
    pub fn pixels_per_unit(&self, z: f64, height: u32) -> f64 {
        self.p11 as f64 * height as f64 * 0.5 / z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn project_inverts_position() {
        let p = Projection::perspective(0.8, 16.0 / 9.0, 0.1, 50.0);
        for (px, py, z) in [(0.5, 0.5, 1.0), (100.25, 33.5, 7.5), (319.5, 179.5, 40.0)] {
            let q = p.position(px, py, z, 320, 180);
            let back = p.project(q, 320, 180).unwrap();
            assert!((back[0] - px).abs() < 1e-9 && (back[1] - py).abs() < 1e-9);
        }
        assert!(p.project([0.0, 0.0, 1.0], 320, 180).is_none());
    }
}
