//! Files and arguments as a hostile user would write them: every case gives a typed error or a
//! correct image, never a panic, an abort, a read outside the scene's folder, a special file
//! replaced, a leftover temporary file or an allocation beyond the import budget.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use base64::Engine;
use glam::{Mat4, Vec3};
use tilelight::error::{GltfError, MeshError};
use tilelight::render::{Msaa, RendererConfig, TileSize, OFFSCREEN_FORMAT};
use tilelight::scene::gltf_import::{self, load_slice, ImportBudget, ImportOptions};
use tilelight::scene::{Material, Mesh};
use tilelight::{Camera, Error, Renderer, Scene};

/// A fresh folder under the target's temporary directory.
fn folder(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("hostile")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn b64(bytes: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// One triangle read from buffer 0, whose URI is `uri`; `image` adds a textured material
/// whose image has that URI.
fn triangle_json(buffer_uri: &str, image_uri: Option<&str>) -> String {
    let material = match image_uri {
        Some(uri) => format!(
            r#","materials":[{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":0}}}}}}],
            "textures":[{{"source":0}}],"images":[{{"uri":"{uri}"}}]"#
        ),
        None => String::new(),
    };
    let prim_material = if image_uri.is_some() {
        r#","material":0"#
    } else {
        ""
    };
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
        "meshes":[{{"name":"tri","primitives":[{{"attributes":{{"POSITION":0}}{prim_material}}}]}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",
            "min":[0,0,0],"max":[1,1,0]}}],
        "bufferViews":[{{"buffer":0,"byteLength":36}}],
        "buffers":[{{"byteLength":36,"uri":"{buffer_uri}"}}]{material}}}"#
    )
}

fn triangle_bytes() -> Vec<u8> {
    [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect()
}

fn load_in(dir: &Path, json: &str) -> tilelight::Result<Scene> {
    let path = dir.join("scene.gltf");
    std::fs::write(&path, json).unwrap();
    gltf_import::load(&path, &ImportOptions::default())
}

#[test]
fn uris_never_leave_the_scene_folder() {
    let root = folder("uris");
    let scene_dir = root.join("scene");
    std::fs::create_dir_all(&scene_dir).unwrap();
    // A secret beside the scene's folder, of a size that must not be told.
    std::fs::write(root.join("secret.bin"), vec![7u8; 1296]).unwrap();
    std::os::unix::fs::symlink(root.join("secret.bin"), scene_dir.join("link.bin")).unwrap();
    let outside = [
        "/etc/passwd",
        "../secret.bin",
        "../../../../etc/passwd",
        "%2e%2e/secret.bin",
        "%2E%2E%2Fsecret.bin",
        "/proc/self/environ",
        "file:///etc/passwd",
        "file:../secret.bin",
        "http://127.0.0.1/scene.bin",
        "https://127.0.0.1/scene.bin",
        "link.bin",
    ];
    for uri in outside {
        for (what, json) in [
            ("buffer", triangle_json(uri, None)),
            (
                "image",
                triangle_json(
                    &format!(
                        "data:application/octet-stream;base64,{}",
                        b64(&triangle_bytes())
                    ),
                    Some(uri),
                ),
            ),
        ] {
            match load_in(&scene_dir, &json) {
                Err(
                    e @ Error::Gltf {
                        reason: GltfError::UriRefused { .. },
                        ..
                    },
                ) => {
                    let message = e.to_string();
                    assert!(message.contains(&format!("{what} '{uri}'")), "{message}");
                    assert!(
                        !message.contains("1296")
                            && !message.contains(root.join("secret.bin").to_str().unwrap()),
                        "the message tells about the outside: {message}"
                    );
                }
                other => panic!("{what} '{uri}' was not refused: {other:?}"),
            }
        }
    }
    // A missing file inside the folder is named as written, not where it was looked for.
    match load_in(&scene_dir, &triangle_json("sub/missing.bin", None)) {
        Err(
            e @ Error::Gltf {
                reason: GltfError::MissingFile { .. },
                ..
            },
        ) => assert!(
            e.to_string()
                .ends_with("buffer 'sub/missing.bin' is missing"),
            "{e}"
        ),
        other => panic!("a missing buffer: {other:?}"),
    }
    // What is inside the folder loads, escaped names and '..' that stays inside included.
    std::fs::create_dir_all(scene_dir.join("sub")).unwrap();
    std::fs::write(scene_dir.join("my tri.bin"), triangle_bytes()).unwrap();
    load_in(&scene_dir, &triangle_json("sub/../my%20tri.bin", None)).expect("inside the folder");
    // In memory there is no folder: only embedded data.
    let json = triangle_json("my%20tri.bin", None);
    assert!(matches!(
        load_slice(json.as_bytes(), None, &ImportOptions::default()),
        Err(GltfError::UriRefused { .. })
    ));
}

/// A glTF document of `nodes` (JSON array text) drawing one embedded triangle.
fn with_nodes(nodes: &str, scene_nodes: &str) -> String {
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":{scene_nodes}}}],"nodes":{nodes},
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",
            "min":[0,0,0],"max":[1,1,0]}}],
        "bufferViews":[{{"buffer":0,"byteLength":36}}],
        "buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,{}"}}]}}"#,
        b64(&triangle_bytes())
    )
}

