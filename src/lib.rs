//! tilelight: a compute-shader tiled deferred lighting renderer on wgpu, with a forward pass
//! for alpha-blended glass.
//!
//! Module map:
//! - [`gpu`]: headless device creation and capture of wgpu validation errors.
//! - [`scene`]: meshes, materials, instances, lights (with validation), camera;
//!   [`scene::generated`] scenes and seeded light fields, [`scene::animation`] deterministic
//!   light motion, [`scene::stage`] a scene with still and moving lights,
//!   [`scene::gltf_import`] glTF 2.0 files with KHR_lights_punctual.
//! - [`render`]: the [`Renderer`] and its passes, one file each: [`render::binning`] (lights
//!   into coarse tiles, compute), [`render::clusters`] (each froxel's lights, compute),
//!   [`render::gbuffer`] (raster G-buffer), [`render::lighting`] (per-tile culling and
//!   shading, compute), [`render::transparent`] (alpha-blended surfaces, sorted and shaded
//!   from their froxels' lists), [`render::markers`] (light markers),
//!   [`render::present`] (exposure, tonemap, sRGB, debug views) and [`render::mipmaps`] (at
//!   upload); the [`render::frame::FrameContext`] every pass encodes from; plus the shared
//!   numbers, shader loading, the uploaded [`GpuScene`], render targets, GPU timing and
//!   readback.
//! - [`reference`](mod@reference): the CPU oracle (f64 shading of a read-back G-buffer, and the tonemap).
//! - [`error`]: typed errors; after a lost device, [`Error::DeviceLost`].
//! - `cli` (feature `cli`, on by default): what the binaries and the benchmark share.
//!
//! The lighting model is written once in `shaders/lighting_equations.wgsl` and mirrored once
//! in [`reference`](mod@reference); `docs/ARCHITECTURE.md` states it.
//!
//! The renderer borrows the caller's device, queue and encoder, and renders into the
//! caller's texture view (this example runs as a test; `examples/embed.rs` does the same into
//! a window of its own):
//!
//! ```
//! use tilelight::{gpu::GpuContext, render::*, scene::generated};
//! # fn main() -> tilelight::Result<()> {
//! let gpu = GpuContext::new_headless()?;
//! let scene = generated::builtin("grid", 256, 1)?;
//! let config = RendererConfig {
//!     width: 320,
//!     height: 180,
//!     output_format: OFFSCREEN_FORMAT,
//!     tile_size: TileSize::Px16,
//!     msaa: Msaa::X4,
//! };
//! let mut renderer = Renderer::new(&gpu.device, config)?;
//! let gpu_scene = renderer.upload_scene(&gpu.device, &gpu.queue, &scene)?;
//! let output = OffscreenTarget::new(&gpu.device, 320, 180)?;
//! let mut encoder = gpu.device.create_command_encoder(&Default::default());
//! renderer.render(&gpu.queue, &mut encoder, &gpu_scene, &scene.camera,
//!                 &RenderOptions::default(), &output.view, None)?;
//! gpu.queue.submit([encoder.finish()]);
//! let image = output.read(&gpu.device, &gpu.queue)?;
//! assert!(image.pixels().any(|p| p.0[..3] != [0, 0, 0]), "256 lights light something");
//! # Ok(()) }
//! ```

#[cfg(feature = "cli")]
pub mod cli;
pub mod error;
pub mod gpu;
pub mod reference;
pub mod render;
pub mod scene;

pub use error::{Error, LightError, Result};
pub use render::{GpuScene, RenderOptions, Renderer, RendererConfig};
pub use scene::{Camera, Light, Scene};
