//! The metallic-roughness model: the GPU against the f64 reference in every term, tiled
//! against brute force bit for bit, an independent ray caster of glTF's Appendix B over an
//! analytic scene (which must also catch a broken Fresnel, visibility term or metallic mix),
//! the material maps through the G-buffer, and bad material input.

mod common;

use common::culling::{every_variant_equals_at_both_sample_counts, seeded_scene};
use common::pbr::{self, BoxSpec, BOXES, FLOOR, FLOOR_SIDE};
use common::{
    config, glass, gpu, render, render_at, save_for_review, shading_inputs, srgb_to_linear, Frame,
};
use glam::{DVec2, DVec3, Vec3};
use tilelight::error::{GltfError, MaterialError};
use tilelight::reference;
use tilelight::render::{Brdf, Msaa, RenderOptions, ShadingMode, TileSize};
use tilelight::scene::gltf_import::{self, ImportOptions};
use tilelight::scene::LightKind;
use tilelight::{Camera, Light, Scene};

const W: u32 = 240;
const H: u32 = 150;

fn pbr_options(mode: ShadingMode) -> RenderOptions {
    RenderOptions {
        mode,
        brdf: Brdf::Pbr,
        ..Default::default()
    }
}

/// The HDR target holds 11 significant bits and lavapipe's storage writes round toward zero:
/// one half-float step is up to 9.77e-4 relative, which leaves the f32 arithmetic 2e-5.
const LIMIT: f64 = 1e-3;
/// Channels below this are compared in absolute terms (a third of an 8-bit sRGB step).
const FLOOR_ABS: f64 = 1e-4;

/// Every pixel of the analytic scene against the f64 reference, at one sample (brute force
/// and tiled) and four (tiled, edge pixels resolved as the reference resolves them); the scene
/// must hold every term: a metal, a smooth and a rough dielectric, grazing views and a spot's
/// cone edge.
#[test]
fn the_gpu_matches_the_f64_reference_in_every_term() {
    let gpu = gpu();
    let scene = pbr::metal_and_dielectrics();
    let cases = [
        (ShadingMode::BruteForce, Msaa::X1),
        (ShadingMode::Tiled, Msaa::X1),
        (ShadingMode::Tiled, Msaa::X4),
    ];
    for (mode, msaa) in cases {
        let frame = render_at(
            &gpu,
            &scene,
            config(W, H, TileSize::Px16, msaa),
            &pbr_options(mode),
        );
        let inputs = shading_inputs(&scene, &frame, Brdf::Pbr);
        let edges: Vec<bool> = frame.hdr.pixels().map(|p| p[3] == 4.0).collect();
        let expected = reference::shade_resolved(&frame.gbuffer, &inputs, |p| edges[p]);
        let mut worst = (0.0f64, 0usize);
        for (i, (want, got)) in expected.iter().zip(frame.hdr.pixels()).enumerate() {
            let got = DVec3::new(got[0].into(), got[1].into(), got[2].into());
            let error =
                ((got - *want).abs() / want.abs().max(DVec3::splat(FLOOR_ABS))).max_element();
            if error > worst.0 {
                worst = (error, i);
            }
        }
        let (x, y) = (worst.1 as u32 % W, worst.1 as u32 / W);
        println!(
            "{mode:?} at {} samples: worst relative error {:.2e} at ({x}, {y})",
            msaa.samples(),
            worst.0
        );
        if worst.0 > LIMIT {
            let path = save_for_review("pbr-reference", &frame.image);
            panic!(
                "{mode:?} at {} samples: relative error {:.3e} at ({x}, {y}): GPU {:?}, CPU {:?}; \
                 image {}",
                msaa.samples(),
                worst.0,
                frame.hdr.pixel(x, y),
                expected[worst.1],
                path.display()
            );
        }
        if msaa == Msaa::X1 && mode == ShadingMode::BruteForce {
            assert_every_term_is_in_view(&scene, &frame);
        }
    }
}

