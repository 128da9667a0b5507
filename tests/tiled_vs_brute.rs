//! Tiled shading must equal the brute-force reference with every culling variant (flat,
//! binned, binned-depth, clustered), at one sample a pixel and at four: culling is
//! conservative, no tile or froxel list overflows or drops a light, the light order is the same, and at four samples both shade the same edge
//! pixels' samples and resolve them alike, so the HDR output is bit-identical.

mod common;

use common::culling::{brute, edge_case_scene, every_variant_equals, seeded_scene, tiled, WIDTH};
use common::gpu;
use glam::Vec3;
use tilelight::render::{Culling, Msaa, TileSize};
use tilelight::scene::generated;

#[test]
fn tiled_equals_brute_force_on_seeded_random_scenes() {
    let gpu = gpu();
    for seed in 1..=5 {
        let scene = seeded_scene(seed, 2000 + seed as usize * 37);
        for msaa in Msaa::ALL {
            let reference = brute(&gpu, &scene, msaa);
            let name = format!("seed-{seed}");
            every_variant_equals(&gpu, &name, &scene, TileSize::Px16, msaa, &reference);
        }
        // Culling did real work: the mean tile shades far fewer lights than exist.
        let (mean, _) = tiled(&gpu, &scene, TileSize::Px16, Culling::Binned, Msaa::X1)
            .tile_stats
            .mean_max();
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
    for msaa in Msaa::ALL {
        let reference = brute(&gpu, &scene, msaa);
        every_variant_equals(
            &gpu,
            "adversarial",
            &scene,
            TileSize::Px16,
            msaa,
            &reference,
        );
    }

    // Every tile with geometry shaded all 2100 lights: nothing was capped or dropped. Spots
    // may be culled by their cone, so count the point lights only as a lower bound.
    let points = scene
        .lights
        .iter()
        .filter(|l| matches!(l.kind, tilelight::scene::LightKind::Point { .. }))
        .count() as u32;
    let counts = &tiled(&gpu, &scene, TileSize::Px16, Culling::Binned, Msaa::X1).tile_stats;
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
    for msaa in Msaa::ALL {
        let reference = brute(&gpu, &scene, msaa);
        for tile in TileSize::ALL {
            every_variant_equals(&gpu, "tile", &scene, tile, msaa, &reference);
            let frame = tiled(&gpu, &scene, tile, Culling::Binned, msaa);
            assert_eq!(frame.tiles_x, WIDTH.div_ceil(tile.pixels()));
        }
    }
}

#[test]
fn tiled_output_is_identical_run_to_run() {
    let gpu = gpu();
    let scene = seeded_scene(7, 1500);
    let mut runs = 0;
    for (culling, msaa) in Culling::ALL
        .into_iter()
        .flat_map(|c| Msaa::ALL.map(|m| (c, m)))
    {
        runs += 1;
        let first = tiled(&gpu, &scene, TileSize::Px16, culling, msaa);
        let second = tiled(&gpu, &scene, TileSize::Px16, culling, msaa);
        assert!(
            first.hdr.bits == second.hdr.bits,
            "two {} renders of one scene at {} samples differ",
            culling.name(),
            msaa.name()
        );
        assert_eq!(first.tile_stats, second.tile_stats, "{}", culling.name());
    }
    // Every culling variant at both sample counts.
    assert_eq!(runs, Culling::ALL.len() * Msaa::ALL.len());
}

#[test]
fn tiled_equals_brute_force_for_lights_at_the_edges_of_binning() {
    let gpu = gpu();
    let scene = edge_case_scene();
    for light in &scene.lights {
        light.validate().expect("a valid light");
    }
    for msaa in Msaa::ALL {
        let reference = brute(&gpu, &scene, msaa);
        for tile in TileSize::ALL {
            every_variant_equals(&gpu, "edges", &scene, tile, msaa, &reference);
        }
    }
}
