//! Light markers: drawn only where the lights are, hidden behind geometry, never changing the
//! lit image elsewhere, and cheap enough for 65,536 lights.

mod common;

use std::process::Command;

use common::{gpu, render};
use glam::{Mat4, Vec3, Vec4Swizzles};
use tilelight::render::{RenderOptions, TileSize};
use tilelight::scene::{generated, Material, Mesh};
use tilelight::{Camera, Light, Scene};

const W: u32 = 200;
const H: u32 = 120;

fn shots(scene: &Scene) -> (common::Frame, common::Frame) {
    let gpu = gpu();
    let off = render(&gpu, scene, W, H, TileSize::Px16, &RenderOptions::default());
    let on = render(
        &gpu,
        scene,
        W,
        H,
        TileSize::Px16,
        &RenderOptions {
            show_lights: true,
            ..Default::default()
        },
    );
    (off, on)
}

/// Where a light lands on screen, in pixels.
fn screen(scene: &Scene, position: Vec3) -> (f32, f32) {
    let aspect = W as f32 / H as f32;
    let clip = scene.camera.projection(aspect) * scene.camera.view() * position.extend(1.0);
    let ndc = clip.xy() / clip.w;
    (
        (ndc.x * 0.5 + 0.5) * W as f32,
        (0.5 - ndc.y * 0.5) * H as f32,
    )
}

#[test]
fn markers_change_the_image_only_at_the_lights() {
    let scene = generated::builtin("boxes", 300, 11).unwrap();
    let (off, on) = shots(&scene);
    let centers: Vec<(f32, f32)> = scene
        .lights
        .iter()
        .filter_map(|l| match l.kind {
            tilelight::scene::LightKind::Point { position, .. }
            | tilelight::scene::LightKind::Spot { position, .. } => Some(screen(&scene, position)),
            _ => None,
        })
        .collect();
    let mut changed = 0;
    for y in 0..H {
        for x in 0..W {
            let i = (y * W + x) as usize;
            if off.hdr.bits[i] != on.hdr.bits[i] {
                changed += 1;
                // Within a marker's radius (3 pixels at this height) of some light.
                let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                assert!(
                    centers
                        .iter()
                        .any(|&(cx, cy)| (cx - px).hypot(cy - py) <= 4.5),
                    "pixel ({x}, {y}) changed away from every light"
                );
            }
        }
    }
    assert!(changed > 100, "only {changed} pixels show markers");
}

#[test]
fn a_light_behind_a_wall_shows_no_marker() {
    let mut scene = Scene::new(Camera::look_at(
        Vec3::new(0.0, 1.0, 6.0),
        Vec3::new(0.0, 1.0, 0.0),
    ));
    let wall = scene.add_mesh(Mesh::plane(20.0));
    let grey = scene.add_material(Material::default());
    // The plane turned up to face the camera, at z = 0.
    scene.add_instance(
        wall,
        grey,
        Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
    );
    scene.lights = vec![Light::point(Vec3::new(0.0, 1.0, -1.0), 4.0, Vec3::ONE, 1.0)];
    let (off, on) = shots(&scene);
    assert_eq!(off.hdr.bits, on.hdr.bits, "a hidden light drew a marker");
    // The same light in front of the wall does draw one.
    scene.lights[0].kind = tilelight::scene::LightKind::Point {
        position: Vec3::new(0.0, 1.0, 1.0),
        range: 4.0,
    };
    let (off, on) = shots(&scene);
    assert_ne!(off.hdr.bits, on.hdr.bits);
}

#[test]
fn sixty_five_thousand_markers_in_one_draw() {
    let out = Command::new(env!("CARGO_BIN_EXE_stress"))
        .args([
            "--headless",
            "--lights",
            "65536",
            "--width",
            "64",
            "--height",
            "48",
        ])
        .args(["--frames", "2", "--show-lights"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("65536 lights") && stdout.contains("light markers (GPU)"),
        "{stdout}"
    );
}
