//! GPU timing benchmarks: brute force and the four culling variants of tiled shading (flat,
//! binned, binned-depth, clustered) across light counts, resolutions, tile sizes and sample
//! counts on the fixed benchmark scene, side by side in one run, with culling tightness, memory
//! figures and plots. The configurations of one light count take their frames in turn, one
//! frame each a round, each with a renderer of its own, so their ratios hold on a host whose
//! speed drifts.
//!
//! `cargo bench --bench lighting` runs the default sweep, sized for a 2-core machine with
//! software Vulkan (configurations predicted to take too long are skipped and listed);
//! `cargo bench --bench lighting -- --full` runs every configuration (for a real GPU);
//! `cargo test` runs one tiny sweep of it (`smoke_run`), so a change that breaks it fails there.
//! `--lights 1024,4096 --res 1280x720 --tile 16 --mode tiled --culling flat,binned` restrict
//! the sweep (quick A/B runs), `--msaa 1,4` adds four samples a pixel (the default is 1); `--out DIR` writes elsewhere than target/bench (one folder per
//! driver); `--help` lists the options. Results: results.json (with the command and the
//! adapter), results.csv and PNG plots (`plots.rs`).
//!
//! The scene: `generated::boxes()` (96-unit ground plane, 12x12 boxes) with a seeded light
//! field over its footprint, 75% point / 25% spot lights, ranges 2 to 6 units, seed 2024.
//! `--glass 0.1` adds twelve alpha-blended panes facing the camera, covering that share of
//! the frame, for the transparent pass. `--shadows off,16,64,256,all` makes the seeded lights
//! cast (the N whose range covers the most of the screen, or all): each shadowed setting is
//! measured twice, with the lights moving by a hair every frame (every shadow view redrawn)
//! and still (none redrawn). `--brdf phong,pbr` measures both shading models (pbr's seeded
//! lights in candela, `Light::photometric_from_phong`).

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;
use tilelight::gpu::GpuContext;
use tilelight::reference;
use tilelight::render::{
    Brdf, ClassList, Culling, GpuTimer, Msaa, OffscreenTarget, Pass, PassTimes, RenderOptions,
    RenderTargets, Renderer, RendererConfig, ShadingMode, ShadowStats, Shadows, Spread, TileClass,
    TileClasses, TileSize, CELL_SIZE, LIGHT_BYTES, OFFSCREEN_FORMAT,
};
use tilelight::scene::generated::{self, LightField};
use tilelight::scene::LightKind;

const LIGHTS: [usize; 6] = [256, 1024, 4096, 16384, 65536, 262144];
const SEED: u64 = 2024;
/// The configurations the README sets targets for; never skipped.
const TARGETS: [(usize, u32, u32); 2] = [(1024, 1280, 720), (4096, 1280, 720)];
/// Where tiled shading (every culling variant) has a target besides those.
const TILED_TARGETS: [(usize, u32, u32); 1] = [(65536, 1280, 720)];

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
struct Config {
    lights: usize,
    width: u32,
    height: u32,
    #[serde(serialize_with = "mode_name")]
    mode: ShadingMode,
    /// The culling of tiled shading; None for brute force.
    #[serde(serialize_with = "culling_name")]
    culling: Option<Culling>,
    tile: u32,
    /// G-buffer samples a pixel.
    msaa: u32,
    /// Which lights cast shadows.
    #[serde(serialize_with = "shadows_name")]
    shadows: Shadows,
    /// Whether the lights stand still (the shadow views are kept) or move by a hair every
    /// frame (every view is redrawn).
    still: bool,
    /// The shading model.
    #[serde(serialize_with = "brdf_name")]
    brdf: Brdf,
    /// Tile classes: off or the few-light threshold (binned culling variants only).
    #[serde(serialize_with = "classes_name")]
    classes: TileClasses,
}

/// A configuration but its light count: resolution, tile, samples, variant, shadows, shading
/// model and tile classes.
type ConfigKey = (u32, u32, u32, u32, &'static str, String);

impl Config {
    /// brute, flat, binned or binned-depth.
    fn variant(&self) -> &'static str {
        self.culling.map_or(self.mode.name(), Culling::name)
    }

    fn key(&self) -> ConfigKey {
        let shadows = format!(
            "{}{}/{}",
            self.shadows.name(),
            if self.still { "" } else { "~" },
            self.brdf.name()
        ) + "/"
            + &self.classes.name();
        let (w, h) = (self.width, self.height);
        (w, h, self.tile, self.msaa, self.variant(), shadows)
    }
}

fn mode_name<S: serde::Serializer>(mode: &ShadingMode, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(mode.name())
}

fn brdf_name<S: serde::Serializer>(brdf: &Brdf, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(brdf.name())
}

fn classes_name<S: serde::Serializer>(classes: &TileClasses, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&classes.name())
}

