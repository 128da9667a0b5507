//! The library used as another program would: its own instance, device, queue, encoder and
//! output texture (here a non-sRGB Bgra8Unorm view, as many window surfaces are).

mod common;

use glam::Vec3;
use tilelight::gpu::{select_adapter, ErrorLog};
use tilelight::render::readback::read_texture;
use tilelight::render::{Msaa, OffscreenTarget, RenderOptions, Renderer, RendererConfig, TileSize};
use tilelight::scene::generated;
use tilelight::scene::LightKind;
use tilelight::Light;

#[test]
fn renders_into_the_callers_texture_with_the_callers_encoder() {
    // The caller's own device and queue.
    let instance = wgpu::Instance::new(tilelight::gpu::instance_descriptor());
    let adapter = pollster::block_on(select_adapter(&instance, None))
        .expect("an adapter (apt-get install -y mesa-vulkan-drivers libvulkan1)");
    let (device, queue) = pollster::block_on(adapter.request_device(&Default::default())).unwrap();
    let errors = ErrorLog::default();
    errors.attach(&device);

    let (width, height) = (120, 80);
    let scene = generated::builtin("grid", 200, 4).unwrap();
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("caller's encoder"),
    });
    // The caller's target: a texture this library knows nothing about.
    let target = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("caller's target"),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Bgra8Unorm,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = target.create_view(&Default::default());
    let mut renderer = Renderer::new(
        &device,
        RendererConfig {
            width,
            height,
            output_format: target.format(),
            tile_size: TileSize::Px16,
            msaa: Msaa::X1,
        },
    )
    .unwrap();
    let gpu_scene = renderer.upload_scene(&device, &queue, &scene).unwrap();
    renderer
        .render(
            &queue,
            &mut encoder,
            &gpu_scene,
            &scene.camera,
            &RenderOptions::default(),
            &view,
            None,
        )
        .unwrap();
    queue.submit([encoder.finish()]);
    let bgra = read_texture(&device, &queue, &target).unwrap();

    // The same frame through the hardware sRGB encoder of the offscreen path.
    let mut srgb_renderer = Renderer::new(
        &device,
        RendererConfig {
            output_format: tilelight::render::OFFSCREEN_FORMAT,
            ..*renderer.config()
        },
    )
    .unwrap();
    let offscreen = OffscreenTarget::new(&device, width, height).unwrap();
    let srgb_scene = srgb_renderer.upload_scene(&device, &queue, &scene).unwrap();
    let mut encoder = device.create_command_encoder(&Default::default());
    srgb_renderer
        .render(
            &queue,
            &mut encoder,
            &srgb_scene,
            &scene.camera,
            &RenderOptions::default(),
            &offscreen.view,
            None,
        )
        .unwrap();
    queue.submit([encoder.finish()]);
    let rgba = offscreen.read(&device, &queue).unwrap();

    let mut worst = 0;
    let mut lit = 0;
    for (b, r) in bgra.chunks_exact(4).zip(rgba.pixels()) {
        let shader_encoded = [b[2], b[1], b[0]];
        for (ours, hardware) in shader_encoded.iter().zip(&r.0[..3]) {
            worst = worst.max(ours.abs_diff(*hardware));
        }
        lit += usize::from(r.0[..3].iter().any(|&v| v > 8));
    }
    assert!(lit > 1000, "the frame is nearly black ({lit} lit pixels)");
    assert!(
        worst <= 1,
        "shader sRGB encoding differs from the hardware's by {worst} steps"
    );
    device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    assert!(errors.take().is_empty());
}

#[test]
fn resize_and_light_updates_keep_working() {
    let gpu = tilelight::gpu::GpuContext::new_headless().expect("an adapter");
    let mut scene = generated::builtin("grid", 100, 2).unwrap();
    let config = RendererConfig {
        width: 64,
        height: 48,
        output_format: tilelight::render::OFFSCREEN_FORMAT,
        tile_size: TileSize::Px32,
        msaa: Msaa::X1,
    };
    let mut renderer = Renderer::new(&gpu.device, config).unwrap();
    let mut gpu_scene = renderer
        .upload_scene(&gpu.device, &gpu.queue, &scene)
        .unwrap();
    for (i, (w, h)) in [(64, 48), (97, 33), (200, 150)].into_iter().enumerate() {
        renderer.resize(&gpu.device, w, h).unwrap();
        // Grow the light list past the buffer's capacity: it must reallocate, not drop.
        scene.lights.extend((0..300).map(|k| {
            Light::point(
                Vec3::new(k as f32 * 0.1 - 15.0, 1.0, i as f32),
                3.0,
                Vec3::ONE,
                0.5,
            )
        }));
        gpu_scene
            .set_lights(&gpu.device, &gpu.queue, &scene.lights)
            .unwrap();
        assert_eq!(gpu_scene.light_count() as usize, scene.lights.len());
        let output = OffscreenTarget::new(&gpu.device, w, h).unwrap();
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        renderer
            .render(
                &gpu.queue,
                &mut encoder,
                &gpu_scene,
                &scene.camera,
                &RenderOptions::default(),
                &output.view,
                None,
            )
            .unwrap();
        gpu.queue.submit([encoder.finish()]);
        let image = output.read(&gpu.device, &gpu.queue).unwrap();
        assert_eq!((image.width(), image.height()), (w, h));
        let counts = renderer.read_tile_stats(&gpu.device, &gpu.queue).unwrap();
        assert_eq!(counts.lights.len() as u32, w.div_ceil(32) * h.div_ceil(32));
        gpu.finish().unwrap();
    }
}

