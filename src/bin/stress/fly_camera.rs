//! A camera flown with WASD (Q/E down and up) and the mouse.

use std::collections::HashSet;

use glam::{Vec2, Vec3};
use tilelight::Camera;
use winit::keyboard::KeyCode;

pub struct FlyCamera {
    pub camera: Camera,
    yaw: f32,
    pitch: f32,
    /// Units a second, from the scene's size.
    speed: f32,
}

impl FlyCamera {
    pub fn new(camera: Camera, scene_size: f32) -> Self {
        let d = (camera.target - camera.eye).normalize();
        Self {
            camera,
            yaw: d.z.atan2(d.x),
            pitch: d.y.asin(),
            speed: scene_size.max(1.0) * 0.25,
        }
    }

    fn forward(&self) -> Vec3 {
        Vec3::new(
            self.pitch.cos() * self.yaw.cos(),
            self.pitch.sin(),
            self.pitch.cos() * self.yaw.sin(),
        )
    }

    /// Turns by the mouse movement `look` (pixels) and moves by the keys held for `dt` seconds.
    pub fn update(&mut self, keys: &HashSet<KeyCode>, look: Vec2, dt: f32) {
        self.yaw += look.x * 0.004;
        self.pitch = (self.pitch - look.y * 0.004).clamp(-1.5, 1.5);
        let forward = self.forward();
        let right = forward.cross(Vec3::Y).normalize_or(Vec3::X);
        let mut step = Vec3::ZERO;
        for (key, direction) in [
            (KeyCode::KeyW, forward),
            (KeyCode::KeyS, -forward),
            (KeyCode::KeyD, right),
            (KeyCode::KeyA, -right),
            (KeyCode::KeyE, Vec3::Y),
            (KeyCode::KeyQ, -Vec3::Y),
        ] {
            if keys.contains(&key) {
                step += direction;
            }
        }
        self.camera.eye += step * self.speed * dt;
        self.camera.target = self.camera.eye + forward;
    }
}
