//! `stress`: thousands of animated lights, in a window or headless, with per-pass GPU timings
//! and debug views.
//!
//! Window keys: WASD move, Q/E down/up, drag with the left mouse button to look, M switch tiled
//! and brute force, C cycle the culling (binned, binned-depth, flat), A switch between one and
//! four samples a pixel, V cycle the debug views,
//! L show or hide the light markers, Up/Down double/halve the light count, P show or hide the
//! control panel, Esc quit.

mod fly_camera;
mod headless;
mod panel;
mod soak;
mod surface;
mod window;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::Parser;
use tilelight::cli::{self, FrameArgs};
use tilelight::gpu::GpuContext;
use tilelight::render::GpuScene;
use tilelight::scene::stage::Stage;

#[derive(Parser, Clone)]
#[command(
    name = "stress",
    version,
    about = "Thousands of animated lights: window or headless"
)]
pub struct Args {
    #[command(flatten)]
    frame: FrameArgs,
    /// Animated point and spot lights added to the scene's own.
    #[arg(long, default_value_t = 4096)]
    lights: usize,
    /// builtin:NAME (see `tilelight scenes`) or a glTF file.
    #[arg(long, default_value = "builtin:boxes")]
    scene: String,
    /// Frames to render, 1 or more (headless default 120; a window runs until closed).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    frames: Option<u64>,
    /// Render offscreen and print a timing table instead of opening a window.
    #[arg(long)]
    headless: bool,
    /// Draw a small glowing disc at every light: true or false [default: true in a window,
    /// false headless].
    #[arg(long, num_args = 0..=1, default_missing_value = "true")]
    show_lights: Option<bool>,
    /// Write the figures as JSON (headless).
    #[arg(long, requires = "headless")]
    json: Option<PathBuf>,
    /// Save the last frame as a PNG or JPEG (headless).
    #[arg(long, requires = "headless")]
    screenshot: Option<PathBuf>,
    /// Write the GPU scopes of every frame as a Chrome trace (.json; Perfetto opens it).
    #[arg(long)]
    trace: Option<PathBuf>,
    /// Window: ask for a 3/4-size window at this frame (for smoke tests).
    #[arg(long, conflicts_with = "headless")]
    resize_at: Option<u64>,
    /// Headless: run N cycles of a schedule that changes the light count, the frame size, the
    /// shading, the view and the scene every `--frames` frames (default 30), and fail if
    /// memory grows after the first cycle or wgpu reports an error.
    #[arg(long, requires = "headless", value_parser = clap::value_parser!(u64).range(1..))]
    soak: Option<u64>,
    /// The second scene of the soak's schedule, after `--scene`.
    #[arg(long, default_value = "assets/colonnade.gltf")]
    soak_scene: String,
    /// Window: start without the control panel (P shows it).
    #[arg(long, conflicts_with = "headless")]
    no_panel: bool,
    /// Window: apply a panel control at a frame, as FRAME:NAME=VALUE (lights=1024,
    /// culling=flat, classes=off, brdf=pbr, shadows=64, mode=brute, tonemap=reinhard,
    /// exposure=2, view=heatmap, markers=false); repeatable (for tests and demos).
    #[arg(long, conflicts_with = "headless", value_parser = parse_panel_action)]
    panel_action: Vec<(u64, panel::Action)>,
    /// Destroy the GPU device at this frame, as a driver reset would (for recovery tests): the
    /// window recovers on a new device, a headless run stops with exit status 1.
    #[arg(long)]
    lose_device_at: Option<u64>,
}

fn main() -> ExitCode {
    cli::init_logging();
    let args: Args = match cli::parse_args() {
        Ok(args) => args,
        Err(code) => return code,
    };
    let result = check_outputs(&args).and_then(|()| {
        if let Some(cycles) = args.soak {
            soak::run(&args, cycles)
        } else if args.headless {
            headless::run(&args)
        } else {
            window::run(&args)
        }
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{}", cli::report(&e));
            ExitCode::FAILURE
        }
    }
}

fn parse_panel_action(text: &str) -> anyhow::Result<(u64, panel::Action)> {
    let (frame, action) = text
        .split_once(':')
        .context("a panel action is FRAME:NAME=VALUE")?;
    Ok((frame.parse()?, action.parse()?))
}

impl Args {
    /// Whether the light markers are drawn (in a window unless asked not to).
    pub fn show_lights(&self) -> bool {
        self.show_lights.unwrap_or(!self.headless)
    }
}

/// Every output path is checked before the first frame, so no run's figures are lost to a
/// path that cannot be written.
fn check_outputs(args: &Args) -> anyhow::Result<()> {
    if let Some(path) = &args.screenshot {
        cli::check_output(path, cli::IMAGE_EXTENSIONS)?;
    }
    for path in [&args.json, &args.trace].into_iter().flatten() {
        cli::check_output(path, cli::JSON_EXTENSIONS)?;
    }
    Ok(())
}

/// Moves the stage's lights to time `t` and uploads them; returns the CPU milliseconds it
/// took.
pub fn update_lights(
    stage: &mut Stage,
    t: f32,
    gpu: &GpuContext,
    gpu_scene: &mut GpuScene,
) -> anyhow::Result<f64> {
    let start = Instant::now();
    gpu_scene.set_lights(&gpu.device, &gpu.queue, stage.lights_at(t))?;
    Ok(start.elapsed().as_secs_f64() * 1e3)
}

/// At most two frames in flight: before going on, wait for the frame before the one just
/// submitted, so the queue never grows without bound when nothing else throttles it.
#[derive(Default)]
pub struct FramePacer {
    previous: Option<wgpu::SubmissionIndex>,
}

impl FramePacer {
    /// Records `submission`; returns once the one before it has finished (true if there was
    /// one to wait for).
    pub fn submitted(
        &mut self,
        device: &wgpu::Device,
        submission: wgpu::SubmissionIndex,
    ) -> anyhow::Result<bool> {
        let Some(oldest) = self.previous.replace(submission) else {
            return Ok(false);
        };
        device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(oldest),
                timeout: None,
            })
            .context("waiting for the GPU")?;
        Ok(true)
    }
}
