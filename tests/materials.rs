//! Real-asset material features on a fixture that has them all (tests/fixtures/normal_mapped.gltf):
//! the G-buffer holds the normal-mapped normal the CPU computes from the tangent basis and the
//! map, MikkTSpace tangents made by the importer match the file's own, cut-outs show what is
//! behind them, vertex colours multiply in, and the lighting is the CPU reference's and the
//! same tiled and brute force.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::golden::check;
use common::{gpu, render};
use glam::{Mat4, Vec2, Vec3, Vec4};
use tilelight::render::{Brdf, RenderOptions, ShadingMode, TileSize};
use tilelight::scene::gltf_import::{self, ImportOptions};
use tilelight::scene::{
    AlphaMode, LightKind, Material, MaterialTexture, Mesh, NormalTexture, SamplerDesc, TextureImage,
};
use tilelight::{Camera, Light, Scene};

const W: u32 = 160;
const H: u32 = 120;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn load(name: &str) -> Scene {
    gltf_import::load(&fixture(name), &ImportOptions::default()).expect(name)
}

/// The panel's UV at a world position on it: it spans -1..1 in x and y at z = 0, with u
/// along +x and v down along -y.
fn panel_uv(position: Vec3) -> Option<Vec2> {
    (position.z.abs() < 1e-3 && position.x.abs() <= 1.0 && position.y.abs() <= 1.0)
        .then(|| Vec2::new((position.x + 1.0) / 2.0, (1.0 - position.y) / 2.0))
}

#[test]
fn the_gbuffer_holds_the_normal_mapped_normal() {
    let scene = load("normal_mapped.gltf");
    let material = &scene.materials[scene.instances[0].material];
    let map = &scene.textures[material.normal_texture.as_ref().unwrap().texture];
    assert!(!map.srgb, "a normal map is linear data");
    let frame = render(
        &gpu(),
        &scene,
        W,
        H,
        TileSize::Px16,
        &RenderOptions::default(),
    );
    let (mut checked, mut off) = (0, 0);
    for i in 0..(W * H) as usize {
        let [x, y, z, w] = frame.gbuffer.position[i];
        let Some(uv) = panel_uv(Vec3::new(x, y, z)).filter(|_| w > 0.0) else {
            continue;
        };
        // Nearest sampling: the texel under the UV (pixels at a texel edge may go either way).
        let texel = |t: f32| ((t * map.width as f32) as u32).min(map.width - 1);
        let (tx, ty) = (texel(uv.x), texel(uv.y));
        let at = ((ty * map.width + tx) * 4) as usize;
        let m = Vec3::new(
            map.rgba8[at] as f32 / 255.0,
            map.rgba8[at + 1] as f32 / 255.0,
            map.rgba8[at + 2] as f32 / 255.0,
        ) * 2.0
            - 1.0;
        // The basis: T = +x, N = +z, B = cross(N, T) * w = -y (the file's w is -1).
        let want = (Vec3::X * m.x + Vec3::NEG_Y * m.y + Vec3::Z * m.z).normalize();
        let got = Vec3::from_slice(&frame.gbuffer.normal[i][..3]);
        checked += 1;
        if (got - want).length() > 4e-3 {
            off += 1;
        }
    }
    assert!(checked > 1000, "only {checked} panel pixels");
    // Only pixels on a texel edge may disagree.
    assert!(
        off * 10 < checked,
        "{off} of {checked} normals differ from the CPU's"
    );
}

#[test]
fn mikktspace_tangents_match_the_files_own() {
    let with = load("normal_mapped.gltf");
    let without = load("normal_mapped_no_tangents.gltf");
    let panel = |s: &Scene| s.meshes[s.instances[0].mesh].clone();
    assert!(panel(&without)
        .tangents
        .iter()
        .all(|t| (*t - Vec4::new(1.0, 0.0, 0.0, -1.0)).length() < 1e-5));
    let gpu = gpu();
    let options = RenderOptions::default();
    let a = render(&gpu, &with, W, H, TileSize::Px16, &options);
    let b = render(&gpu, &without, W, H, TileSize::Px16, &options);
    for (i, (p, q)) in a.gbuffer.normal.iter().zip(&b.gbuffer.normal).enumerate() {
        let d = Vec4::from_array(*p) - Vec4::from_array(*q);
        assert!(
            d.length() < 2e-3,
            "pixel {i}: {p:?} with TANGENT, {q:?} without"
        );
    }
}

