//! Scenes for the metallic-roughness model: flat boxes of a metal, a smooth and a rough
//! dielectric on a rough floor (flat faces, so a ray caster meets exactly the rasterised
//! geometry), and the photometric form of any Phong scene.

use glam::{Mat4, Quat, Vec3};
use tilelight::scene::{Camera, Material, Mesh};
use tilelight::{Light, Scene};

/// One box of [`metal_and_dielectrics`]: centre, size, turn about +y (radians), material.
#[derive(Debug, Clone, Copy)]
pub struct BoxSpec {
    pub centre: Vec3,
    pub size: Vec3,
    pub turn: f32,
    pub base_color: Vec3,
    pub metallic: f32,
    pub roughness: f32,
}

/// The floor: a square of this side at y = 0.
pub const FLOOR_SIDE: f32 = 40.0;
/// The floor's base colour and roughness (a dielectric).
pub const FLOOR: (Vec3, f32) = (Vec3::new(0.55, 0.55, 0.55), 0.85);

/// A gold metal, a smooth red dielectric and a rough blue one.
pub const BOXES: [BoxSpec; 3] = [
    BoxSpec {
        centre: Vec3::new(-2.3, 0.8, 0.0),
        size: Vec3::new(1.5, 1.6, 1.5),
        turn: 0.5,
        base_color: Vec3::new(1.0, 0.77, 0.33),
        metallic: 1.0,
        roughness: 0.3,
    },
    BoxSpec {
        centre: Vec3::new(0.0, 0.8, -0.4),
        size: Vec3::new(1.5, 1.6, 1.5),
        turn: -0.35,
        base_color: Vec3::new(0.8, 0.15, 0.1),
        metallic: 0.0,
        roughness: 0.25,
    },
    BoxSpec {
        centre: Vec3::new(2.3, 0.8, 0.0),
        size: Vec3::new(1.5, 1.6, 1.5),
        turn: 0.2,
        base_color: Vec3::new(0.15, 0.3, 0.8),
        metallic: 0.0,
        roughness: 0.7,
    },
];

/// The three boxes on the floor, seen low so the far floor is at grazing angles, lit in
/// candela and lux: a point light before each box, a spot whose cone edge crosses the floor
/// in view, and a low directional light from behind the boxes (grazing on the floor, where
/// Fresnel and the visibility term weigh most). None casts a shadow.
pub fn metal_and_dielectrics() -> Scene {
    let mut scene = Scene::new(Camera::look_at(
        Vec3::new(0.0, 1.6, 7.0),
        Vec3::new(0.0, 0.7, 0.0),
    ));
    scene.ambient = Vec3::splat(0.04);
    let floor_mesh = scene.add_mesh(Mesh::plane(FLOOR_SIDE));
    let cube = scene.add_mesh(Mesh::cuboid(Vec3::ONE));
    let floor = scene.add_material(material(FLOOR.0, 0.0, FLOOR.1));
    scene.add_instance(floor_mesh, floor, Mat4::IDENTITY);
    for b in BOXES {
        let m = scene.add_material(material(b.base_color, b.metallic, b.roughness));
        scene.add_instance(cube, m, box_transform(&b));
    }
    scene.lights = vec![
        Light::point(
            Vec3::new(-2.0, 2.2, 2.4),
            9.0,
            Vec3::new(1.0, 0.9, 0.8),
            12.0,
        ),
        Light::point(
            Vec3::new(0.6, 1.9, 2.0),
            8.0,
            Vec3::new(0.9, 0.95, 1.0),
            9.0,
        ),
        Light::point(
            Vec3::new(3.2, 2.5, 1.8),
            8.0,
            Vec3::new(1.0, 0.85, 0.7),
            10.0,
        ),
        Light::spot(
            Vec3::new(-1.0, 4.0, 3.5),
            Vec3::new(0.3, -1.0, -0.1),
            12.0,
            0.25,
            0.45,
            Vec3::new(0.6, 0.8, 1.0),
            40.0,
        ),
        Light::directional(Vec3::new(0.15, -0.2, 1.0), Vec3::new(1.0, 0.95, 0.9), 2.5),
    ];
    scene
}

/// Box `b`'s model matrix: the unit cube scaled, turned and placed.
pub fn box_transform(b: &BoxSpec) -> Mat4 {
    Mat4::from_scale_rotation_translation(b.size, Quat::from_rotation_y(b.turn), b.centre)
}

/// A metallic-roughness material (its Phong numbers from the roughness, as the importer's).
pub fn material(base_color: Vec3, metallic: f32, roughness: f32) -> Material {
    let (shininess, specular) = tilelight::scene::gltf_import::phong_from_roughness(roughness);
    Material {
        metallic,
        roughness,
        ..Material::new(base_color, shininess, specular)
    }
}

/// `scene` for the metallic-roughness model: its lights in candela and lux
/// (`Light::photometric_from_phong`), and every other material a metal of a roughness that
/// varies from material to material.
pub fn photometric(mut scene: Scene) -> Scene {
    for light in &mut scene.lights {
        *light = light.photometric_from_phong();
    }
    let count = scene.materials.len().max(1) as f32;
    for (i, m) in scene.materials.iter_mut().enumerate() {
        m.metallic = if i % 2 == 1 { 1.0 } else { 0.0 };
        m.roughness = 0.15 + 0.8 * i as f32 / count;
    }
    scene
}
