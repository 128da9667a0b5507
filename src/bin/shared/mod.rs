//! Command-line pieces both binaries use: argument parsers, scene loading, PNG output.
// Each binary uses its own part of this module.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::ValueEnum;
use tilelight::render::{DebugView, ShadingMode, TileSize};
use tilelight::scene::generated;
use tilelight::scene::gltf_import::{self, ImportOptions};
use tilelight::Scene;

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Mode {
    Tiled,
    Brute,
}

impl From<Mode> for ShadingMode {
    fn from(mode: Mode) -> Self {
        match mode {
            Mode::Tiled => ShadingMode::Tiled,
            Mode::Brute => ShadingMode::BruteForce,
        }
    }
}

/// What a frame is: its size, shading mode, tile size, light seed and view.
#[derive(clap::Args, Clone)]
pub struct FrameArgs {
    #[arg(long, default_value_t = 1280, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub width: u32,
    #[arg(long, default_value_t = 720, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub height: u32,
    #[arg(long, value_enum, default_value_t = Mode::Tiled)]
    pub mode: Mode,
    /// Tile side in pixels: 8, 16 or 32.
    #[arg(long, default_value = "16", value_parser = parse_tile)]
    pub tile: TileSize,
    /// Seed of the random lights (and of their motion).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// What to show: lit, heatmap (lights per pixel), position, normal, albedo, shininess.
    #[arg(long, default_value = "lit", value_parser = parse_view)]
    pub view: DebugView,
}

pub fn parse_tile(s: &str) -> Result<TileSize, String> {
    let pixels: u32 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    TileSize::from_pixels(pixels).ok_or_else(|| format!("tile must be 8, 16 or 32, not {pixels}"))
}

pub fn parse_view(s: &str) -> Result<DebugView, String> {
    DebugView::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = DebugView::ALL.iter().map(|v| v.name()).collect();
        format!("view must be one of {}, not '{s}'", names.join(", "))
    })
}

pub fn parse_positive(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(e) if e.is_finite() && e > 0.0 => Ok(e),
        _ => Err(format!("expected a finite number above 0, not '{s}'")),
    }
}

/// `builtin:NAME` or a glTF file, with `extra_lights` seeded random lights added inside its
/// bounds.
pub fn load_scene(
    spec: &str,
    extra_lights: usize,
    seed: u64,
    import: &ImportOptions,
) -> anyhow::Result<Scene> {
    if let Some(name) = spec.strip_prefix("builtin:") {
        return Ok(generated::builtin(name, extra_lights, seed)?);
    }
    let mut scene = gltf_import::load(Path::new(spec), import)?;
    generated::add_random_lights(&mut scene, extra_lights, seed);
    Ok(scene)
}

/// Writes through a temporary file and renames it, so a failure never leaves a partial PNG.
pub fn write_png(image: &image::RgbaImage, path: &Path) -> anyhow::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".partial");
    let tmp = PathBuf::from(tmp);
    image
        .save_with_format(&tmp, image::ImageFormat::Png)
        .with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// Parses the command line; help and version are answers (exit 0), every bad argument is an
/// error (exit 1, not clap's 2).
pub fn parse_args<T: clap::Parser>() -> Result<T, std::process::ExitCode> {
    T::try_parse().map_err(|e| {
        let _ = e.print();
        if e.use_stderr() {
            std::process::ExitCode::FAILURE
        } else {
            std::process::ExitCode::SUCCESS
        }
    })
}

/// Logging to stderr, warnings and up unless RUST_LOG says otherwise.
pub fn init_logging() {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
}