/// The frame shows each material (by its G-buffer metalness and roughness), views at grazing
/// angles and points inside the spot's cone edge.
fn assert_every_term_is_in_view(scene: &Scene, frame: &Frame) {
    let (mut metal, mut smooth, mut rough, mut grazing, mut cone_edge) = (0, 0, 0, 0, 0);
    let spot = scene
        .lights
        .iter()
        .find_map(|l| match l.kind {
            LightKind::Spot {
                position,
                direction,
                inner_angle,
                outer_angle,
                ..
            } => Some((position, direction, inner_angle, outer_angle)),
            _ => None,
        })
        .expect("a spot");
    for i in 0..(W * H) as usize {
        let Some(s) = frame.gbuffer.centre_surface(i, &scene.camera) else {
            continue;
        };
        let (roughness, metallic) = (s.shininess, s.specular);
        metal += usize::from(metallic > 0.99);
        smooth += usize::from(metallic < 0.01 && roughness < 0.3);
        rough += usize::from(metallic < 0.01 && roughness > 0.6);
        let to_eye = (scene.camera.eye.as_dvec3() - s.position).normalize();
        grazing += usize::from(s.normal.dot(to_eye) < 0.2);
        let (position, direction, inner, outer) = spot;
        let cos = (s.position - position.as_dvec3())
            .normalize()
            .dot(direction.as_dvec3().normalize());
        cone_edge += usize::from(cos < f64::from(inner).cos() && cos > f64::from(outer).cos());
    }
    println!(
        "pixels: metal {metal}, smooth dielectric {smooth}, rough dielectric {rough}, grazing \
         {grazing}, in the spot's cone edge {cone_edge}"
    );
    for (what, count) in [
        ("metal", metal),
        ("smooth dielectric", smooth),
        ("rough dielectric", rough),
        ("grazing", grazing),
        ("spot cone edge", cone_edge),
    ] {
        assert!(count > 200, "only {count} {what} pixels in view");
    }
}

/// Tiled shading under the metallic-roughness model equals brute force bit for bit, in every
/// culling variant, at one sample and four, with alpha-blended glass.
#[test]
fn tiled_equals_brute_force_under_pbr() {
    let gpu = gpu();
    for (name, scene) in [
        ("seeded", pbr::photometric(seeded_scene(2, 800))),
        ("panes", pbr::photometric(glass::panes(300, 7))),
        ("metal and dielectrics", pbr::metal_and_dielectrics()),
    ] {
        every_variant_equals_at_both_sample_counts(&gpu, name, &scene, Brdf::Pbr);
    }
}

/// Which term of the ray caster's BRDF is broken on purpose (to show the comparison catches
/// it).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Broken {
    Nothing,
    /// Fresnel without Schlick's angle term: F = f0.
    Fresnel,
    /// No Smith visibility: the bare Cook-Torrance 1 / (4 n.l n.v).
    Visibility,
    /// Metalness ignored: every surface shaded as a dielectric.
    MetallicMix,
}

/// What a camera ray meets first: the distance along it, the unit normal, the material
/// (base colour, metalness, roughness) and which object (0 the floor, 1.. the boxes).
struct Hit {
    t: f64,
    normal: DVec3,
    material: (DVec3, f64, f64),
    object: usize,
}

/// The first hit of the ray `origin + t * dir` with the analytic floor (the square at y = 0)
/// and boxes (each a slab test in the box's own frame).
fn cast(origin: DVec3, dir: DVec3) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    if dir.y < 0.0 {
        let t = -origin.y / dir.y;
        let p = origin + dir * t;
        let half = f64::from(FLOOR_SIDE) / 2.0;
        if p.x.abs() <= half && p.z.abs() <= half {
            best = Some(Hit {
                t,
                normal: DVec3::Y,
                material: (FLOOR.0.as_dvec3(), 0.0, f64::from(FLOOR.1)),
                object: 0,
            });
        }
    }
    for (k, b) in BOXES.iter().enumerate() {
        if let Some((t, normal)) = cast_box(b, origin, dir) {
            if best.as_ref().is_none_or(|h| t < h.t) {
                let material = (
                    b.base_color.as_dvec3(),
                    f64::from(b.metallic),
                    f64::from(b.roughness),
                );
                best = Some(Hit {
                    t,
                    normal,
                    material,
                    object: k + 1,
                });
            }
        }
    }
    best
}

