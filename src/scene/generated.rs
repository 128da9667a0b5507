//! Generated scenes for tests, benchmarks and the CLI, and a seeded random light field.

use glam::{Mat4, Quat, Vec3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg32;

use crate::error::{Error, Result};
use crate::render::config::Brdf;
use crate::scene::camera::Camera;
use crate::scene::light::Light;
use crate::scene::material::{AlphaMode, Material};
use crate::scene::mesh::Mesh;
use crate::scene::model::Scene;

/// Names accepted by [`builtin`], with a one-line description each.
pub const BUILTIN_SCENES: &[(&str, &str)] = &[
    (
        "grid",
        "ground plane with a grid of boxes, smooth spheres and faceted spheres",
    ),
    (
        "boxes",
        "the benchmark scene: ground plane and a grid of boxes of varied heights",
    ),
    (
        "glass",
        "the grid scene behind a row of tinted glass panes, with glass spheres among its objects",
    ),
    (
        "cubes",
        "the reading's photograph: a white, a red and a blue cube under white, blue and red lamps",
    ),
];

/// A built-in scene by name, with `lights` seeded random lights added to its own.
pub fn builtin(name: &str, lights: usize, seed: u64) -> Result<Scene> {
    let mut scene = match name {
        "grid" => grid(),
        "boxes" => boxes(),
        "glass" => glass(),
        "cubes" => colour_cubes(),
        _ => {
            let names: Vec<&str> = BUILTIN_SCENES.iter().map(|(n, _)| *n).collect();
            return Err(Error::UnknownScene {
                name: name.to_owned(),
                known: names.join(", "),
            });
        }
    };
    add_random_lights(&mut scene, lights, seed);
    Ok(scene)
}

/// Adds `count` seeded random point and spot lights over the scene's bounds (none for a scene
/// with no geometry), with ranges of 2 to 6 units and their intensity scaled to keep the image
/// exposed alike at any count. The built-in scenes and the benchmarks use this.
pub fn add_random_lights(scene: &mut Scene, count: usize, seed: u64) {
    if let Some((lo, hi)) = scene.bounds() {
        let field = LightField::for_bounds(lo, hi).with_exposure_for(count);
        scene.lights.extend(field.generate(count, seed));
    }
}

/// Adds `count` seeded random lights sized to the scene: ranges and the field's margins scale
/// with its bounds ([`LightField::scaled_to`]), so a 1-unit box and a 100-unit hall both come
/// out lit. The CLI uses this for files, whose units are anyone's.
pub fn add_scaled_lights(scene: &mut Scene, count: usize, seed: u64) {
    if let Some((lo, hi)) = scene.bounds() {
        let field = LightField::scaled_to(lo, hi, count).with_exposure_for(count);
        scene.lights.extend(field.generate(count, seed));
    }
}

/// A key light, a fill light and an ambient that make any model readable at first look,
/// placed from its bounds and the camera: the key above and to the left of the viewer, the
/// fill low on the other side. Both reach past the whole model and cast shadows, in the units
/// of `brdf`'s lights. None for an empty scene.
pub fn default_rig(scene: &Scene, brdf: Brdf) -> Option<(Vec<Light>, Vec3)> {
    let (lo, hi) = scene.bounds()?;
    let center = 0.5 * (lo + hi);
    let radius = (0.5 * lo.distance(hi)).max(1e-3);
    let toward_eye = (scene.camera.eye - center).normalize_or(Vec3::Z);
    let left = Vec3::Y.cross(toward_eye).normalize_or(Vec3::X);
    let place = |offset: Vec3| center + offset.normalize_or(Vec3::Y) * radius * 2.0;
    let key = place(toward_eye + Vec3::Y * 1.2 + left * 0.8);
    let fill = place(toward_eye - left * 1.2 + Vec3::Y * 0.2);
    // Ranges of 6 radii: the far side of the model still gets most of the light.
    let range = radius * 6.0;
    let lights = [
        Light::point(key, range, Vec3::ONE, 1.6).casting_shadow(),
        Light::point(fill, range, Vec3::new(0.85, 0.9, 1.0), 0.5).casting_shadow(),
    ];
    let lights = match brdf {
        Brdf::Phong => lights.to_vec(),
        Brdf::Pbr => lights.map(Light::photometric_from_phong).to_vec(),
    };
    Some((lights, Vec3::splat(0.08)))
}

/// Twelve alpha-blended square panes facing the camera, one in each cell of a 4x3 grid over
/// the frame, together covering `share` of it (at most half) at aspect ratio `aspect`: a pane
/// square to the view axis at view depth d covers side^2 / (4 d^2 tan^2(fov/2) aspect) of the
/// frame wherever it sits. They stand at 25% to 60% of the way from the eye to the target.
pub fn add_glass_panes(scene: &mut Scene, share: f32, aspect: f32) {
    let share = share.clamp(0.0, 0.5);
    if share == 0.0 {
        return;
    }
    let camera = scene.camera;
    let to_target = camera.target - camera.eye;
    let forward = to_target.normalize();
    let right = forward.cross(camera.up).normalize();
    let up = right.cross(forward);
    let tan = (camera.fov_y * 0.5).tan();
    let mesh = scene.add_mesh(Mesh::plane(1.0));
    let facing = Quat::from_rotation_arc(Vec3::Y, -forward);
    for k in 0..12 {
        let (column, row) = (k % 4, k / 4);
        let depth = to_target.length() * (0.25 + 0.35 * k as f32 / 11.0);
        let side = 2.0 * depth * tan * (aspect * share / 12.0).sqrt();
        let ndc = (
            (column as f32 + 0.5) / 2.0 - 1.0,
            1.0 - (row as f32 + 0.5) / 1.5,
        );
        let at = camera.eye
            + forward * depth
            + right * (ndc.0 * depth * tan * aspect)
            + up * (ndc.1 * depth * tan);
        let hue = k as f32 / 12.0;
        let material = scene.add_material(Material {
            name: format!("glass {k}"),
            base_alpha: 0.4,
            alpha_mode: AlphaMode::Blend,
            ..Material::new(Vec3::new(0.5 + 0.4 * hue, 0.7, 0.9 - 0.4 * hue), 64.0, 0.8)
        });
        let transform =
            Mat4::from_scale_rotation_translation(Vec3::new(side, 1.0, side), facing, at);
        scene.add_instance(mesh, material, transform);
    }
}

/// Ground plane 48 units wide and a 7x7 grid of boxes, smooth spheres and faceted spheres.
pub fn grid() -> Scene {
    let mut scene = Scene::new(Camera::look_at(
        Vec3::new(0.0, 16.0, 28.0),
        Vec3::new(0.0, 0.0, 2.0),
    ));
    let plane = scene.add_mesh(Mesh::plane(48.0));
    let cube = scene.add_mesh(Mesh::cuboid(Vec3::splat(1.6)));
    let sphere = Mesh::sphere(1.0, 32, 16);
    let faceted = scene.add_mesh(sphere.faceted());
    let smooth = scene.add_mesh(sphere);
    let floor = scene.add_material(Material::new(Vec3::splat(0.6), 16.0, 0.3));
    let palette = [
        Vec3::new(0.9, 0.9, 0.9),
        Vec3::new(0.9, 0.3, 0.2),
        Vec3::new(0.2, 0.6, 0.9),
        Vec3::new(0.9, 0.8, 0.2),
    ];
    let materials: Vec<usize> = palette
        .iter()
        .enumerate()
        .map(|(i, &c)| scene.add_material(Material::new(c, [8.0, 32.0, 64.0, 128.0][i], 1.0)))
        .collect();
    scene.add_instance(plane, floor, Mat4::IDENTITY);
    for row in 0..7 {
        for col in 0..7 {
            let at = Vec3::new((col as f32 - 3.0) * 5.0, 0.0, (row as f32 - 3.0) * 5.0);
            let (mesh, lift) = match (row + col) % 3 {
                0 => (cube, 0.8),
                1 => (smooth, 1.0),
                _ => (faceted, 1.0),
            };
            let material = materials[(row * 7 + col) % materials.len()];
            let spin = Quat::from_rotation_y((row * 7 + col) as f32 * 0.7);
            scene.add_instance(
                mesh,
                material,
                Mat4::from_rotation_translation(spin, at + Vec3::Y * lift),
            );
        }
    }
    scene
}

/// The grid scene with glass: a row of upright tinted panes (alpha 0.4 to 0.6) across the
/// middle, one turned to cross the view, and three single-sided glass spheres among the
/// objects, all alpha-blended.
pub fn glass() -> Scene {
    let mut scene = grid();
    let pane = scene.add_mesh(Mesh::plane(1.0));
    let tints = [
        (Vec3::new(0.95, 0.2, 0.15), 0.55),
        (Vec3::new(0.2, 0.9, 0.3), 0.45),
        (Vec3::new(0.15, 0.35, 0.95), 0.6),
        (Vec3::new(0.95, 0.8, 0.15), 0.4),
        (Vec3::new(0.75, 0.25, 0.9), 0.55),
    ];
    // Upright: the plane's +Y normal turned to +Z, towards the camera.
    let upright = Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
    for (k, &(colour, alpha)) in tints.iter().enumerate() {
        let material = scene.add_material(Material {
            name: format!("glass pane {k}"),
            base_alpha: alpha,
            alpha_mode: AlphaMode::Blend,
            double_sided: true,
            ..Material::new(colour, 96.0, 0.9)
        });
        let turn = Quat::from_rotation_y(if k == 3 { 0.9 } else { 0.0 });
        let at = Vec3::new((k as f32 - 2.0) * 7.0, 2.0, 5.0 + (k % 2) as f32 * 1.5);
        let transform =
            Mat4::from_scale_rotation_translation(Vec3::new(5.0, 1.0, 4.0), turn * upright, at);
        scene.add_instance(pane, material, transform);
    }
    let ball = scene.add_mesh(Mesh::sphere(1.4, 32, 16));
    let clear = scene.add_material(Material {
        name: "glass sphere".into(),
        base_alpha: 0.3,
        alpha_mode: AlphaMode::Blend,
        ..Material::new(Vec3::new(0.8, 0.9, 1.0), 128.0, 1.0)
    });
    for at in [
        Vec3::new(-7.5, 1.4, 12.0),
        Vec3::new(2.5, 1.4, 10.0),
        Vec3::new(10.0, 1.4, -5.0),
    ] {
        scene.add_instance(ball, clear, Mat4::from_translation(at));
    }
    scene
}

/// The benchmark scene: a 96-unit ground plane and a 12x12 grid of boxes of varied heights,
/// seen from high up so the whole floor is in view. Lights spread over its footprint (ranges
/// 2 to 6), so at 1024 lights only a few reach each point, as in a large many-light level.
/// Deterministic: no randomness in the geometry.
pub fn boxes() -> Scene {
    let mut scene = Scene::new(Camera::look_at(
        Vec3::new(0.0, 62.0, 70.0),
        Vec3::new(0.0, 0.0, 4.0),
    ));
    let plane = scene.add_mesh(Mesh::plane(96.0));
    let cube = scene.add_mesh(Mesh::cuboid(Vec3::ONE));
    let floor = scene.add_material(Material::new(Vec3::splat(0.6), 16.0, 0.3));
    let block = scene.add_material(Material::new(Vec3::splat(0.85), 48.0, 0.8));
    scene.add_instance(plane, floor, Mat4::IDENTITY);
    for row in 0..12 {
        for col in 0..12 {
            let height = 1.0 + ((row * 3 + col * 5) % 4) as f32;
            let at = Vec3::new(
                (col as f32 - 5.5) * 7.5,
                height * 0.5,
                (row as f32 - 5.5) * 7.5,
            );
            scene.add_instance(
                cube,
                block,
                Mat4::from_scale_rotation_translation(
                    Vec3::new(2.5, height, 2.5),
                    Quat::IDENTITY,
                    at,
                ),
            );
        }
    }
    scene
}

/// The reading's photograph of three cubes: a white cube under a white lamp, a red cube under
/// a blue lamp and a blue cube under a red lamp. With zero ambient the last two render black.
pub fn colour_cubes() -> Scene {
    let mut scene = Scene::new(Camera::look_at(
        Vec3::new(0.0, 4.5, 9.0),
        Vec3::new(0.0, 0.6, 0.0),
    ));
    scene.ambient = Vec3::ZERO;
    let cube = scene.add_mesh(Mesh::cuboid(Vec3::splat(1.6)));
    let plane = scene.add_mesh(Mesh::plane(30.0));
    let floor = scene.add_material(Material::new(Vec3::splat(0.5), 8.0, 0.2));
    scene.add_instance(plane, floor, Mat4::IDENTITY);
    let cubes = [
        (-3.0, Vec3::ONE, Vec3::ONE),
        (0.0, Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 1.0)),
        (3.0, Vec3::new(0.0, 0.0, 1.0), Vec3::new(1.0, 0.0, 0.0)),
    ];
    for (x, surface, lamp) in cubes {
        let material = scene.add_material(Material::new(surface, 32.0, 0.0));
        scene.add_instance(
            cube,
            material,
            Mat4::from_rotation_translation(Quat::from_rotation_y(0.6), Vec3::new(x, 0.8, 0.0)),
        );
        // A lamp above each cube, its cone wide enough to light the cube and little else.
        scene.lights.push(Light::spot(
            Vec3::new(x, 4.0, 1.5),
            Vec3::new(0.0, -1.0, -0.4),
            9.0,
            12f32.to_radians(),
            22f32.to_radians(),
            lamp,
            3.0,
        ));
    }
    scene
}

