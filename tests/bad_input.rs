//! Bad input gives a typed error that names the cause, never a panic or a silent clamp: invalid
//! lights and scenes, impossible sizes, too many lights for the device, and bad CLI arguments.

mod common;

use std::f32::consts::FRAC_PI_2;
use std::process::Command;

use common::gpu;
use glam::Vec3;
use tilelight::error::{CameraError, MaterialError, MeshError, SceneError};
use tilelight::render::{Msaa, RendererConfig, TileSize, OFFSCREEN_FORMAT};
use tilelight::scene::{generated, LightKind};
use tilelight::{Error, Light, LightError, Renderer};

fn point() -> Light {
    Light::point(Vec3::ZERO, 5.0, Vec3::ONE, 1.0)
}

fn spot() -> Light {
    Light::spot(Vec3::ZERO, Vec3::NEG_Y, 5.0, 0.2, 0.4, Vec3::ONE, 1.0)
}

/// A light and a test of the cause its rejection must name.
type Case = (Light, fn(&LightError) -> bool);

fn with_kind(mut light: Light, f: impl FnOnce(&mut LightKind)) -> Light {
    f(&mut light.kind);
    light
}

#[test]
fn invalid_lights_are_rejected_with_their_index_and_cause() {
    let cases: Vec<Case> = vec![
        (
            Light {
                intensity: f32::NAN,
                ..point()
            },
            |e| {
                matches!(
                    e,
                    LightError::NotFinite {
                        field: "intensity",
                        ..
                    }
                )
            },
        ),
        (
            Light {
                intensity: -1.0,
                ..point()
            },
            |e| {
                matches!(
                    e,
                    LightError::Negative {
                        field: "intensity",
                        ..
                    }
                )
            },
        ),
        (
            Light {
                color: Vec3::new(1.0, f32::INFINITY, 0.0),
                ..point()
            },
            |e| matches!(e, LightError::NotFinite { field: "color", .. }),
        ),
        (
            Light {
                color: Vec3::new(1.0, -0.5, 0.0),
                ..point()
            },
            |e| {
                matches!(
                    e,
                    LightError::Negative {
                        field: "color.g",
                        ..
                    }
                )
            },
        ),
        (
            with_kind(point(), |k| {
                if let LightKind::Point { position, .. } = k {
                    position.x = f32::NAN
                }
            }),
            |e| {
                matches!(
                    e,
                    LightError::NotFinite {
                        field: "position",
                        ..
                    }
                )
            },
        ),
        (
            with_kind(point(), |k| {
                if let LightKind::Point { range, .. } = k {
                    *range = -2.0
                }
            }),
            |e| matches!(e, LightError::Negative { field: "range", .. }),
        ),
        (
            with_kind(point(), |k| {
                if let LightKind::Point { range, .. } = k {
                    *range = 0.0
                }
            }),
            |e| matches!(e, LightError::ZeroRange(_)),
        ),
        (
            with_kind(point(), |k| {
                if let LightKind::Point { range, .. } = k {
                    *range = f32::INFINITY
                }
            }),
            |e| matches!(e, LightError::NotFinite { field: "range", .. }),
        ),
        (Light::directional(Vec3::ZERO, Vec3::ONE, 1.0), |e| {
            matches!(e, LightError::ZeroDirection)
        }),
        (
            with_kind(spot(), |k| {
                if let LightKind::Spot { direction, .. } = k {
                    *direction = Vec3::ZERO
                }
            }),
            |e| matches!(e, LightError::ZeroDirection),
        ),
        (
            with_kind(spot(), |k| {
                if let LightKind::Spot { inner_angle, .. } = k {
                    *inner_angle = 0.5
                }
            }),
            |e| matches!(e, LightError::InnerAboveOuter { .. }),
        ),
        (
            with_kind(spot(), |k| {
                if let LightKind::Spot { outer_angle, .. } = k {
                    *outer_angle = FRAC_PI_2 + 0.1
                }
            }),
            |e| matches!(e, LightError::OuterOutOfRange(_)),
        ),
        (
            with_kind(spot(), |k| {
                if let LightKind::Spot { inner_angle, .. } = k {
                    *inner_angle = f32::NAN
                }
            }),
            |e| {
                matches!(
                    e,
                    LightError::NotFinite {
                        field: "inner_angle",
                        ..
                    }
                )
            },
        ),
    ];
    let gpu = gpu();
    let config = RendererConfig {
        width: 64,
        height: 64,
        output_format: OFFSCREEN_FORMAT,
        tile_size: TileSize::Px16,
        msaa: Msaa::X1,
    };
    let renderer = Renderer::new(&gpu.device, config).unwrap();
    let mut gpu_scene = renderer
        .upload_scene(&gpu.device, &gpu.queue, &generated::grid())
        .unwrap();
    for (bad, expected) in cases {
        let mut scene = generated::grid();
        scene.lights = vec![point(), point(), bad];
        // At the API boundary: validation, upload and per-frame update all refuse it.
        for result in [
            scene.validate(),
            renderer
                .upload_scene(&gpu.device, &gpu.queue, &scene)
                .map(|_| ()),
            gpu_scene.set_lights(&gpu.device, &gpu.queue, &scene.lights),
        ] {
            match result {
                Err(Error::InvalidLight { index: 2, reason }) => {
                    assert!(expected(&reason), "{bad:?} gave the wrong cause: {reason}");
                    let message = Error::InvalidLight { index: 2, reason }.to_string();
                    assert!(message.starts_with("light 2: "), "message: {message}");
                }
                other => panic!("{bad:?} was not rejected as light 2: {other:?}"),
            }
        }
    }
    // A refused update changes nothing: the previous (empty) light list is still in place.
    assert_eq!(gpu_scene.light_count(), 0);
    gpu.finish().unwrap();
}

