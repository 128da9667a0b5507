//! The GPU against the CPU reference (f64): the lighting pass on a scene with every light type,
//! and the present pass (exposure, each tonemap, sRGB encoding) on its HDR output.

mod common;

use common::{config, gpu, render, render_at, save_for_review};
use glam::{DVec3, Vec3};
use tilelight::reference::{self, ShadingInputs};
use tilelight::render::{Brdf, Msaa, RenderOptions, ShadingMode, TileSize, Tonemap};
use tilelight::scene::generated;
use tilelight::{Light, Scene};

/// The grid scene lit by every light type: a directional light, point lights and spots
/// (including one with inner == outer), with a coloured ambient.
fn every_light_type() -> Scene {
    let mut scene = generated::grid();
    scene.ambient = Vec3::new(0.03, 0.02, 0.04);
    scene.lights = vec![
        Light::directional(Vec3::new(-0.4, -1.0, -0.3), Vec3::new(1.0, 0.95, 0.9), 0.4),
        Light::point(
            Vec3::new(-4.0, 2.0, 4.0),
            7.0,
            Vec3::new(1.0, 0.3, 0.2),
            2.0,
        ),
        Light::point(Vec3::new(6.0, 1.5, 8.0), 5.0, Vec3::new(0.2, 1.0, 0.4), 1.5),
        Light::spot(
            Vec3::new(0.0, 6.0, 6.0),
            Vec3::new(0.0, -1.0, -0.3),
            14.0,
            15f32.to_radians(),
            30f32.to_radians(),
            Vec3::new(0.3, 0.5, 1.0),
            3.0,
        ),
        Light::spot(
            Vec3::new(-8.0, 4.0, -2.0),
            Vec3::new(0.5, -1.0, 0.2),
            10.0,
            25f32.to_radians(),
            25f32.to_radians(),
            Vec3::new(1.0, 1.0, 0.2),
            2.0,
        ),
    ];
    scene.lights.extend(
        generated::LightField::for_bounds(Vec3::splat(-24.0), Vec3::new(24.0, 2.0, 24.0))
            .generate(60, 5),
    );
    scene
}

/// What bounds the comparison: the HDR target is Rgba16Float (11 significant bits) and
/// lavapipe's storage writes round toward zero, so a channel can lie up to one f16 ULP below
/// the exact value: 2^-10 = 9.77e-4 relative just above a power of two. A 1e-3
/// limit therefore leaves about 2e-5 for the f32 arithmetic, which is what it uses.
const LIMIT: f64 = 1e-3;

/// Channels below this are compared in absolute terms: near a light's range or cone edge, f32
/// rounding of `1 - d^2/r^2` dominates a value that is invisible anyway (1e-4 linear is a
/// third of one 8-bit sRGB step).
const FLOOR: f64 = 1e-4;

#[test]
fn lighting_pass_matches_cpu_reference() {
    let gpu = gpu();
    let scene = every_light_type();
    for specular_tint in [false, true] {
        for mode in [ShadingMode::Tiled, ShadingMode::BruteForce] {
            let options = RenderOptions {
                mode,
                specular_tint,
                ..Default::default()
            };
            let frame = render(&gpu, &scene, 257, 161, TileSize::Px16, &options);
            let inputs = ShadingInputs {
                lights: &scene.lights,
                ambient: scene.ambient.as_dvec3(),
                camera: &scene.camera,
                specular_tint,
                brdf: Brdf::Phong,
                shadows: frame.shadows.as_ref(),
            };
            let expected = reference::shade_gbuffer(&frame.gbuffer, &inputs);
            let mut worst = (0.0f64, 0usize);
            let mut shaded = 0;
            for (i, (want, got)) in expected.iter().zip(frame.hdr.pixels()).enumerate() {
                if frame.gbuffer.surface(i).is_some() {
                    shaded += 1;
                }
                let got = DVec3::new(got[0].into(), got[1].into(), got[2].into());
                let error =
                    ((got - *want).abs() / want.abs().max(DVec3::splat(FLOOR))).max_element();
                if error > worst.0 {
                    worst = (error, i);
                }
            }
            assert!(
                shaded > 257 * 161 / 3,
                "too little geometry in view ({shaded} pixels)"
            );
            let (x, y) = (worst.1 % 257, worst.1 / 257);
            println!("tint {specular_tint}, {mode:?}: worst relative error {:.2e} at ({x}, {y}): GPU {:?}, CPU {:?}", worst.0, frame.hdr.pixel(x as u32, y as u32), expected[worst.1]);
            if worst.0 > LIMIT {
                let path = save_for_review("reference-gpu", &frame.image);
                panic!(
                    "{mode:?} (tint {specular_tint}): relative error {:.3e} at ({x}, {y}): GPU {:?}, CPU {:?}; image {}",
                    worst.0,
                    frame.hdr.pixel(x as u32, y as u32),
                    expected[worst.1],
                    path.display()
                );
            }
        }
    }
}

