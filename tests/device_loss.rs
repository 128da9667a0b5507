//! A lost device, simulated with `Device::destroy()` mid-run: the library answers every call
//! after it with `Error::DeviceLost` (never a panic), and a new device, renderer and scene
//! render again; the stress binary recovers in its window and exits 1 headless.

mod common;

use std::process::Command;

use tilelight::error::Error;
use tilelight::gpu::GpuContext;
use tilelight::render::GpuScene;
use tilelight::render::OFFSCREEN_FORMAT;
use tilelight::render::{
    GpuTimer, Msaa, OffscreenTarget, RenderOptions, Renderer, RendererConfig, TileSize,
};
use tilelight::scene::generated;
use tilelight::Scene;

fn config() -> RendererConfig {
    RendererConfig {
        width: 64,
        height: 48,
        output_format: OFFSCREEN_FORMAT,
        tile_size: TileSize::Px16,
        msaa: Msaa::X1,
    }
}

/// Records one frame of `scene` into `output` and submits it.
fn submit_frame(
    gpu: &GpuContext,
    renderer: &mut Renderer,
    gpu_scene: &GpuScene,
    scene: &Scene,
    output: &OffscreenTarget,
    timer: Option<&mut GpuTimer>,
) -> tilelight::Result<()> {
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    let result = renderer.render(
        &gpu.queue,
        &mut encoder,
        gpu_scene,
        &scene.camera,
        &RenderOptions::default(),
        &output.view,
        timer,
    );
    gpu.queue.submit([encoder.finish()]);
    result
}

#[test]
fn after_a_lost_device_the_renderer_says_so_and_a_new_device_renders() {
    let scene = generated::builtin("cubes", 64, 1).unwrap();
    let gpu = common::gpu();
    // What the first device draws, for the new one to match.
    let before = common::render(
        &gpu,
        &scene,
        64,
        48,
        TileSize::Px16,
        &RenderOptions::default(),
    );
    let mut renderer = Renderer::new(&gpu.device, config()).unwrap();
    let gpu_scene = renderer
        .upload_scene(&gpu.device, &gpu.queue, &scene)
        .unwrap();
    let output = OffscreenTarget::new(&gpu.device, 64, 48).unwrap();
    let frame =
        |renderer: &mut Renderer| submit_frame(&gpu, renderer, &gpu_scene, &scene, &output, None);
    frame(&mut renderer).unwrap();
    gpu.finish().unwrap();
    assert_eq!(renderer.device_lost(), None);

    // Lost mid-run, with a frame in flight.
    frame(&mut renderer).unwrap();
    gpu.device.destroy();
    // wgpu reports the loss once the queue has drained.
    let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
    let answer = frame(&mut renderer);
    assert!(
        matches!(answer, Err(Error::DeviceLost(ref why)) if why.contains("Destroyed")),
        "render after the loss: {answer:?}"
    );
    assert!(renderer.device_lost().is_some());
    assert!(matches!(
        renderer.upload_scene(&gpu.device, &gpu.queue, &scene),
        Err(Error::DeviceLost(_))
    ));
    // Readback fails with an error too, not a panic.
    assert!(renderer.read_hdr(&gpu.device, &gpu.queue).is_err());

    // Recovery: a new device, renderer and scene draw what the first one did, bit for bit.
    let again = common::gpu();
    let fresh = common::render(
        &again,
        &scene,
        64,
        48,
        TileSize::Px16,
        &RenderOptions::default(),
    );
    assert!(fresh.image.pixels().any(|p| p.0[..3] != [0, 0, 0]));
    assert!(
        fresh.image == before.image && fresh.hdr.pixels().eq(before.hdr.pixels()),
        "the new device's frame differs from the first device's"
    );
}

/// A loss after a frame's timestamps have been read back and mapped, before the timer
/// processes them: collecting answers without that frame instead of panicking (wgpu-profiler
/// reads a finished frame's mapped range with an `expect`, which fails on a destroyed device).
#[test]
fn a_loss_while_timestamps_are_mapped_does_not_panic() {
    let scene = generated::builtin("cubes", 16, 1).unwrap();
    let gpu = common::gpu();
    let mut renderer = Renderer::new(&gpu.device, config()).unwrap();
    let gpu_scene = renderer
        .upload_scene(&gpu.device, &gpu.queue, &scene)
        .unwrap();
    let output = OffscreenTarget::new(&gpu.device, 64, 48).unwrap();
    let mut timer = GpuTimer::new(&gpu.device, &gpu.queue)
        .expect("the test adapter (lavapipe) has timestamp queries");
    let mut frame = |timer: &mut GpuTimer| {
        submit_frame(
            &gpu,
            &mut renderer,
            &gpu_scene,
            &scene,
            &output,
            Some(&mut *timer),
        )
        .unwrap();
        timer.after_submit();
    };
    // A frame timed end to end first: the timer works on this device.
    frame(&mut timer);
    assert_eq!(timer.collect(&gpu.device, true).len(), 1);
    // The next frame's readback is mapped by the wait; then the device goes.
    frame(&mut timer);
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .unwrap();
    gpu.device.destroy();
    let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
    assert!(renderer.device_lost().is_some());
    assert!(timer.collect(&gpu.device, false).is_empty());
    assert!(timer.collect(&gpu.device, true).is_empty());
}

#[test]
fn stress_headless_exits_1_when_the_device_is_lost() {
    let out = Command::new(env!("CARGO_BIN_EXE_stress"))
        .args([
            "--headless",
            "--lights",
            "64",
            "--width",
            "64",
            "--height",
            "48",
        ])
        .args(["--frames", "20", "--lose-device-at", "5"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("the GPU device was lost"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}
