//! Offscreen regression suite: fixed scenes for every lighting feature, compared with golden
//! PNGs under tests/golden/ (see tests/common/golden.rs for the allowances and blessing), on
//! lavapipe, which drew them, and again on SwiftShader, each golden within its own allowance.

mod common;

use common::golden::{self, check};
use common::{config, gpu, render, render_at, swiftshader, Frame};
use glam::{Mat4, Vec3};
use tilelight::render::{
    Brdf, DebugView, Msaa, RenderOptions, ShadingMode, TileClasses, TileSize, Tonemap,
};
use tilelight::scene::{generated, Camera, LightKind, Material, Mesh};
use tilelight::{Light, Scene};

const W: u32 = 160;
const H: u32 = 120;

/// Every other test of this file again on SwiftShader, in a child process: each golden within
/// its SwiftShader allowance, and each perturbation caught by it.
#[test]
fn goldens_hold_on_swiftshader() {
    if !swiftshader::in_child() {
        return swiftshader::run_all_in_child(&["goldens_stay_small"]);
    }
    let adapter = gpu().adapter_summary();
    println!("adapter: {adapter}");
    assert!(adapter.starts_with("SwiftShader"), "got {adapter}");
}

fn shoot(scene: &Scene, options: &RenderOptions) -> Frame {
    render(&gpu(), scene, W, H, TileSize::Px16, options)
}

fn lit(scene: &Scene) -> image::RgbaImage {
    shoot(scene, &RenderOptions::default()).image
}

/// A grey floor and, on it, a smooth sphere and a faceted one; no lights, dim ambient.
fn stage() -> Scene {
    let mut scene = Scene::new(Camera::look_at(
        Vec3::new(0.0, 4.0, 8.0),
        Vec3::new(0.0, 0.6, 0.0),
    ));
    scene.ambient = Vec3::splat(0.03);
    let floor = scene.add_mesh(Mesh::plane(30.0));
    let sphere = Mesh::sphere(1.0, 32, 16);
    let faceted = scene.add_mesh(sphere.faceted());
    let smooth = scene.add_mesh(sphere);
    let grey = scene.add_material(Material::new(Vec3::splat(0.6), 16.0, 0.2));
    let red = scene.add_material(Material::new(Vec3::new(0.8, 0.2, 0.15), 64.0, 1.0));
    scene.add_instance(floor, grey, Mat4::IDENTITY);
    scene.add_instance(
        smooth,
        red,
        Mat4::from_translation(Vec3::new(-1.4, 1.0, 0.0)),
    );
    scene.add_instance(
        faceted,
        red,
        Mat4::from_translation(Vec3::new(1.4, 1.0, 0.0)),
    );
    scene
}

fn with_lights(mut scene: Scene, lights: Vec<Light>) -> Scene {
    scene.lights = lights;
    scene
}

#[test]
fn ambient_only() {
    let mut scene = generated::grid();
    scene.ambient = Vec3::splat(0.35);
    check("ambient_only", &lit(&scene));
}

#[test]
fn one_directional_light() {
    let sun = Light::directional(Vec3::new(-0.5, -1.0, -0.4), Vec3::new(1.0, 0.95, 0.85), 0.7);
    check("directional", &lit(&with_lights(stage(), vec![sun])));
}

#[test]
fn point_light_at_its_range_edge() {
    // Range 6 at height 2: on the floor the light ends in a ring of radius sqrt(32) ≈ 5.7.
    let point = Light::point(Vec3::new(0.0, 2.0, 0.0), 6.0, Vec3::ONE, 1.2);
    check("point_range_edge", &lit(&with_lights(stage(), vec![point])));
}

#[test]
fn spot_light_inner_and_outer_cone() {
    let spot = Light::spot(
        Vec3::new(0.0, 5.0, 2.0),
        Vec3::new(0.0, -1.0, -0.35),
        14.0,
        15f32.to_radians(),
        32f32.to_radians(),
        Vec3::new(1.0, 0.9, 0.7),
        4.0,
    );
    check("spot_cones", &lit(&with_lights(stage(), vec![spot])));
}

