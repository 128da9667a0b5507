//! The colour cases of the lighting model (docs/ARCHITECTURE.md): lights add, surface colour
//! multiplies, attenuation and cones end exactly, back lights add nothing.

mod common;

use common::{gpu, render, Frame};
use glam::{DVec3, Mat4, Vec3};
use tilelight::render::{RenderOptions, TileSize};
use tilelight::scene::{Camera, Material, Mesh};
use tilelight::{Light, Scene};

const W: u32 = 160;
const H: u32 = 120;

/// A 40-unit floor of one colour seen from above at an angle, with zero ambient.
fn floor(albedo: Vec3, lights: Vec<Light>) -> Scene {
    let mut scene = Scene::new(Camera::look_at(Vec3::new(0.0, 9.0, 9.0), Vec3::ZERO));
    scene.ambient = Vec3::ZERO;
    let plane = scene.add_mesh(Mesh::plane(40.0));
    let material = scene.add_material(Material::new(albedo, 32.0, 1.0));
    scene.add_instance(plane, material, Mat4::IDENTITY);
    scene.lights = lights;
    scene
}

fn shade(scene: &Scene, specular_tint: bool) -> Frame {
    let options = RenderOptions {
        specular_tint,
        ..Default::default()
    };
    render(&gpu(), scene, W, H, TileSize::Px16, &options)
}

/// (pixel index, world position, HDR rgb) of every pixel with geometry.
fn lit_pixels(frame: &Frame) -> Vec<(usize, DVec3, [f32; 3])> {
    frame
        .hdr
        .pixels()
        .enumerate()
        .filter_map(|(i, p)| {
            let s = frame.gbuffer.surface(i)?;
            Some((i, s.position, [p[0], p[1], p[2]]))
        })
        .collect()
}

fn overhead_point(color: Vec3) -> Light {
    Light::point(Vec3::new(0.0, 3.0, 0.0), 12.0, color, 2.0)
}

#[test]
fn red_surface_under_blue_light_is_black() {
    let red = Vec3::new(1.0, 0.0, 0.0);
    let blue = Vec3::new(0.0, 0.0, 1.0);
    // Tinted highlights: the whole surface is black, as the reading's photograph shows.
    let frame = shade(&floor(red, vec![overhead_point(blue)]), true);
    let pixels = lit_pixels(&frame);
    assert!(pixels.len() > (W * H / 2) as usize);
    assert!(
        pixels.iter().all(|(_, _, c)| *c == [0.0; 3]),
        "a red surface under blue light must be black"
    );
    // White (untinted) highlights are the light's colour: blue only, diffuse still black.
    let frame = shade(&floor(red, vec![overhead_point(blue)]), false);
    assert!(lit_pixels(&frame)
        .iter()
        .all(|(_, _, c)| c[0] == 0.0 && c[1] == 0.0));
    assert!(
        lit_pixels(&frame).iter().any(|(_, _, c)| c[2] > 0.0),
        "the highlight should show"
    );
}

#[test]
fn purple_light_on_blue_surface_reflects_blue_only() {
    let purple = Vec3::new(1.0, 0.0, 1.0);
    let frame = shade(
        &floor(Vec3::new(0.0, 0.0, 1.0), vec![overhead_point(purple)]),
        true,
    );
    let pixels = lit_pixels(&frame);
    assert!(pixels.iter().all(|(_, _, c)| c[0] == 0.0 && c[1] == 0.0));
    let lit = pixels.iter().filter(|(_, _, c)| c[2] > 0.0).count();
    assert!(
        lit > pixels.len() / 4,
        "blue should be reflected ({lit} of {} pixels)",
        pixels.len()
    );
}