/// Parameters of a seeded random field of point and spot lights.
#[derive(Debug, Clone, PartialEq)]
pub struct LightField {
    /// Light positions are drawn uniformly from this box.
    pub min: Vec3,
    pub max: Vec3,
    /// Ranges are drawn uniformly from `range.0..range.1`.
    pub range: (f32, f32),
    /// Fraction of spot lights (the rest are point lights).
    pub spot_fraction: f32,
    pub intensity: f32,
}

impl LightField {
    /// A field over the footprint of `lo..hi`, from just above the floor to a little above
    /// the tallest object, with ranges of 2 to 6 units and a quarter of the lights spots.
    pub fn for_bounds(lo: Vec3, hi: Vec3) -> Self {
        Self {
            min: Vec3::new(lo.x, lo.y + 0.25, lo.z),
            max: Vec3::new(hi.x, lo.y + (hi.y - lo.y).max(1.0) + 1.5, hi.z),
            range: (2.0, 6.0),
            spot_fraction: 0.25,
            intensity: 1.0,
        }
    }

    /// A field sized to the scene `lo..hi` for `count` lights: positions over the bounds grown
    /// by a twentieth of their size, and ranges of 0.5 to 1.5 times the radius at which four
    /// lights reach an average point, within 2% to 50% of the bounds' diagonal.
    pub fn scaled_to(lo: Vec3, hi: Vec3, count: usize) -> Self {
        let size = (hi - lo).max(Vec3::splat(1e-3));
        let margin = size.max_element() * 0.05;
        let (min, max) = (lo - Vec3::splat(margin), hi + Vec3::splat(margin));
        let volume = (max - min).element_product();
        let diagonal = size.length();
        // count x (4/3 pi r^3) / volume = 4
        let radius = (3.0 * volume / (std::f32::consts::PI * count.max(1) as f32)).cbrt();
        let radius = radius.clamp(diagonal * 0.02, diagonal * 0.5);
        Self {
            min,
            max,
            range: (radius * 0.5, radius * 1.5),
            spot_fraction: 0.25,
            intensity: 1.0,
        }
    }