fn highlight_scene(eye: Vec3) -> Scene {
    let mut scene = with_lights(
        stage(),
        vec![Light::point(
            Vec3::new(-3.0, 4.0, 3.0),
            12.0,
            Vec3::ONE,
            2.0,
        )],
    );
    scene.camera.eye = eye;
    scene
}

/// The brightest pixel of an image (the specular highlight).
fn brightest(image: &image::RgbaImage) -> (u32, u32) {
    let (i, _) = image
        .pixels()
        .enumerate()
        .max_by_key(|(_, p)| u32::from(p.0[0]) + u32::from(p.0[1]) + u32::from(p.0[2]))
        .unwrap();
    (i as u32 % W, i as u32 / W)
}

#[test]
fn specular_highlight_moves_with_the_camera() {
    let a = lit(&highlight_scene(Vec3::new(0.0, 4.0, 8.0)));
    let b = lit(&highlight_scene(Vec3::new(-5.0, 3.0, 6.5)));
    check("specular_view_a", &a);
    check("specular_view_b", &b);
    // A reflection, not a diffuse spot: seen from elsewhere it lands elsewhere on the sphere.
    let (pa, pb) = (brightest(&a), brightest(&b));
    assert!(
        pa.0.abs_diff(pb.0) + pa.1.abs_diff(pb.1) > 4,
        "highlight stayed at {pa:?}"
    );
}

#[test]
fn smooth_and_hard_normals_on_the_same_sphere() {
    let light = Light::point(Vec3::new(0.0, 4.0, 4.0), 12.0, Vec3::ONE, 2.5);
    let image = lit(&with_lights(stage(), vec![light]));
    check("smooth_vs_hard", &image);
}

#[test]
fn three_overlapping_coloured_lights_add() {
    let at = |x: f32, z: f32| Vec3::new(x, 1.5, z);
    let lights = vec![
        Light::point(at(-1.2, 1.5), 5.0, Vec3::new(1.0, 0.0, 0.0), 2.0),
        Light::point(at(1.2, 1.5), 5.0, Vec3::new(0.0, 1.0, 0.0), 2.0),
        Light::point(at(0.0, 3.4), 5.0, Vec3::new(0.0, 0.0, 1.0), 2.0),
    ];
    let mut scene = Scene::new(Camera::look_at(
        Vec3::new(0.0, 9.0, 7.0),
        Vec3::new(0.0, 0.0, 2.0),
    ));
    scene.ambient = Vec3::ZERO;
    let floor = scene.add_mesh(Mesh::plane(30.0));
    let white = scene.add_material(Material::new(Vec3::ONE, 8.0, 0.0));
    scene.add_instance(floor, white, Mat4::IDENTITY);
    check("three_lights", &lit(&with_lights(scene, lights)));
}

#[test]
fn red_cube_under_blue_and_blue_cube_under_red_are_black() {
    let frame = shoot(&generated::colour_cubes(), &RenderOptions::default());
    check("colour_cubes", &frame.image);
    // The middle (red under blue) and right (blue under red) cubes render black: check the
    // pixels the cubes cover in the G-buffer.
    let mut black = [0usize; 2];
    for (i, texel) in frame.hdr.pixels().enumerate() {
        let Some(s) = frame.gbuffer.surface(i) else {
            continue;
        };
        let cube = if s.position.x.abs() < 1.0 && s.position.y > 0.01 {
            0
        } else if (s.position.x - 3.0).abs() < 1.0 && s.position.y > 0.01 {
            1
        } else {
            continue;
        };
        if texel[..3].iter().all(|&c| c == 0.0) {
            black[cube] += 1;
        } else {
            panic!("cube {cube} is not black at pixel {i}: {texel:?}");
        }
    }
    assert!(
        black.iter().all(|&n| n > 100),
        "cube pixels found: {black:?}"
    );
}

#[test]
fn two_thousand_random_lights_tiled() {
    let scene = generated::builtin("grid", 2000, 42).unwrap();
    let options = RenderOptions {
        mode: ShadingMode::Tiled,
        ..Default::default()
    };
    check("random_2000", &shoot(&scene, &options).image);
}

#[test]
fn resolution_not_a_multiple_of_the_tile() {
    let scene = generated::builtin("grid", 300, 5).unwrap();
    let frame = render(
        &gpu(),
        &scene,
        150,
        97,
        TileSize::Px16,
        &RenderOptions::default(),
    );
    check("odd_resolution", &frame.image);
}

