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

use crate::render::readback::round_scale;
use crate::render::{
    check_light_count, max_lights, Brdf, Culling, DebugView, GpuTimer, Msaa, RenderOptions,
    Renderer, ShadingMode, ShadowStats, Shadows, TileClasses, TileSize,
};
use crate::scene::generated;
use crate::scene::gltf_import::{self, ImportOptions};
use crate::scene::stage::{LightSpread, Stage};
use crate::Scene;

/// What a frame is: its size, shading mode, tile size, light seed and view.
#[derive(clap::Args, Clone, Debug)]
pub struct FrameArgs {
    #[arg(long, default_value_t = 1280, allow_hyphen_values = true, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub width: u32,
    #[arg(long, default_value_t = 720, allow_hyphen_values = true, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub height: u32,
    /// tiled or brute (the brute-force reference).
    #[arg(long, default_value = "tiled")]
    pub mode: ShadingMode,
    /// How tiled shading finds a tile's lights: binned (a pre-pass bins lights into 64-pixel
    /// coarse tiles), binned-depth (binned, and 32 depth slices a cell), flat (every tile
    /// tests every light) or clustered (a cluster pass lists each froxel's lights, and pixels
    /// shade their froxel's list). All four give the same image.
    #[arg(long, default_value = "binned")]
    pub culling: Culling,
    /// Tile classes of binned culling (binned, binned-depth, clustered): N sorts the tiles
    /// into ambient-only, few-light (at most N lights binned into the tile's coarse tile,
    /// shaded per pixel without a shared list) and many-light, each shaded by its own
    /// pipeline; off shades every tile alike. The same image either way.
    #[arg(long, default_value_t = TileClasses::default())]
    pub classes: TileClasses,
    /// Tile side in pixels: 8, 16 or 32.
    #[arg(long, default_value = "16", allow_hyphen_values = true)]
    pub tile: TileSize,
    /// G-buffer samples a pixel: 4 (anti-aliased edges: the lighting pass shades edge pixels at
    /// every sample), or 1.
    #[arg(long, default_value = "4")]
    pub msaa: Msaa,
    /// Seed of the random lights (and of their motion).
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub seed: u64,
    /// What to show: lit, heatmap (lights per pixel), position, normal, albedo, shininess, edges
    /// (the pixels shaded at every sample), froxels (the lights each glass pane's froxel lists),
    /// shadows (the shadow atlas, tiles outlined), shadowed (the lights each pixel lies in the
    /// shadow of), classes (each tile's class: ambient grey, few green, few with edges cyan,
    /// many orange, many with edges red).
    #[arg(long, default_value = "lit")]
    pub view: DebugView,
    /// Which lights cast shadows: marked (a glTF file's own lights and the default key and
    /// fill; seeded lights are not marked), off, all, or N (the N lights whose range covers the
    /// most of the screen).
    #[arg(long, default_value = "marked")]
    pub shadows: Shadows,
    /// Side of the shadow atlas in texels: a power of two from 1024 to 16384, within the
    /// device's largest texture.
    #[arg(long, default_value_t = 4096, allow_hyphen_values = true)]
    pub shadow_atlas: u32,
    /// The shading model: pbr (glTF's metallic-roughness, lights in candela and lux; the
    /// default for a glTF file) or phong (the default for a built-in scene).
    #[arg(long)]
    pub brdf: Option<Brdf>,
}

impl FrameArgs {
    /// The render options these arguments choose for the scene `spec` names, the rest at
    /// their defaults.
    pub fn render_options(&self, spec: &str) -> RenderOptions {
        RenderOptions {
            brdf: self.brdf_for(spec),
            mode: self.mode,
            culling: self.culling,
            tile_classes: self.classes,
            debug_view: self.view,
            shadows: self.shadows,
            shadow_atlas: self.shadow_atlas,
            ..Default::default()
        }
    }
}