#[test]
fn two_lights_add() {
    let a = Light::point(
        Vec3::new(-2.0, 2.0, 0.0),
        10.0,
        Vec3::new(1.0, 0.5, 0.2),
        1.0,
    );
    let b = Light::spot(
        Vec3::new(2.0, 4.0, 1.0),
        Vec3::new(-0.2, -1.0, 0.0),
        12.0,
        0.3,
        0.6,
        Vec3::new(0.2, 0.6, 1.0),
        1.5,
    );
    let white = Vec3::splat(0.8);
    let only_a = shade(&floor(white, vec![a]), false);
    let only_b = shade(&floor(white, vec![b]), false);
    let both = shade(&floor(white, vec![a, b]), false);
    let mut overlap = 0;
    for ((pa, pb), pab) in only_a
        .hdr
        .pixels()
        .zip(only_b.hdr.pixels())
        .zip(both.hdr.pixels())
    {
        for c in 0..3 {
            let sum = pa[c] + pb[c];
            // Each image is rounded to f16 (2^-10 relative at worst) before the sum.
            assert!(
                (pab[c] - sum).abs() <= 2.5e-3 * sum.max(1e-3),
                "{} + {} != {}",
                pa[c],
                pb[c],
                pab[c]
            );
        }
        if pa[0] > 0.0 && pb[0] > 0.0 {
            overlap += 1;
        }
    }
    assert!(
        overlap > 1000,
        "the lights should overlap somewhere ({overlap} pixels)"
    );
}

#[test]
fn attenuation_is_exactly_zero_at_and_beyond_the_range() {
    let range = 6.0f32;
    let at = Vec3::new(1.0, 2.0, -1.0);
    let frame = shade(
        &floor(Vec3::ONE, vec![Light::point(at, range, Vec3::ONE, 3.0)]),
        false,
    );
    let (mut outside, mut inside) = (0, 0);
    for (_, p, c) in lit_pixels(&frame) {
        let d = (p - at.as_dvec3()).length() / f64::from(range);
        // A relative 1e-6 band around the edge is left to f32 rounding of the distance.
        if d >= 1.0 + 1e-6 {
            assert_eq!(
                c, [0.0; 3],
                "light beyond its range at distance {d} x range"
            );
            outside += 1;
        } else if d <= 0.995 {
            assert!(
                c.iter().all(|&v| v > 0.0),
                "no light inside the range at distance {d}"
            );
            inside += 1;
        }
    }
    assert!(
        outside > 1000 && inside > 1000,
        "{outside} pixels outside, {inside} inside"
    );
}

#[test]
fn spot_is_exactly_zero_outside_its_outer_cone() {
    let (apex, axis) = (Vec3::new(0.0, 5.0, 0.0), Vec3::NEG_Y);
    let (inner, outer) = (20f32.to_radians(), 35f32.to_radians());
    let spot = Light::spot(apex, axis, 30.0, inner, outer, Vec3::ONE, 2.0);
    let frame = shade(&floor(Vec3::ONE, vec![spot]), false);
    let (mut outside, mut inside) = (0, 0);
    for (_, p, c) in lit_pixels(&frame) {
        let cos = (p - apex.as_dvec3()).normalize().dot(axis.as_dvec3());
        if cos <= f64::from(outer).cos() - 1e-6 {
            assert_eq!(c, [0.0; 3], "spot light outside its outer cone (cos {cos})");
            outside += 1;
        } else if cos >= f64::from(inner).cos() {
            assert!(c.iter().all(|&v| v > 0.0), "no light inside the inner cone");
            inside += 1;
        }
    }
    assert!(
        outside > 1000 && inside > 100,
        "{outside} pixels outside, {inside} inside"
    );
}

#[test]
fn light_behind_the_surface_adds_nothing() {
    let lights = vec![
        // Below the floor, well within range of it.
        Light::point(Vec3::new(0.0, -1.0, 0.0), 30.0, Vec3::ONE, 5.0),
        Light::spot(
            Vec3::new(2.0, -2.0, 0.0),
            Vec3::Y,
            30.0,
            0.5,
            1.0,
            Vec3::ONE,
            5.0,
        ),
        // Travelling upwards: it strikes the floor from behind.
        Light::directional(Vec3::Y, Vec3::ONE, 5.0),
    ];
    let frame = shade(&floor(Vec3::ONE, lights), false);
    let pixels = lit_pixels(&frame);
    assert!(pixels.len() > (W * H / 2) as usize);
    assert!(
        pixels.iter().all(|(_, _, c)| *c == [0.0; 3]),
        "light from behind reached the front"
    );
}
