//! Scenes with alpha-blended panes, shared by the tests of the transparent pass on lavapipe
//! (`transparency.rs`, `tiled_vs_brute.rs`) and SwiftShader (`swiftshader.rs`).

use std::f32::consts::FRAC_PI_2;

use glam::{Mat4, Quat, Vec3};
use tilelight::render::constants::CLUSTER_SLICES;
use tilelight::scene::{generated, AlphaMode, LightKind, Material, Mesh};
use tilelight::{Camera, Light, Scene};

/// The camera of every glass scene: on +z, looking at the wall's centre.
pub const EYE: Vec3 = Vec3::new(0.0, 1.0, 18.0);

/// An alpha-blended material of `colour` and `alpha`.
pub fn glass(colour: Vec3, alpha: f32) -> Material {
    Material {
        name: format!("glass {colour} {alpha}"),
        base_alpha: alpha,
        alpha_mode: AlphaMode::Blend,
        ..Material::new(colour, 64.0, 0.8)
    }
}

/// A `width` x `height` rectangle at `at` facing +z (turned by `turn` about the y axis), of
/// `material`.
pub fn add_pane(
    scene: &mut Scene,
    at: Vec3,
    (width, height): (f32, f32),
    turn: f32,
    material: usize,
) {
    let mesh = scene.add_mesh(Mesh::plane(1.0));
    let rotation = Quat::from_rotation_y(turn) * Quat::from_rotation_x(FRAC_PI_2);
    let transform =
        Mat4::from_scale_rotation_translation(Vec3::new(width, 1.0, height), rotation, at);
    scene.add_instance(mesh, material, transform);
}

/// A lit grey wall at z = 0 filling the view, and nothing else.
pub fn wall() -> Scene {
    let mut scene = Scene::new(Camera::look_at(EYE, Vec3::new(0.0, 1.0, 0.0)));
    let grey = scene.add_material(Material::new(Vec3::splat(0.7), 16.0, 0.4));
    add_pane(
        &mut scene,
        Vec3::new(0.0, 1.0, 0.0),
        (60.0, 40.0),
        0.0,
        grey,
    );
    scene.ambient = Vec3::splat(0.05);
    scene
}

/// The wall with panes at several depths in front of it: overlapping tinted panes at z = 2,
/// 4 and 6, one turned 60 degrees so it crosses many froxel depth slices, a double-sided
/// glass box (its back faces shade too), and `lights` seeded lights between the panes and
/// the wall, among the panes and in front of them.
pub fn panes(lights: usize, seed: u64) -> Scene {
    let mut scene = wall();
    let tints = [
        (Vec3::new(0.9, 0.2, 0.2), 0.5),
        (Vec3::new(0.2, 0.8, 0.3), 0.35),
        (Vec3::new(0.2, 0.4, 0.9), 0.6),
    ];
    for (k, &(colour, alpha)) in tints.iter().enumerate() {
        let material = scene.add_material(glass(colour, alpha));
        let x = k as f32 * 1.5 - 1.5;
        let y = 1.5 - k as f32 * 0.8;
        add_pane(
            &mut scene,
            Vec3::new(x, y, 2.0 + 2.0 * k as f32),
            (4.0, 3.0),
            0.0,
            material,
        );
    }
    let clear = scene.add_material(glass(Vec3::new(0.8, 0.8, 0.9), 0.25));
    add_pane(
        &mut scene,
        Vec3::new(-5.0, 1.0, 4.0),
        (3.0, 12.0),
        60f32.to_radians(),
        clear,
    );
    let mut box_glass = glass(Vec3::new(0.9, 0.8, 0.3), 0.4);
    box_glass.double_sided = true;
    let box_material = scene.add_material(box_glass);
    let cube = scene.add_mesh(Mesh::cuboid(Vec3::splat(2.0)));
    let spin = Quat::from_rotation_y(0.6) * Quat::from_rotation_x(0.3);
    scene.add_instance(
        cube,
        box_material,
        Mat4::from_rotation_translation(spin, Vec3::new(4.5, -1.5, 5.0)),
    );
    scene.lights.extend(
        generated::LightField {
            min: Vec3::new(-10.0, -5.0, 0.2),
            max: Vec3::new(10.0, 7.0, 10.0),
            range: (2.0, 6.0),
            spot_fraction: 0.25,
            intensity: 1.0,
        }
        .with_exposure_for(lights)
        .generate(lights, seed),
    );
    scene.lights.push(Light::directional(
        Vec3::new(0.2, -0.5, -1.0),
        Vec3::ONE,
        0.15,
    ));
    scene
}