fn shadows_name<S: serde::Serializer>(shadows: &Shadows, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&shadows.name())
}

fn culling_name<S: serde::Serializer>(c: &Option<Culling>, s: S) -> Result<S::Ok, S::Error> {
    match c {
        Some(c) => s.serialize_str(c.name()),
        None => s.serialize_none(),
    }
}

#[derive(Debug, Clone, Serialize)]
struct Measurement {
    config: Config,
    frames: usize,
    /// `<pass>_ms` for every pass of the pass list (`Pass::key`), GPU milliseconds; zeros for
    /// a pass the frames did not run (binning for flat and brute force, the cluster pass but
    /// for clustered or tiled with glass, the transparent pass without glass).
    #[serde(flatten)]
    passes: BTreeMap<String, Spread>,
    /// `<list>_list_ms` for each list of classed tiles the lighting pass shaded
    /// (`ClassList::name`), GPU milliseconds, their sum the lighting pass's; empty unclassed.
    #[serde(flatten)]
    lists: BTreeMap<String, Spread>,
    /// The share of the frame the glass panes cover.
    glass_coverage: f64,
    frame_wall_ms: Spread,
    /// CPU milliseconds of `Renderer::render`: planning (the shadow plan and caster culling
    /// included), uploads and recording, before the submit.
    record_cpu_ms: Spread,
    lights_per_tile_mean: f64,
    lights_per_tile_max: u32,
    /// Mean over pixels with geometry of the lights their tile shaded.
    shaded_per_pixel: f64,
    /// Mean over pixels with geometry of the lights that truly reach them.
    reaching_per_pixel: Option<f64>,
    /// shaded_per_pixel / reaching_per_pixel (1.0 is the limit).
    culling_tightness: Option<f64>,
    /// The least tightness culling with one list per 8x8 cell can reach: per pixel, the
    /// lights that truly reach any pixel of its cell, over those that reach it.
    cell_limit_tightness: Option<f64>,
    /// Brute-force lighting ms / this lighting ms (with the classification pass's, classed),
    /// brute force measured in the same run.
    speedup_vs_brute: Option<f64>,
    /// This lighting ms (with the classification pass's) over what shading only the lights
    /// that truly reach each pixel would cost at brute force's cost a light (brute ms x
    /// reaching_per_pixel / lights, brute force in the same run): the pass's overhead over
    /// ideal culling (1.0 is none).
    over_reaching_at_brute_cost: Option<f64>,
    /// Tiles of each class in the last frame, in `TileClass::ALL` order (all 0 unclassed).
    class_tiles: [u32; TileClass::ALL.len()],
    /// Bytes of render targets per pixel: the G-buffer (every sample), the HDR texture and the
    /// RGBA8 output the present pass writes.
    render_target_bytes_per_pixel: u64,
    /// The share of the frame's pixels the lighting pass shaded at every sample (edges).
    edge_pixel_share: f64,
    /// Bytes of per-tile culling statistics per pixel (a buffer, not a render target).
    tile_stats_bytes_per_pixel: f64,
    light_bytes_per_light: u64,
    /// Bytes of light-binning masks cleared and filled each frame (0 without binning).
    binning_mask_bytes: u64,
    binning_mask_bytes_per_light: f64,
    /// Side of a coarse tile in pixels (0 without binning).
    coarse_tile: u32,
    /// Bytes of cluster lists and offsets the frame used, and the longest list (clustered).
    cluster_list_bytes: u64,
    cluster_longest_list: u32,
    /// GPU objects (buffers, textures, views, bind groups) created during the timed frames.
    gpu_objects_created_per_frame: f64,
    /// The last timed frame's shadows: casting lights, views, views redrawn and caster draws,
    /// lights that did not fit, atlas bytes and atlas texels a view.
    shadow_lights: u32,
    shadow_views: u32,
    shadow_views_drawn: u32,
    shadow_draws: u32,
    shadow_unfit: u32,
    shadow_atlas_bytes: u64,
    shadow_texels_per_view: f64,
}

/// A resolution written WIDTHxHEIGHT.
fn resolution(s: &str) -> Result<(u32, u32), String> {
    let parse = |v: &str| v.parse::<u32>().ok().filter(|&v| v > 0);
    s.split_once('x')
        .and_then(|(w, h)| Some((parse(w)?, parse(h)?)))
        .ok_or_else(|| format!("'{s}' is not WIDTHxHEIGHT"))
}