#[test]
fn the_embed_example_shows_a_gltf_file_in_a_window() {
    // The example beside this test's binary (cargo test builds the examples first).
    let exe = std::env::current_exe().unwrap();
    let example = exe
        .parent()
        .unwrap()
        .parent()
        .unwrap()
        .join("examples/embed");
    let x = common::xserver::XServer::start();
    let run = |file: &str| {
        std::process::Command::new(&example)
            .args([file, "5"])
            .env("DISPLAY", &x.display)
            .output()
            .unwrap_or_else(|e| panic!("{}: {e}", example.display()))
    };
    let shown = run("assets/colonnade.gltf");
    let stderr = String::from_utf8_lossy(&shown.stderr);
    assert!(shown.status.success(), "{stderr}");
    // A broken file: exit 1 and the importer's message.
    let broken = run("tests/fixtures/malformed.gltf");
    let stderr = String::from_utf8_lossy(&broken.stderr);
    assert_eq!(broken.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("malformed.gltf: not a glTF file"),
        "{stderr}"
    );
}

#[test]
fn the_embed_example_builds_without_the_cli_feature() {
    // Its own target folder, so the outer build's features stay as they are.
    let target = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("no-cli");
    let out = std::process::Command::new(env!("CARGO"))
        .args([
            "check",
            "--quiet",
            "--example",
            "embed",
            "--no-default-features",
        ])
        .arg("--target-dir")
        .arg(&target)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The GPU objects a device holds now (wgpu's `counters`, live objects of each kind), and the
/// memory attributed to buffers and textures.
fn live_objects(device: &wgpu::Device) -> [(&'static str, isize); 8] {
    let hal = device.get_internal_counters().hal;
    [
        ("buffers", hal.buffers.read()),
        ("textures", hal.textures.read()),
        ("texture views", hal.texture_views.read()),
        ("bind groups", hal.bind_groups.read()),
        ("samplers", hal.samplers.read()),
        ("query sets", hal.query_sets.read()),
        ("buffer bytes", hal.buffer_memory.read()),
        ("texture bytes", hal.texture_memory.read()),
    ]
}

/// Frames after the first few, recorded in pairs: the second of a pair is recorded while the
/// first's command buffer, unsubmitted, still holds everything the first used, so an object a
/// frame makes or replaces is alive twice and counted. wgpu stages each queue write in a buffer
/// of its own, which holds the written buffer until it is submitted. In one pair the writes
/// stay pending: a buffer replaced and written each frame is then alive twice, and the second
/// frame may add only the staging the first added. In the other each frame's writes are
/// flushed by an empty submission first: the second frame may add nothing at all (a buffer
/// made and used each frame is then counted).
#[test]
fn a_grown_renderers_frames_create_nothing() {
    let gpu = tilelight::gpu::GpuContext::new_headless().expect("an adapter");
    let (device, queue) = (&gpu.device, &gpu.queue);
    // Glass (the transparent pass and its froxel lists), shadows and moving lights: every
    // buffer a frame may grow.
    let mut scene = generated::builtin("glass", 300, 5).unwrap();
    let options = RenderOptions {
        culling: tilelight::render::Culling::Clustered,
        shadows: tilelight::render::Shadows::All,
        ..Default::default()
    };
    let config = RendererConfig {
        width: 96,
        height: 64,
        output_format: tilelight::render::OFFSCREEN_FORMAT,
        tile_size: TileSize::Px16,
        msaa: Msaa::X4,
    };
    let mut renderer = Renderer::new(device, config).unwrap();
    let mut gpu_scene = renderer.upload_scene(device, queue, &scene).unwrap();
    let output = OffscreenTarget::new(device, 96, 64).unwrap();
    let mut record = |k: u32| {
        // The lights move every frame, as the README's embedding loop has them.
        for light in &mut scene.lights {
            if let LightKind::Point { position, .. } | LightKind::Spot { position, .. } =
                &mut light.kind
            {
                position.y += 0.01 * k as f32;
            }
        }
        gpu_scene.set_lights(device, queue, &scene.lights).unwrap();
        let mut encoder = device.create_command_encoder(&Default::default());
        renderer
            .render(
                queue,
                &mut encoder,
                &gpu_scene,
                &scene.camera,
                &options,
                &output.view,
                None,
            )
            .unwrap();
        encoder.finish()
    };
    // The first frames grow the lists and draw the shadow views.
    for k in 0..3 {
        queue.submit([record(k)]);
        gpu.finish().unwrap();
    }
    let grown = live_objects(device);
    assert!(
        grown[0].1 > 0,
        "wgpu counts no buffers: is its `counters` feature on?"
    );
    // A frame recorded, with its queue writes flushed and done or left pending.
    let mut recorded = |k: u32, flush: bool| {
        let commands = record(k);
        if flush {
            queue.submit([]);
            gpu.finish().unwrap();
        }
        commands
    };
    for (pair, flush) in [(3, false), (5, true)] {
        let first = recorded(pair, flush);
        let before = live_objects(device);
        let second = recorded(pair + 1, flush);
        let during = live_objects(device);
        for ((name, grown), ((_, before), (_, during))) in
            grown.iter().zip(before.iter().zip(during))
        {
            let staged = if !flush && name.starts_with("buffer") {
                before - grown
            } else {
                0
            };
            assert_eq!(during - before, staged, "frame {} made {name}", pair + 1);
        }
        queue.submit([first, second]);
        gpu.finish().unwrap();
        for ((name, grown), (_, after)) in grown.iter().zip(live_objects(device)) {
            assert_eq!(
                after,
                *grown,
                "frames {pair} and {} left {name} behind",
                pair + 1
            );
        }
    }
}
