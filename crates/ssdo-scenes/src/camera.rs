//! A pinhole camera with wgpu conventions (right-handed view space, depth 0..1).

use glam::{Mat4, Vec3};
use serde::{Deserialize, Serialize};

use crate::aabb::Aabb;
use crate::error::SceneError;

/// A perspective camera looking from `eye` at `target`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    /// Eye position in world space.
    pub eye: Vec3,
    /// Point the camera looks at.
    pub target: Vec3,
    /// Approximate up direction (need not be orthogonal to the view direction).
    pub up: Vec3,
    /// Vertical field of view in radians.
    pub fov_y_radians: f32,
    /// Near clip distance (view-space units, > 0).
    pub near: f32,
    /// Far clip distance (view-space units, > near).
    pub far: f32,
}

/// Default vertical field of view for framed cameras: 45 degrees.
pub const DEFAULT_FOV_Y_RADIANS: f32 = std::f32::consts::FRAC_PI_4;

impl Camera {
    /// World-to-view matrix (right-handed, the camera looks down -z).
    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye, self.target, self.up)
    }

    /// View-to-clip matrix for wgpu (right-handed, depth 0 at `near`, 1 at `far`).
    pub fn projection(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(self.fov_y_radians, aspect, self.near, self.far)
    }

    /// `projection(aspect) * view()`.
    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }

    /// Unit view direction in world space.
    pub fn forward(&self) -> Vec3 {
        (self.target - self.eye).normalize_or_zero()
    }

    /// World-space unit direction of the ray through the centre of pixel `(x, y)` of a
    /// `width` x `height` image (row 0 at the top), consistent with [`Camera::projection`].
    pub fn pixel_ray_direction(&self, x: u32, y: u32, width: u32, height: u32) -> Vec3 {
        let aspect = width as f32 / height.max(1) as f32;
        let ndc_x = (x as f32 + 0.5) / width.max(1) as f32 * 2.0 - 1.0;
        let ndc_y = 1.0 - (y as f32 + 0.5) / height.max(1) as f32 * 2.0;
        let tan = (self.fov_y_radians * 0.5).tan();
        let (right, up, forward) = self.basis();
        (right * (ndc_x * tan * aspect) + up * (ndc_y * tan) + forward).normalize()
    }

    /// Orthonormal world-space camera basis `(right, up, forward)`, as used by [`Camera::view`].
    pub fn basis(&self) -> (Vec3, Vec3, Vec3) {
        let f = self.forward();
        let r = f.cross(self.up).normalize_or_zero();
        let u = r.cross(f);
        (r, u, f)
    }

    /// A camera that frames `bounds` from a 3/4 view (front-right, above), fov in radians.
    pub fn frame(bounds: &Aabb, fov_y_radians: f32) -> Camera {
        let fov = if fov_y_radians.is_finite() && fov_y_radians > 0.01 && fov_y_radians < 3.0 {
            fov_y_radians
        } else {
            DEFAULT_FOV_Y_RADIANS
        };
        let (center, radius) = if bounds.is_empty() || !bounds.diagonal().is_finite() {
            (Vec3::ZERO, 1.0)
        } else {
            (bounds.center(), (bounds.diagonal() * 0.5).max(1e-3))
        };
        // Azimuth about 35 degrees to the right of +z, elevation about 25 degrees.
        let dir = Vec3::new(0.55, 0.45, 0.75).normalize();
        // Fit the bounding sphere into the narrower (vertical) field of view, 10 % margin.
        let distance = radius / (fov * 0.5).sin() * 1.1;
        Camera {
            eye: center + dir * distance,
            target: center,
            up: Vec3::Y,
            fov_y_radians: fov,
            near: (distance - radius * 1.5).max(distance * 1e-3),
            far: distance + radius * 3.0,
        }
    }

    /// Checks that the camera is usable (finite, eye != target, up not parallel, 0 < near < far).
    pub fn validate(&self, scene: &str) -> Result<(), SceneError> {
        let finite = self.eye.is_finite()
            && self.target.is_finite()
            && self.up.is_finite()
            && self.fov_y_radians.is_finite()
            && self.near.is_finite()
            && self.far.is_finite();
        if !finite {
            return Err(SceneError::invalid(scene, "camera has a non-finite value"));
        }
        let f = self.target - self.eye;
        if f.length() < 1e-6 {
            return Err(SceneError::invalid(scene, "camera eye equals its target"));
        }
        if f.normalize().cross(self.up.normalize_or_zero()).length() < 1e-4 {
            return Err(SceneError::invalid(
                scene,
                "camera up is zero or parallel to the view direction",
            ));
        }
        if !(self.fov_y_radians > 0.0 && self.fov_y_radians < std::f32::consts::PI) {
            return Err(SceneError::invalid(
                scene,
                "camera fov must lie strictly between 0 and 180 degrees",
            ));
        }
        if !(self.near > 0.0 && self.far > self.near) {
            return Err(SceneError::invalid(scene, "camera needs 0 < near < far"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixel_rays_project_to_pixel_centres() {
        let cam = crate::builtin("contact").unwrap().camera;
        let (w, h) = (64u32, 36u32);
        let vp = cam.view_projection(w as f32 / h as f32);
        for &(x, y) in &[(0u32, 0u32), (63, 0), (10, 20), (63, 35), (32, 18)] {
            let dir = cam.pixel_ray_direction(x, y, w, h);
            let p = cam.eye + dir * 5.0;
            let clip = vp * p.extend(1.0);
            let ndc = clip.truncate() / clip.w;
            let px = (ndc.x * 0.5 + 0.5) * w as f32;
            let py = (0.5 - ndc.y * 0.5) * h as f32;
            assert!((px - (x as f32 + 0.5)).abs() < 1e-3, "x {x}: {px}");
            assert!((py - (y as f32 + 0.5)).abs() < 1e-3, "y {y}: {py}");
            assert!(ndc.z > 0.0 && ndc.z < 1.0, "depth {}", ndc.z);
            // View space: the camera looks down -z.
            assert!(cam.view().transform_point3(p).z < 0.0);
        }
    }

    #[test]
    fn frame_sees_the_whole_box() {
        let b = Aabb::new(Vec3::new(-1.0, 0.0, -2.0), Vec3::new(3.0, 1.0, 0.5));
        let cam = Camera::frame(&b, 45f32.to_radians());
        cam.validate("framed").unwrap();
        let vp = cam.view_projection(1.0);
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { b.min.x } else { b.max.x },
                if i & 2 == 0 { b.min.y } else { b.max.y },
                if i & 4 == 0 { b.min.z } else { b.max.z },
            );
            let clip = vp * c.extend(1.0);
            let ndc = clip.truncate() / clip.w;
            assert!(
                ndc.x.abs() < 1.0 && ndc.y.abs() < 1.0,
                "corner {c} at {ndc}"
            );
            assert!(ndc.z > 0.0 && ndc.z < 1.0, "corner {c} depth {}", ndc.z);
        }
        assert!(cam.eye.y > b.center().y, "looks from above");
        // Degenerate inputs still give a usable camera.
        Camera::frame(&Aabb::EMPTY, f32::NAN)
            .validate("empty")
            .unwrap();
    }

    #[test]
    fn validate_rejects_bad_cameras() {
        let good = Camera::frame(&Aabb::new(Vec3::ZERO, Vec3::ONE), 0.8);
        let mut c = good;
        c.target = c.eye;
        assert!(c.validate("t").is_err());
        let mut c = good;
        c.up = c.forward();
        assert!(c.validate("t").is_err());
        let mut c = good;
        c.near = 0.0;
        assert!(c.validate("t").is_err());
        let mut c = good;
        c.fov_y_radians = f32::NAN;
        assert!(c.validate("t").is_err());
    }
}