#[derive(clap::Parser)]
#[command(about = "GPU timing of brute force and each culling variant, side by side")]
struct Options {
    /// Run every configuration, however long (for a real GPU).
    #[arg(long)]
    full: bool,
    /// Light counts.
    #[arg(long, value_delimiter = ',', default_values_t = LIGHTS)]
    lights: Vec<usize>,
    /// Resolutions, WIDTHxHEIGHT.
    #[arg(long = "res", value_delimiter = ',', value_parser = resolution,
          default_values = ["640x360", "1280x720", "1920x1080"])]
    resolutions: Vec<(u32, u32)>,
    /// Tile sizes: 8, 16 or 32.
    #[arg(long = "tile", value_delimiter = ',', default_values = ["16"])]
    tiles: Vec<TileSize>,
    /// Shading modes: brute, tiled.
    #[arg(long = "mode", value_delimiter = ',', default_values = ["brute", "tiled"])]
    modes: Vec<ShadingMode>,
    /// Culling variants of tiled shading: flat, binned, binned-depth.
    #[arg(long = "culling", value_delimiter = ',', default_values = ["flat", "binned", "binned-depth", "clustered"])]
    cullings: Vec<Culling>,
    /// Samples a pixel: 1, 4.
    #[arg(long = "msaa", value_delimiter = ',', default_values = ["1"])]
    msaa: Vec<Msaa>,
    /// Share of the frame covered by alpha-blended panes (0 to 0.5; 0.1 covers 10%).
    #[arg(long, default_value_t = 0.0)]
    glass: f64,
    /// Which seeded lights cast shadows: off, a count (the lights covering the most of the
    /// screen) or all; each setting but off is measured moving and still.
    #[arg(long, value_delimiter = ',', default_values = ["off"])]
    shadows: Vec<Shadows>,
    /// Shading models: phong, pbr.
    #[arg(long = "brdf", value_delimiter = ',', default_values = ["phong"])]
    brdfs: Vec<Brdf>,
    /// Tile classes of the binned culling variants: off, or few-light thresholds (a sweep).
    #[arg(long = "classes", value_delimiter = ',', default_values_t = [TileClasses::default()])]
    classes: Vec<TileClasses>,
    /// The folder for results.{json,csv} and the plots [default: target/bench].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Passed by `cargo bench`.
    #[arg(long, hide = true)]
    bench: bool,
}

fn main() {
    // `cargo test` runs this target too, without `--bench` and with the test runner's own
    // arguments: then it measures one tiny sweep and checks what it wrote, so that a change
    // that breaks the bench fails the tests.
    if !std::env::args().any(|a| a == "--bench") {
        smoke_run();
        return;
    }
    let options = <Options as clap::Parser>::parse();
    // What wrote the results, as a person would type it.
    let command = std::iter::once("cargo bench --bench lighting --".to_string())
        .chain(std::env::args().skip(1).filter(|a| a != "--bench"))
        .collect::<Vec<_>>()
        .join(" ");
    run(&options, &command, 65536);
}

/// Measures the sweep `options` asks for and writes its results; the light update is timed at
/// `update_lights` lights.
fn run(options: &Options, command: &str, update_lights: usize) -> Vec<Measurement> {
    let out = options
        .out
        .clone()
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench"));
    let gpu = GpuContext::new_headless().unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(1)
    });
    let adapter = gpu.adapter_summary();
    println!("adapter: {adapter}");
    if !gpu.has_timestamps() {
        eprintln!("error: this adapter has no timestamp queries; GPU timings need them");
        std::process::exit(1);
    }
    let started = Instant::now();
    let update = light_update_cost(&gpu, update_lights);
    println!(
        "light update at {} lights (animate, validate, convert, upload): median {:.2} ms, p95 {:.2} ms",
        update.lights, update.ms.median, update.ms.p95
    );
    let results = sweep(&gpu, options);
    std::fs::create_dir_all(&out).expect("create the output folder");
    write_outputs(&out, &adapter, command, &update, &results);
    println!(
        "{} configurations in {:.0} s; wrote {}",
        results.len(),
        started.elapsed().as_secs_f64(),
        out.display()
    );
    results
}

/// The run `cargo test` makes: 16 lights at 64x36, brute force and two culling variants, each
/// without shadows and with four lights casting, moving and still, under both shading models;
/// every configuration must be measured and every file written.
fn smoke_run() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bench-smoke");
    let _ = std::fs::remove_dir_all(&out);
    let out_arg = out.to_str().expect("a UTF-8 path");
    let options = <Options as clap::Parser>::parse_from([
        "lighting",
        "--lights",
        "16",
        "--res",
        "64x36",
        "--mode",
        "brute,tiled",
        "--culling",
        "binned,clustered",
        "--shadows",
        "off,4",
        "--brdf",
        "phong,pbr",
        "--out",
        out_arg,
    ]);
    let results = run(&options, "cargo test (the bench's smoke run)", 1024);
    assert_eq!(results.len(), 18, "configurations measured");
    assert!(results.iter().all(|m| m.frames > 0));
    let csv = std::fs::read_to_string(out.join("results.csv")).expect("results.csv");
    assert_eq!(
        csv.lines().count(),
        1 + results.len(),
        "rows of results.csv"
    );
    for file in [
        "results.json",
        "ms_vs_lights.png",
        "speedup_vs_lights.png",
        "tightness_vs_lights.png",
    ] {
        assert!(out.join(file).is_file(), "{file} written");
    }
}