#[test]
fn the_fixture_lights_as_the_cpu_says_and_alike_tiled_and_brute_force() {
    let gpu = gpu();
    let mut scene = load("normal_mapped.gltf");
    // The lamp moves across the panel: the ridges catch it from each side.
    for x in [-1.5f32, 0.0, 1.5] {
        if let LightKind::Point { position, .. } = &mut scene.lights[0].kind {
            *position = Vec3::new(x, 0.8, 1.2);
        }
        let tiled = render(
            &gpu,
            &scene,
            W,
            H,
            TileSize::Px16,
            &RenderOptions::default(),
        );
        let brute = render(
            &gpu,
            &scene,
            W,
            H,
            TileSize::Px16,
            &RenderOptions {
                mode: ShadingMode::BruteForce,
                ..Default::default()
            },
        );
        assert_eq!(
            tiled.hdr.bits, brute.hdr.bits,
            "lamp at x = {x}: tiled differs from brute force"
        );
        // The fixture's lamp casts shadows: partly lit lookups add their filter's slack.
        let inputs = common::shading_inputs(&scene, &tiled, Brdf::Phong);
        common::assert_matches_reference(&tiled, &scene, &inputs, &format!("lamp at x = {x}"));
        if x == 1.5 {
            // Cut-outs show the backdrop (at z = -1) through the panel.
            let through = tiled
                .gbuffer
                .position
                .iter()
                .filter(|p| {
                    p[3] > 0.0 && p[0].abs() < 0.9 && p[1].abs() < 0.9 && (p[2] + 1.0).abs() < 1e-3
                })
                .count();
            assert!(
                through > 100,
                "only {through} pixels see the backdrop through the holes"
            );
            check("normal_mapped_cutout", &tiled.image);
        }
    }
}

#[test]
fn a_mirrored_panel_mirrors_its_normal_map() {
    let gpu = gpu();
    let scene = load("normal_mapped.gltf");
    let mut mirrored = scene.clone();
    mirrored.instances[0].transform = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    let options = RenderOptions::default();
    let a = render(&gpu, &scene, W, H, TileSize::Px16, &options);
    let b = render(&gpu, &mirrored, W, H, TileSize::Px16, &options);
    // The camera looks straight down -z at x = 0: the mirrored panel is the image flipped
    // left to right, its normals' x turned round.
    let (mut compared, mut off) = (0, 0);
    for y in 0..H {
        for x in 0..W {
            let i = (y * W + x) as usize;
            let j = (y * W + (W - 1 - x)) as usize;
            if a.gbuffer.position[i][2].abs() > 1e-3 || a.gbuffer.position[i][3] <= 0.0 {
                continue;
            }
            let n = a.gbuffer.normal[i];
            let m = b.gbuffer.normal[j];
            compared += 1;
            if (n[0] + m[0]).abs() > 4e-3
                || (n[1] - m[1]).abs() > 4e-3
                || (n[2] - m[2]).abs() > 4e-3
            {
                off += 1;
            }
        }
    }
    assert!(compared > 1000, "{compared} panel pixels");
    // Only pixels on a texel edge may sample the neighbouring texel.
    assert!(
        off * 10 < compared,
        "{off} of {compared} mirrored normals are wrong"
    );
}

