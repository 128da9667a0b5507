//! What the `tilelight` and `stress` binaries and the benchmark share (the `cli` feature):
//! frame arguments, scene loading, the output-file policy and logging.
//!
//! Output files are written safely: the extension picks the format (`.png`, `.jpg`/`.jpeg`;
//! any other is refused before rendering), the bytes go to a temporary file beside the target
//! which is renamed over it only when the target is absent or a regular file, and the
//! temporary file is removed on any failure. An existing target that is not a regular file (a
//! device, FIFO, symbolic link or directory) is refused: it is never replaced or followed.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};

use crate::render::{DebugView, ShadingMode, TileSize};
use crate::scene::generated;
use crate::scene::gltf_import::{self, ImportOptions};
use crate::Scene;

/// What a frame is: its size, shading mode, tile size, light seed and view.
#[derive(clap::Args, Clone, Debug)]
pub struct FrameArgs {
    #[arg(long, default_value_t = 1280, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub width: u32,
    #[arg(long, default_value_t = 720, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub height: u32,
    /// tiled or brute (the brute-force reference).
    #[arg(long, default_value = "tiled")]
    pub mode: ShadingMode,
    /// Tile side in pixels: 8, 16 or 32.
    #[arg(long, default_value = "16")]
    pub tile: TileSize,
    /// Seed of the random lights (and of their motion).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// What to show: lit, heatmap (lights per pixel), position, normal, albedo, shininess.
    #[arg(long, default_value = "lit")]
    pub view: DebugView,
}

/// A finite number above 0.
pub fn parse_positive(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(e) if e.is_finite() && e > 0.0 => Ok(e),
        _ => Err(format!("expected a finite number above 0, not '{s}'")),
    }
}

/// `builtin:NAME` or a glTF file. A built-in scene gets `extra_lights` seeded random lights
/// of ranges 2 to 6; a file gets them sized to its bounds. The count is checked against the
/// device first (`max_lights`), so a huge one costs nothing.
pub fn load_scene(
    spec: &str,
    extra_lights: usize,
    seed: u64,
    import: &ImportOptions,
    max_lights: u64,
) -> anyhow::Result<Scene> {
    let check = |own: usize| -> anyhow::Result<()> {
        let total = own.checked_add(extra_lights);
        match total {
            Some(total) if total as u64 <= max_lights => Ok(()),
            _ => bail!(
                "{own} lights of the scene and {extra_lights} more are more than this device \
                 holds: at most {max_lights} lights"
            ),
        }
    };
    if let Some(name) = spec.strip_prefix("builtin:") {
        let mut scene = generated::builtin(name, 0, seed)?;
        check(scene.lights.len())?;
        generated::add_random_lights(&mut scene, extra_lights, seed);
        return Ok(scene);
    }
    let mut scene = gltf_import::load(Path::new(spec), import)?;
    check(scene.lights.len())?;
    generated::add_scaled_lights(&mut scene, extra_lights, seed);
    Ok(scene)
}

/// The image formats an output path may ask for, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageKind {
    Png,
    Jpeg,
}

/// The format for `path`'s extension, or why it cannot be written; checks too that an
/// existing target may be replaced. Call it before rendering, so a bad path costs nothing.
pub fn check_output(path: &Path, allowed: &[&str]) -> anyhow::Result<Option<ImageKind>> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let kind = match extension.as_deref() {
        Some("png") => Some(ImageKind::Png),
        Some("jpg" | "jpeg") => Some(ImageKind::Jpeg),
        Some(e) if allowed.contains(&e) => None,
        _ => bail!(
            "{}: the extension must be one of {} (it picks the format)",
            path.display(),
            allowed.join(", ")
        ),
    };
    check_replaceable(path)?;
    Ok(kind)
}

/// An existing target must be a regular file (not followed if it is a link).
fn check_replaceable(path: &Path) -> anyhow::Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if !m.file_type().is_file() => bail!(
            "{}: exists and is not a regular file (a directory, link, device or FIFO); \
             refusing to replace it",
            path.display()
        ),
        _ => Ok(()),
    }
}

/// Has `write` make the file at a temporary path beside `path`, then renames it over the
/// target, which must be absent or a regular file; on any failure the temporary file is
/// removed and the target is untouched.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&Path) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    check_replaceable(path)?;
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .with_context(|| format!("{}: not a file name", path.display()))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.partial", std::process::id()));
    let tmp = folder.join(tmp_name);
    let result: anyhow::Result<()> = (|| {
        write(&tmp)?;
        std::fs::File::open(&tmp)?.sync_all()?;
        check_replaceable(path)?;
        std::fs::rename(&tmp, path)?;
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("writing {}", path.display()))
}

/// Writes an image in the format its extension names (see [`check_output`]).
pub fn write_image(image: &image::RgbaImage, path: &Path) -> anyhow::Result<()> {
    let kind = check_output(path, &[])?.context("not an image extension")?;
    write_atomically(path, |tmp| {
        match kind {
            ImageKind::Png => image.save_with_format(tmp, image::ImageFormat::Png)?,
            // JPEG has no alpha; the renderer's output is opaque.
            ImageKind::Jpeg => image::DynamicImage::ImageRgba8(image.clone())
                .into_rgb8()
                .save_with_format(tmp, image::ImageFormat::Jpeg)?,
        }
        Ok(())
    })
}

/// Writes `text` (a JSON report, say) safely, as [`write_atomically`] does.
pub fn write_text(path: &Path, text: &str) -> anyhow::Result<()> {
    write_atomically(path, |tmp| Ok(std::fs::write(tmp, text)?))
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

/// An error as the binaries report it: the whole chain of causes on one line.
pub fn report(error: &anyhow::Error) -> String {
    format!("error: {error:#}")
}
