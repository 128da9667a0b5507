//! Scenes and comparisons shared by the tests that hold tiled shading to brute force, on
//! lavapipe (`tiled_vs_brute.rs`) and SwiftShader (`swiftshader.rs`).

use glam::{Quat, Vec3};
use tilelight::gpu::GpuContext;
use tilelight::render::{Brdf, Culling, Msaa, RenderOptions, ShadingMode, TileSize};
use tilelight::scene::generated;
use tilelight::{Light, Scene};

use super::{config, f16_ulps, render_at, save_for_review, Frame};

// Not a multiple of any tile size: edge tiles are partial in both directions.
pub const WIDTH: u32 = 333;
pub const HEIGHT: u32 = 197;

/// Tiled must be the brute-force image bit for bit: both drivers give 0 ULP in every
/// comparison, so any difference fails, naming the worst pixel. Returns the channels compared.
pub fn compare(name: &str, tiled: &Frame, brute: &Frame) -> usize {
    let mut worst = (0, 0usize);
    let mut differing = 0;
    for (i, (a, b)) in tiled.hdr.bits.iter().zip(&brute.hdr.bits).enumerate() {
        for c in 0..4 {
            let d = f16_ulps(a[c], b[c]);
            if d > 0 {
                differing += 1;
            }
            if d > worst.0 {
                worst = (d, i);
            }
        }
    }
    if worst.0 > 0 {
        let tiled_path = save_for_review(&format!("{name}-tiled"), &tiled.image);
        let brute_path = save_for_review(&format!("{name}-brute"), &brute.image);
        let (x, y) = (worst.1 as u32 % WIDTH, worst.1 as u32 / WIDTH);
        panic!(
            "{name}: tiled differs from brute force by {} ULP at pixel ({x}, {y}): {:?} vs {:?}; \
             {differing} channels differ; images: {} and {}",
            worst.0,
            tiled.hdr.pixel(x, y),
            brute.hdr.pixel(x, y),
            tiled_path.display(),
            brute_path.display()
        );
    }
    tiled.hdr.bits.len() * 4
}

pub fn brute(gpu: &GpuContext, scene: &Scene, msaa: Msaa) -> Frame {
    brute_under(gpu, scene, msaa, Brdf::Phong)
}

/// The brute-force frame under shading model `brdf`.
pub fn brute_under(gpu: &GpuContext, scene: &Scene, msaa: Msaa, brdf: Brdf) -> Frame {
    let options = RenderOptions {
        mode: ShadingMode::BruteForce,
        brdf,
        ..Default::default()
    };
    render_at(
        gpu,
        scene,
        config(WIDTH, HEIGHT, TileSize::Px16, msaa),
        &options,
    )
}

pub fn tiled(
    gpu: &GpuContext,
    scene: &Scene,
    tile: TileSize,
    culling: Culling,
    msaa: Msaa,
) -> Frame {
    tiled_under(gpu, scene, (tile, culling, msaa), Brdf::Phong)
}

/// The tiled frame of one culling variant under shading model `brdf`.
pub fn tiled_under(
    gpu: &GpuContext,
    scene: &Scene,
    (tile, culling, msaa): (TileSize, Culling, Msaa),
    brdf: Brdf,
) -> Frame {
    let options = RenderOptions {
        culling,
        brdf,
        ..Default::default()
    };
    render_at(gpu, scene, config(WIDTH, HEIGHT, tile, msaa), &options)
}

/// Every culling variant of `scene` at `tile` against one brute-force frame of `brute`'s
/// sample count.
pub fn every_variant_equals(
    gpu: &GpuContext,
    name: &str,
    scene: &Scene,
    tile: TileSize,
    msaa: Msaa,
    brute: &Frame,
) {
    every_variant_equals_under(gpu, name, scene, (tile, msaa), Brdf::Phong, brute);
}

/// Every culling variant of `scene` under `brdf` against brute force, at one sample and four,
/// 16-pixel tiles.
pub fn every_variant_equals_at_both_sample_counts(
    gpu: &GpuContext,
    name: &str,
    scene: &Scene,
    brdf: Brdf,
) {
    for msaa in Msaa::ALL {
        let reference = brute_under(gpu, scene, msaa, brdf);
        every_variant_equals_under(gpu, name, scene, (TileSize::Px16, msaa), brdf, &reference);
    }
}