/// At four samples: every point the GPU shaded (the centre of a simple pixel, placed on the
/// CPU from its surface depth; all four samples of an edge pixel, as its alpha says), shaded
/// on the CPU and resolved with the same weight.
#[test]
fn lighting_pass_at_four_samples_matches_cpu_reference() {
    let gpu = gpu();
    let scene = every_light_type();
    let (width, height) = (257, 161);
    for mode in [ShadingMode::Tiled, ShadingMode::BruteForce] {
        let options = RenderOptions {
            mode,
            ..Default::default()
        };
        let frame = render_at(
            &gpu,
            &scene,
            config(width, height, TileSize::Px16, Msaa::X4),
            &options,
        );
        assert_eq!(frame.gbuffer.samples, 4);
        let inputs = ShadingInputs {
            lights: &scene.lights,
            ambient: scene.ambient.as_dvec3(),
            camera: &scene.camera,
            specular_tint: false,
            brdf: Brdf::Phong,
            shadows: frame.shadows.as_ref(),
        };
        let edges: Vec<bool> = frame.hdr.pixels().map(|p| p[3] == 4.0).collect();
        let expected = reference::shade_resolved(&frame.gbuffer, &inputs, |p| edges[p]);
        let edge_count = edges.iter().filter(|&&e| e).count();
        assert!(
            edge_count > 200,
            "{mode:?}: only {edge_count} edge pixels in a scene of boxes"
        );
        let mut worst = (0.0f64, 0usize);
        for (i, (want, got)) in expected.iter().zip(frame.hdr.pixels()).enumerate() {
            let got = DVec3::new(got[0].into(), got[1].into(), got[2].into());
            let error = ((got - *want).abs() / want.abs().max(DVec3::splat(FLOOR))).max_element();
            if error > worst.0 {
                worst = (error, i);
            }
        }
        let (x, y) = (worst.1 % width as usize, worst.1 / width as usize);
        println!(
            "{mode:?}, 4 samples: {edge_count} edge pixels; worst relative error {:.2e} at ({x}, {y})",
            worst.0
        );
        assert!(
            worst.0 <= LIMIT,
            "{mode:?} at 4 samples: relative error {:.3e} at ({x}, {y}): GPU {:?}, CPU {:?}; image {}",
            worst.0,
            frame.hdr.pixel(x as u32, y as u32),
            expected[worst.1],
            save_for_review("reference-msaa-gpu", &frame.image).display()
        );
    }
}

#[test]
fn present_pass_matches_cpu_tonemap_and_srgb() {
    let gpu = gpu();
    let scene = every_light_type();
    for tonemap in Tonemap::ALL {
        for exposure in [0.5f32, 2.0] {
            let options = RenderOptions {
                tonemap,
                exposure,
                ..Default::default()
            };
            let frame = render(&gpu, &scene, 96, 64, TileSize::Px16, &options);
            let mut worst = 0;
            for (hdr, ldr) in frame.hdr.pixels().zip(frame.image.pixels()) {
                let hdr = DVec3::new(hdr[0].into(), hdr[1].into(), hdr[2].into());
                let want = reference::present(hdr, exposure.into(), tonemap);
                for (w, got) in want.iter().zip(&ldr.0[..3]) {
                    worst = worst.max(w.abs_diff(*got));
                }
                assert_eq!(ldr.0[3], 255);
            }
            assert!(
                worst <= 1,
                "{tonemap:?} x{exposure}: present differs from the CPU by {worst} steps"
            );
        }
    }
}