/// Distance and world normal where a ray enters box `b` (rotated about +y by `b.turn`).
fn cast_box(b: &BoxSpec, origin: DVec3, dir: DVec3) -> Option<(f64, DVec3)> {
    let (sin, cos) = f64::from(b.turn).sin_cos();
    // World to the box's frame: the rotation undone.
    let to_local = |v: DVec3| DVec3::new(cos * v.x - sin * v.z, v.y, sin * v.x + cos * v.z);
    let to_world = |v: DVec3| DVec3::new(cos * v.x + sin * v.z, v.y, -sin * v.x + cos * v.z);
    let o = to_local(origin - b.centre.as_dvec3());
    let d = to_local(dir);
    let half = b.size.as_dvec3() / 2.0;
    let (mut near, mut far, mut axis) = (f64::NEG_INFINITY, f64::INFINITY, DVec3::ZERO);
    for i in 0..3 {
        if d[i].abs() < 1e-15 {
            if o[i].abs() > half[i] {
                return None;
            }
            continue;
        }
        let (a, c) = ((-half[i] - o[i]) / d[i], (half[i] - o[i]) / d[i]);
        let (enter, leave) = (a.min(c), a.max(c));
        if enter > near {
            near = enter;
            axis = DVec3::ZERO;
            axis[i] = -d[i].signum();
        }
        far = far.min(leave);
    }
    (near <= far && near > 0.0).then(|| (near, to_world(axis)))
}

/// glTF 2.0 Appendix B, written from the specification: the colour a surface point sends
/// to the eye from every light (KHR_lights_punctual's units and falloff), the ambient and no
/// emission, with `broken` replacing one term.
fn appendix_b(scene: &Scene, hit: &Hit, p: DVec3, eye: DVec3, broken: Broken) -> DVec3 {
    use std::f64::consts::PI;
    let (base, mut metallic, roughness) = hit.material;
    if broken == Broken::MetallicMix {
        metallic = 0.0;
    }
    let n = hit.normal;
    let v = (eye - p).normalize();
    let alpha = roughness * roughness;
    let black = DVec3::ZERO;
    let c_diff = base + (black - base) * metallic;
    let f0 = DVec3::splat(0.04) + (base - DVec3::splat(0.04)) * metallic;
    let mut colour = scene.ambient.as_dvec3() * c_diff;
    for light in &scene.lights {
        let (l, radiance) = match light.kind {
            LightKind::Directional { direction } => (
                -direction.as_dvec3().normalize(),
                light.color.as_dvec3() * f64::from(light.intensity),
            ),
            LightKind::Point { position, range }
            | LightKind::Spot {
                position, range, ..
            } => {
                let to_light = position.as_dvec3() - p;
                let d = to_light.length();
                let r = f64::from(range);
                let window = (1.0 - (d / r).powi(4)).clamp(0.0, 1.0);
                let mut k = window / (d * d);
                if let LightKind::Spot {
                    direction,
                    inner_angle,
                    outer_angle,
                    ..
                } = light.kind
                {
                    let cos = (-to_light / d).dot(direction.as_dvec3().normalize());
                    let (cos_outer, cos_inner) =
                        (f64::from(outer_angle).cos(), f64::from(inner_angle).cos());
                    let t = ((cos - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0);
                    k *= t * t;
                }
                (
                    to_light / d,
                    light.color.as_dvec3() * f64::from(light.intensity) * k,
                )
            }
        };
        let n_dot_l = n.dot(l);
        if n_dot_l <= 0.0 {
            continue;
        }
        let n_dot_v = n.dot(v).max(0.0);
        let h = (l + v).normalize();
        let n_dot_h = n.dot(h).max(0.0);
        let v_dot_h = v.dot(h).max(0.0);
        let fresnel = match broken {
            Broken::Fresnel => f0,
            _ => f0 + (DVec3::ONE - f0) * (1.0 - v_dot_h).powi(5),
        };
        let a2 = alpha * alpha;
        let d_ggx = a2 / (PI * (n_dot_h * n_dot_h * (a2 - 1.0) + 1.0).powi(2));
        let vis = match broken {
            Broken::Visibility => 1.0 / (4.0 * n_dot_l * n_dot_v).max(1e-12),
            _ => {
                let ggx_v = n_dot_l * (n_dot_v * n_dot_v * (1.0 - a2) + a2).sqrt();
                let ggx_l = n_dot_v * (n_dot_l * n_dot_l * (1.0 - a2) + a2).sqrt();
                0.5 / (ggx_v + ggx_l)
            }
        };
        let specular = fresnel * d_ggx * vis;
        let diffuse = (DVec3::ONE - fresnel) * c_diff / PI;
        colour += (diffuse + specular) * radiance * n_dot_l;
    }
    colour
}

/// Narkowicz's fit of the ACES filmic curve, then sRGB-encoded to 8 bits: the present pass's
/// default.
fn to_8bit(c: DVec3) -> [u8; 3] {
    let aces = |x: f64| ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0);
    let encode = |x: f64| {
        if x <= 0.0031308 {
            12.92 * x
        } else {
            1.055 * x.powf(1.0 / 2.4) - 0.055
        }
    };
    c.to_array()
        .map(|x| (encode(aces(x.max(0.0))) * 255.0).round() as u8)
}

