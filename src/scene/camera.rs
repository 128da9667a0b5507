//! A perspective camera looking from an eye point at a target.

use glam::{Mat4, Vec3};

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

    pub fn validate(&self) -> Result<(), String> {
        let finite = [self.eye, self.target, self.up]
            .iter()
            .all(|v| v.is_finite())
            && self.fov_y.is_finite()
            && self.near.is_finite()
            && self.far.is_finite();
        if !finite {
            return Err("camera has a non-finite value".into());
        }
        if (self.target - self.eye).length_squared() == 0.0 {
            return Err("camera eye and target coincide".into());
        }
        if (self.target - self.eye).cross(self.up).length_squared() == 0.0 {
            return Err("camera up vector is parallel to the view direction".into());
        }
        if !(self.fov_y > 0.0 && self.fov_y < std::f32::consts::PI) {
            return Err(format!("camera fov_y {} must lie in (0, pi)", self.fov_y));
        }
        if !(self.near > 0.0 && self.far > self.near) {
            return Err(format!(
                "camera planes need 0 < near < far (near {}, far {})",
                self.near, self.far
            ));
        }
        Ok(())
    }
}