#[test]
fn each_tonemap() {
    let mut scene = generated::builtin("grid", 150, 9).unwrap();
    scene.lights.push(Light::directional(
        Vec3::new(0.3, -1.0, -0.5),
        Vec3::ONE,
        1.5,
    ));
    for (name, tonemap) in [
        ("tonemap_none", Tonemap::None),
        ("tonemap_reinhard", Tonemap::Reinhard),
        ("tonemap_aces", Tonemap::Aces),
    ] {
        let options = RenderOptions {
            tonemap,
            exposure: 1.5,
            ..Default::default()
        };
        check(name, &shoot(&scene, &options).image);
    }
}

/// The comparison must be able to fail: small deliberate changes to a golden scene.
#[test]
fn comparison_catches_a_doubled_shininess() {
    let scene = highlight_scene(Vec3::new(0.0, 4.0, 8.0));
    let expected = image::open(golden::golden_path("specular_view_a"))
        .expect("golden")
        .to_rgba8();
    let mut changed = scene.clone();
    for m in &mut changed.materials {
        m.shininess *= 2.0;
    }
    let (comparison, _) = golden::compare(&expected, &lit(&changed));
    let allowance = golden::allowance("specular_view_a");
    assert!(
        !comparison.passes(&allowance),
        "doubling shininess went unnoticed: {comparison:?}"
    );
    // The unchanged scene still passes, so it is the change that fails.
    assert!(golden::compare(&expected, &lit(&scene))
        .0
        .passes(&allowance));
}

#[test]
fn comparison_catches_a_light_moved_by_a_few_pixels() {
    let point = |x: f32| Light::point(Vec3::new(x, 2.0, 0.0), 6.0, Vec3::ONE, 1.2);
    let expected = image::open(golden::golden_path("point_range_edge"))
        .expect("golden")
        .to_rgba8();
    // 0.15 units is about three pixels at this distance.
    let (comparison, _) =
        golden::compare(&expected, &lit(&with_lights(stage(), vec![point(0.15)])));
    let allowance = golden::allowance("point_range_edge");
    assert!(
        !comparison.passes(&allowance),
        "moving the light went unnoticed: {comparison:?}"
    );
    assert!(
        golden::compare(&expected, &lit(&with_lights(stage(), vec![point(0.0)])))
            .0
            .passes(&allowance)
    );
}

