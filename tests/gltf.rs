//! glTF import: every broken file gives an error naming the file and the cause; unusual but
//! valid files render; imported scenes agree with the CPU reference, put geometry and lights
//! where the file says, and render alike in tiled and brute-force mode.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{f16_ulps, gpu, render};
use glam::Vec3;
use tilelight::error::{GltfError, MeshError};
use tilelight::render::{Brdf, RenderOptions, ShadingMode, TileSize};
use tilelight::scene::gltf_import::{self, ImportOptions};
use tilelight::scene::stage::LightSpread;
use tilelight::scene::{generated, LightKind};
use tilelight::{Error, Light};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn asset(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(name)
}

fn load(path: &Path) -> tilelight::Result<tilelight::Scene> {
    gltf_import::load(path, &ImportOptions::default())
}

/// A broken file, the cause its error must have, and the words the CLI must print for it.
type Broken = (&'static str, fn(&GltfError) -> bool, &'static str);

const BROKEN: &[Broken] = &[
    (
        "does_not_exist.gltf",
        |e| matches!(e, GltfError::NotFound),
        "file not found",
    ),
    (
        "not_gltf.gltf",
        |e| matches!(e, GltfError::Parse(_)),
        "not a glTF file or malformed",
    ),
    (
        "malformed.gltf",
        |e| matches!(e, GltfError::Parse(m) if m.contains("EOF while parsing")),
        "not a glTF file or malformed: EOF while parsing",
    ),
    (
        "missing_bin.gltf",
        |e| matches!(e, GltfError::MissingFile { what: "buffer", uri } if uri == "missing.bin"),
        "buffer 'missing.bin' is missing",
    ),
    (
        "missing_image.gltf",
        |e| matches!(e, GltfError::MissingFile { what: "image", uri } if uri == "missing.png"),
        "image 'missing.png' is missing",
    ),
    (
        "accessor_index.gltf",
        |e| matches!(e, GltfError::Parse(m) if m.contains("accessor 17 does not exist")),
        "accessor 17 does not exist",
    ),
    (
        "image_without_source.gltf",
        |e| matches!(e, GltfError::BadImage { image: 0, reason } if reason.contains("neither")),
        "image 0: it has neither a uri nor a bufferView",
    ),
    (
        "image_view_without_mime.gltf",
        |e| matches!(e, GltfError::BadImage { image: 0, reason } if reason.contains("mimeType")),
        "image 0: it has a bufferView but no mimeType",
    ),
    (
        "camera_type_mismatch.gltf",
        |e| matches!(e, GltfError::UnusableCamera(0, _)),
        "camera 0 is missing the properties of the projection its type names",
    ),
    (
        "accessor_overrun.gltf",
        |e| {
            matches!(e, GltfError::AccessorOutOfRange { mesh, what: "POSITION", accessor: 0 }
                if mesh == "overrun")
        },
        "mesh 'overrun': POSITION accessor 0 reads outside its buffer",
    ),
    (
        "index_out_of_range.gltf",
        |e| {
            matches!(e, GltfError::BadMesh { mesh, reason: MeshError::IndexOutOfRange {
                index: 9, vertices: 4 } } if mesh == "bad_index")
        },
        "mesh 'bad_index': index 9 is out of range (4 vertices)",
    ),
    (
        "nan_position.gltf",
        |e| {
            matches!(e, GltfError::BadMesh { mesh, reason: MeshError::NonFinitePosition(_) }
                if mesh == "nan")
        },
        "mesh 'nan': non-finite position",
    ),
    (
        "cycle.gltf",
        |e| matches!(e, GltfError::Cycle(node) if node == "a"),
        "the node graph has a cycle through node 'a'",
    ),
    (
        "no_triangles.gltf",
        |e| matches!(e, GltfError::NoTriangles(mesh) if mesh == "dots"),
        "mesh 'dots' has no triangles",
    ),
    (
        "empty.gltf",
        |e| matches!(e, GltfError::Empty),
        "the file has no scene and no nodes",
    ),
    (
        "draco.gltf",
        |e| matches!(e, GltfError::UnsupportedExtension(x) if x == "KHR_draco_mesh_compression"),
        "requires the extension KHR_draco_mesh_compression, which is not supported",
    ),
];