/// Predicted frame time above which the default sweep skips a configuration.
const TILED_CAP_MS: f64 = 3500.0;
const BRUTE_CAP_MS: f64 = 25000.0;

fn sweep(gpu: &GpuContext, options: &Options) -> Vec<Measurement> {
    let base = generated::boxes();
    let (lo, hi) = base.bounds().expect("the benchmark scene has geometry");
    let field = LightField::for_bounds(lo, hi);
    let mut results: Vec<Measurement> = Vec::new();
    // Lighting ms per configuration but its light count at the last light count measured, to
    // predict the next: lighting cost grows about linearly with the light count.
    let mut last: HashMap<ConfigKey, (usize, f64)> = HashMap::new();
    // Per pixel: lights truly reaching it, and lights truly reaching its cell.
    let mut reaching: HashMap<(usize, u32), (Vec<u32>, Vec<u32>)> = HashMap::new();
    let mut skipped = Vec::new();
    let axes = options.resolutions.iter().flat_map(|&res| {
        options
            .tiles
            .iter()
            .flat_map(move |&tile| options.msaa.iter().map(move |&msaa| (res, tile, msaa)))
    });
    for ((width, height), tile, msaa) in axes {
        let config = RendererConfig {
            width,
            height,
            output_format: OFFSCREEN_FORMAT,
            tile_size: tile,
            msaa,
        };
        let mut scene = base.clone();
        generated::add_glass_panes(
            &mut scene,
            options.glass as f32,
            width as f32 / height as f32,
        );
        let output = OffscreenTarget::new(&gpu.device, width, height).expect("output");
        for &lights in &options.lights {
            scene.lights = field.generate(lights, SEED);
            // Tile classes matter only where tiles read the binning masks.
            let variants = options.modes.iter().flat_map(|&mode| match mode {
                ShadingMode::BruteForce => vec![(mode, None, TileClasses::Off)],
                ShadingMode::Tiled => options
                    .cullings
                    .iter()
                    .flat_map(|&c| {
                        match c.needs_binning() {
                            true => options.classes.clone(),
                            false => vec![TileClasses::Off],
                        }
                        .into_iter()
                        .map(move |classes| (mode, Some(c), classes))
                    })
                    .collect(),
            });
            let shadows = options.shadows.iter().flat_map(|&shadows| match shadows {
                Shadows::Off => vec![(shadows, true)],
                _ => vec![(shadows, false), (shadows, true)],
            });
            let variants: Vec<_> = variants
                .flat_map(|v| shadows.clone().map(move |s| (v, s)))
                .flat_map(|v| options.brdfs.iter().map(move |&b| (v, b)))
                .collect();
            let mut runs = Vec::new();
            for (((mode, culling, classes), (shadows, still)), brdf) in variants {
                let c = Config {
                    lights,
                    width,
                    height,
                    mode,
                    culling,
                    tile: tile.pixels(),
                    msaa: msaa.samples(),
                    shadows,
                    still,
                    brdf,
                    classes,
                };
                // Brute force does the same work at every tile size: once is enough; and at
                // 1920x1080 it takes minutes a frame here, with no target to check.
                if mode == ShadingMode::BruteForce
                    && (tile != options.tiles[0] || width > 1280)
                    && !options.full
                {
                    continue;
                }
                // From a run with lights: a run of none says nothing of what lights cost.
                let predicted = last
                    .get(&c.key())
                    .filter(|&&(n, _)| n > 0)
                    .map(|&(n, ms)| ms * lights as f64 / n as f64);
                let cap = match mode {
                    ShadingMode::Tiled => TILED_CAP_MS,
                    ShadingMode::BruteForce => BRUTE_CAP_MS,
                };
                let target = TARGETS.contains(&(lights, width, height))
                    || (mode == ShadingMode::Tiled
                        && TILED_TARGETS.contains(&(lights, width, height)));
                if !options.full && !target && predicted.is_some_and(|p| p > cap) {
                    skipped.push(c);
                    continue;
                }
                let frames = match (options.full, predicted) {
                    (true, _) => 20,
                    // Brute force at tens of seconds a frame: one frame says enough.
                    (false, Some(p)) if p > 10000.0 => 1,
                    (false, Some(p)) => ((6000.0 / p) as usize).clamp(2, 10),
                    (false, None) => 5,
                };
                runs.push(Run::new(gpu, config, &scene, c, frames));
            }
            measure_in_turn(gpu, &mut runs, &scene, &output);
            for run in runs {
                let mut m = run.measurement(gpu);
                m.glass_coverage = options.glass.clamp(0.0, 0.5);
                last.insert(m.config.key(), (lights, m.ms(Pass::Lighting).median));
                // Culling tightness: shaded lights per pixel over the lights that truly
                // reach it (from the CPU reference on the read-back G-buffer); culling is
                // the same at every sample count.
                if m.config.mode == ShadingMode::Tiled && msaa == Msaa::X1 {
                    let gbuffer = run
                        .renderer
                        .read_gbuffer(&gpu.device, &gpu.queue)
                        .expect("gbuffer");
                    let (counts, per_cell) = reaching.entry((lights, width)).or_insert_with(|| {
                        (
                            reference::count_reaching_lights(&gbuffer, &scene.lights),
                            reference::count_reaching_per_block(&gbuffer, &scene.lights, CELL_SIZE),
                        )
                    });
                    let covered = (0..counts.len())
                        .filter(|&i| gbuffer.surface(i).is_some())
                        .count() as f64;
                    let mean =
                        |c: &[u32]| c.iter().map(|&c| f64::from(c)).sum::<f64>() / covered.max(1.0);
                    let reach = mean(counts);
                    m.reaching_per_pixel = Some(reach);
                    // Undefined where no light reaches anything (a run without lights).
                    if reach > 0.0 {
                        m.culling_tightness = Some(m.shaded_per_pixel / reach);
                        m.cell_limit_tightness = Some(mean(per_cell) / reach);
                    }
                }
                print_row(&m);
                results.push(m);
            }
        }
    }
    // Speedups against the brute-force run of the same resolution and light count.
    let same = |c: &Config| (c.lights, c.width, c.msaa, c.shadows, c.still, c.brdf);
    let brute: HashMap<_, f64> = results
        .iter()
        .filter(|m| m.config.mode == ShadingMode::BruteForce)
        .map(|m| (same(&m.config), m.ms(Pass::Lighting).median))
        .collect();
    for m in results
        .iter_mut()
        .filter(|m| m.config.mode == ShadingMode::Tiled)
    {
        // A classed frame's lighting includes sorting its tiles.
        let lighting = m.ms(Pass::Lighting).median + m.ms(Pass::Classify).median;
        let brute = brute.get(&same(&m.config)).copied();
        m.speedup_vs_brute = brute.map(|b| b / lighting);
        let ideal = brute
            .zip(m.reaching_per_pixel)
            .map(|(b, reach)| b * reach / m.config.lights.max(1) as f64);
        m.over_reaching_at_brute_cost = ideal.filter(|&i| i > 0.0).map(|i| lighting / i);
    }
    if !skipped.is_empty() {
        println!("skipped (predicted over {TILED_CAP_MS} ms tiled / {BRUTE_CAP_MS} ms brute per frame; run with --full):");
        for c in skipped {
            println!(
                "  {} {} lights {}x{} tile {} msaa {}",
                c.variant(),
                c.lights,
                c.width,
                c.height,
                c.tile,
                c.msaa
            );
        }
    }
    results
}