impl FrameArgs {
    /// The shading model for the scene `spec` names: `--brdf`, else pbr for a glTF file (its
    /// materials and lights are written for it) and phong for a built-in scene.
    pub fn brdf_for(&self, spec: &str) -> Brdf {
        self.brdf.unwrap_or(if spec.starts_with("builtin:") {
            Brdf::Phong
        } else {
            Brdf::Pbr
        })
    }

    /// The animated stage of the scene `spec` names: its own lights fixed and `moving`
    /// seeded lights that move, spread and in the units its model wants, every count checked
    /// against `device` first. The stress binary's window, headless run and soak all start here.
    pub fn load_stage(
        &self,
        spec: &str,
        moving: usize,
        device: &wgpu::Device,
    ) -> anyhow::Result<Stage> {
        let brdf = self.brdf_for(spec);
        let scene = load_scene(
            spec,
            0,
            self.seed,
            &ImportOptions::default(),
            max_lights(device),
            brdf,
        )?;
        check_light_count(device, scene.lights.len().saturating_add(moving))?;
        Ok(Stage::new(scene, moving, spread_for(spec), self.seed, brdf))
    }
}

/// A frame's shadows for reports: `shadows: 2 lights, 12 views (12 drawn, 40 draws),
/// 0 unfit, atlas 64.0 MiB`.
pub fn shadow_line(stats: &ShadowStats) -> String {
    format!(
        "shadows: {} lights, {} views ({} drawn, {} draws), {} unfit, atlas {:.1} MiB",
        stats.lights,
        stats.views,
        stats.views_drawn,
        stats.draws,
        stats.unfit,
        stats.atlas_bytes as f64 / (1024.0 * 1024.0)
    )
}