/// The ray through the centre of pixel (x, y) of a `W` x `H` frame, from the camera's own
/// eye, target, up and field of view.
fn pixel_ray(camera: &Camera, x: u32, y: u32) -> DVec3 {
    let eye = camera.eye.as_dvec3();
    let forward = (camera.target.as_dvec3() - eye).normalize();
    let right = forward.cross(camera.up.as_dvec3()).normalize();
    let up = right.cross(forward);
    let tan = (f64::from(camera.fov_y) / 2.0).tan();
    let aspect = f64::from(W) / f64::from(H);
    let ndc = DVec2::new(
        (f64::from(x) + 0.5) / f64::from(W) * 2.0 - 1.0,
        1.0 - (f64::from(y) + 0.5) / f64::from(H) * 2.0,
    );
    (forward + right * (ndc.x * tan * aspect) + up * (ndc.y * tan)).normalize()
}

/// The ray-cast image (with `broken`) and, per pixel, which object the centre ray meets.
fn ray_cast(scene: &Scene, broken: Broken) -> (Vec<[u8; 3]>, Vec<Option<usize>>) {
    let eye = scene.camera.eye.as_dvec3();
    (0..W * H)
        .map(|i| {
            let dir = pixel_ray(&scene.camera, i % W, i / W);
            match cast(eye, dir) {
                Some(hit) => {
                    let p = eye + dir * hit.t;
                    (
                        to_8bit(appendix_b(scene, &hit, p, eye, broken)),
                        Some(hit.object),
                    )
                }
                None => ([0; 3], None),
            }
        })
        .unzip()
}

/// Of the interior pixels (the centre ray and its eight neighbours meet one object), the share
/// within two 8-bit steps of `cast` in every channel, and how many there are.
fn share_within_two_steps(
    image: &image::RgbaImage,
    cast: &[[u8; 3]],
    objects: &[Option<usize>],
) -> (f64, usize) {
    let (mut interior, mut close) = (0usize, 0usize);
    for y in 1..H - 1 {
        for x in 1..W - 1 {
            let i = (y * W + x) as usize;
            let Some(object) = objects[i] else { continue };
            let same = (-1i32..=1).all(|dy| {
                (-1i32..=1).all(|dx| {
                    let j = ((y as i32 + dy) * W as i32 + x as i32 + dx) as usize;
                    objects[j] == Some(object)
                })
            });
            if !same {
                continue;
            }
            interior += 1;
            let got = image.get_pixel(x, y).0;
            close += usize::from((0..3).all(|c| got[c].abs_diff(cast[i][c]) <= 2));
        }
    }
    (close as f64 / interior.max(1) as f64, interior)
}

