//! Tiled shading must equal the brute-force reference: culling is conservative, no tile list
//! overflows, and the light order is the same, so the HDR output is expected bit-identical
//! (one unit in the last place of Rgba16Float is allowed).

mod common;

use common::{f16_ulps, gpu, mode, render, save_for_review, Frame};
use glam::{Quat, Vec3};
use tilelight::gpu::GpuContext;
use tilelight::render::{ShadingMode, TileSize};
use tilelight::scene::generated;
use tilelight::{Light, Scene};

// Not a multiple of any tile size: edge tiles are partial in both directions.
const WIDTH: u32 = 333;
const HEIGHT: u32 = 197;

/// The largest ULP difference over all channels, and how many channels differ at all.
fn compare(name: &str, tiled: &Frame, brute: &Frame) -> (u32, usize) {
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
    if worst.0 > 1 {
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
    (worst.0, differing)
}

fn shade(gpu: &GpuContext, scene: &Scene, tile: TileSize, shading: ShadingMode) -> Frame {
    render(gpu, scene, WIDTH, HEIGHT, tile, &mode(shading))
}

fn seeded_scene(seed: u64, lights: usize) -> Scene {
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

#[test]
fn tiled_equals_brute_force_on_seeded_random_scenes() {
    let gpu = gpu();
    for seed in 1..=5 {
        let scene = seeded_scene(seed, 2000 + seed as usize * 37);
        let tiled = shade(&gpu, &scene, TileSize::Px16, ShadingMode::Tiled);
        let brute = shade(&gpu, &scene, TileSize::Px16, ShadingMode::BruteForce);
        let (ulps, differing) = compare(&format!("seed-{seed}"), &tiled, &brute);
        println!(
            "seed {seed}: {} lights, max {ulps} ULP, {differing} channels differ",
            scene.lights.len()
        );
        // Culling did real work: the mean tile shades far fewer lights than exist.
        let (mean, _) = tiled.tile_stats.mean_max();
        assert!(
            mean < scene.lights.len() as f64 / 4.0,
            "seed {seed}: culling kept {mean:.0} of {} lights per tile",
            scene.lights.len()
        );
    }
}

#[test]
fn tiled_equals_brute_force_when_every_light_covers_every_tile() {
    let gpu = gpu();
    let mut scene = generated::grid();
    let mut field = generated::LightField::for_bounds(Vec3::splat(-20.0), Vec3::splat(20.0));
    field.range = (500.0, 1000.0);
    field.intensity = 0.002;
    // More lights than the 2048-entry tile list holds: the list fills, is shaded and emptied,
    // and the last round of culling is partial.
    scene.lights = field.generate(2100, 99);
    let tiled = shade(&gpu, &scene, TileSize::Px16, ShadingMode::Tiled);
    let brute = shade(&gpu, &scene, TileSize::Px16, ShadingMode::BruteForce);
    compare("adversarial", &tiled, &brute);

    // Every tile with geometry shaded all 2100 lights: nothing was capped or dropped. Spots
    // may be culled by their cone, so count the point lights only as a lower bound.
    let points = scene
        .lights
        .iter()
        .filter(|l| matches!(l.kind, tilelight::scene::LightKind::Point { .. }))
        .count() as u32;
    let counts = &tiled.tile_stats;
    assert!(counts.has_geometry.iter().filter(|&&g| g).count() > 100);
    let tiles_with_geometry = counts
        .lights
        .iter()
        .zip(&counts.has_geometry)
        .filter(|(_, &g)| g);
    for (&count, _) in tiles_with_geometry {
        assert!(
            count >= points,
            "a tile shaded {count} lights, fewer than the {points} point lights covering it"
        );
        assert!(count <= 2100);
    }
}

#[test]
fn tiled_equals_brute_force_for_every_tile_size() {
    let gpu = gpu();
    let scene = seeded_scene(11, 600);
    let brute = shade(&gpu, &scene, TileSize::Px16, ShadingMode::BruteForce);
    for tile in TileSize::ALL {
        let tiled = shade(&gpu, &scene, tile, ShadingMode::Tiled);
        compare(&format!("tile-{}", tile.pixels()), &tiled, &brute);
        assert_eq!(tiled.tiles_x, WIDTH.div_ceil(tile.pixels()));
    }
}

#[test]
fn tiled_output_is_identical_run_to_run() {
    let gpu = gpu();
    let scene = seeded_scene(7, 1500);
    let first = shade(&gpu, &scene, TileSize::Px16, ShadingMode::Tiled);
    let second = shade(&gpu, &scene, TileSize::Px16, ShadingMode::Tiled);
    assert!(
        first.hdr.bits == second.hdr.bits,
        "two tiled renders of one scene differ"
    );
    assert_eq!(first.tile_stats, second.tile_stats);
}