#[test]
fn broken_files_give_an_error_naming_the_file_and_the_cause() {
    for (name, cause, _) in BROKEN {
        let path = fixture(name);
        match load(&path) {
            Err(e @ Error::Gltf { .. }) => {
                let message = e.to_string();
                assert!(
                    message.starts_with(&path.display().to_string()),
                    "{name}: {message}"
                );
                let Error::Gltf { reason, .. } = &e else {
                    unreachable!()
                };
                assert!(cause(reason), "{name}: the wrong cause: {reason:?}");
            }
            Err(other) => panic!("{name}: not a glTF error: {other}"),
            Ok(_) => panic!("{name} loaded"),
        }
    }
}

#[test]
fn the_cli_exits_1_on_broken_files_and_writes_no_png() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("broken.png");
    for (name, _, cause) in BROKEN {
        let _ = std::fs::remove_file(&out);
        let path = fixture(name);
        let result = Command::new(env!("CARGO_BIN_EXE_tilelight"))
            .args([
                "render",
                path.to_str().unwrap(),
                "--width",
                "32",
                "--height",
                "32",
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(1), "{name}: {stderr}");
        assert!(
            stderr.contains(cause) && stderr.contains(name),
            "{name}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{name} panicked: {stderr}");
        assert!(!out.exists(), "{name}: a PNG was written");
    }
}