/// A pane facing the eye `distance` from it across the middle of the view, `size` square.
pub fn centre_pane(scene: &mut Scene, distance: f32, size: f32, material: Material) {
    let material = scene.add_material(material);
    add_pane(
        scene,
        Vec3::new(0.0, 1.0, EYE.z - distance),
        (size, size),
        0.0,
        material,
    );
}

/// The wall behind a pane 12 units from the eye, without and with a light between them: 6
/// units from the eye, 2 in front of the wall, it lights the wall behind the pane and only the
/// pane's back, which faces away from the eye.
pub fn light_between_pane_and_wall() -> (Scene, Scene) {
    let mut dark = wall();
    centre_pane(&mut dark, 12.0, 4.0, glass(Vec3::new(0.3, 0.6, 0.9), 0.5));
    let mut lit = dark.clone();
    lit.lights
        .push(Light::point(Vec3::new(0.0, 1.0, 2.0), 3.0, Vec3::ONE, 2.0));
    (dark, lit)
}

/// The same pane, without and with a light one unit in front of it and five from the wall:
/// its range reaches the pane only.
pub fn light_in_front_of_pane() -> (Scene, Scene) {
    let mut dark = wall();
    centre_pane(&mut dark, 12.0, 4.0, glass(Vec3::new(0.9, 0.9, 0.9), 0.5));
    let mut lit = dark.clone();
    lit.lights
        .push(Light::point(Vec3::new(0.0, 1.0, 7.0), 1.5, Vec3::ONE, 2.0));
    (dark, lit)
}

/// The panes, and one more over the whole screen 3 units from the eye.
pub fn whole_screen_pane() -> Scene {
    let mut scene = panes(200, 11);
    centre_pane(&mut scene, 3.0, 100.0, glass(Vec3::new(0.6, 0.7, 0.8), 0.3));
    scene
}

/// The panes, and small panes facing the eye on every froxel depth boundary between 4 and 17
/// units from it, and a hair either side of each.
pub fn froxel_boundary_panes() -> Scene {
    let mut scene = panes(300, 3);
    let camera = scene.camera;
    let slices = CLUSTER_SLICES as f32;
    let slice_start = |k: u32| camera.near * (camera.far / camera.near).powf(k as f32 / slices);
    let boundaries: Vec<f32> = (0..CLUSTER_SLICES)
        .map(slice_start)
        .filter(|&d| d > 4.0 && d < 17.0)
        .collect();
    assert!(boundaries.len() >= 3, "{boundaries:?}");
    for (k, &d) in boundaries.iter().enumerate() {
        for (j, nudge) in [-1e-4f32, 0.0, 1e-4].into_iter().enumerate() {
            let material = scene.add_material(glass(Vec3::new(0.8, 0.5, 0.3), 0.2));
            let x = (k as f32 - 1.0) * 2.5 + j as f32 * 0.6;
            let at = Vec3::new(x, 1.0 + j as f32 * 0.5, EYE.z - d * (1.0 + nudge));
            add_pane(&mut scene, at, (1.5, 1.5), 0.0, material);
        }
    }
    scene
}

/// The panes under the point lights of a 2100-light field, each given a range of 1000 so that
/// every one reaches every froxel up to the far plane: longer lists than any cap.
pub fn lights_on_every_froxel() -> Scene {
    let mut scene = panes(0, 0);
    scene.lights = panes(2100, 5)
        .lights
        .into_iter()
        .filter_map(|mut light| match &mut light.kind {
            LightKind::Point { range, .. } => {
                *range = 1000.0;
                light.intensity = 1.5e-3;
                Some(light)
            }
            _ => None,
        })
        .collect();
    scene
}
