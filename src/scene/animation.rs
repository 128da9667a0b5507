//! Deterministic light motion for stress tests: each point and spot light orbits its start
//! position and bobs up and down, so a frame at time t is the same on every run.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg32;

use crate::scene::light::{Light, LightKind};

/// One light's motion: an orbit in the horizontal plane and a vertical bob.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Motion {
    radius: f32,
    /// Radians per second.
    speed: f32,
    phase: f32,
    bob_height: f32,
    bob_speed: f32,
    bob_phase: f32,
}

/// Lights in motion. [`LightAnimation::lights_at`] writes the lights at time `t` into a
/// buffer the caller keeps, so animating allocates nothing after the first frame.
#[derive(Debug, Clone)]
pub struct LightAnimation {
    base: Vec<Light>,
    motion: Vec<Motion>,
}

impl LightAnimation {
    /// Motion for each light from `seed`; directional lights stay still.
    pub fn new(lights: Vec<Light>, seed: u64) -> Self {
        let mut rng = Pcg32::seed_from_u64(seed ^ 0x5eed_a11e);
        let motion = lights
            .iter()
            .map(|_| Motion {
                radius: rng.random_range(0.3..2.0),
                speed: rng.random_range(0.3..1.5) * if rng.random() { 1.0 } else { -1.0 },
                phase: rng.random_range(0.0..std::f32::consts::TAU),
                bob_height: rng.random_range(0.0..0.4),
                bob_speed: rng.random_range(0.5..2.0),
                bob_phase: rng.random_range(0.0..std::f32::consts::TAU),
            })
            .collect();
        Self {
            base: lights,
            motion,
        }
    }

    pub fn len(&self) -> usize {
        self.base.len()
    }

    pub fn is_empty(&self) -> bool {
        self.base.is_empty()
    }

    /// The lights at `t` seconds (at t = 0, where they started).
    pub fn lights_at(&self, t: f32, out: &mut Vec<Light>) {
        out.clear();
        out.extend(self.base.iter().zip(&self.motion).map(|(light, m)| {
            let (sin, cos) = (m.speed * t + m.phase).sin_cos();
            let (sin0, cos0) = m.phase.sin_cos();
            let bob = (m.bob_speed * t + m.bob_phase).sin() - m.bob_phase.sin();
            let offset = glam::Vec3::new(
                (cos - cos0) * m.radius,
                bob * m.bob_height,
                (sin - sin0) * m.radius,
            );
            let mut moved = *light;
            match &mut moved.kind {
                LightKind::Directional { .. } => {}
                LightKind::Point { position, .. } | LightKind::Spot { position, .. } => {
                    *position += offset;
                }
            }
            moved
        }));
    }
}

/// A scene's lights for animated frames: its own lights, which stay still, and moving ones,
/// combined into one list per frame in a buffer that is reused (no allocation per frame).
#[derive(Debug, Clone)]
pub struct AnimatedLights {
    fixed: Vec<Light>,
    moving: LightAnimation,
    frame: Vec<Light>,
}

impl AnimatedLights {
    pub fn new(fixed: Vec<Light>, moving: Vec<Light>, seed: u64) -> Self {
        Self {
            fixed,
            moving: LightAnimation::new(moving, seed),
            frame: Vec::new(),
        }
    }

    /// Applies `f` to every still light.
    pub fn map_fixed(&mut self, f: impl Fn(Light) -> Light) {
        for light in &mut self.fixed {
            *light = f(*light);
        }
    }

    /// Replaces the moving lights (the still ones stay).
    pub fn set_moving(&mut self, moving: Vec<Light>, seed: u64) {
        self.moving = LightAnimation::new(moving, seed);
    }

    pub fn moving_len(&self) -> usize {
        self.moving.len()
    }

    /// All lights: the still ones and the moving ones.
    pub fn len(&self) -> usize {
        self.fixed.len() + self.moving.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every light at `t` seconds: the moving ones, then the still ones.
    pub fn at(&mut self, t: f32) -> &[Light] {
        self.moving.lights_at(t, &mut self.frame);
        self.frame.extend_from_slice(&self.fixed);
        &self.frame
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn motion_is_deterministic_and_starts_in_place() {
        let lights = vec![
            Light::point(Vec3::new(1.0, 2.0, 3.0), 4.0, Vec3::ONE, 1.0),
            Light::directional(Vec3::NEG_Y, Vec3::ONE, 1.0),
        ];
        let a = LightAnimation::new(lights.clone(), 9);
        let b = LightAnimation::new(lights.clone(), 9);
        let (mut x, mut y) = (Vec::new(), Vec::new());
        a.lights_at(0.0, &mut x);
        for (moved, original) in x.iter().zip(&lights) {
            let (p, q) = (moved.sphere().map(|s| s.0), original.sphere().map(|s| s.0));
            assert!(p.zip(q).is_none_or(|(p, q)| p.distance(q) < 1e-5));
        }
        a.lights_at(2.5, &mut x);
        b.lights_at(2.5, &mut y);
        assert_eq!(x, y);
        assert_ne!(x[0], lights[0], "the point light moved");
        assert_eq!(x[1], lights[1], "the directional light stays");
    }

    #[test]
    fn animated_lights_put_the_still_ones_after_the_moving_ones() {
        let still = vec![Light::directional(Vec3::NEG_Y, Vec3::ONE, 0.5)];
        let moving = vec![Light::point(Vec3::ZERO, 2.0, Vec3::ONE, 1.0); 3];
        let mut lights = AnimatedLights::new(still.clone(), moving, 4);
        assert_eq!((lights.len(), lights.moving_len()), (4, 3));
        let frame = lights.at(1.0).to_vec();
        assert_eq!(frame.len(), 4);
        assert_eq!(frame[3], still[0]);
        lights.set_moving(Vec::new(), 4);
        assert_eq!(lights.at(1.0), &still[..]);
    }
}
