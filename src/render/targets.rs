//! The frame's render targets: the G-buffer, the HDR lighting output and per-tile statistics.

use crate::error::{Error, Result};
use crate::render::config::TileSize;

/// World position (xyz) and a geometry flag (w). 32-bit: 16-bit floats lose whole units
/// at a few hundred units from the origin, and the lighting needs exact positions.
pub const POSITION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Unit normal (xyz) and specular intensity (w).
pub const NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Linear albedo (rgb) and Phong shininess (a); 16-bit floats hold shininess up to 65504.
pub const ALBEDO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Linear HDR radiance written by the lighting pass.
pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// A texture and its default view.
pub struct Target {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

impl Target {
    /// A single-level 2D texture of `format`.
    pub fn new(
        device: &wgpu::Device,
        label: &str,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
        usage: wgpu::TextureUsages,
    ) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        Self { texture, view }
    }
}

/// All size-dependent GPU memory of the renderer, rebuilt on resize.
pub struct RenderTargets {
    pub width: u32,
    pub height: u32,
    pub tiles_x: u32,
    pub tiles_y: u32,
    pub position: Target,
    pub normal: Target,
    pub albedo: Target,
    pub depth: Target,
    pub hdr: Target,
    /// Culling statistics, `TileSize::stats_words` u32 a tile (see `TileStats`).
    pub tile_stats: wgpu::Buffer,
}

impl RenderTargets {
    pub fn new(device: &wgpu::Device, width: u32, height: u32, tile: TileSize) -> Result<Self> {
        check_size(device, width, height)?;
        let gbuffer = wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC;
        let target =
            |label, format, usage| Target::new(device, label, width, height, format, usage);
        let tiles_x = width.div_ceil(tile.pixels());
        let tiles_y = height.div_ceil(tile.pixels());
        Ok(Self {
            width,
            height,
            tiles_x,
            tiles_y,
            position: target("GBufferPass::position", POSITION_FORMAT, gbuffer),
            normal: target("GBufferPass::normal", NORMAL_FORMAT, gbuffer),
            albedo: target("GBufferPass::albedo", ALBEDO_FORMAT, gbuffer),
            depth: target(
                "GBufferPass::depth",
                DEPTH_FORMAT,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            ),
            hdr: target(
                "LightingPass::hdr",
                HDR_FORMAT,
                wgpu::TextureUsages::STORAGE_BINDING
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_SRC,
            ),
            tile_stats: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("LightingPass::tile_stats"),
                size: u64::from(tiles_x * tiles_y * tile.stats_words()) * 4,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
        })
    }

    /// Bytes of render targets per pixel, without the caller's output texture.
    pub fn bytes_per_pixel() -> u64 {
        [
            POSITION_FORMAT,
            NORMAL_FORMAT,
            ALBEDO_FORMAT,
            DEPTH_FORMAT,
            HDR_FORMAT,
        ]
        .iter()
        .map(|f| u64::from(f.block_copy_size(None).unwrap_or(4)))
        .sum()
    }
}

/// A render size the device can hold, or an error naming why not.
pub fn check_size(device: &wgpu::Device, width: u32, height: u32) -> Result<()> {
    let max = device.limits().max_texture_dimension_2d;
    let reason = if width == 0 || height == 0 {
        "width and height must be at least 1".to_string()
    } else if width > max || height > max {
        format!("this device allows at most {max} pixels a side")
    } else {
        return Ok(());
    };
    Err(Error::InvalidSize {
        width,
        height,
        reason,
    })
}
