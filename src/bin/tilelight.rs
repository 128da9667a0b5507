//! `tilelight render`: renders a scene offscreen to an image and prints the adapter and timings.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context};
use clap::{Parser, Subcommand};
use glam::Vec3;
use tilelight::cli::{self, check_output, load_scene, parse_positive, write_image, FrameArgs};
use tilelight::gpu::GpuContext;
use tilelight::render::{
    max_lights, OffscreenTarget, RenderOptions, Renderer, RendererConfig, Tonemap, OFFSCREEN_FORMAT,
};
use tilelight::scene::generated::{self, BUILTIN_SCENES};
use tilelight::scene::gltf_import::{ImportBudget, ImportOptions};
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
    /// Render a scene offscreen and write it as a PNG or JPEG.
    Render(Box<RenderArgs>),
    /// List the built-in scenes.
    Scenes,
}

#[derive(clap::Args)]
struct RenderArgs {
    #[command(flatten)]
    frame: FrameArgs,
    /// A glTF 2.0 file (.gltf or .glb) to render instead of --scene.
    file: Option<PathBuf>,
    /// Built-in scene to render: builtin:NAME (see `tilelight scenes`) [default: builtin:grid].
    #[arg(long, conflicts_with = "file")]
    scene: Option<String>,
    /// Seeded random point and spot lights added to the scene's own, sized to its bounds for
    /// files [default: 1024 for built-in scenes, 0 for files].
    #[arg(long, allow_hyphen_values = true, value_parser = parse_count)]
    lights: Option<usize>,
    /// For a file without lights (and no --lights): render without the default key and fill
    /// lights.
    #[arg(long)]
    no_default_lights: bool,
    /// glTF camera N (cameras[N]) instead of the file's first perspective camera.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_count)]
    camera: Option<usize>,
    /// Range of glTF point and spot lights that have none [default: 16 * sqrt(intensity)].
    #[arg(long, allow_hyphen_values = true, value_parser = parse_positive)]
    light_range: Option<f32>,
    /// Limits on what a glTF file may contain, KEY=N[,KEY=N]: vertices, indices, instances,
    /// texture-pixels, node-depth, buffer-bytes [default: 33554432, 100663296, 262144,
    /// 268435456, 1024, 4294967296].
    #[arg(long, value_parser = parse_budget)]
    budget: Option<ImportBudget>,
    /// none, reinhard or aces.
    #[arg(long, default_value = "aces")]
    tonemap: Tonemap,
    /// Multiplies the HDR radiance before the tonemap (2^-20 to 2^20).
    #[arg(long, default_value_t = 1.0, value_parser = parse_exposure, allow_hyphen_values = true)]
    exposure: f32,
    /// Ambient colour as linear R,G,B (overrides the scene's).
    #[arg(long, value_parser = parse_rgb, allow_hyphen_values = true)]
    ambient: Option<Vec3>,
    /// Tint specular highlights by the surface colour.
    #[arg(long)]
    specular_tint: bool,
    /// Draw a small glowing disc at every point and spot light.
    #[arg(long)]
    show_lights: bool,
    /// Output image; its extension picks the format: .png, .jpg or .jpeg.
    #[arg(long, default_value = "tilelight.png")]
    out: PathBuf,
    /// Write the GPU scopes of the rendered frames as a Chrome trace (.json; Perfetto opens it).
    #[arg(long)]
    trace: Option<PathBuf>,
}

fn parse_count(s: &str) -> Result<usize, String> {
    s.parse()
        .map_err(|_| format!("expected a whole number of 0 or more, not '{s}'"))
}

fn parse_exposure(s: &str) -> Result<f32, String> {
    let range = RenderOptions::EXPOSURE;
    match s.parse::<f32>() {
        Ok(e) if range.contains(&e) => Ok(e),
        _ => Err(format!(
            "exposure must be a number from 2^-20 to 2^20 ({} to {}), not '{s}'",
            range.start(),
            range.end()
        )),
    }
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

fn parse_budget(s: &str) -> Result<ImportBudget, String> {
    let mut budget = ImportBudget::default();
    for item in s.split(',') {
        let (key, value) = item
            .split_once('=')
            .ok_or_else(|| format!("expected KEY=N, not '{item}'"))?;
        let n: u64 = value
            .trim()
            .parse()
            .map_err(|_| format!("{key}: expected a whole number, not '{value}'"))?;
        match key.trim() {
            "vertices" => budget.vertices = n,
            "indices" => budget.indices = n,
            "instances" => budget.instances = n,
            "texture-pixels" => budget.texture_pixels = n,
            "node-depth" => budget.node_depth = n as usize,
            "buffer-bytes" => budget.buffer_bytes = n,
            other => {
                return Err(format!(
                    "unknown budget '{other}' (vertices, indices, instances, texture-pixels, \
                     node-depth, buffer-bytes)"
                ))
            }
        }
    }
    Ok(budget)
}

fn main() -> ExitCode {
    cli::init_logging();
    let cli: Cli = match cli::parse_args() {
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
            eprintln!("{}", cli::report(&e));
            ExitCode::FAILURE
        }
    }
}

/// What the arguments name: the glTF file, or the built-in scene (`builtin:grid` by default).
fn scene_spec(args: &RenderArgs) -> String {
    match &args.file {
        Some(file) => file.to_string_lossy().into_owned(),
        None => args.scene.clone().unwrap_or_else(|| "builtin:grid".into()),
    }
}