fn chain(depth: usize) -> String {
    let nodes: Vec<String> = (0..depth)
        .map(|i| {
            if i + 1 < depth {
                format!(r#"{{"children":[{}]}}"#, i + 1)
            } else {
                r#"{"mesh":0}"#.to_string()
            }
        })
        .collect();
    with_nodes(&format!("[{}]", nodes.join(",")), "[0]")
}

#[test]
fn a_camera_whose_far_plane_is_not_beyond_its_near_plane_is_refused() {
    for (znear, zfar) in [
        ("1.0", "0.5"),
        ("1.0", "1.0"),
        ("0.0", "10.0"),
        ("-1.0", "10.0"),
    ] {
        let json = with_nodes(r#"[{"mesh":0},{"camera":0,"translation":[0,0,5]}]"#, "[0, 1]")
            .replacen(
                r#""nodes":[{"mesh":0}"#,
                &format!(
                    r#""cameras":[{{"type":"perspective","perspective":{{"yfov":0.8,"znear":{znear},"zfar":{zfar}}}}}],"nodes":[{{"mesh":0}}"#
                ),
                1,
            );
        match load_slice(json.as_bytes(), None, &ImportOptions::default()) {
            Err(GltfError::UnusableCamera(0, _)) | Err(GltfError::Parse(_)) => {}
            other => panic!("znear {znear}, zfar {zfar}: {other:?}"),
        }
    }
}

#[test]
fn deep_and_shared_hierarchies_are_bounded() {
    let options = ImportOptions::default();
    // Deep chains are walked without recursion: within the depth budget they load...
    let scene = load_slice(chain(1000).as_bytes(), None, &options).expect("depth 1000");
    assert_eq!(scene.instances.len(), 1);
    // ...and beyond it they are refused, however deep.
    for depth in [1025, 20_000] {
        assert!(
            matches!(
                load_slice(chain(depth).as_bytes(), None, &options),
                Err(GltfError::TooDeep { limit: 1024, .. })
            ),
            "depth {depth}"
        );
    }
    // Nodes that share children (40 levels would be 2^40 instances) are not a tree.
    let nodes: Vec<String> = (0..40)
        .map(|i| {
            if i < 39 {
                format!(r#"{{"children":[{}]}}"#, i + 1)
            } else {
                r#"{"mesh":0}"#.into()
            }
        })
        .chain((0..40).map(|i| {
            if i < 39 {
                format!(r#"{{"children":[{}]}}"#, i + 1)
            } else {
                r#"{"mesh":0}"#.into()
            }
        }))
        .collect();
    // Node 40 also lists node 1 as a child: node 1 has two parents.
    let mut nodes = nodes;
    nodes[40] = r#"{"children":[41, 1]}"#.into();
    let json = with_nodes(&format!("[{}]", nodes.join(",")), "[0, 40]");
    match load_slice(json.as_bytes(), None, &options) {
        Err(GltfError::SharedNode(node)) => assert_eq!(node, "#1"),
        other => panic!("a shared child: {other:?}"),
    }
    // So is a root that is also somebody's child, or a root listed twice.
    for roots in ["[0, 1]", "[0, 0]"] {
        let json = with_nodes(r#"[{"children":[1]},{"mesh":0}]"#, roots);
        assert!(
            matches!(
                load_slice(json.as_bytes(), None, &options),
                Err(GltfError::SharedNode(_))
            ),
            "roots {roots}"
        );
    }
}

/// One primitive whose POSITION accessor is `accessor` (JSON object text).
fn with_position_accessor(accessor: &str) -> String {
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
        "meshes":[{{"name":"m","primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
        "accessors":[{accessor}],
        "bufferViews":[{{"buffer":0,"byteLength":36}},{{"buffer":0,"byteLength":4}}],
        "buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,{}"}}]}}"#,
        b64(&triangle_bytes())
    )
}

#[test]
fn accessor_counts_are_checked_before_anything_is_read() {
    let options = ImportOptions::default();
    let over_budget = |accessor: &str| {
        let json = with_position_accessor(accessor);
        match load_slice(json.as_bytes(), None, &options) {
            Err(GltfError::OverBudget {
                what: "vertices",
                limit,
                ..
            }) => assert_eq!(limit, ImportBudget::default().vertices),
            other => panic!("{accessor}: {other:?}"),
        }
    };
    // Sparse accessors with no buffer view (zeros) of 2^31 and 2^26 elements.
    for count in [1u64 << 31, 1 << 26] {
        over_budget(&format!(
            r#"{{"componentType":5126,"count":{count},"type":"VEC3","min":[0,0,0],"max":[1,1,0],
            "sparse":{{"count":1,"indices":{{"bufferView":1,"componentType":5125}},
            "values":{{"bufferView":0}}}}}}"#
        ));
    }
    // A count that would wrap round when multiplied by the element size.
    over_budget(&format!(
        r#"{{"bufferView":0,"componentType":5126,"count":{},"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}"#,
        1u64 << 62
    ));
    // Within the budget, an accessor longer than its view is out of range, not wrapped.
    let json = with_position_accessor(
        r#"{"bufferView":0,"componentType":5126,"count":3000,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}"#,
    );
    assert!(matches!(
        load_slice(json.as_bytes(), None, &options),
        Err(GltfError::AccessorOutOfRange { .. })
    ));
    // Positions of 1e30 are named as such (not as a camera problem).
    let big: Vec<u8> = [0f32, 0., 0., 1e30, 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    let json = with_position_accessor(
        r#"{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1e30,1,0]}"#,
    )
    .replace(&b64(&triangle_bytes()), &b64(&big));
    assert!(matches!(
        load_slice(json.as_bytes(), None, &options),
        Err(GltfError::BadMesh {
            reason: MeshError::PositionTooLarge(_),
            ..
        })
    ));
}

#[test]
fn buffers_declared_beyond_the_budget_are_not_read() {
    // A buffer that claims a terabyte is refused before it is opened or decoded.
    let json = triangle_json(
        &format!(
            "data:application/octet-stream;base64,{}",
            b64(&triangle_bytes())
        ),
        None,
    )
    .replace(
        r#""byteLength":36,"uri""#,
        r#""byteLength":1099511627776,"uri""#,
    );
    match load_slice(json.as_bytes(), None, &ImportOptions::default()) {
        Err(GltfError::OverBudget {
            what: "bytes",
            count: 1099511627776,
            ..
        }) => {}
        other => panic!("a terabyte buffer: {other:?}"),
    }
}

#[test]
fn instance_and_texture_budgets_hold() {
    // 101 drawn nodes against a budget of 100 instances.
    let nodes: Vec<&str> = vec![r#"{"mesh":0}"#; 101];
    let roots: Vec<String> = (0..101).map(|i| i.to_string()).collect();
    let json = with_nodes(
        &format!("[{}]", nodes.join(",")),
        &format!("[{}]", roots.join(",")),
    );
    let options = ImportOptions {
        budget: ImportBudget {
            instances: 100,
            ..Default::default()
        },
        ..Default::default()
    };
    assert!(matches!(
        load_slice(json.as_bytes(), None, &options),
        Err(GltfError::OverBudget {
            what: "instances",
            limit: 100,
            ..
        })
    ));
    // An image whose header claims more pixels than the budget is refused before decoding.
    let image = png(300, 200);
    let json = triangle_json(
        &format!(
            "data:application/octet-stream;base64,{}",
            b64(&triangle_bytes())
        ),
        Some(&format!("data:image/png;base64,{}", b64(&image))),
    );
    let options = ImportOptions {
        budget: ImportBudget {
            texture_pixels: 50_000,
            ..Default::default()
        },
        ..Default::default()
    };
    match load_slice(json.as_bytes(), None, &options) {
        Err(GltfError::OverBudget {
            what: "texture pixels",
            count: 60_000,
            limit: 50_000,
            element,
        }) => assert_eq!(element, "image 0"),
        other => panic!("a 300x200 image over a 50,000-pixel budget: {other:?}"),
    }
}

fn png(width: u32, height: u32) -> Vec<u8> {
    let mut bytes = Vec::new();
    image::RgbaImage::from_pixel(width, height, image::Rgba([200, 100, 50, 255]))
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .unwrap();
    bytes
}

#[test]
fn what_the_device_cannot_hold_is_named_before_upload() {
    let gpu = common::gpu();
    let renderer = Renderer::new(
        &gpu.device,
        RendererConfig {
            width: 32,
            height: 32,
            output_format: OFFSCREEN_FORMAT,
            tile_size: TileSize::Px16,
            msaa: Msaa::X1,
        },
    )
    .unwrap();
    // A texture one pixel wider than the device allows, from a file.
    let wide = gpu.device.limits().max_texture_dimension_2d + 1;
    let json = triangle_json(
        &format!(
            "data:application/octet-stream;base64,{}",
            b64(&triangle_bytes())
        ),
        Some(&format!("data:image/png;base64,{}", b64(&png(wide, 1)))),
    );
    let scene = load_slice(json.as_bytes(), None, &ImportOptions::default()).unwrap();
    match renderer.upload_scene(&gpu.device, &gpu.queue, &scene) {
        Err(Error::ExceedsDevice { what, size, .. }) => {
            assert!(what.starts_with("texture image 0 ('unnamed')"), "{what}");
            assert_eq!(size, u64::from(wide));
        }
        Err(other) => panic!("a {wide}-pixel texture: {other}"),
        Ok(_) => panic!("a {wide}-pixel texture: uploaded"),
    }
    // A million instances: more instance records than one storage binding holds.
    let mut scene = Scene::new(Camera::look_at(Vec3::Z * 5.0, Vec3::ZERO));
    let mesh = scene.add_mesh(Mesh::plane(1.0));
    let material = scene.add_material(Material::default());
    scene.instances = (0..1_000_000)
        .map(|_| tilelight::scene::Instance {
            mesh,
            material,
            transform: Mat4::IDENTITY,
        })
        .collect();
    match renderer.upload_scene(&gpu.device, &gpu.queue, &scene) {
        Err(Error::ExceedsDevice { what, .. }) => {
            assert!(what.contains("1000000 instances"), "{what}")
        }
        Err(other) => panic!("a million instances: {other}"),
        Ok(_) => panic!("a million instances: uploaded"),
    }
    assert!(gpu.errors.take().is_empty(), "nothing reached wgpu");
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn tilelight(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tilelight"))
        .args(args)
        .output()
        .expect("run tilelight")
}

fn stress(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stress"))
        .args(args)
        .output()
        .expect("run stress")
}

/// Exit 1 with `needle` on stderr, and no panic.
fn refused(out: &Output, needle: &str, what: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{what}: {stderr}");
    assert!(stderr.contains(needle), "{what}: no '{needle}' in {stderr}");
    assert!(!stderr.contains("panicked"), "{what} panicked: {stderr}");
}

/// The largest resident set of any child process waited for so far, in bytes.
fn peak_child_memory() -> u64 {
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage writes one rusage struct into the one we own.
    assert_eq!(
        unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) },
        0
    );
    usage.ru_maxrss as u64 * 1024
}

#[test]
fn hostile_arguments_are_refused_cheaply_with_the_real_reason() {
    let dir = folder("arguments");
    let out = dir.join("out.png");
    let out = out.to_str().unwrap();
    let small = ["--width", "32", "--height", "32", "--out", out];
    let cases: &[(&[&str], &str)] = &[
        (
            &["--ambient", "-1,0,0"],
            "expected three finite non-negative numbers",
        ),
        (
            &["--exposure", "-inf"],
            "exposure must be a number from 2^-20 to 2^20",
        ),
        (
            &["--exposure", "1e30"],
            "exposure must be a number from 2^-20 to 2^20",
        ),
        (&["--tile", "-16"], "tile must be 8, 16 or 32, not -16"),
        (
            &["--lights", "-5"],
            "expected a whole number of 0 or more, not '-5'",
        ),
        (&["--light-range", "-2"], "expected a finite number above 0"),
        (
            &["--lights", "288230376151711744"],
            "more than this device holds",
        ),
        (
            &["--lights", "1099511627776"],
            "more than this device holds",
        ),
        (&["--lights", "100000000"], "more than this device holds"),
        (
            &["--scene", "builtin:grid", "FILE.gltf"],
            "cannot be used with",
        ),
        (&["--out", "x.bmp"], "must end in .png, .jpg, .jpeg"),
        (&["--trace", "trace.txt"], "must end in .json"),
        (&["/"], "not a regular file"),
        (&["/dev/null"], "not a regular file"),
    ];
    for (args, needle) in cases {
        let mut all = vec!["render"];
        all.extend_from_slice(args);
        // The later --out wins over the default: the bad-extension case names its own.
        if !args.contains(&"--out") {
            all.extend_from_slice(&small);
        }
        refused(&tilelight(&all), needle, &format!("{args:?}"));
    }
    assert!(!Path::new(out).exists());
    // None of them came near the memory a huge light count would take.
    let peak = peak_child_memory();
    assert!(peak < 1 << 30, "a refused run peaked at {} MB", peak >> 20);

    let stress_cases: &[(&[&str], &str)] = &[
        (&["--headless", "--frames", "0"], "0 is not in 1.."),
        (&["--headless", "--resize-at", "3"], "cannot be used with"),
        (
            &[
                "--headless",
                "--scene",
                "builtin:cubes",
                "--lights",
                "18446744073709551615",
            ],
            "lights need",
        ),
        (
            &["--headless", "--json", "/nonexistent-folder/x.json"],
            "the folder /nonexistent-folder does not exist",
        ),
        (&["--json", "x.json"], "--headless"),
        (
            &["--headless", "--screenshot", "shot.txt"],
            "must end in .png",
        ),
    ];
    for (args, needle) in stress_cases {
        refused(&stress(args), needle, &format!("stress {args:?}"));
    }
}

#[test]
fn outputs_are_written_safely() {
    let dir = folder("outputs");
    let render_to = |out: &Path| {
        tilelight(&[
            "render",
            "--width",
            "32",
            "--height",
            "24",
            "--lights",
            "8",
            "--out",
            out.to_str().unwrap(),
        ])
    };
    // The extension picks the format.
    let jpeg = dir.join("frame.jpg");
    let out = render_to(&jpeg);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(&std::fs::read(&jpeg).unwrap()[..3], &[0xff, 0xd8, 0xff]);
    let png = dir.join("frame.PNG");
    assert!(render_to(&png).status.success());
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
    // An existing regular file is replaced.
    assert!(render_to(&png).status.success());

    // Special files are refused and left as they were: a link, a FIFO, a directory, a device.
    let target = dir.join("target.txt");
    std::fs::write(&target, "keep me").unwrap();
    let link = dir.join("link.png");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let fifo = dir.join("fifo.png");
    let c_path = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo reads a NUL-terminated path we own.
    assert_eq!(unsafe { libc::mkfifo(c_path.as_ptr(), 0o644) }, 0);
    let directory = dir.join("folder.png");
    std::fs::create_dir(&directory).unwrap();
    for special in [&link, &fifo, &directory] {
        refused(
            &render_to(special),
            "is not a regular file",
            &special.display().to_string(),
        );
    }
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(directory.is_dir());
    // Nothing half-written is left behind.
    let leftovers: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "left behind: {leftovers:?}");
}

