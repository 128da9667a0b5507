//! `tilelight render`: renders a scene offscreen to a PNG and prints the adapter and timings.

mod shared;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::bail;
use clap::{Parser, Subcommand, ValueEnum};
use glam::Vec3;
use shared::{load_scene, parse_positive, write_png, FrameArgs};
use tilelight::gpu::GpuContext;
use tilelight::render::{
    DebugView, GpuTimer, OffscreenTarget, RenderOptions, Renderer, RendererConfig, Tonemap,
    OFFSCREEN_FORMAT,
};
use tilelight::scene::generated::BUILTIN_SCENES;
use tilelight::scene::gltf_import::ImportOptions;
use tilelight::Scene;

#[derive(Parser)]
#[command(
    name = "tilelight",
    version,
    about = "Tiled deferred lighting renderer on wgpu"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene offscreen and write it as a PNG.
    Render(RenderArgs),
    /// List the built-in scenes.
    Scenes,
}

#[derive(clap::Args)]
struct RenderArgs {
    #[command(flatten)]
    frame: FrameArgs,
    /// A glTF 2.0 file (.gltf or .glb) to render instead of --scene.
    file: Option<PathBuf>,
    /// Built-in scene to render: builtin:NAME (see `tilelight scenes`).
    #[arg(long, default_value = "builtin:grid")]
    scene: String,
    /// Seeded random point and spot lights added inside the scene's bounds to its own
    /// [default: 1024 for built-in scenes, 0 for files].
    #[arg(long)]
    lights: Option<usize>,
    /// glTF camera N (cameras[N]) instead of the file's first perspective camera.
    #[arg(long)]
    camera: Option<usize>,
    /// Range of glTF point and spot lights that have none [default: 16 * sqrt(intensity)].
    #[arg(long, value_parser = parse_positive)]
    light_range: Option<f32>,
    #[arg(long, value_enum, default_value_t = TonemapArg::Aces)]
    tonemap: TonemapArg,
    /// Multiplies the HDR radiance before the tonemap.
    #[arg(long, default_value_t = 1.0, value_parser = parse_exposure, allow_negative_numbers = true)]
    exposure: f32,
    /// Ambient colour as linear R,G,B (overrides the scene's).
    #[arg(long, value_parser = parse_rgb)]
    ambient: Option<Vec3>,
    /// Tint specular highlights by the surface colour.
    #[arg(long)]
    specular_tint: bool,
    /// Output PNG.
    #[arg(long, default_value = "tilelight.png")]
    out: PathBuf,
}

#[derive(Clone, Copy, ValueEnum)]
enum TonemapArg {
    None,
    Reinhard,
    Aces,
}

fn parse_exposure(s: &str) -> Result<f32, String> {
    parse_positive(s).map_err(|_| format!("exposure must be a finite number above 0, not '{s}'"))
}

fn parse_rgb(s: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = s.split(',').collect();
    let values: Vec<f32> = parts
        .iter()
        .filter_map(|p| p.trim().parse::<f32>().ok())
        .filter(|v| v.is_finite() && *v >= 0.0)
        .collect();
    match values[..] {
        [r, g, b] if parts.len() == 3 => Ok(Vec3::new(r, g, b)),
        _ => Err(format!(
            "expected three finite non-negative numbers R,G,B, not '{s}'"
        )),
    }
}