fn scene_for(args: &RenderArgs, max_lights: u64) -> anyhow::Result<Scene> {
    let brdf = args.frame.brdf_for(&scene_spec(args));
    if let Some(file) = &args.file {
        let import = ImportOptions {
            camera: args.camera,
            default_light_range: args.light_range,
            budget: args.budget.unwrap_or_default(),
        };
        let extra = args.lights.unwrap_or(0);
        let mut scene = load_scene(
            &file.to_string_lossy(),
            extra,
            args.frame.seed,
            &import,
            max_lights,
            brdf,
        )?;
        if scene.lights.is_empty() && !args.no_default_lights {
            if let Some((lights, ambient)) = generated::default_rig(&scene, brdf) {
                scene.lights = lights;
                scene.ambient = ambient;
                eprintln!(
                    "note: {} has no lights: added a key and a fill light and an ambient of \
                     {ambient} (--no-default-lights turns this off)",
                    file.display(),
                    ambient = ambient.x
                );
            }
        }
        return Ok(scene);
    }
    if args.camera.is_some()
        || args.light_range.is_some()
        || args.budget.is_some()
        || args.no_default_lights
    {
        bail!("--camera, --light-range, --budget and --no-default-lights apply to glTF files only");
    }
    let spec = args.scene.as_deref().unwrap_or("builtin:grid");
    if !spec.starts_with("builtin:") {
        bail!(
            "--scene must be builtin:NAME, not '{spec}' (see `tilelight scenes`; a glTF file is \
             the FILE argument)"
        );
    }
    load_scene(
        spec,
        args.lights.unwrap_or(1024),
        args.frame.seed,
        &ImportOptions::default(),
        max_lights,
        brdf,
    )
}

fn render(args: &RenderArgs) -> anyhow::Result<()> {
    // Every output is checked before any work, so a bad path costs nothing.
    check_output(&args.out, cli::IMAGE_EXTENSIONS)?;
    if let Some(trace) = &args.trace {
        check_output(trace, cli::JSON_EXTENSIONS)?;
    }
    let gpu = GpuContext::new_headless()?;
    println!("adapter: {}", gpu.adapter_summary());
    let mut scene = scene_for(args, max_lights(&gpu.device))?;
    if let Some(ambient) = args.ambient {
        scene.ambient = ambient;
    }

    let config = RendererConfig {
        width: args.frame.width,
        height: args.frame.height,
        output_format: OFFSCREEN_FORMAT,
        tile_size: args.frame.tile,
        msaa: args.frame.msaa,
    };
    let mut renderer = Renderer::new(&gpu.device, config)?;
    // What the device cannot hold is named by the library; the file is named here.
    let gpu_scene = renderer
        .upload_scene(&gpu.device, &gpu.queue, &scene)
        .with_context(|| match &args.file {
            Some(file) => format!("{}: uploading the scene", file.display()),
            None => "uploading the scene".into(),
        })?;
    let output = OffscreenTarget::new(&gpu.device, args.frame.width, args.frame.height)?;
    let mut options = RenderOptions {
        tonemap: args.tonemap,
        exposure: args.exposure,
        specular_tint: args.specular_tint,
        show_lights: args.show_lights,
        ..args.frame.render_options(&scene_spec(args))
    };
    let mut timer = cli::gpu_timer(&gpu.device, &gpu.queue, args.trace.as_deref());

    // The first frame pays for lazy driver work; the second is the one timed.
    let mut frame_ms = 0.0;
    let mut times = Vec::new();
    let mut first_shadows = None;
    for frame in 0..2 {
        if frame == 1 {
            // Scale the heatmap or the froxel view to what the first frame shaded.
            let scale = cli::debug_view_scale(
                &renderer,
                &gpu.device,
                &gpu.queue,
                args.frame.view,
                scene.lights.len(),
            )?;
            if let Some(scale) = scale {
                options.heatmap_max = scale;
            }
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
        first_shadows.get_or_insert(renderer.shadow_stats());
        if let Some(t) = timer.as_mut() {
            times.extend(t.collect(&gpu.device, true));
        }
    }
    let image = output.read(&gpu.device, &gpu.queue)?;
    gpu.finish()?;
    write_image(&image, &args.out)?;

    println!(
        "rendered {}x{} {}, {} lights ({}, {}px tiles) in {frame_ms:.1} ms wall",
        args.frame.width,
        args.frame.height,
        args.file.as_ref().map_or_else(
            || args.scene.clone().unwrap_or_else(|| "builtin:grid".into()),
            |f| f.display().to_string()
        ),
        scene.lights.len(),
        cli::shading_name(&options),
        args.frame.tile.pixels()
    );
    match times.last() {
        // Each pass the frame ran: binning and clusters where the frame used them, the
        // transparent pass where it had blended draws, the markers where shown.
        Some(t) => println!("GPU: {t}, total {:.2} ms", t.total_ms()),
        None => println!("GPU: no timestamp queries on this adapter (wall time only)"),
    }
    // The first frame draws the shadow views; the still second frame keeps them.
    if let Some(stats) = first_shadows {
        println!("first frame {}", cli::shadow_line(&stats));
    }
    if options.mode == tilelight::render::ShadingMode::Tiled {
        let stats = renderer.read_tile_stats(&gpu.device, &gpu.queue)?;
        if let Some(line) = stats.class_line() {
            println!("{line}");
        }
    }
    println!("wrote {}", args.out.display());
    cli::write_trace(timer.as_ref(), args.trace.as_deref())
}