#[test]
fn invalid_scenes_are_rejected() {
    let mut scene = generated::grid();
    scene.instances[3].mesh = 99;
    assert!(matches!(
        scene.validate(),
        Err(Error::InvalidScene(SceneError::MissingPart {
            index: 3,
            mesh: 99,
            ..
        }))
    ));

    let mut scene = generated::grid();
    scene.meshes[0].positions[1].y = f32::NAN;
    assert!(matches!(
        scene.validate(),
        Err(Error::InvalidMesh {
            reason: MeshError::NonFinitePosition(_),
            ..
        })
    ));

    let mut scene = generated::grid();
    scene.materials[0].shininess = 0.0;
    assert!(matches!(
        scene.validate(),
        Err(Error::InvalidMaterial {
            reason: MaterialError::Shininess(s),
            ..
        }) if s == 0.0
    ));

    let mut scene = generated::grid();
    scene.camera.target = scene.camera.eye;
    assert!(matches!(
        scene.validate(),
        Err(Error::InvalidCamera(CameraError::EyeAtTarget))
    ));

    let mut scene = generated::grid();
    scene.camera.far = scene.camera.near * 0.5;
    assert!(matches!(
        scene.validate(),
        Err(Error::InvalidCamera(CameraError::Planes { .. }))
    ));

    let mut scene = generated::grid();
    scene.ambient.y = -1.0;
    assert!(matches!(
        scene.validate(),
        Err(Error::InvalidScene(SceneError::Ambient(_)))
    ));

    assert!(matches!(
        generated::builtin("nope", 0, 0),
        Err(Error::UnknownScene { name, .. }) if name == "nope"
    ));
}

#[test]
fn impossible_sizes_are_errors() {
    let gpu = gpu();
    for (width, height) in [(0, 64), (64, 0), (100_000, 64)] {
        let config = RendererConfig {
            width,
            height,
            output_format: OFFSCREEN_FORMAT,
            tile_size: TileSize::Px16,
            msaa: Msaa::X1,
        };
        match Renderer::new(&gpu.device, config) {
            Err(Error::InvalidSize {
                width: w,
                height: h,
                ..
            }) => assert_eq!((w, h), (width, height)),
            Err(other) => panic!("{width}x{height}: wrong error {other}"),
            Ok(_) => panic!("{width}x{height} was accepted"),
        }
    }
    let config = RendererConfig {
        width: 64,
        height: 64,
        output_format: OFFSCREEN_FORMAT,
        tile_size: TileSize::Px16,
        msaa: Msaa::X1,
    };
    let mut renderer = Renderer::new(&gpu.device, config).unwrap();
    assert!(matches!(
        renderer.resize(&gpu.device, 0, 0),
        Err(Error::InvalidSize { .. })
    ));
    gpu.finish().unwrap();
}