/// How a frame is shaded, for reports: `brute`, or `tiled` with its culling, then the shading
/// model (`tiled/binned pbr`).
pub fn shading_name(options: &RenderOptions) -> String {
    let mode = match options.mode {
        ShadingMode::Tiled => format!("tiled/{}", options.culling.name()),
        ShadingMode::BruteForce => options.mode.name().into(),
    };
    format!("{mode} {}", options.brdf.name())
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
/// device first (`max_lights`), so a huge one costs nothing. Under [`Brdf::Pbr`] the lights
/// made here (a built-in scene's own and the seeded ones) are in its units; a file's own lights
/// are in them already.
pub fn load_scene(
    spec: &str,
    extra_lights: usize,
    seed: u64,
    import: &ImportOptions,
    max_lights: u64,
    brdf: Brdf,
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
    let mut scene = match spec.strip_prefix("builtin:") {
        Some(name) => generated::builtin(name, 0, seed)?,
        None => gltf_import::load(Path::new(spec), import)?,
    };
    check(scene.lights.len())?;
    if brdf == Brdf::Pbr && spec.starts_with("builtin:") {
        scene.lights = scene
            .lights
            .iter()
            .map(|light| light.photometric_from_phong())
            .collect();
    }
    add_lights(spec, &mut scene, extra_lights, seed, brdf);
    Ok(scene)
}

/// Adds `count` seeded random lights to the scene `spec` names: ranges of 2 to 6 units for a
/// built-in scene (what the benchmarks measure), sized to the bounds for a file; in the units
/// of `brdf`'s lights.
pub fn add_lights(spec: &str, scene: &mut Scene, count: usize, seed: u64, brdf: Brdf) {
    spread_for(spec).add(scene, count, seed, brdf);
}

/// How random lights spread over the scene `spec` names.
pub fn spread_for(spec: &str) -> LightSpread {
    if spec.starts_with("builtin:") {
        LightSpread::Benchmark
    } else {
        LightSpread::Scaled
    }
}

/// A round top for the colour scale of `view` from the renderer's last frame: the most lights
/// a cell shaded (heatmap), or the longest froxel list (froxels; every light in brute force);
/// None for the other views.
pub fn debug_view_scale(
    renderer: &Renderer,
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    view: DebugView,
    lights: usize,
) -> crate::Result<Option<u32>> {
    Ok(match view {
        DebugView::Heatmap => Some(renderer.read_tile_stats(device, queue)?.heatmap_scale()),
        DebugView::Froxels => {
            let longest = match renderer.read_cluster_lists(device, queue)? {
                Some(lists) => lists.bytes_and_longest().1,
                None => lights as u32,
            };
            Some(round_scale(longest))
        }
        DebugView::Shadowed => Some(round_scale(renderer.shadow_stats().lights.max(1))),
        _ => None,
    })
}

/// GPU timing where the device has timestamp queries, keeping every frame when a trace file
/// is asked for.
pub fn gpu_timer(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    trace: Option<&Path>,
) -> Option<GpuTimer> {
    let mut timer = GpuTimer::new(device, queue)?;
    if trace.is_some() {
        timer.keep_trace();
    }
    Some(timer)
}

/// Writes the trace `timer` kept to `path` (nothing without both), safely, and says so.
pub fn write_trace(timer: Option<&GpuTimer>, path: Option<&Path>) -> anyhow::Result<()> {
    if let (Some(timer), Some(path)) = (timer, path) {
        write_atomically(path, |tmp| Ok(timer.write_trace(tmp)?))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// The extensions an image output may have; the extension picks the format.
pub const IMAGE_EXTENSIONS: &[&str] = &["png", "jpg", "jpeg"];
/// The extension of JSON outputs (reports, traces).
pub const JSON_EXTENSIONS: &[&str] = &["json"];

/// Checks that `path` has one of `extensions` and that an existing target may be replaced.
/// Call it before rendering, so a bad path costs nothing.
pub fn check_output(path: &Path, extensions: &[&str]) -> anyhow::Result<()> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !extension.is_some_and(|e| extensions.contains(&e.as_str())) {
        bail!(
            "{}: the file name must end in .{}",
            path.display(),
            extensions.join(", .")
        );
    }
    let folder = folder_of(path);
    if !folder.is_dir() {
        bail!(
            "{}: the folder {} does not exist",
            path.display(),
            folder.display()
        );
    }
    check_replaceable(path)
}

/// The folder a file path lies in ("." for a bare name).
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    }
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
    let folder = folder_of(path);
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

/// Writes an image in the format its extension names: PNG, or JPEG for .jpg and .jpeg.
pub fn write_image(image: &image::RgbaImage, path: &Path) -> anyhow::Result<()> {
    check_output(path, IMAGE_EXTENSIONS)?;
    let format = image::ImageFormat::from_path(path)?;
    write_atomically(path, |tmp| {
        if format == image::ImageFormat::Jpeg {
            // JPEG has no alpha; the renderer's output is opaque.
            image::DynamicImage::ImageRgba8(image.clone())
                .into_rgb8()
                .save_with_format(tmp, format)?;
        } else {
            image.save_with_format(tmp, format)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_the_target_and_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("tilelight-cli-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("out.png");
        std::fs::write(&target, "before").unwrap();
        let result = write_atomically(&target, |tmp| {
            std::fs::write(tmp, "half")?;
            bail!("the disk is full")
        });
        assert!(result.unwrap_err().to_string().contains("writing"));
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "before");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out.png")]);
        write_text(&target, "after").unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "after");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn outputs_need_a_known_extension_and_an_existing_folder() {
        assert!(check_output(Path::new("a.png"), IMAGE_EXTENSIONS).is_ok());
        assert!(check_output(Path::new("a.JPG"), IMAGE_EXTENSIONS).is_ok());
        assert!(check_output(Path::new("a.exr"), IMAGE_EXTENSIONS).is_err());
        assert!(check_output(Path::new("a"), IMAGE_EXTENSIONS).is_err());
        assert!(check_output(Path::new("a.png"), JSON_EXTENSIONS).is_err());
        assert!(check_output(Path::new("/no/such/folder/a.json"), JSON_EXTENSIONS).is_err());
    }
}