fn gpu_objects(gpu: &GpuContext) -> usize {
    gpu.instance.generate_report().map_or(0, |r| {
        let h = r.hub_report();
        [
            &h.buffers,
            &h.textures,
            &h.texture_views,
            &h.bind_groups,
            &h.samplers,
        ]
        .iter()
        .map(|r| r.num_allocated + r.num_released_from_user)
        .sum()
    })
}

/// One configuration under measurement, with a renderer and a scene upload of its own, so
/// that the configurations of a light count can take their frames in turn and each keep its
/// state (a still shadowed frame its shadow tiles).
struct Run {
    config: Config,
    frames: usize,
    renderer: Renderer,
    gpu_scene: tilelight::GpuScene,
    timer: GpuTimer,
    options: RenderOptions,
    /// The lights of a moving configuration's frame.
    moved: Vec<tilelight::Light>,
    count: u32,
    /// Per timed frame: the GPU times, the wall and the CPU recording milliseconds.
    samples: Vec<(PassTimes, f64, f64)>,
    /// GPU objects the timed frames created.
    objects: usize,
}

impl Run {
    fn new(
        gpu: &GpuContext,
        renderer_config: RendererConfig,
        scene: &tilelight::Scene,
        config: Config,
        frames: usize,
    ) -> Self {
        let renderer = Renderer::new(&gpu.device, renderer_config).expect("renderer");
        let mut scene = scene.clone();
        if config.brdf == Brdf::Pbr {
            for light in &mut scene.lights {
                *light = light.photometric_from_phong();
            }
        }
        let gpu_scene = renderer
            .upload_scene(&gpu.device, &gpu.queue, &scene)
            .expect("upload");
        Self {
            config,
            frames,
            renderer,
            gpu_scene,
            timer: GpuTimer::new(&gpu.device, &gpu.queue).expect("timestamps"),
            options: RenderOptions {
                mode: config.mode,
                culling: config.culling.unwrap_or(Culling::Flat),
                shadows: config.shadows,
                brdf: config.brdf,
                tile_classes: config.classes,
                ..Default::default()
            },
            moved: scene.lights.clone(),
            count: 0,
            samples: Vec::new(),
            objects: 0,
        }
    }

