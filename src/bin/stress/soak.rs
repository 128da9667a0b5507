//! `stress --headless --soak N`: N cycles of a schedule that changes the light count (0 to
//! 65,536), the frame size (1x1 to 1920x1080), the shading, the debug view and the scene (a
//! built-in one and a glTF file) every few dozen frames. After each cycle it reports the
//! process's resident memory, wgpu's allocator report where the backend has one, and the
//! validation errors; it fails on any error, or when memory after a cycle from the third on
//! is above memory after the second (the first warms up).

use std::time::Instant;

use anyhow::{bail, Context};
use tilelight::gpu::GpuContext;
use tilelight::render::{
    check_light_count, Culling, DebugView, OffscreenTarget, RenderOptions, Renderer,
    RendererConfig, ShadingMode, OFFSCREEN_FORMAT,
};

use crate::Args;

/// One cycle: animated lights, frame size and shading per step, the extremes next to each
/// other. Brute force shades every light at every pixel, so it gets the steps where that is
/// cheap; the culling variants take the rest.
const STEPS: [(usize, u32, u32, Shading); 8] = [
    (0, 1, 1, Shading::BruteForce),
    (1024, 640, 360, Shading::Tiled(Culling::Binned)),
    (65_536, 320, 180, Shading::Tiled(Culling::BinnedDepth)),
    (4096, 1920, 1080, Shading::Tiled(Culling::Binned)),
    (16, 1280, 720, Shading::BruteForce),
    (65_536, 1, 1, Shading::Tiled(Culling::Flat)),
    (256, 333, 197, Shading::BruteForce),
    (0, 1920, 1080, Shading::Tiled(Culling::Flat)),
];

#[derive(Clone, Copy)]
enum Shading {
    BruteForce,
    Tiled(Culling),
}

/// Resident memory after warm-up may drift by this share at most.
const RSS_TOLERANCE: f64 = 0.05;

/// What one cycle ends with.
struct CycleEnd {
    rss_bytes: Option<u64>,
    gpu_reserved_bytes: Option<u64>,
}

pub fn run(args: &Args, cycles: u64) -> anyhow::Result<()> {
    let gpu = GpuContext::new_headless()?;
    println!("adapter: {}", gpu.adapter_summary());
    let scenes = [args.scene.as_str(), args.soak_scene.as_str()];
    let frames_per_step = args.frames.unwrap_or(30);
    let mut renderer = Renderer::new(
        &gpu.device,
        RendererConfig {
            width: 1,
            height: 1,
            output_format: OFFSCREEN_FORMAT,
            tile_size: args.frame.tile,
            msaa: args.frame.msaa,
        },
    )?;
    let started = Instant::now();
    let mut ends: Vec<CycleEnd> = Vec::new();
    let mut step_index = 0usize;
    for cycle in 0..cycles {
        let cycle_started = Instant::now();
        let mut frames = 0u64;
        for (half, spec) in scenes.iter().enumerate() {
            // Each scene for half the steps: built-in to glTF and back, every cycle.
            let mut stage = args.frame.load_stage(spec, 0, &gpu.device)?;
            let mut gpu_scene = renderer.upload_scene(&gpu.device, &gpu.queue, &stage.scene)?;
            for &(lights, width, height, shading) in &STEPS[half * 4..half * 4 + 4] {
                check_light_count(&gpu.device, stage.light_count() + lights)?;
                stage.set_moving_count(lights);
                renderer.resize(&gpu.device, width, height)?;
                let output = OffscreenTarget::new(&gpu.device, width, height)?;
                let (mode, culling) = match shading {
                    Shading::BruteForce => (ShadingMode::BruteForce, Culling::default()),
                    Shading::Tiled(culling) => (ShadingMode::Tiled, culling),
                };
                let options = RenderOptions {
                    mode,
                    culling,
                    debug_view: DebugView::ALL[step_index % DebugView::ALL.len()],
                    show_lights: step_index % 2 == 0,
                    ..args.frame.render_options(spec)
                };
                step_index += 1;
                for frame in 0..frames_per_step {
                    let t = (frames + frame) as f32 / 60.0;
                    gpu_scene.set_lights(&gpu.device, &gpu.queue, stage.lights_at(t))?;
                    let mut encoder = gpu.device.create_command_encoder(&Default::default());
                    renderer.render(
                        &gpu.queue,
                        &mut encoder,
                        &gpu_scene,
                        &stage.scene.camera,
                        &options,
                        &output.view,
                        None,
                    )?;
                    gpu.queue.submit([encoder.finish()]);
                }
                frames += frames_per_step;
                gpu.finish().with_context(|| {
                    format!(
                        "cycle {cycle}, {spec}, {lights} lights at {width}x{height}, {} {}",
                        mode.name(),
                        culling.name()
                    )
                })?;
            }
        }
        let end = CycleEnd {
            rss_bytes: resident_bytes(),
            gpu_reserved_bytes: gpu
                .device
                .generate_allocator_report()
                .map(|r| r.total_reserved_bytes),
        };
        println!(
            "cycle {}/{cycles}: {frames} frames in {:.1} s, RSS {}, GPU memory reserved {}, no \
             validation errors",
            cycle + 1,
            cycle_started.elapsed().as_secs_f64(),
            mib(end.rss_bytes),
            mib(end.gpu_reserved_bytes),
        );
        ends.push(end);
    }
    // The first cycle warms up (buffers grow to the largest need, caches fill); from the
    // second on nothing may grow: every later cycle is held to the second, so memory that
    // grows and falls back between cycles is caught too, not only a last cycle above it.
    if let Some(second) = ends.get(1) {
        for (index, end) in ends.iter().enumerate().skip(2) {
            let cycle = index + 1;
            if let (Some(a), Some(b)) = (second.rss_bytes, end.rss_bytes) {
                if b as f64 > a as f64 * (1.0 + RSS_TOLERANCE) {
                    bail!(
                        "resident memory grew from {} after cycle 2 to {} after cycle {cycle}",
                        mib(Some(a)),
                        mib(Some(b)),
                    );
                }
            }
            if let (Some(a), Some(b)) = (second.gpu_reserved_bytes, end.gpu_reserved_bytes) {
                if b > a {
                    bail!(
                        "GPU memory reserved grew from {} after cycle 2 to {} after cycle {cycle}",
                        mib(Some(a)),
                        mib(Some(b)),
                    );
                }
            }
        }
    }
    println!(
        "soak passed: {cycles} cycles in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The process's resident set size, where the system says (Linux's /proc).
fn resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

fn mib(bytes: Option<u64>) -> String {
    bytes.map_or("n/a".into(), |b| {
        format!("{:.1} MiB", b as f64 / (1 << 20) as f64)
    })
}