#[test]
fn unusual_but_valid_files_render() {
    let gpu = gpu();
    for name in [
        "no_materials.gltf",
        "no_normals.gltf",
        "degenerate.gltf",
        "no_default_scene.gltf",
        "no_scenes.gltf",
        "topologies.gltf",
    ] {
        let mut scene = load(&fixture(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        scene.lights.push(Light::directional(
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::ONE,
            1.0,
        ));
        let frame = render(
            &gpu,
            &scene,
            48,
            48,
            TileSize::Px16,
            &RenderOptions::default(),
        );
        let covered = (0..48 * 48)
            .filter(|&i| frame.gbuffer.surface(i).is_some())
            .count();
        assert!(covered > 100, "{name}: only {covered} pixels of geometry");
        let lit = frame.hdr.pixels().filter(|p| p[0] > 0.1).count();
        assert!(lit > 100, "{name}: the geometry is not lit ({lit} pixels)");
    }
    // The strip, the fan and the plain list survive; the lines are skipped.
    let scene = load(&fixture("topologies.gltf")).unwrap();
    assert_eq!(scene.meshes.len(), 3);
    assert_eq!(
        scene
            .meshes
            .iter()
            .map(|m| m.triangle_count())
            .collect::<Vec<_>>(),
        [2, 2, 1]
    );
    // Generated face normals point out of the quad.
    let scene = load(&fixture("no_normals.gltf")).unwrap();
    assert!(scene.meshes[0].normals.iter().all(|&n| n == Vec3::Z));
}

#[test]
fn node_transforms_put_geometry_where_the_file_says() {
    let scene = load(&fixture("layout.gltf")).unwrap();
    assert_eq!(scene.camera.eye, Vec3::new(0.0, 0.0, 10.0));
    let (w, h) = (200u32, 120u32);
    let frame = render(
        &gpu(),
        &scene,
        w,
        h,
        TileSize::Px16,
        &RenderOptions::default(),
    );
    let view_proj = scene.camera.projection(w as f32 / h as f32) * scene.camera.view();
    let pixel = |p: Vec3| {
        let c = view_proj.project_point3(p);
        let (x, y) = (
            ((c.x + 1.0) * 0.5 * w as f32) as u32,
            ((1.0 - c.y) * 0.5 * h as f32) as u32,
        );
        (y * w + x) as usize
    };
    let at = |p: Vec3| {
        frame
            .gbuffer
            .surface(pixel(p))
            .map(|s| s.position.as_vec3())
    };
    // The child: parent +3 in x (TRS), child +1 in y (matrix), a unit quad.
    let child = at(Vec3::new(3.0, 1.0, 0.0)).expect("child quad");
    assert!(
        child.distance(Vec3::new(3.0, 1.0, 0.0)) < 0.05,
        "child at {child}"
    );
    assert!(at(Vec3::new(3.0, 1.45, 0.0)).is_some() && at(Vec3::new(3.0, 0.4, 0.0)).is_none());
    // The big quad: scaled 2x about -3 in x, so it reaches x = -3.9 but not x = -4.1.
    assert!(
        at(Vec3::new(-3.9, 0.9, 0.0)).is_some_and(|p| p.distance(Vec3::new(-3.9, 0.9, 0.0)) < 0.05)
    );
    assert!(at(Vec3::new(-4.1, 0.0, 0.0)).is_none());
    assert!(at(Vec3::ZERO).is_none(), "nothing is drawn at the origin");
}

#[test]
fn khr_lights_match_the_same_lights_built_through_the_api() {
    let from_file = load(&fixture("lights.gltf")).unwrap();
    let mut from_api = from_file.clone();
    from_api.lights = vec![
        Light::point(
            Vec3::new(-2.0, 2.0, 0.0),
            6.0,
            Vec3::new(1.0, 0.5, 0.25),
            2.0,
        ),
        Light::spot(
            Vec3::new(2.0, 4.0, 0.0),
            Vec3::NEG_Y,
            10.0,
            0.2,
            0.4,
            Vec3::new(0.25, 0.5, 1.0),
            3.0,
        ),
        Light::directional(Vec3::NEG_Y, Vec3::ONE, 0.25),
    ];
    // The file's lights are those, up to the rounding of node rotations.
    for (a, b) in from_file.lights.iter().zip(&from_api.lights) {
        assert_eq!((a.color, a.intensity), (b.color, b.intensity));
        match (a.kind, b.kind) {
            (
                LightKind::Point {
                    position: p,
                    range: r,
                },
                LightKind::Point {
                    position: q,
                    range: s,
                },
            ) => {
                assert!(p.distance(q) < 1e-5 && r == s);
            }
            (
                LightKind::Spot {
                    position: p,
                    direction: d,
                    range: r,
                    inner_angle: i,
                    outer_angle: o,
                },
                LightKind::Spot {
                    position: q,
                    direction: e,
                    range: s,
                    inner_angle: j,
                    outer_angle: u,
                },
            ) => {
                assert!(p.distance(q) < 1e-5 && d.distance(e) < 1e-5 && (r, i, o) == (s, j, u));
            }
            (LightKind::Directional { direction: d }, LightKind::Directional { direction: e }) => {
                assert!(d.distance(e) < 1e-5);
            }
            other => panic!("kinds differ: {other:?}"),
        }
    }
    let gpu = gpu();
    let a = render(
        &gpu,
        &from_file,
        160,
        120,
        TileSize::Px16,
        &RenderOptions::default(),
    );
    let b = render(
        &gpu,
        &from_api,
        160,
        120,
        TileSize::Px16,
        &RenderOptions::default(),
    );
    let lit = a
        .hdr
        .pixels()
        .filter(|p| p[0] > 0.05 || p[2] > 0.05)
        .count();
    assert!(lit > 2000, "the lights light little ({lit} pixels)");
    let worst = a
        .hdr
        .bits
        .iter()
        .zip(&b.hdr.bits)
        .flat_map(|(p, q)| (0..3).map(move |c| f16_ulps(p[c], q[c])))
        .max()
        .unwrap();
    assert!(worst <= 1, "file and API lights differ by {worst} ULP");
}

#[test]
fn an_imported_scene_agrees_with_the_cpu_reference() {
    let scene = load(&asset("showcase.glb")).unwrap();
    assert_eq!(scene.lights.len(), 3);
    for brdf in Brdf::ALL {
        let options = RenderOptions {
            brdf,
            ..Default::default()
        };
        let frame = render(&gpu(), &scene, 200, 120, TileSize::Px16, &options);
        // The file's lights cast shadows: partly lit lookups add their filter's slack.
        let inputs = common::shading_inputs(&scene, &frame, brdf);
        common::assert_matches_reference(&frame, &scene, &inputs, brdf.name());
        // The material channels: the spheres' extras set shininess 64 under Phong; the gold
        // sphere is a metal of roughness 0.3 under metallic-roughness.
        match brdf {
            Brdf::Phong => assert!(frame.gbuffer.albedo.iter().any(|a| a[3] == 64.0)),
            Brdf::Pbr => assert!(frame
                .gbuffer
                .normal
                .iter()
                .zip(&frame.gbuffer.albedo)
                .any(|(n, a)| n[3] == 1.0 && (a[3] - 0.3).abs() < 1e-3)),
        }
    }
}

#[test]
fn bundled_assets_render_alike_tiled_and_brute_force() {
    let gpu = gpu();
    for name in ["colonnade.gltf", "showcase.glb"] {
        let mut scene = load(&asset(name)).unwrap();
        // Many-light work: random lights inside the bounds on top of the file's own, shaded
        // with the files' own model.
        LightSpread::Benchmark.add(&mut scene, 300, 7, Brdf::Pbr);
        let shade = |mode| RenderOptions {
            mode,
            brdf: Brdf::Pbr,
            ..Default::default()
        };
        let tiled = render(
            &gpu,
            &scene,
            197,
            111,
            TileSize::Px16,
            &shade(ShadingMode::Tiled),
        );
        let brute = render(
            &gpu,
            &scene,
            197,
            111,
            TileSize::Px16,
            &shade(ShadingMode::BruteForce),
        );
        assert!(
            tiled.hdr.bits == brute.hdr.bits,
            "{name}: tiled and brute force differ"
        );
        let covered = (0..197 * 111)
            .filter(|&i| tiled.gbuffer.surface(i).is_some())
            .count();
        assert!(covered > 197 * 111 / 2, "{name}: little geometry in view");
    }
}

#[test]
fn the_colonnade_floor_is_textured_and_the_camera_is_the_files() {
    let scene = load(&asset("colonnade.gltf")).unwrap();
    assert_eq!(scene.textures.len(), 1);
    assert!(scene.camera.eye.distance(Vec3::new(0.0, 2.4, 12.5)) < 1e-4);
    // One spot (30 cd) has no range in the file: derived as 16 * sqrt(intensity), where
    // I / d^2 falls to 1/256.
    let derived = scene.lights.iter().filter_map(|l| match l.kind {
        LightKind::Spot { range, .. } => Some(range),
        _ => None,
    });
    assert!(
        derived
            .clone()
            .any(|r| (r - 16.0 * 30f32.sqrt()).abs() < 1e-3),
        "{:?}",
        derived.collect::<Vec<_>>()
    );
    let frame = render(
        &gpu(),
        &scene,
        160,
        90,
        TileSize::Px16,
        &RenderOptions::default(),
    );
    // The checker's two tones show in the G-buffer albedo of the floor (y = 0).
    let mut tones: Vec<u32> = (0..160 * 90)
        .filter(|&i| {
            frame
                .gbuffer
                .surface(i)
                .is_some_and(|s| s.position.y.abs() < 1e-3)
        })
        .map(|i| (frame.gbuffer.albedo[i][0] * 100.0).round() as u32)
        .collect();
    tones.sort_unstable();
    tones.dedup();
    assert!(tones.len() >= 2, "floor albedo is uniform: {tones:?}");
    // --light-range: the override applies to lights without a range.
    let options = ImportOptions {
        default_light_range: Some(3.0),
        ..Default::default()
    };
    let scene = gltf_import::load(&asset("colonnade.gltf"), &options).unwrap();
    assert!(scene
        .lights
        .iter()
        .any(|l| matches!(l.kind, LightKind::Spot { range, .. } if range == 3.0)));
}

#[test]
fn camera_choice() {
    let options = ImportOptions {
        camera: Some(3),
        ..Default::default()
    };
    assert!(matches!(
        gltf_import::load(&asset("showcase.glb"), &options),
        Err(Error::Gltf {
            reason: GltfError::NoSuchCamera(3, 1),
            ..
        })
    ));
    // Without a camera the view frames the scene's bounds.
    let scene = load(&fixture("no_materials.gltf")).unwrap();
    assert_eq!(scene.camera.target, Vec3::ZERO);
}

#[test]
fn texture_transforms_match_the_same_transform_baked_into_the_uvs() {
    let gpu = gpu();
    let options = RenderOptions::default();
    // Full ambient light: the image is the texture as mapped.
    let shoot = |name: &str| {
        let mut scene = load(&fixture(name)).unwrap();
        scene.ambient = Vec3::ONE;
        render(&gpu, &scene, 96, 96, TileSize::Px16, &options).image
    };
    let transformed = shoot("texture_transform.gltf");
    common::save_for_review("texture_transform", &transformed);
    let baked = shoot("texture_transform_baked.gltf");
    // Nearest sampling: a rounding difference at a texel edge may flip a pixel, no more.
    let differing = |a: &image::RgbaImage, b: &image::RgbaImage| {
        a.pixels()
            .zip(b.pixels())
            .filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > 2))
            .count()
    };
    let flipped = differing(&transformed, &baked);
    assert!(flipped <= 96, "{flipped} pixels differ from the baked UVs");
    // And the transform does something: without it the image is another one.
    let mut plain = load(&fixture("texture_transform.gltf")).unwrap();
    plain.ambient = Vec3::ONE;
    for material in &mut plain.materials {
        if let Some(t) = material.base_color_texture.as_mut() {
            t.transform = Default::default();
        }
    }
    let untransformed = render(&gpu, &plain, 96, 96, TileSize::Px16, &options).image;
    assert!(differing(&transformed, &untransformed) > 1000);
}