fn main() -> ExitCode {
    shared::init_logging();
    let cli: Cli = match shared::parse_args() {
        Ok(cli) => cli,
        Err(code) => return code,
    };
    let result = match cli.command {
        Command::Render(args) => render(&args),
        Command::Scenes => {
            for (name, about) in BUILTIN_SCENES {
                println!("builtin:{name:8} {about}");
            }
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn scene_for(args: &RenderArgs) -> anyhow::Result<Scene> {
    if let Some(file) = &args.file {
        let import = ImportOptions {
            camera: args.camera,
            default_light_range: args.light_range,
        };
        return load_scene(
            &file.to_string_lossy(),
            args.lights.unwrap_or(0),
            args.frame.seed,
            &import,
        );
    }
    if args.camera.is_some() || args.light_range.is_some() {
        bail!("--camera and --light-range apply to glTF files only");
    }
    if !args.scene.starts_with("builtin:") {
        bail!(
            "--scene must be builtin:NAME, not '{}' (see `tilelight scenes`; a glTF file is the \
             FILE argument)",
            args.scene
        );
    }
    load_scene(
        &args.scene,
        args.lights.unwrap_or(1024),
        args.frame.seed,
        &ImportOptions::default(),
    )
}

fn render(args: &RenderArgs) -> anyhow::Result<()> {
    let mut scene = scene_for(args)?;
    if let Some(ambient) = args.ambient {
        scene.ambient = ambient;
    }
    let gpu = GpuContext::new_headless()?;
    println!("adapter: {}", gpu.adapter_summary());

    let tile_size = args.frame.tile;
    let config = RendererConfig {
        width: args.frame.width,
        height: args.frame.height,
        output_format: OFFSCREEN_FORMAT,
        tile_size,
    };
    let renderer = Renderer::new(&gpu.device, config)?;
    let gpu_scene = renderer.upload_scene(&gpu.device, &gpu.queue, &scene)?;
    let output = OffscreenTarget::new(&gpu.device, args.frame.width, args.frame.height)?;
    let options = RenderOptions {
        mode: args.frame.mode.into(),
        tonemap: match args.tonemap {
            TonemapArg::None => Tonemap::None,
            TonemapArg::Reinhard => Tonemap::Reinhard,
            TonemapArg::Aces => Tonemap::Aces,
        },
        exposure: args.exposure,
        ..Default::default()
    };
    let mut options = RenderOptions {
        specular_tint: args.specular_tint,
        debug_view: args.frame.view,
        ..options
    };
    let mut timer = GpuTimer::new(&gpu.device, &gpu.queue);

    // The first frame pays for lazy driver work; the second is the one timed.
    let mut frame_ms = 0.0;
    for frame in 0..2 {
        if frame == 1 && args.frame.view == DebugView::Heatmap {
            // Scale the heatmap to what the first frame shaded.
            options.heatmap_max = renderer
                .read_tile_stats(&gpu.device, &gpu.queue)?
                .heatmap_scale();
        }
        let start = Instant::now();
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        renderer.render(
            &gpu.queue,
            &mut encoder,
            &gpu_scene,
            &scene.camera,
            &options,
            &output.view,
            timer.as_mut(),
        )?;
        gpu.queue.submit([encoder.finish()]);
        if let Some(t) = timer.as_mut() {
            t.after_submit();
        }
        gpu.finish()?;
        frame_ms = start.elapsed().as_secs_f64() * 1e3;
    }
    let image = output.read(&gpu.device, &gpu.queue)?;
    gpu.finish()?;
    write_png(&image, &args.out)?;

    println!(
        "rendered {}x{} {}, {} lights ({:?}, {}px tiles) in {frame_ms:.1} ms wall",
        args.frame.width,
        args.frame.height,
        args.file
            .as_ref()
            .map_or(args.scene.clone(), |f| f.display().to_string()),
        scene.lights.len(),
        options.mode,
        args.frame.tile.pixels()
    );
    match timer.and_then(|mut t| t.collect(&gpu.device, true).pop()) {
        Some(t) => println!(
            "GPU: G-buffer {:.2} ms, lighting {:.2} ms, present {:.2} ms, total {:.2} ms",
            t.gbuffer_ms,
            t.lighting_ms,
            t.present_ms,
            t.total_ms()
        ),
        None => println!("GPU: no timestamp queries on this adapter (wall time only)"),
    }
    println!("wrote {}", args.out.display());
    Ok(())
}
