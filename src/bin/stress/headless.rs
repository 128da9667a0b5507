//! Headless stress runs: N animated frames offscreen, then a table of per-pass GPU times,
//! frame time, light-update time and lights per tile, optionally as JSON.

use std::collections::BTreeMap;
use std::time::Instant;

use serde::Serialize;
use tilelight::cli;
use tilelight::gpu::GpuContext;
use tilelight::render::timing::Pass;
use tilelight::render::{
    ClassList, GpuScene, GpuTimer, OffscreenTarget, RenderOptions, Renderer, RendererConfig,
    ShadingMode, Spread, TileClass, OFFSCREEN_FORMAT,
};

use crate::{update_lights, Args, FramePacer};

#[derive(Serialize)]
struct Report {
    adapter: String,
    scene: String,
    lights: usize,
    width: u32,
    height: u32,
    mode: &'static str,
    /// The culling of tiled shading (flat, binned, binned-depth); absent for brute force.
    culling: Option<&'static str>,
    tile: u32,
    frames: u64,
    /// "gpu timestamps", or "cpu wall time" where the adapter has no timestamp queries.
    timing_source: &'static str,
    /// `<pass>_ms` for every pass the frames ran (`Pass::key`), in GPU milliseconds; the
    /// passes of every frame are null without timestamps.
    #[serde(flatten)]
    passes: BTreeMap<String, Option<Spread>>,
    /// `<list>_list_ms` for each list of classed tiles the lighting pass shaded
    /// (`ClassList::name`), GPU milliseconds; none unclassed or without timestamps.
    #[serde(flatten)]
    lists: BTreeMap<String, Spread>,
    frame_ms: Spread,
    light_update_ms: Spread,
    lights_per_tile_mean: f64,
    lights_per_tile_max: u32,
    /// Tiles of each class in the last frame (`TileClass::name`); empty when not classed.
    tile_classes: BTreeMap<&'static str, u32>,
    #[serde(skip)]
    class_line: Option<String>,
    shadows: ShadowReport,
}

/// What the frames' shadows took.
#[derive(Serialize)]
struct ShadowReport {
    /// `--shadows`: off, marked, all or the count.
    mode: String,
    /// Casting lights and their views in the last frame.
    lights: u32,
    views: u32,
    /// Views redrawn and caster draws a frame, as the mean over the frames.
    views_drawn_mean: f64,
    draws_mean: f64,
    /// The most lights any frame asked to cast that did not fit the atlas.
    unfit_max: u32,
    atlas_bytes: u64,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let gpu = GpuContext::new_headless()?;
    println!("adapter: {}", gpu.adapter_summary());
    let mut stage = args
        .frame
        .load_stage(&args.scene, args.lights, &gpu.device)?;
    let config = RendererConfig {
        width: args.frame.width,
        height: args.frame.height,
        output_format: OFFSCREEN_FORMAT,
        tile_size: args.frame.tile,
        msaa: args.frame.msaa,
    };
    let mut renderer = Renderer::new(&gpu.device, config)?;
    let mut gpu_scene = renderer.upload_scene(&gpu.device, &gpu.queue, &stage.scene)?;
    let output = OffscreenTarget::new(&gpu.device, args.frame.width, args.frame.height)?;
    let mut timer = cli::gpu_timer(&gpu.device, &gpu.queue, args.trace.as_deref());
    let mut options = RenderOptions {
        show_lights: args.show_lights(),
        ..args.frame.render_options(&args.scene)
    };
    let frames = args.frames.unwrap_or(120);
    let progress = indicatif::ProgressBar::new(frames);
    progress.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} frames {elapsed} (eta {eta})",
        )
        .expect("progress template"),
    );

    let (mut pass_times, mut update_ms) = (Vec::new(), Vec::new());
    let mut shadow_stats = Vec::new();
    // When each frame was seen complete; frame time is the interval between completions,
    // the first measured from the start of the run.
    let mut completions = vec![Instant::now()];
    let mut pacer = FramePacer::default();
    let camera = stage.scene.camera;
    let render_frame = |renderer: &mut Renderer,
                        gpu_scene: &GpuScene,
                        options: &RenderOptions,
                        timer: Option<&mut GpuTimer>| {
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        renderer.render(
            &gpu.queue,
            &mut encoder,
            gpu_scene,
            &camera,
            options,
            &output.view,
            timer,
        )?;
        anyhow::Ok(gpu.queue.submit([encoder.finish()]))
    };
    for frame in 0..frames {
        if args.lose_device_at == Some(frame) {
            gpu.device.destroy();
        }
        update_ms.push(update_lights(
            &mut stage,
            frame as f32 / 60.0,
            &gpu,
            &mut gpu_scene,
        )?);
        let submission = render_frame(&mut renderer, &gpu_scene, &options, timer.as_mut())?;
        shadow_stats.push(renderer.shadow_stats());
        if let Some(t) = timer.as_mut() {
            t.after_submit();
            pass_times.extend(t.collect(&gpu.device, false));
        }
        if pacer.submitted(&gpu.device, submission)? {
            completions.push(Instant::now());
        }
        progress.inc(1);
    }
    gpu.finish()?;
    completions.push(Instant::now());
    progress.finish_and_clear();
    if let Some(t) = timer.as_mut() {
        pass_times.extend(t.collect(&gpu.device, true));
    }
    let frame_ms: Vec<f64> = completions
        .windows(2)
        .map(|w| (w[1] - w[0]).as_secs_f64() * 1e3)
        .collect();
    // Culling statistics from one more frame, outside the timed ones.
    let stats = {
        render_frame(&mut renderer, &gpu_scene, &options, None)?;
        renderer.read_tile_stats(&gpu.device, &gpu.queue)?
    };
    if let Some(path) = &args.screenshot {
        let lights = stage.scene.lights.len();
        let scale =
            cli::debug_view_scale(&renderer, &gpu.device, &gpu.queue, args.frame.view, lights)?;
        if let Some(scale) = scale {
            options.heatmap_max = scale;
        }
        render_frame(&mut renderer, &gpu_scene, &options, None)?;
        cli::write_image(&output.read(&gpu.device, &gpu.queue)?, path)?;
        println!("wrote {}", path.display());
    }
    gpu.finish()?;

    let (mean, max) = stats.mean_max();
    let passes = Pass::ALL
        .into_iter()
        .filter_map(|pass| {
            let times: Vec<f64> = pass_times.iter().filter_map(|t| t.ran(pass)).collect();
            let spread = (!times.is_empty()).then(|| Spread::of(times));
            (spread.is_some() || pass.every_frame()).then(|| (format!("{}_ms", pass.key()), spread))
        })
        .collect();
    let lists = ClassList::ALL
        .into_iter()
        .filter_map(|list| {
            let times: Vec<f64> = pass_times.iter().filter_map(|t| t.list_ms(list)).collect();
            (!times.is_empty()).then(|| (list_column(list), Spread::of(times)))
        })
        .collect();
    let last = shadow_stats.last().copied().unwrap_or_default();
    let average = |f: fn(&tilelight::render::ShadowStats) -> u32| {
        shadow_stats.iter().map(|s| f64::from(f(s))).sum::<f64>() / shadow_stats.len().max(1) as f64
    };
    let shadows = ShadowReport {
        mode: options.shadows.name(),
        lights: last.lights,
        views: last.views,
        views_drawn_mean: average(|s| s.views_drawn),
        draws_mean: average(|s| s.draws),
        unfit_max: shadow_stats.iter().map(|s| s.unfit).max().unwrap_or(0),
        atlas_bytes: last.atlas_bytes,
    };
    let report = Report {
        adapter: gpu.adapter_summary(),
        scene: args.scene.clone(),
        lights: stage.light_count(),
        width: args.frame.width,
        height: args.frame.height,
        mode: args.frame.mode.name(),
        culling: (options.mode == ShadingMode::Tiled).then(|| options.culling.name()),
        tile: args.frame.tile.pixels(),
        frames,
        timing_source: if pass_times.is_empty() {
            "cpu wall time"
        } else {
            "gpu timestamps"
        },
        passes,
        lists,
        frame_ms: Spread::of(frame_ms),
        light_update_ms: Spread::of(update_ms),
        lights_per_tile_mean: mean,
        lights_per_tile_max: max,
        tile_classes: TileClass::ALL
            .iter()
            .zip(stats.class_counts())
            .filter(|_| stats.class_line().is_some())
            .map(|(class, n)| (class.name(), n))
            .collect(),
        class_line: stats.class_line(),
        shadows,
    };
    print_table(&report);
    if let Some(path) = &args.json {
        cli::write_text(path, &serde_json::to_string_pretty(&report)?)?;
        println!("wrote {}", path.display());
    }
    cli::write_trace(timer.as_ref(), args.trace.as_deref())
}

