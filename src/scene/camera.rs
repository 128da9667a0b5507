//! A perspective camera looking from an eye point at a target.

use glam::{Mat4, Vec3};

use crate::error::CameraError;

/// Perspective camera; the aspect ratio comes from the output size at render time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view in radians.
    pub fov_y: f32,
    pub near: f32,
    pub far: f32,
}

impl Camera {
    pub fn look_at(eye: Vec3, target: Vec3) -> Self {
        Self {
            eye,
            target,
            up: Vec3::Y,
            fov_y: 50f32.to_radians(),
            near: 0.1,
            far: 500.0,
        }
    }

    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye, self.target, self.up)
    }

    /// Projection to wgpu clip space (depth 0..1).
    pub fn projection(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(self.fov_y, aspect, self.near, self.far)
    }

    /// A camera that sees all of `bounds` (a unit cube around the origin when `None`) from in
    /// front and above.
    pub fn framing(bounds: Option<(Vec3, Vec3)>) -> Self {
        let (lo, hi) = bounds.unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0)));
        let center = 0.5 * (lo + hi);
        let radius = (0.5 * lo.distance(hi)).max(1e-3);
        let fov_y = 50f32.to_radians();
        let distance = radius / (0.5 * fov_y).sin() * 1.05;
        let eye = center + Vec3::new(0.0, 0.5, 1.0).normalize() * distance;
        Self {
            eye,
            target: center,
            up: Vec3::Y,
            fov_y,
            near: distance * 0.01,
            far: distance + radius * 2.0,
        }
    }

    pub fn validate(&self) -> Result<(), CameraError> {
        let finite = [self.eye, self.target, self.up]
            .iter()
            .all(|v| v.is_finite())
            && self.fov_y.is_finite()
            && self.near.is_finite()
            && self.far.is_finite();
        if !finite {
            return Err(CameraError::NotFinite);
        }
        if (self.target - self.eye).length_squared() == 0.0 {
            return Err(CameraError::EyeAtTarget);
        }
        if (self.target - self.eye).cross(self.up).length_squared() == 0.0 {
            return Err(CameraError::UpParallel);
        }
        if !(self.fov_y > 0.0 && self.fov_y < std::f32::consts::PI) {
            return Err(CameraError::FieldOfView(self.fov_y));
        }
        if !(self.near > 0.0 && self.far > self.near) {
            return Err(CameraError::Planes {
                near: self.near,
                far: self.far,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn framing_looks_at_the_middle_from_outside() {
        let camera = Camera::framing(Some((Vec3::splat(-2.0), Vec3::splat(2.0))));
        assert_eq!(camera.target, Vec3::ZERO);
        assert!(camera.eye.length() > 4.0);
        assert_eq!(camera.validate(), Ok(()));
    }

    #[test]
    fn bad_cameras_name_their_fault() {
        let good = Camera::look_at(Vec3::Z, Vec3::ZERO);
        let with = |f: fn(&mut Camera)| {
            let mut c = good;
            f(&mut c);
            c.validate()
        };
        assert_eq!(with(|c| c.eye.x = f32::NAN), Err(CameraError::NotFinite));
        assert_eq!(with(|c| c.target = c.eye), Err(CameraError::EyeAtTarget));
        assert_eq!(with(|c| c.up = Vec3::Z), Err(CameraError::UpParallel));
        assert_eq!(with(|c| c.fov_y = 4.0), Err(CameraError::FieldOfView(4.0)));
        assert!(matches!(
            with(|c| c.far = 0.05),
            Err(CameraError::Planes { .. })
        ));
    }
}