/// An independent ray caster of Appendix B over the analytic boxes agrees with the GPU frame
/// (one sample, tiled, ACES) within two 8-bit steps on at least 99.5% of interior pixels, and
/// the same comparison fails once Fresnel, the visibility term or the metallic mix is broken.
#[test]
fn an_appendix_b_ray_caster_agrees_and_catches_each_broken_term() {
    let scene = pbr::metal_and_dielectrics();
    let frame = render(
        &gpu(),
        &scene,
        W,
        H,
        TileSize::Px16,
        &pbr_options(ShadingMode::Tiled),
    );
    let (cast, objects) = ray_cast(&scene, Broken::Nothing);
    let (share, interior) = share_within_two_steps(&frame.image, &cast, &objects);
    println!(
        "ray caster: {:.3}% of {interior} interior pixels within 2/255",
        share * 100.0
    );
    assert!(
        interior > (W * H / 2) as usize,
        "{interior} interior pixels"
    );
    if share < 0.995 {
        let mut expected = image::RgbaImage::new(W, H);
        for (i, c) in cast.iter().enumerate() {
            expected.put_pixel(
                i as u32 % W,
                i as u32 / W,
                image::Rgba([c[0], c[1], c[2], 255]),
            );
        }
        let gpu_path = save_for_review("pbr-raycast-gpu", &frame.image);
        let cast_path = save_for_review("pbr-raycast-cpu", &expected);
        panic!(
            "only {:.3}% of interior pixels within 2/255 of the ray caster; images {} and {}",
            share * 100.0,
            gpu_path.display(),
            cast_path.display()
        );
    }
    for broken in [Broken::Fresnel, Broken::Visibility, Broken::MetallicMix] {
        let (cast, _) = ray_cast(&scene, broken);
        let (share, _) = share_within_two_steps(&frame.image, &cast, &objects);
        println!("broken {broken:?}: {:.3}% within 2/255", share * 100.0);
        assert!(
            share < 0.995,
            "a ray caster with a broken {broken:?} still agrees on {:.3}% of pixels",
            share * 100.0
        );
    }
}

/// The metallic-roughness, occlusion and emissive maps of a glTF file (one-texel images,
/// factors, KHR_materials_emissive_strength) reach the G-buffer as the specification combines
/// them, and the frame adds the emission after lighting.
#[test]
fn material_maps_reach_the_gbuffer() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/metallic_roughness.gltf");
    let mut scene = gltf_import::load(&path, &ImportOptions::default()).unwrap();
    let m = &scene.materials[0];
    assert_eq!((m.metallic, m.roughness), (0.5, 0.8));
    assert!((m.emissive - Vec3::new(0.6, 1.2, 1.8)).abs().max_element() < 1e-6);
    assert_eq!(m.occlusion_texture.as_ref().map(|t| t.strength), Some(0.5));
    scene.lights.clear();
    scene.ambient = Vec3::splat(0.25);
    let frame = render(
        &gpu(),
        &scene,
        64,
        64,
        TileSize::Px16,
        &pbr_options(ShadingMode::Tiled),
    );
    let unorm = |v: u8| f64::from(v) / 255.0;
    let metallic = 0.5 * unorm(200);
    let roughness = 0.8 * unorm(128);
    let occlusion = 1.0 + 0.5 * (unorm(100) - 1.0);
    let emissive = DVec3::new(0.6, 1.2, 1.8)
        * DVec3::new(srgb_to_linear(255), srgb_to_linear(128), srgb_to_linear(64));
    let mut covered = 0;
    for i in 0..64 * 64 {
        let Some(s) = frame.gbuffer.surface(i) else {
            continue;
        };
        covered += 1;
        let close = |got: f64, want: f64| (got - want).abs() <= want.abs() * 2e-3 + 1e-3;
        assert!(
            close(s.specular, metallic),
            "metalness {} for {metallic}",
            s.specular
        );
        assert!(
            close(s.shininess, roughness),
            "roughness {} for {roughness}",
            s.shininess
        );
        assert!(
            close(s.occlusion, occlusion),
            "occlusion {} for {occlusion}",
            s.occlusion
        );
        for c in 0..3 {
            assert!(
                close(s.emissive[c], emissive[c]),
                "emission {} for {emissive}",
                s.emissive
            );
        }
        // No lights: ambient * mix(base, 0, metallic) * occlusion, plus the emission.
        let base = DVec3::new(0.9, 0.8, 0.7);
        let want = 0.25 * base * (1.0 - metallic) * occlusion + emissive;
        let got = frame.hdr.pixels().nth(i).unwrap();
        for c in 0..3 {
            assert!(
                close(f64::from(got[c]), want[c]),
                "pixel {i}: {got:?} where ambient and emission give {want}"
            );
        }
    }
    assert!(covered > 500, "{covered} pixels of the quad");
}