/// One light lost from 2000: the light nearest the point the camera looks at, whose reach the
/// frame shows.
#[test]
fn comparison_catches_a_lost_light() {
    let scene = generated::builtin("grid", 2000, 42).unwrap();
    let options = RenderOptions {
        mode: ShadingMode::Tiled,
        ..Default::default()
    };
    let expected = image::open(golden::golden_path("random_2000"))
        .expect("golden")
        .to_rgba8();
    let target = scene.camera.target;
    let nearest = (0..scene.lights.len())
        .filter_map(|i| match scene.lights[i].kind {
            LightKind::Point { position, .. } | LightKind::Spot { position, .. } => {
                Some((i, position.distance(target)))
            }
            LightKind::Directional { .. } => None,
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a point or spot light")
        .0;
    let mut lost = scene.clone();
    lost.lights.remove(nearest);
    let (comparison, _) = golden::compare(&expected, &shoot(&lost, &options).image);
    let allowance = golden::allowance("random_2000");
    assert!(
        !comparison.passes(&allowance),
        "losing light {nearest} went unnoticed: {comparison:?}"
    );
    assert!(golden::compare(&expected, &shoot(&scene, &options).image)
        .0
        .passes(&allowance));
}

#[test]
fn goldens_stay_small() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    for entry in std::fs::read_dir(&dir).expect("tests/golden") {
        let path = entry.unwrap().path();
        let size = std::fs::metadata(&path).unwrap().len();
        assert!(
            size < 64 * 1024,
            "{} is {size} bytes (keep goldens under 64 KiB)",
            path.display()
        );
    }
}

#[test]
fn each_bundled_asset() {
    for name in ["colonnade.gltf", "showcase.glb"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets")
            .join(name);
        let scene = tilelight::scene::gltf_import::load(&path, &Default::default()).unwrap();
        let golden_name = format!("asset_{}", name.split('.').next().unwrap());
        // A file's own model, as the command line renders it.
        let options = RenderOptions {
            brdf: Brdf::Pbr,
            ..Default::default()
        };
        check(&golden_name, &shoot(&scene, &options).image);
    }
}

/// The metallic-roughness model on flat boxes: a gold metal, a smooth and a rough dielectric
/// on a rough floor, under point lights, a spot and a low sun.
#[test]
fn metal_and_dielectrics() {
    let options = RenderOptions {
        brdf: Brdf::Pbr,
        ..Default::default()
    };
    check(
        "pbr_metal_and_dielectrics",
        &shoot(&common::pbr::metal_and_dielectrics(), &options).image,
    );
}

#[test]
fn lights_per_pixel_heatmap() {
    let scene = generated::builtin("grid", 600, 3).unwrap();
    let options = RenderOptions {
        debug_view: tilelight::render::DebugView::Heatmap,
        heatmap_max: 50,
        ..Default::default()
    };
    // Large enough for the legend (a 256-pixel colour bar with its numbers).
    let gpu = gpu();
    let frame = render(&gpu, &scene, 320, 180, TileSize::Px16, &options);
    check("heatmap", &frame.image);
    // The default culling is binned: binning only ever removes lights from a cell's list,
    // so no cell shades more lights than with flat culling (and a few shade fewer). Both
    // unclassed: a few-light tile's cells keep the lights their world bounds meet, where the
    // tiled entry also culls by their view-space bounds, so they may keep more.
    let unclassed = RenderOptions {
        tile_classes: tilelight::render::TileClasses::Off,
        ..options
    };
    let frame = render(&gpu, &scene, 320, 180, TileSize::Px16, &unclassed);
    let flat = RenderOptions {
        culling: tilelight::render::Culling::Flat,
        ..unclassed
    };
    let flat = render(&gpu, &scene, 320, 180, TileSize::Px16, &flat);
    let (mut fewer, mut total) = (0, 0);
    for y in 0..180 {
        for x in 0..320 {
            let (binned, flat) = (
                frame.tile_stats.at_pixel(x, y),
                flat.tile_stats.at_pixel(x, y),
            );
            assert!(
                binned <= flat,
                "pixel ({x}, {y}): binned {binned}, flat {flat}"
            );
            fewer += usize::from(binned < flat);
            total += 1;
        }
    }
    println!("{fewer} of {total} pixels shade fewer lights binned than flat");
}

/// A double-sided panel seen from behind, lit from the viewer's side: its back face shades
/// with the normal turned to the viewer. Were the normal not flipped, the panel would be dark.
#[test]
fn double_sided_back_face() {
    let mut scene = Scene::new(Camera::look_at(
        Vec3::new(0.5, 1.5, -6.0),
        Vec3::new(0.0, 1.5, 0.0),
    ));
    scene.ambient = Vec3::splat(0.02);
    // The plane faces +Y; turned up it faces +Z, away from the camera at -Z.
    let panel = scene.add_mesh(Mesh::plane(3.0));
    let floor = scene.add_mesh(Mesh::plane(20.0));
    let grey = scene.add_material(Material::new(Vec3::splat(0.5), 16.0, 0.2));
    let two_sided = scene.add_material(Material {
        double_sided: true,
        ..Material::new(Vec3::new(0.9, 0.6, 0.2), 32.0, 0.6)
    });
    scene.add_instance(floor, grey, Mat4::IDENTITY);
    scene.add_instance(
        panel,
        two_sided,
        Mat4::from_translation(Vec3::new(0.0, 1.6, 0.0))
            * Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
    );
    scene.lights = vec![Light::point(
        Vec3::new(-1.0, 2.5, -2.5),
        8.0,
        Vec3::ONE,
        2.0,
    )];
    let image = lit(&scene);
    // The panel's middle is well lit from behind.
    let middle = image.get_pixel(W / 2, H / 2 - 8);
    assert!(middle.0[0] > 120, "the back face is dark: {middle:?}");
    check("double_sided_back_face", &image);
}

/// The lights themselves, drawn as glowing discs in their colours; the one behind the sphere
/// is hidden by it.
#[test]
fn light_markers() {
    let options = RenderOptions {
        show_lights: true,
        ..Default::default()
    };
    check("light_markers", &shoot(&marker_scene(), &options).image);
}

fn marker_scene() -> Scene {
    with_lights(
        stage(),
        vec![
            Light::point(
                Vec3::new(-2.5, 1.5, 1.5),
                5.0,
                Vec3::new(1.0, 0.3, 0.2),
                1.5,
            ),
            Light::point(Vec3::new(2.5, 2.0, 1.0), 5.0, Vec3::new(0.2, 0.5, 1.0), 1.5),
            Light::spot(
                Vec3::new(0.0, 3.0, 1.0),
                Vec3::NEG_Y,
                6.0,
                0.3,
                0.5,
                Vec3::new(0.3, 1.0, 0.3),
                2.0,
            ),
            // Behind the smooth sphere, seen from the camera.
            Light::point(Vec3::new(-1.4, 1.0, -1.5), 3.0, Vec3::ONE, 1.0),
        ],
    )
}

fn shoot_msaa(scene: &Scene, options: &RenderOptions) -> image::RgbaImage {
    render_at(
        &gpu(),
        scene,
        config(W, H, TileSize::Px16, Msaa::X4),
        options,
    )
    .image
}

/// At four samples: the lit image, the heatmap (each sample's cell), the tile classes, the
/// edges view and the markers (each occluded in proportion to the samples in front of it).
#[test]
fn four_samples_lit_heatmap_and_markers() {
    let scene = marker_scene();
    check("msaa_lit", &shoot_msaa(&scene, &RenderOptions::default()));
    // The heatmap of the culled cells: unclassed, every tile culls per cell (a classed
    // frame's per-pixel tiles count the lights each pixel block kept).
    let heatmap = RenderOptions {
        debug_view: DebugView::Heatmap,
        heatmap_max: 4,
        tile_classes: TileClasses::Off,
        ..Default::default()
    };
    check("msaa_heatmap", &shoot_msaa(&scene, &heatmap));
    // Each tile's class, with the legend: ambient sky, the few-light floor, and the few-light
    // tiles that hold the boxes' edges. At a threshold of its own, so that the picture shows
    // the view, not whichever threshold is the default.
    let classes = RenderOptions {
        debug_view: DebugView::Classes,
        tile_classes: TileClasses::FewLights(8),
        ..Default::default()
    };
    check("msaa_classes", &shoot_msaa(&scene, &classes));
    let markers = RenderOptions {
        show_lights: true,
        ..Default::default()
    };
    check("msaa_markers", &shoot_msaa(&scene, &markers));
    let edges = RenderOptions {
        debug_view: DebugView::Edges,
        ..Default::default()
    };
    check("msaa_edges", &shoot_msaa(&scene, &edges));
}

/// The four-sample golden catches a change of one sample's worth: the view moved a quarter
/// of a pixel (each edge pixel gains or loses a sample of each side), and the same frame at
/// one sample.
#[test]
fn four_sample_comparison_catches_a_quarter_pixel_shift_and_one_sample() {
    let expected = image::open(golden::golden_path("msaa_lit"))
        .expect("golden")
        .to_rgba8();
    let scene = marker_scene();
    let options = RenderOptions::default();
    let mut shifted = scene.clone();
    let camera = &mut shifted.camera;
    // A quarter pixel of the 160-pixel width, at the target's distance, sideways.
    let distance = camera.eye.distance(camera.target);
    let pixel = 2.0 * distance * (camera.fov_y * 0.5).tan() / H as f32;
    let side = (camera.target - camera.eye).cross(camera.up).normalize();
    camera.eye += side * pixel * 0.25;
    camera.target += side * pixel * 0.25;
    let (moved, _) = golden::compare(&expected, &shoot_msaa(&shifted, &options));
    let allowance = golden::allowance("msaa_lit");
    assert!(
        !moved.passes(&allowance),
        "a quarter-pixel shift went unnoticed: {moved:?}"
    );
    let (single, _) = golden::compare(&expected, &shoot(&scene, &options).image);
    assert!(
        !single.passes(&allowance),
        "one sample a pixel went unnoticed: {single:?}"
    );
    assert!(golden::compare(&expected, &shoot_msaa(&scene, &options))
        .0
        .passes(&allowance));
}