#[test]
fn reaching_light_count_matches_a_plain_loop() {
    let scene = generated::builtin("grid", 400, 8).unwrap();
    let frame = render(
        &gpu(),
        &scene,
        120,
        80,
        TileSize::Px16,
        &RenderOptions::default(),
    );
    let counts = reference::count_reaching_lights(&frame.gbuffer, &scene.lights);
    let mut reached = 0;
    for (i, &count) in counts.iter().enumerate() {
        let expected = frame.gbuffer.surface(i).map_or(0, |s| {
            scene
                .lights
                .iter()
                .filter(|l| reference::light_reaches(l, s.position))
                .count()
        });
        assert_eq!(count as usize, expected, "pixel {i}");
        reached += count;
    }
    assert!(reached > 1000);
}

/// Shadowed lights against the CPU reference's shadow lookup in the read-back atlas (the same
/// view choice, normal offset and 3x3 bilinear comparisons, in f64). Where every shadowed
/// light's lookup is wholly lit or wholly blocked the limit is the unshadowed one; where one is
/// partly lit the GPU's quantised filter weights add `reference::shadow_slack`.
#[test]
fn shadowed_lights_match_the_cpu_reference_lookup() {
    let gpu = gpu();
    let mut scene = every_light_type();
    for light in scene.lights.iter_mut().take(5) {
        light.casts_shadow = true;
    }
    let (width, height) = (257, 161);
    for msaa in Msaa::ALL {
        let frame = render_at(
            &gpu,
            &scene,
            config(width, height, TileSize::Px16, msaa),
            &RenderOptions::default(),
        );
        let shadows = frame.shadows.as_ref().expect("the frame cast shadows");
        assert_eq!(
            shadows
                .light_words
                .iter()
                .filter(|&&w| w != u32::MAX)
                .count(),
            5
        );
        let inputs = ShadingInputs {
            lights: &scene.lights,
            ambient: scene.ambient.as_dvec3(),
            camera: &scene.camera,
            specular_tint: false,
            brdf: Brdf::Phong,
            shadows: Some(shadows),
        };
        let (mut hard, mut soft, mut blocked) = (0, 0, 0);
        let mut worst = (0.0f64, 0usize);
        let mut worst_hard = 0.0f64;
        let pixels = (width * height) as usize;
        for i in 0..pixels {
            let got = frame.hdr.pixel(i as u32 % width, i as u32 / width);
            // Pixels the lighting pass shaded once, at their centre (at four samples, edges
            // resolve several).
            let Some(s) = frame
                .gbuffer
                .centre_surface(i, &scene.camera)
                .filter(|_| got[3] == 1.0)
            else {
                continue;
            };
            let want = reference::shade(&s, &inputs);
            let got = DVec3::new(got[0].into(), got[1].into(), got[2].into());
            let slack = reference::shadow_slack(&s, &inputs);
            for (k, light) in scene.lights.iter().enumerate().take(5) {
                let c = reference::light_contribution(light, &s, &inputs);
                let v = reference::shadow_visibility(shadows, k, light, &s);
                blocked += usize::from(c != DVec3::ZERO && v == 0.0);
            }
            if slack == DVec3::ZERO {
                hard += 1;
            } else {
                soft += 1;
            }
            let bound = want.abs().max(DVec3::splat(FLOOR)) * LIMIT + slack;
            let error = ((got - want).abs() / bound).max_element();
            if slack == DVec3::ZERO {
                worst_hard = worst_hard.max(error);
            }
            if error > worst.0 {
                worst = (error, i);
            }
        }
        let (x, y) = (worst.1 as u32 % width, worst.1 as u32 / width);
        println!(
            "msaa {}: {hard} pixels wholly lit or blocked, {soft} partly lit, {blocked} light-pixel pairs blocked; worst {:.2} of its bound at ({x}, {y}), {worst_hard:.2} where no light is partly lit",
            msaa.name(),
            worst.0
        );
        assert!(
            blocked > 1000 && soft > 100,
            "the scene shows too few shadows"
        );
        assert!(
            worst.0 <= 1.0,
            "msaa {}: {:.2} times the bound at ({x}, {y}): GPU {:?}",
            msaa.name(),
            worst.0,
            frame.hdr.pixel(x, y)
        );
    }
}