#[test]
fn extensions_used_but_unknown_are_warned_about_once() {
    let out = tilelight(&[
        "render",
        fixture("unknown_extension.gltf").to_str().unwrap(),
        "--width",
        "16",
        "--height",
        "16",
        "--out",
        folder("extension").join("x.png").to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert_eq!(
        stderr
            .matches("uses the extension EXT_made_up_extension, which is not supported")
            .count(),
        1,
        "{stderr}"
    );
}

#[test]
fn a_glb_header_shorter_than_itself_is_an_error() {
    // Found by the fuzzer: gltf 1.4 subtracted the header size unchecked.
    let bytes = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fuzz_regressions/glb_length_below_header.glb"),
    )
    .unwrap();
    assert!(matches!(
        load_slice(&bytes, None, &ImportOptions::default()),
        Err(GltfError::Parse(m)) if m.contains("GLB header")
    ));
}

#[test]
fn every_fuzzer_finding_stays_fixed() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        // A scene or a typed error; a panic fails the test.
        let _ = load_slice(&bytes, None, &ImportOptions::default());
        count += 1;
    }
    assert!(count >= 1, "no fuzzer regressions in {}", dir.display());
}

#[test]
fn extreme_exposure_saturates_instead_of_turning_black() {
    use tilelight::render::{RenderOptions, Tonemap};
    let gpu = common::gpu();
    let mut scene = tilelight::scene::generated::builtin("cubes", 0, 1).unwrap();
    scene.ambient = Vec3::splat(0.5);
    for tonemap in Tonemap::ALL {
        let options = RenderOptions {
            tonemap,
            exposure: *RenderOptions::EXPOSURE.end(),
            ..Default::default()
        };
        let frame = common::render(&gpu, &scene, 64, 48, TileSize::Px16, &options);
        // Every channel with any light saturates; none overflows into black or NaN.
        for (x, y, pixel) in frame.image.enumerate_pixels() {
            let hdr = frame.hdr.pixel(x, y);
            for (c, &radiance) in hdr[..3].iter().enumerate() {
                if radiance > 0.0 {
                    assert_eq!(pixel.0[c], 255, "{tonemap:?}: pixel ({x}, {y}) channel {c}");
                }
            }
        }
    }
}