#[test]
fn vertex_colours_multiply_the_material() {
    let mut scene = Scene::new(Camera::look_at(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO));
    scene.ambient = Vec3::splat(0.6);
    let mut quad = Mesh::plane(2.0);
    // Red, green, blue and white corners.
    quad.colors = vec![
        Vec4::new(1.0, 0.1, 0.1, 1.0),
        Vec4::new(0.1, 1.0, 0.1, 1.0),
        Vec4::new(0.1, 0.1, 1.0, 1.0),
        Vec4::ONE,
    ];
    let quad = scene.add_mesh(quad);
    let material = scene.add_material(Material::new(Vec3::splat(0.9), 16.0, 0.3));
    scene.add_instance(
        quad,
        material,
        Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
    );
    scene.lights = vec![Light::point(Vec3::new(0.5, 0.5, 2.0), 6.0, Vec3::ONE, 1.0)];
    let frame = render(
        &gpu(),
        &scene,
        W,
        H,
        TileSize::Px16,
        &RenderOptions::default(),
    );
    // The G-buffer's albedo is the material's colour times the interpolated vertex colour.
    let centre = (H / 2 * W + W / 2) as usize;
    let albedo = frame.gbuffer.albedo[centre];
    // The centre lies on the diagonal from corner 0 to corner 2, both triangles' shared edge.
    let mean = (Vec3::new(1.0, 0.1, 0.1) + Vec3::new(0.1, 0.1, 1.0)) / 2.0;
    for (c, &expected) in mean.to_array().iter().enumerate() {
        assert!(
            (albedo[c] - 0.9 * expected).abs() < 0.05,
            "centre albedo {albedo:?}"
        );
    }
    check("vertex_colours", &frame.image);
}