    /// Renders one frame; when `timed`, keeps its times and the GPU objects it made.
    fn frame(
        &mut self,
        gpu: &GpuContext,
        scene: &tilelight::Scene,
        output: &OffscreenTarget,
        timed: bool,
    ) {
        // Moving lights: every frame each light moves by a hair (1e-4 units, back and
        // forth), so every shadow view is redrawn while the image stays the same.
        if !self.config.still {
            self.count += 1;
            let nudge = if self.count % 2 == 0 { 1e-4 } else { 0.0 };
            for (light, original) in self.moved.iter_mut().zip(&scene.lights) {
                if let (
                    LightKind::Point { position, .. } | LightKind::Spot { position, .. },
                    LightKind::Point { position: from, .. }
                    | LightKind::Spot { position: from, .. },
                ) = (&mut light.kind, original.kind)
                {
                    *position = from + glam::Vec3::X * nudge;
                }
            }
            self.gpu_scene
                .set_lights(&gpu.device, &gpu.queue, &self.moved)
                .expect("lights");
        }
        let objects_before = gpu_objects(gpu);
        let start = Instant::now();
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        self.renderer
            .render(
                &gpu.queue,
                &mut encoder,
                &self.gpu_scene,
                &scene.camera,
                &self.options,
                &output.view,
                Some(&mut self.timer),
            )
            .expect("render");
        let record = start.elapsed().as_secs_f64() * 1e3;
        gpu.queue.submit([encoder.finish()]);
        self.timer.after_submit();
        let times = self.timer.collect(&gpu.device, true);
        let wall = start.elapsed().as_secs_f64() * 1e3;
        if timed {
            self.objects += gpu_objects(gpu).saturating_sub(objects_before);
            self.samples
                .push((times.last().copied().expect("frame timing"), wall, record));
        }
    }

    /// What the timed frames measured, with the statistics read back after the last.
    fn measurement(&self, gpu: &GpuContext) -> Measurement {
        let (config, renderer, samples) = (self.config, &self.renderer, &self.samples);
        let frames = samples.len();
        let binned = config.culling.is_some_and(Culling::needs_binning);
        let grid = renderer.binning_grid(config.lights as u32);
        gpu.finish().expect("no validation errors");
        let shadows: ShadowStats = renderer.shadow_stats();
        let counts = renderer
            .read_tile_stats(&gpu.device, &gpu.queue)
            .expect("counts");
        let (mean, max) = counts.mean_max();
        let gbuffer = renderer
            .read_gbuffer(&gpu.device, &gpu.queue)
            .expect("gbuffer");
        let (mut shaded, mut covered) = (0u64, 0u64);
        for y in 0..config.height {
            for x in 0..config.width {
                if gbuffer.surface((y * config.width + x) as usize).is_some() {
                    shaded += u64::from(counts.at_pixel(x, y));
                    covered += 1;
                }
            }
        }
        let (cluster_list_bytes, cluster_longest_list) = match config.culling {
            Some(Culling::Clustered) => renderer
                .read_cluster_lists(&gpu.device, &gpu.queue)
                .expect("cluster lists")
                .map_or((0, 0), |lists| lists.bytes_and_longest()),
            _ => (0, 0),
        };
        let hdr = renderer.read_hdr(&gpu.device, &gpu.queue).expect("hdr");
        let edges = hdr.pixels().filter(|p| p[3] > 1.0).count();
        let passes = Pass::ALL
            .into_iter()
            .map(|pass| {
                let ms = samples.iter().map(|(t, _, _)| t.ms(pass)).collect();
                (pass_column(pass), Spread::of(ms))
            })
            .collect();
        let lists = ClassList::ALL
            .into_iter()
            .filter_map(|list| {
                let ms: Option<Vec<f64>> =
                    samples.iter().map(|(t, _, _)| t.list_ms(list)).collect();
                Some((
                    list_column(list),
                    Spread::of(ms.filter(|ms| !ms.is_empty())?),
                ))
            })
            .collect();
        Measurement {
            config,
            frames,
            passes,
            lists,
            glass_coverage: 0.0,
            frame_wall_ms: Spread::of(samples.iter().map(|(_, w, _)| *w).collect()),
            record_cpu_ms: Spread::of(samples.iter().map(|(_, _, r)| *r).collect()),
            lights_per_tile_mean: mean,
            lights_per_tile_max: max,
            shaded_per_pixel: shaded as f64 / covered.max(1) as f64,
            reaching_per_pixel: None,
            culling_tightness: None,
            cell_limit_tightness: None,
            speedup_vs_brute: None,
            over_reaching_at_brute_cost: None,
            class_tiles: counts.class_counts(),
            // The caller's output texture (RGBA8) counts as a target too.
            render_target_bytes_per_pixel: RenderTargets::bytes_per_pixel(renderer.config().msaa)
                + 4,
            edge_pixel_share: edges as f64 / f64::from(config.width * config.height),
            tile_stats_bytes_per_pixel: f64::from(renderer.config().tile_size.stats_words() * 4)
                / f64::from(config.tile * config.tile),
            light_bytes_per_light: LIGHT_BYTES,
            binning_mask_bytes: if binned { grid.bytes() } else { 0 },
            binning_mask_bytes_per_light: if binned {
                grid.bytes() as f64 / config.lights.max(1) as f64
            } else {
                0.0
            },
            coarse_tile: if binned { grid.coarse_size } else { 0 },
            cluster_list_bytes,
            cluster_longest_list,
            gpu_objects_created_per_frame: self.objects as f64 / frames.max(1) as f64,
            shadow_lights: shadows.lights,
            shadow_views: shadows.views,
            shadow_views_drawn: shadows.views_drawn,
            shadow_draws: shadows.draws,
            shadow_unfit: shadows.unfit,
            shadow_atlas_bytes: shadows.atlas_bytes,
            shadow_texels_per_view: shadows.texels as f64 / f64::from(shadows.views.max(1)),
        }
    }
}