/// The brightest 1% of an image's pixels, by their brightest channel.
fn top_percent(image: &image::RgbaImage) -> u8 {
    let mut values: Vec<u8> = image
        .pixels()
        .map(|p| p.0[..3].iter().copied().max().unwrap())
        .collect();
    values.sort_unstable();
    values[values.len() - values.len() / 100 - 1]
}

#[test]
fn a_file_without_lights_is_visible_at_first_look() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("first-look");
    std::fs::create_dir_all(&dir).unwrap();
    let shot = |extra: &[&str]| {
        let out = dir.join("look.png");
        let result = Command::new(env!("CARGO_BIN_EXE_tilelight"))
            .args(["render", fixture("no_materials.gltf").to_str().unwrap()])
            .args([
                "--width",
                "96",
                "--height",
                "64",
                "--out",
                out.to_str().unwrap(),
            ])
            .args(extra)
            .output()
            .unwrap();
        assert!(
            result.status.success(),
            "{}",
            String::from_utf8_lossy(&result.stderr)
        );
        let stderr = String::from_utf8_lossy(&result.stderr).into_owned();
        (image::open(&out).unwrap().to_rgba8(), stderr)
    };
    let (image, stderr) = shot(&[]);
    assert!(
        stderr.contains("has no lights: added a key and a fill light"),
        "{stderr}"
    );
    assert!(
        top_percent(&image) > 64,
        "brightest 1%: {}",
        top_percent(&image)
    );
    let (dark, stderr) = shot(&["--no-default-lights"]);
    assert!(!stderr.contains("has no lights"), "{stderr}");
    assert!(
        top_percent(&dark) < 64,
        "without the rig: {}",
        top_percent(&dark)
    );
}

#[test]
fn random_lights_for_files_follow_the_scene_size() {
    let gpu = gpu();
    for size in [1.0f32, 100.0] {
        // A box on a floor, both `size` across.
        let mut scene = tilelight::Scene::new(tilelight::Camera::look_at(Vec3::ONE, Vec3::ZERO));
        let floor = scene.add_mesh(tilelight::scene::Mesh::plane(size * 3.0));
        let cube = scene.add_mesh(tilelight::scene::Mesh::cuboid(Vec3::splat(size)));
        let white = scene.add_material(tilelight::scene::Material::default());
        scene.add_instance(floor, white, glam::Mat4::IDENTITY);
        scene.add_instance(
            cube,
            white,
            glam::Mat4::from_translation(Vec3::Y * size * 0.5),
        );
        scene.camera = tilelight::Camera::framing(scene.bounds());
        generated::add_scaled_lights(&mut scene, 64, 5);
        let image = render(
            &gpu,
            &scene,
            96,
            64,
            TileSize::Px16,
            &RenderOptions::default(),
        )
        .image;
        assert!(
            top_percent(&image) > 64,
            "{size}-unit scene: brightest 1% {}",
            top_percent(&image)
        );
    }
}