/// Factors outside glTF's ranges are refused with a typed error naming the material.
#[test]
fn out_of_range_factors_are_refused() {
    let fixture = |name: &str| {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures")
            .join(name)
    };
    match gltf_import::load(
        &fixture("roughness_out_of_range.gltf"),
        &ImportOptions::default(),
    ) {
        Err(tilelight::Error::Gltf {
            reason:
                GltfError::BadMaterial {
                    reason: MaterialError::OutOfUnitRange { name, value },
                    ..
                },
            ..
        }) => assert_eq!((name, value), ("roughness", 1.5)),
        other => panic!("expected a roughness error, got {other:?}"),
    }
    match gltf_import::load(
        &fixture("negative_emissive_strength.gltf"),
        &ImportOptions::default(),
    ) {
        Err(tilelight::Error::Gltf {
            reason:
                GltfError::BadMaterial {
                    reason: MaterialError::Emissive(_),
                    ..
                },
            ..
        }) => {}
        other => panic!("expected an emission error, got {other:?}"),
    }
}

/// A Phong light in candela lights a surface at half its range as Phong lit it there.
#[test]
fn photometric_lights_match_phong_at_half_their_range() {
    let phong = Light::point(Vec3::ZERO, 6.0, Vec3::ONE, 2.0);
    let pbr = phong.photometric_from_phong();
    let d = 3.0f64;
    let phong_diffuse = 2.0 * (1.0 - (d / 6.0).powi(2)).powi(2);
    let pbr_diffuse =
        f64::from(pbr.intensity) / std::f64::consts::PI * (1.0 - (d / 6.0).powi(4)) / (d * d);
    assert!(
        (phong_diffuse - pbr_diffuse).abs() < 1e-5 * phong_diffuse,
        "{phong_diffuse} vs {pbr_diffuse}"
    );
}

/// A perceptual roughness below `MIN_ROUGHNESS` (a mirror's 0) is shaded at the bound: the
/// G-buffer holds 0.045, and the frame stays finite.
#[test]
fn roughness_below_the_bound_is_shaded_at_it() {
    let mut scene = pbr::metal_and_dielectrics();
    for m in &mut scene.materials {
        m.roughness = 0.0;
    }
    let frame = render(
        &gpu(),
        &scene,
        64,
        40,
        TileSize::Px16,
        &pbr_options(ShadingMode::Tiled),
    );
    let bound = f64::from(tilelight::scene::MIN_ROUGHNESS);
    let mut covered = 0;
    for i in 0..64 * 40 {
        let Some(s) = frame.gbuffer.surface(i) else {
            continue;
        };
        covered += 1;
        assert!(
            (s.shininess - bound).abs() < 1e-4,
            "roughness {}",
            s.shininess
        );
    }
    assert!(covered > 1000, "{covered} pixels with geometry");
    assert!(frame.hdr.pixels().all(|p| p.iter().all(|c| c.is_finite())));
}
