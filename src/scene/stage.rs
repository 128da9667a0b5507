//! A stage for animated frames: a scene whose own lights stay still, with a field of random
//! lights that move over it. The stress binary and the web page both draw one.

use crate::render::config::Brdf;
use crate::scene::animation::AnimatedLights;
use crate::scene::generated;
use crate::scene::light::Light;
use crate::scene::model::Scene;

/// Where a stage's random lights go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LightSpread {
    /// The benchmarks' field: ranges of 2 to 6 units, for the built-in scenes.
    Benchmark,
    /// Ranges scaled to the scene's bounds, for scenes from files.
    Scaled,
}

impl LightSpread {
    /// Adds `count` seeded random lights to `scene`, in the units of `brdf`'s lights
    /// ([`Light::photometric_from_phong`] under the metallic-roughness model).
    pub fn add(self, scene: &mut Scene, count: usize, seed: u64, brdf: Brdf) {
        let first = scene.lights.len();
        match self {
            Self::Benchmark => generated::add_random_lights(scene, count, seed),
            Self::Scaled => generated::add_scaled_lights(scene, count, seed),
        }
        if brdf == Brdf::Pbr {
            for light in &mut scene.lights[first..] {
                *light = light.photometric_from_phong();
            }
        }
    }
}

/// A scene without its lights, and its lights: its own (still) and the random ones (moving).
#[derive(Debug, Clone)]
pub struct Stage {
    pub scene: Scene,
    pub lights: AnimatedLights,
    spread: LightSpread,
    seed: u64,
    brdf: Brdf,
}

impl Stage {
    /// The most moving lights the interactive front ends offer (the web page's control, the
    /// stress window's Up key); a stage itself takes any count the device holds.
    pub const MAX_MOVING_LIGHTS: usize = 65_536;

    /// `scene`'s own lights stay still; `count` random lights spread by `spread` move, in
    /// the units of `brdf`'s lights.
    pub fn new(mut scene: Scene, count: usize, spread: LightSpread, seed: u64, brdf: Brdf) -> Self {
        let fixed = std::mem::take(&mut scene.lights);
        let mut stage = Self {
            lights: AnimatedLights::new(fixed, Vec::new(), seed),
            scene,
            spread,
            seed,
            brdf,
        };
        stage.set_moving_count(count);
        stage
    }

    /// Replaces the moving lights with `count` new ones.
    pub fn set_moving_count(&mut self, count: usize) {
        let mut field = self.scene.clone();
        self.spread.add(&mut field, count, self.seed, self.brdf);
        self.lights.set_moving(field.lights, self.seed);
    }

    /// The units of the stage's lights: on a change of shading model the still lights are
    /// converted ([`Light::photometric_from_phong`] and its inverse), so they light about as
    /// brightly as before, and the moving field is drawn again in the new units.
    pub fn set_brdf(&mut self, brdf: Brdf) {
        if brdf == self.brdf {
            return;
        }
        self.lights.map_fixed(match brdf {
            Brdf::Pbr => Light::photometric_from_phong,
            Brdf::Phong => Light::phong_from_photometric,
        });
        self.brdf = brdf;
        self.set_moving_count(self.lights.moving_len());
    }

    /// Every light, still and moving.
    pub fn light_count(&self) -> usize {
        self.lights.len()
    }

    /// Every light at `t` seconds (a buffer reused from frame to frame).
    pub fn lights_at(&mut self, t: f32) -> &[Light] {
        self.lights.at(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scene_lights_stay_still_and_the_field_moves() {
        let mut scene = generated::boxes();
        generated::add_random_lights(&mut scene, 3, 1);
        let mut stage = Stage::new(scene, 10, LightSpread::Benchmark, 7, Brdf::Phong);
        assert!(stage.scene.lights.is_empty());
        assert_eq!(stage.light_count(), 13);
        let at_start: Vec<Light> = stage.lights_at(0.0).to_vec();
        let later = stage.lights_at(5.0);
        assert_eq!(&later[10..], &at_start[10..], "the scene's own lights stay");
        assert_ne!(&later[..10], &at_start[..10], "the field moves");
        stage.set_moving_count(70_000);
        assert_eq!(stage.light_count(), 70_003);
    }

    #[test]
    fn a_change_of_model_converts_every_light_and_back() {
        let mut scene = generated::boxes();
        generated::add_random_lights(&mut scene, 3, 1);
        let mut stage = Stage::new(scene, 10, LightSpread::Benchmark, 7, Brdf::Phong);
        let phong: Vec<Light> = stage.lights_at(0.0).to_vec();
        stage.set_brdf(Brdf::Pbr);
        let pbr: Vec<Light> = stage.lights_at(0.0).to_vec();
        assert_eq!(pbr.len(), phong.len());
        for (a, b) in phong.iter().zip(&pbr) {
            let want = a.photometric_from_phong().intensity;
            assert!((b.intensity - want).abs() <= want * 1e-6, "{b:?} for {a:?}");
        }
        stage.set_brdf(Brdf::Phong);
        for (a, b) in phong.iter().zip(stage.lights_at(0.0)) {
            assert!((a.intensity - b.intensity).abs() <= a.intensity * 1e-5);
        }
    }
}