#[test]
fn alpha_modes_import_as_masks_and_blends() {
    let scene = load("normal_mapped.gltf");
    assert_eq!(scene.materials[0].alpha_mode, AlphaMode::Mask(0.5));
    let blend = load("blend.gltf");
    assert_eq!(blend.materials[0].alpha_mode, AlphaMode::Blend);
    // A blended material renders with no warning: the transparent pass draws it.
    let out = Command::new(env!("CARGO_BIN_EXE_tilelight"))
        .args([
            "render",
            fixture("blend.gltf").to_str().unwrap(),
            "--width",
            "16",
            "--height",
            "16",
        ])
        .arg("--out")
        .arg(Path::new(env!("CARGO_TARGET_TMPDIR")).join("blend.png"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("glass"), "{stderr}");
}

/// A one-colour RGBA8 image: every sample of it, at any level and filter, is this texel.
fn flat_texture(name: &str, texel: [u8; 4], srgb: bool) -> TextureImage {
    TextureImage {
        name: name.into(),
        width: 4,
        height: 4,
        rgba8: texel.repeat(16),
        srgb,
    }
}

/// A camera on +z looking at the origin, and the plane of `Mesh::plane` turned to face it.
fn facing_panel_scene() -> (Scene, usize) {
    let mut scene = Scene::new(Camera::look_at(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO));
    scene.ambient = Vec3::ONE;
    let panel = scene.add_mesh(Mesh::plane(2.0).with_tangents());
    (scene, panel)
}

#[test]
fn the_normal_maps_scale_applies_to_both_axes() {
    // Tangent-space (0.5, -0.5, 0.8): both in-plane components nonzero, so a scale lost on
    // either axis tilts the normal another way.
    let texel = [191, 64, 230, 255];
    let m = Vec3::new(191.0, 64.0, 230.0) / 255.0 * 2.0 - 1.0;
    let gpu = gpu();
    for scale in [0.0, 0.4, 2.5] {
        let (mut scene, panel) = facing_panel_scene();
        scene.textures.push(flat_texture("normals", texel, false));
        let material = scene.add_material(Material {
            normal_texture: Some(NormalTexture {
                texture: 0,
                sampler: SamplerDesc::default(),
                scale,
                transform: Default::default(),
            }),
            ..Material::new(Vec3::ONE, 16.0, 0.5)
        });
        // The plane faces +y; turned to face the camera, its tangent (+u = +x) stays +x, its
        // normal becomes +z and its bitangent cross(N, T) * w.
        scene.add_instance(
            panel,
            material,
            Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
        );
        let mesh = &scene.meshes[panel];
        let (t, w) = (mesh.tangents[0].truncate(), mesh.tangents[0].w);
        let rotate = Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
        let t = rotate.transform_vector3(t);
        let n = Vec3::Z;
        let b = n.cross(t) * w;
        let want = (t * m.x * scale + b * m.y * scale + n * m.z).normalize();
        let frame = render(
            &gpu,
            &scene,
            64,
            64,
            TileSize::Px16,
            &RenderOptions::default(),
        );
        let mut covered = 0;
        for (i, normal) in frame.gbuffer.normal.iter().enumerate() {
            if frame.gbuffer.position[i][3] <= 0.0 {
                continue;
            }
            covered += 1;
            let got = Vec3::from_slice(&normal[..3]);
            assert!(
                (got - want).length() < 2e-3,
                "scale {scale}, pixel {i}: {got} where the map gives {want}"
            );
        }
        assert!(covered > 1000, "scale {scale}: {covered} panel pixels");
    }
}

#[test]
fn the_alpha_cutoff_drops_fragments_just_below_it_and_keeps_those_just_above() {
    // Four panels side by side per cutoff: alpha from the material's factor and from the
    // texture, each one step below and one step above the cutoff.
    let gpu = gpu();
    for cutoff in [0.2f32, 0.5, 0.9] {
        let mut scene = Scene::new(Camera::look_at(Vec3::new(0.0, 0.0, 6.0), Vec3::ZERO));
        scene.ambient = Vec3::ONE;
        let panel = scene.add_mesh(Mesh::plane(1.0));
        // One 8-bit step of the texture's alpha either side; the factor alike.
        let below = ((cutoff * 255.0).floor() - 1.0) / 255.0;
        let above = ((cutoff * 255.0).ceil() + 1.0) / 255.0;
        let mut cases = Vec::new();
        for (k, (alpha, from_texture)) in
            [(below, false), (above, false), (below, true), (above, true)]
                .into_iter()
                .enumerate()
        {
            let texture = from_texture.then(|| {
                scene.textures.push(flat_texture(
                    "alpha",
                    [255, 255, 255, (alpha * 255.0).round() as u8],
                    true,
                ));
                MaterialTexture {
                    texture: scene.textures.len() - 1,
                    sampler: SamplerDesc::default(),
                    texcoord: 0,
                    transform: Default::default(),
                }
            });
            let material = scene.add_material(Material {
                base_alpha: if from_texture { 1.0 } else { alpha },
                base_color_texture: texture,
                alpha_mode: AlphaMode::Mask(cutoff),
                ..Material::new(Vec3::ONE, 16.0, 0.0)
            });
            let x = k as f32 * 1.5 - 2.25;
            scene.add_instance(
                panel,
                material,
                Mat4::from_translation(Vec3::new(x, 0.0, 0.0))
                    * Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
            );
            cases.push((x, alpha >= cutoff, from_texture));
        }
        let (w, h) = (160, 64);
        let frame = render(
            &gpu,
            &scene,
            w,
            h,
            TileSize::Px16,
            &RenderOptions::default(),
        );
        for (x, kept, from_texture) in cases {
            // The panel's centre on screen.
            let clip = scene.camera.projection(w as f32 / h as f32)
                * scene.camera.view()
                * Vec3::new(x, 0.0, 0.0).extend(1.0);
            let px = ((clip.x / clip.w * 0.5 + 0.5) * w as f32) as u32;
            let i = (h / 2 * w + px) as usize;
            let drawn = frame.gbuffer.position[i][3] > 0.0;
            let source = if from_texture { "texture" } else { "factor" };
            assert_eq!(
                drawn,
                kept,
                "cutoff {cutoff}, alpha from the {source} {}: drawn {drawn}",
                if kept { "above" } else { "below" }
            );
        }
    }
}
