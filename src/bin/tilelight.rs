//! `tilelight render`: renders a scene offscreen to a PNG and prints the adapter and timings.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context};
use clap::{Parser, Subcommand, ValueEnum};
use glam::Vec3;
use tilelight::gpu::GpuContext;
use tilelight::render::{
    GpuTimer, OffscreenTarget, RenderOptions, Renderer, RendererConfig, ShadingMode, TileSize,
    Tonemap, OFFSCREEN_FORMAT,
};
use tilelight::scene::generated::{self, BUILTIN_SCENES};
use tilelight::scene::gltf_import::{self, ImportOptions};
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
    /// Seed of the random lights.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long, default_value_t = 1280, value_parser = clap::value_parser!(u32).range(1..=16384))]
    width: u32,
    #[arg(long, default_value_t = 720, value_parser = clap::value_parser!(u32).range(1..=16384))]
    height: u32,
    #[arg(long, value_enum, default_value_t = Mode::Tiled)]
    mode: Mode,
    /// Tile side in pixels.
    #[arg(long, default_value_t = 16, value_parser = parse_tile)]
    tile: u32,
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
enum Mode {
    Tiled,
    Brute,
}

#[derive(Clone, Copy, ValueEnum)]
enum TonemapArg {
    None,
    Reinhard,
    Aces,
}

fn parse_tile(s: &str) -> Result<u32, String> {
    let pixels: u32 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    TileSize::from_pixels(pixels)
        .map(TileSize::pixels)
        .ok_or_else(|| format!("tile must be 8, 16 or 32, not {pixels}"))
}

fn parse_positive(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(e) if e.is_finite() && e > 0.0 => Ok(e),
        _ => Err(format!("expected a finite number above 0, not '{s}'")),
    }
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
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            // Help and version are answers, not errors; every bad argument exits 1.
            return if e.use_stderr() {
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            };
        }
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

fn load_scene(args: &RenderArgs) -> anyhow::Result<Scene> {
    if let Some(file) = &args.file {
        let options = ImportOptions {
            camera: args.camera,
            default_light_range: args.light_range,
        };
        let mut scene = gltf_import::load(file, &options)?;
        generated::add_random_lights(&mut scene, args.lights.unwrap_or(0), args.seed);
        return Ok(scene);
    }
    if args.camera.is_some() || args.light_range.is_some() {
        bail!("--camera and --light-range apply to glTF files only");
    }
    let Some(name) = args.scene.strip_prefix("builtin:") else {
        bail!(
            "--scene must be builtin:NAME, not '{}' (see `tilelight scenes`; a glTF file is the \
             FILE argument)",
            args.scene
        );
    };
    Ok(generated::builtin(
        name,
        args.lights.unwrap_or(1024),
        args.seed,
    )?)
}

fn render(args: &RenderArgs) -> anyhow::Result<()> {
    let mut scene = load_scene(args)?;
    if let Some(ambient) = args.ambient {
        scene.ambient = ambient;
    }
    let gpu = GpuContext::new_headless()?;
    println!("adapter: {}", gpu.adapter_summary());

    let tile_size = TileSize::from_pixels(args.tile).context("tile size")?;
    let config = RendererConfig {
        width: args.width,
        height: args.height,
        output_format: OFFSCREEN_FORMAT,
        tile_size,
    };
    let renderer = Renderer::new(&gpu.device, config)?;
    let gpu_scene = renderer.upload_scene(&gpu.device, &gpu.queue, &scene)?;
    let output = OffscreenTarget::new(&gpu.device, args.width, args.height)?;
    let options = RenderOptions {
        mode: match args.mode {
            Mode::Tiled => ShadingMode::Tiled,
            Mode::Brute => ShadingMode::BruteForce,
        },
        tonemap: match args.tonemap {
            TonemapArg::None => Tonemap::None,
            TonemapArg::Reinhard => Tonemap::Reinhard,
            TonemapArg::Aces => Tonemap::Aces,
        },
        exposure: args.exposure,
        ..Default::default()
    };
    let options = RenderOptions {
        specular_tint: args.specular_tint,
        ..options
    };
    let mut timer = GpuTimer::new(&gpu.device, &gpu.queue);

    // The first frame pays for lazy driver work; the second is the one timed.
    let mut frame_ms = 0.0;
    for _ in 0..2 {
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
        args.width,
        args.height,
        args.file
            .as_ref()
            .map_or(args.scene.clone(), |f| f.display().to_string()),
        scene.lights.len(),
        options.mode,
        args.tile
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

/// Writes through a temporary file and renames it, so a failure never leaves a partial PNG.
fn write_png(image: &image::RgbaImage, path: &Path) -> anyhow::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".partial");
    let tmp = PathBuf::from(tmp);
    image
        .save_with_format(&tmp, image::ImageFormat::Png)
        .with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