    /// Lights that reach an average point of the field: count x the mean range-sphere volume
    /// over the field's volume.
    pub fn expected_overlap(&self, count: usize) -> f32 {
        let (a, b) = self.range;
        // E[r^3] for r uniform in a..b.
        let mean_cube = (b.powi(4) - a.powi(4)) / (4.0 * (b - a).max(f32::EPSILON));
        let sphere = 4.0 / 3.0 * std::f32::consts::PI * mean_cube;
        let size = (self.max - self.min).max(Vec3::splat(0.1));
        count as f32 * sphere / (size.x * size.y * size.z)
    }

    /// Scales the intensity so that about three lights' worth of full-intensity light reach an
    /// average point whatever the count: images stay exposed alike from 16 to 65,536 lights.
    pub fn with_exposure_for(mut self, count: usize) -> Self {
        self.intensity = (3.0 / self.expected_overlap(count).max(1e-6)).min(1.0);
        self
    }

    /// `count` lights from `seed`; the same seed always gives the same lights (PCG32 is a
    /// portable, versioned generator).
    pub fn generate(&self, count: usize, seed: u64) -> Vec<Light> {
        let mut rng = Pcg32::seed_from_u64(seed);
        (0..count)
            .map(|_| {
                let position = Vec3::new(
                    rng.random_range(self.min.x..=self.max.x),
                    rng.random_range(self.min.y..=self.max.y),
                    rng.random_range(self.min.z..=self.max.z),
                );
                let range = rng.random_range(self.range.0..=self.range.1);
                let color = hue(rng.random::<f32>());
                if rng.random::<f32>() < self.spot_fraction {
                    let tilt = rng.random_range(0.0..0.6f32);
                    let spin = rng.random_range(0.0..std::f32::consts::TAU);
                    let direction = Vec3::new(
                        tilt.sin() * spin.cos(),
                        -tilt.cos(),
                        tilt.sin() * spin.sin(),
                    );
                    let outer = rng.random_range(20f32..50.0).to_radians();
                    let inner = outer * rng.random_range(0.3..0.9);
                    Light::spot(
                        position,
                        direction,
                        range,
                        inner,
                        outer,
                        color,
                        self.intensity,
                    )
                } else {
                    Light::point(position, range, color, self.intensity)
                }
            })
            .collect()
    }
}