/// The report's key of a list's time: `per_pixel_list_ms`.
fn list_column(list: ClassList) -> String {
    format!("{}_list_ms", list.name())
}

fn print_table(r: &Report) {
    println!(
        "{} lights, {}x{}, {} mode{}, {}px tiles, {} frames, {}",
        r.lights,
        r.width,
        r.height,
        r.mode,
        r.culling
            .map(|c| format!(" ({c} culling)"))
            .unwrap_or_default(),
        r.tile,
        r.frames,
        r.scene
    );
    println!("{:<22} {:>10} {:>10}", "", "median", "p95");
    let row = |name: &str, s: Option<Spread>| match s {
        Some(s) => println!("{name:<22} {:>8.2}ms {:>8.2}ms", s.median, s.p95),
        None => println!("{name:<22} {:>10} {:>10}", "n/a", "n/a"),
    };
    for pass in Pass::ALL {
        if let Some(&spread) = r.passes.get(&format!("{}_ms", pass.key())) {
            row(&format!("{} (GPU)", pass.title()), spread);
        }
        if pass == Pass::Lighting {
            for list in ClassList::ALL {
                if let Some(&spread) = r.lists.get(&list_column(list)) {
                    row(&format!("  {} list (GPU)", list.name()), Some(spread));
                }
            }
        }
    }
    row("frame (wall)", Some(r.frame_ms));
    row("light update (CPU)", Some(r.light_update_ms));
    println!(
        "lights per tile: mean {:.1}, max {}",
        r.lights_per_tile_mean, r.lights_per_tile_max
    );
    if let Some(line) = &r.class_line {
        println!("{line}");
    }
    let s = &r.shadows;
    println!(
        "shadows ({}): {} lights, {} views; a frame redrew {:.1} views in {:.1} draws; {} unfit \
         at most; atlas {:.1} MiB",
        s.mode,
        s.lights,
        s.views,
        s.views_drawn_mean,
        s.draws_mean,
        s.unfit_max,
        s.atlas_bytes as f64 / (1024.0 * 1024.0)
    );
}