/// A device of the default adapter whose storage bindings hold at most `bytes`.
fn device_with_storage_bindings_of(bytes: u64) -> (wgpu::Device, wgpu::Queue) {
    let instance = wgpu::Instance::new(tilelight::gpu::instance_descriptor());
    let adapter = pollster::block_on(tilelight::gpu::select_adapter(&instance, None)).unwrap();
    pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        required_limits: wgpu::Limits {
            max_storage_buffer_binding_size: bytes,
            ..Default::default()
        },
        ..Default::default()
    }))
    .unwrap()
}

#[test]
fn more_lights_than_the_device_holds_is_an_error_naming_the_limit() {
    // A device that allows 1000 lights' worth of storage binding.
    let limit = 1000 * tilelight::render::LIGHT_BYTES;
    let (device, queue) = device_with_storage_bindings_of(limit);
    let config = RendererConfig {
        width: 32,
        height: 32,
        output_format: OFFSCREEN_FORMAT,
        tile_size: TileSize::Px16,
        msaa: Msaa::X1,
    };
    let renderer = Renderer::new(&device, config).unwrap();
    let mut scene = generated::builtin("grid", 1000, 3).unwrap();
    let mut gpu_scene = renderer.upload_scene(&device, &queue, &scene).unwrap();
    assert_eq!(gpu_scene.light_count(), 1000);
    scene.lights.push(point());
    match gpu_scene.set_lights(&device, &queue, &scene.lights) {
        Err(
            e @ Error::TooManyLights {
                count: 1001,
                max_lights: 1000,
                ..
            },
        ) => {
            let message = e.to_string();
            assert!(
                message.contains(&limit.to_string()) && message.contains("at most 1000 lights"),
                "{message}"
            );
        }
        other => panic!("1001 lights on a 1000-light device: {other:?}"),
    }
    assert_eq!(
        gpu_scene.light_count(),
        1000,
        "the refused update must not drop lights"
    );
}

#[test]
fn tile_class_lists_beyond_the_device_are_an_error_naming_the_limit() {
    // A device whose storage bindings hold 8 KiB: a 640x360 frame's class lists (a count and
    // 4 bytes a tile for each half of each list, then each tile's own light list and its
    // cells' bounds record, 920 tiles of 16 pixels) do not fit.
    let (device, _queue) = device_with_storage_bindings_of(8192);
    let config = RendererConfig {
        width: 640,
        height: 360,
        output_format: OFFSCREEN_FORMAT,
        tile_size: TileSize::Px16,
        msaa: Msaa::X1,
    };
    let tiles = 40 * 23;
    let lists = tilelight::render::ClassList::SLOTS as u64 * (1 + tiles);
    let per_tile = TileSize::Px16.list_words() + TileSize::Px16.bounds_words();
    let bytes = 4 * (lists + tiles * u64::from(per_tile));
    match Renderer::new(&device, config) {
        Err(
            e @ Error::ExceedsDevice {
                size, limit: 8192, ..
            },
        ) if size == bytes => {
            let message = e.to_string();
            assert!(message.contains("tile class lists"), "{message}");
        }
        Err(other) => panic!("another error: {other}"),
        Ok(_) => panic!("a renderer whose class lists do not fit was made"),
    }
}

fn cli(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tilelight"))
        .args(args)
        .output()
        .expect("run tilelight")
}

#[test]
fn bad_cli_arguments_exit_1_with_a_message() {
    let cases: &[(&[&str], &str)] = &[
        (&["render", "--frobnicate"], "--frobnicate"),
        (&["render", "--width", "0"], "--width"),
        (&["render", "--height", "-3"], "'-3'"),
        (&["render", "--lights", "many"], "--lights"),
        (&["render", "--tile", "12"], "tile must be 8, 16 or 32"),
        (&["render", "--exposure", "-1"], "exposure must be"),
        (&["render", "--exposure", "nan"], "exposure must be"),
        (&["render", "--ambient", "1,2"], "R,G,B"),
        (&["render", "--ambient", "1,x,2"], "R,G,B"),
        (&["render", "--mode", "fast"], "--mode"),
        (&["render", "--tonemap", "filmic"], "--tonemap"),
        (
            &["render", "--scene", "builtin:nope"],
            "unknown built-in scene 'nope'",
        ),
        (&["paint"], "paint"),
        (&[], "Usage"),
    ];
    for (args, needle) in cases {
        let out = cli(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{args:?} exited {:?}; stderr: {stderr}",
            out.status
        );
        assert!(
            stderr.contains(needle),
            "{args:?}: stderr does not mention '{needle}': {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    }
    let help = cli(&["render", "--help"]);
    assert_eq!(help.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&help.stdout).contains("--lights"));
}