/// Runs every configuration's frames in turn, one frame of each a round, so that a machine
/// whose speed drifts (a shared 2-core host) slows every configuration alike and the ratios
/// between them hold: first one warm-up frame each (pipeline and driver caches; none before a
/// single frame of many seconds, where it would double the run for nothing), then the timed
/// rounds.
fn measure_in_turn(
    gpu: &GpuContext,
    runs: &mut [Run],
    scene: &tilelight::Scene,
    output: &OffscreenTarget,
) {
    for run in runs.iter_mut().filter(|r| r.frames > 1) {
        run.frame(gpu, scene, output, false);
    }
    let rounds = runs.iter().map(|r| r.frames).max().unwrap_or(0);
    for round in 0..rounds {
        for run in runs.iter_mut().filter(|r| round < r.frames) {
            run.frame(gpu, scene, output, true);
        }
    }
}

/// The column of `pass` in results.json and results.csv.
fn pass_column(pass: Pass) -> String {
    format!("{}_ms", pass.key())
}

fn list_column(list: ClassList) -> String {
    format!("{}_list_ms", list.name())
}

impl Measurement {
    /// The spread of `pass`'s GPU milliseconds.
    fn ms(&self, pass: Pass) -> Spread {
        self.passes[&pass_column(pass)]
    }
}

fn print_row(m: &Measurement) {
    let c = &m.config;
    println!(
        "{:>12} classes {:>3} {:>6} lights {:>4}x{:<4} tile {:>2} msaa {} {} shadows {}{}: lighting p95 {:>9.2} ms; {}; {:>6.1} lights/tile (max {:>5}), tightness {}, {} frames; shadow views {} ({} drawn, {} draws, {} unfit)",
        c.variant(),
        c.classes.name(),
        c.lights,
        c.width,
        c.height,
        c.tile,
        c.msaa,
        c.brdf.name(),
        c.shadows.name(),
        if c.still { "" } else { " moving" },
        m.ms(Pass::Lighting).p95,
        Pass::ALL
            .map(|pass| format!("{} {:.2}", pass.title(), m.ms(pass).median))
            .into_iter()
            .chain(m.lists.iter().map(|(column, s)| format!("{column} {:.2}", s.median)))
            .collect::<Vec<_>>()
            .join(", "),
        m.lights_per_tile_mean,
        m.lights_per_tile_max,
        m.culling_tightness
            .zip(m.cell_limit_tightness)
            .map_or("n/a".into(), |(t, l)| format!("{t:.2} (cell limit {l:.2})")),
        m.frames,
        m.shadow_views,
        m.shadow_views_drawn,
        m.shadow_draws,
        m.shadow_unfit
    );
}

#[derive(Serialize)]
struct UpdateCost {
    lights: usize,
    ms: Spread,
}

