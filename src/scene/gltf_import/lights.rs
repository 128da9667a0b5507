//! KHR_lights_punctual lights, placed by their nodes.

use glam::{Mat4, Vec3};

use crate::scene::gltf_import::importer::Importer;
use crate::scene::light::Light;

impl Importer<'_> {
    pub(super) fn light(&self, light: &gltf::khr_lights_punctual::Light, world: Mat4) -> Light {
        use gltf::khr_lights_punctual::Kind;
        let position = world.transform_point3(Vec3::ZERO);
        // Lights shine down their node's -Z axis.
        let direction = world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
        let color = Vec3::from(light.color());
        let intensity = light.intensity();
        let range = light
            .range()
            .or(self.options.default_light_range)
            .unwrap_or_else(|| 16.0 * intensity.max(0.0).sqrt());
        // A file's lights are its author's: they cast shadows, as in every glTF viewer.
        let light = match light.kind() {
            Kind::Directional => Light::directional(direction, color, intensity),
            Kind::Point => Light::point(position, range, color, intensity),
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => Light::spot(
                position,
                direction,
                range,
                inner_cone_angle,
                outer_cone_angle,
                color,
                intensity,
            ),
        };
        light.casting_shadow()
    }
}