/// [`every_variant_equals`] under shading model `brdf` (`brute` shaded under it too).
pub fn every_variant_equals_under(
    gpu: &GpuContext,
    name: &str,
    scene: &Scene,
    (tile, msaa): (TileSize, Msaa),
    brdf: Brdf,
    brute: &Frame,
) {
    for culling in Culling::ALL {
        let frame = tiled_under(gpu, scene, (tile, culling, msaa), brdf);
        let name = format!(
            "{name}-{}-{}-msaa{}",
            brdf.name(),
            culling.name(),
            msaa.name()
        );
        let channels = compare(&name, &frame, brute);
        println!("{name}, {}px: {channels} channels identical", tile.pixels());
    }
}

pub fn seeded_scene(seed: u64, lights: usize) -> Scene {
    let mut scene = generated::builtin("grid", lights, seed).unwrap();
    // A different camera for every seed: orbit and raise the eye around the target.
    let orbit = Quat::from_rotation_y(seed as f32 * 1.3);
    scene.camera.eye = orbit * scene.camera.eye + Vec3::Y * (seed % 3) as f32 * 4.0;
    // Directional lights are never culled: mix two in among the point and spot lights.
    scene.lights.insert(
        lights / 3,
        Light::directional(Vec3::new(-0.3, -1.0, -0.2), Vec3::new(1.0, 0.9, 0.8), 0.3),
    );
    scene.lights.push(Light::directional(
        Vec3::new(0.5, -0.4, 0.7),
        Vec3::new(0.2, 0.3, 1.0),
        0.2,
    ));
    scene
}

/// The point at pixel (x, y) of a `WIDTH` x `HEIGHT` frame, `depth` in front of the eye.
pub fn unproject(camera: &tilelight::Camera, x: f32, y: f32, depth: f32) -> Vec3 {
    let aspect = WIDTH as f32 / HEIGHT as f32;
    let inverse = (camera.projection(aspect) * camera.view()).inverse();
    let ndc = glam::Vec2::new(2.0 * x / WIDTH as f32 - 1.0, 1.0 - 2.0 * y / HEIGHT as f32);
    let far = inverse.project_point3(ndc.extend(0.5));
    camera.eye + (far - camera.eye).normalize() * depth
}

/// Lights where screen-space binning is easiest to get wrong: containing the eye, straddling
/// the near plane, behind the camera, centred exactly on tile and coarse-tile borders, and a
/// spot pointing straight at the eye.
pub fn edge_case_scene() -> Scene {
    let mut scene = generated::grid();
    let camera = scene.camera;
    let forward = (camera.target - camera.eye).normalize();
    let color = Vec3::new(1.0, 0.8, 0.6);
    let mut lights = vec![
        // Contains the eye.
        Light::point(camera.eye + Vec3::new(0.3, -0.2, 0.1), 6.0, color, 2.0),
        // Centre just behind the near plane, reaching well in front of it.
        Light::point(camera.eye + forward * (camera.near * 0.5), 4.0, color, 1.5),
        // Straddles the near plane off to the side.
        Light::point(
            camera.eye + forward * camera.near + Vec3::new(2.0, -1.0, 0.0),
            3.0,
            color,
            1.5,
        ),
        // Behind the camera: must reach nothing it is culled for, and must not be lost.
        Light::point(camera.eye - forward * 3.0, 2.5, color, 3.0),
        Light::point(
            camera.eye - forward * 1.0 + Vec3::new(0.0, -2.0, 0.0),
            5.0,
            color,
            3.0,
        ),
        // A spot at the target pointing straight at the eye, and one from the eye forwards.
        Light::spot(
            camera.target,
            camera.eye - camera.target,
            40.0,
            0.2,
            0.35,
            color,
            4.0,
        ),
        Light::spot(camera.eye, forward, 60.0, 0.3, 0.6, color, 3.0),
    ];
    // Centred on tile borders (multiples of 8 and 16 pixels) and coarse-tile borders (64),
    // on the ground and in the air, small and large.
    for (i, &(x, y)) in [
        (64.0, 64.0),
        (128.0, 64.0),
        (16.0, 48.0),
        (192.0, 128.0),
        (320.0, 192.0),
        (256.0, 0.0),
    ]
    .iter()
    .enumerate()
    {
        for (j, depth) in [8.0, 20.0, 45.0].into_iter().enumerate() {
            let range = [0.5, 2.0, 7.0][(i + j) % 3];
            lights.push(Light::point(
                unproject(&camera, x, y, depth),
                range,
                color,
                1.0,
            ));
        }
    }
    scene.lights = lights;
    scene
}