/// CPU cost of the per-frame light update of the stress test at 65,536 lights, alone: move
/// every light, validate, convert and upload.
fn light_update_cost(gpu: &GpuContext, lights: usize) -> UpdateCost {
    use tilelight::scene::animation::LightAnimation;
    let scene = generated::builtin("boxes", lights, SEED).expect("scene");
    let config = RendererConfig {
        width: 64,
        height: 64,
        output_format: OFFSCREEN_FORMAT,
        tile_size: TileSize::Px16,
        msaa: Msaa::X1,
    };
    let renderer = Renderer::new(&gpu.device, config).expect("renderer");
    let mut gpu_scene = renderer
        .upload_scene(&gpu.device, &gpu.queue, &scene)
        .expect("upload");
    let animation = LightAnimation::new(scene.lights, SEED);
    let mut frame_lights = Vec::new();
    let samples = (0..60)
        .map(|frame| {
            let start = Instant::now();
            animation.lights_at(frame as f32 / 60.0, &mut frame_lights);
            gpu_scene
                .set_lights(&gpu.device, &gpu.queue, &frame_lights)
                .expect("lights");
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    gpu.finish().expect("no validation errors");
    UpdateCost {
        lights,
        ms: Spread::of(samples),
    }
}

fn write_outputs(
    out: &Path,
    adapter: &str,
    command: &str,
    update: &UpdateCost,
    results: &[Measurement],
) {
    #[derive(Serialize)]
    struct Report<'a> {
        adapter: &'a str,
        command: &'a str,
        scene: &'static str,
        light_update: &'a UpdateCost,
        results: &'a [Measurement],
    }
    let report = Report {
        adapter,
        command,
        scene: "generated::boxes(), LightField::for_bounds (75% point / 25% spot, ranges 2-6), seed 2024",
        light_update: update,
        results,
    };
    std::fs::write(
        out.join("results.json"),
        serde_json::to_string_pretty(&report).unwrap(),
    )
    .expect("write results.json");

    let pass_columns: Vec<String> = Pass::ALL.map(pass_column).to_vec();
    let list_columns: Vec<String> = ClassList::ALL.map(list_column).to_vec();
    let mut csv = format!(
        "variant,lights,width,height,tile,msaa,shadows,still,edge_pixel_share,frames,{},lighting_p95_ms,frame_wall_ms,record_cpu_ms,lights_per_tile_mean,lights_per_tile_max,shaded_per_pixel,reaching_per_pixel,culling_tightness,cell_limit_tightness,speedup_vs_brute,target_bytes_per_pixel,tile_stats_bytes_per_pixel,light_bytes,binning_mask_bytes,coarse_tile,cluster_list_bytes,cluster_longest_list,glass_coverage,gpu_objects_per_frame,shadow_lights,shadow_views,shadow_views_drawn,shadow_draws,shadow_unfit,shadow_atlas_bytes,shadow_texels_per_view,brdf,classes,over_reaching_at_brute_cost,{},{}\n",
        pass_columns.join(","),
        TileClass::ALL.map(|c| format!("{}_tiles", c.name())).join(","),
        list_columns.join(",")
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.3}"));
    for m in results {
        let c = &m.config;
        let passes: Vec<String> = Pass::ALL
            .map(|pass| format!("{:.3}", m.ms(pass).median))
            .to_vec();
        let lists: Vec<String> = list_columns
            .iter()
            .map(|column| opt(m.lists.get(column).map(|s| s.median)))
            .collect();
        csv += &format!(
            "{},{},{},{},{},{},{},{},{:.4},{},{},{:.3},{:.3},{:.3},{:.2},{},{:.2},{},{},{},{},{},{:.3},{},{},{},{},{},{:.3},{},{},{},{},{},{},{},{:.1},{},{},{},{},{}\n",
            c.variant(),
            c.lights,
            c.width,
            c.height,
            c.tile,
            c.msaa,
            c.shadows.name(),
            c.still,
            m.edge_pixel_share,
            m.frames,
            passes.join(","),
            m.ms(Pass::Lighting).p95,
            m.frame_wall_ms.median,
            m.record_cpu_ms.median,
            m.lights_per_tile_mean,
            m.lights_per_tile_max,
            m.shaded_per_pixel,
            opt(m.reaching_per_pixel),
            opt(m.culling_tightness),
            opt(m.cell_limit_tightness),
            opt(m.speedup_vs_brute),
            m.render_target_bytes_per_pixel,
            m.tile_stats_bytes_per_pixel,
            m.light_bytes_per_light,
            m.binning_mask_bytes,
            m.coarse_tile,
            m.cluster_list_bytes,
            m.cluster_longest_list,
            m.glass_coverage,
            m.gpu_objects_created_per_frame,
            m.shadow_lights,
            m.shadow_views,
            m.shadow_views_drawn,
            m.shadow_draws,
            m.shadow_unfit,
            m.shadow_atlas_bytes,
            m.shadow_texels_per_view,
            c.brdf.name(),
            c.classes.name(),
            opt(m.over_reaching_at_brute_cost),
            m.class_tiles.map(|n| n.to_string()).join(","),
            lists.join(",")
        );
    }
    std::fs::write(out.join("results.csv"), csv).expect("write results.csv");
    // The plots compare culling at one sample a pixel, without shadows.
    let single: Vec<Measurement> = results
        .iter()
        .filter(|m| m.config.msaa == 1 && m.config.shadows == Shadows::Off)
        .cloned()
        .collect();
    if let Err(e) = plots::draw(out, &single) {
        eprintln!("plots not drawn: {e}");
    }
}

mod plots;
