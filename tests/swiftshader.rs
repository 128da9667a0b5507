//! The culling variants on the second software driver, SwiftShader: every variant equals brute
//! force and repeats itself exactly, as on lavapipe (`tiled_vs_brute.rs`), with and without
//! alpha-blended panes (`transparency.rs`), under both shading models (`pbr.rs`), in a child
//! process on SwiftShader (`common::swiftshader`).

mod common;

use common::culling::{
    brute, edge_case_scene, every_variant_equals, every_variant_equals_at_both_sample_counts,
    seeded_scene, tiled,
};
use common::{glass, pbr, swiftshader};
use tilelight::render::{Brdf, Culling, Msaa, TileSize};

const TEST: &str = "every_culling_variant_equals_brute_force_on_swiftshader";

#[test]
fn every_culling_variant_equals_brute_force_on_swiftshader() {
    if !swiftshader::in_child() {
        return swiftshader::run_in_child(TEST);
    }
    on_swiftshader();
}

fn on_swiftshader() {
    let gpu = common::gpu();
    let adapter = gpu.adapter_summary();
    println!("adapter: {adapter}");
    assert!(adapter.starts_with("SwiftShader"), "got {adapter}");
    for (name, scene) in [
        ("seeded", seeded_scene(3, 1500)),
        ("edges", edge_case_scene()),
    ] {
        for msaa in Msaa::ALL {
            let reference = brute(&gpu, &scene, msaa);
            // Every tile size at one sample; at four the tile size changes nothing the samples
            // do (lavapipe's suite holds every size at both counts).
            let tiles = match msaa {
                Msaa::X1 => &[TileSize::Px8, TileSize::Px16, TileSize::Px32][..],
                Msaa::X4 => &[TileSize::Px16][..],
            };
            for &tile in tiles {
                every_variant_equals(&gpu, name, &scene, tile, msaa, &reference);
            }
        }
        for culling in Culling::ALL {
            let first = tiled(&gpu, &scene, TileSize::Px16, culling, Msaa::X4);
            let second = tiled(&gpu, &scene, TileSize::Px16, culling, Msaa::X4);
            assert!(
                first.hdr.bits == second.hdr.bits && first.tile_stats == second.tile_stats,
                "{name}: two {} frames differ",
                culling.name()
            );
        }
    }
    // Alpha-blended panes, shaded from froxel lists by the transparent pass: the scenes of
    // transparency.rs (the 2100-light one on its first frame, where no list fits).
    let glass_scenes = [
        ("panes", glass::panes(300, 7)),
        (
            "light between pane and wall",
            glass::light_between_pane_and_wall().1,
        ),
        (
            "light in front of a pane",
            glass::light_in_front_of_pane().1,
        ),
        ("whole-screen pane", glass::whole_screen_pane()),
        ("froxel boundaries", glass::froxel_boundary_panes()),
        ("lights on every froxel", glass::lights_on_every_froxel()),
    ];
    for (name, scene) in glass_scenes {
        for msaa in Msaa::ALL {
            let reference = brute(&gpu, &scene, msaa);
            every_variant_equals(&gpu, name, &scene, TileSize::Px16, msaa, &reference);
        }
    }
    // The metallic-roughness model: a seeded scene with metals, and panes of glass.
    for (name, scene) in [
        ("seeded pbr", pbr::photometric(seeded_scene(4, 1200))),
        ("panes pbr", pbr::photometric(glass::panes(300, 7))),
    ] {
        every_variant_equals_at_both_sample_counts(&gpu, name, &scene, Brdf::Pbr);
    }
}