/// A saturated colour for hue `h` in 0..1, with a little white so no channel is exactly zero.
fn hue(h: f32) -> Vec3 {
    let f = |n: f32| {
        let k = (n + h * 6.0) % 6.0;
        1.0 - (k.min(4.0 - k).clamp(0.0, 1.0))
    };
    Vec3::new(f(5.0), f(3.0), f(1.0)) * 0.85 + Vec3::splat(0.15)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn light_fields_are_seeded_and_inside_their_box() {
        let field = LightField::for_bounds(Vec3::splat(-4.0), Vec3::splat(4.0));
        let lights = field.generate(200, 9);
        assert_eq!(lights, field.generate(200, 9));
        assert_ne!(lights, field.generate(200, 10));
        assert_eq!(
            crate::scene::light::validate_lights(&lights).map_err(|e| e.to_string()),
            Ok(())
        );
        let spots = lights
            .iter()
            .filter(|l| matches!(l.kind, crate::scene::light::LightKind::Spot { .. }))
            .count();
        assert!((25..=75).contains(&spots), "{spots} spots of 200");
        for light in &lights {
            let (crate::scene::light::LightKind::Point { position, range }
            | crate::scene::light::LightKind::Spot {
                position, range, ..
            }) = light.kind
            else {
                panic!("a directional light in a field");
            };
            assert!(position.cmpge(field.min).all() && position.cmple(field.max).all());
            assert!((2.0..=6.0).contains(&range));
        }
    }

    #[test]
    fn scaled_fields_follow_the_scene_size() {
        let small = LightField::scaled_to(Vec3::ZERO, Vec3::ONE, 64);
        let large = LightField::scaled_to(Vec3::ZERO, Vec3::splat(100.0), 64);
        assert!((large.range.1 / small.range.1 - 100.0).abs() < 1e-2);
        // Four lights reach an average point of the field, whatever its size.
        for field in [&small, &large] {
            let overlap = field.expected_overlap(64);
            assert!((3.0..=7.0).contains(&overlap), "overlap {overlap}");
        }
    }

    #[test]
    fn the_default_rig_surrounds_the_model() {
        let scene = colour_cubes();
        let (lights, ambient) = default_rig(&scene, Brdf::Phong).expect("a rig");
        assert_eq!(lights.len(), 2);
        assert!(ambient.min_element() > 0.0);
        let (lo, hi) = scene.bounds().unwrap();
        for light in &lights {
            let crate::scene::light::LightKind::Point { position, range } = light.kind else {
                panic!("the rig has point lights");
            };
            assert!(position.distance(hi) < range && position.distance(lo) < range);
        }
        assert!(default_rig(&Scene::new(scene.camera), Brdf::Phong).is_none());
    }
}
