//! Copies of GPU textures and buffers back to the CPU, for tests, references and PNG output.

use crate::error::{Error, Result};
use crate::render::config::{TileClass, TileSize};
use crate::render::constants::{
    CELL_SIZE, TILE_STATS_CLASS_SHIFT, TILE_STATS_GEOMETRY, TILE_STATS_HEADER_WORDS,
    TILE_STATS_SHADOWED,
};
use crate::render::gpu_data::GpuShadowView;

/// The bytes of mip 0 of a 2D texture, rows tightly packed (the copy's row padding removed).
pub fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Result<Vec<u8>> {
    read_texture_level(device, queue, texture, 0)
}

/// The bytes of one mip level of a 2D texture, rows tightly packed.
pub fn read_texture_level(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    level: u32,
) -> Result<Vec<u8>> {
    let format = texture.format();
    let texel = u64::from(format.block_copy_size(None).ok_or_else(|| {
        Error::Readback(format!(
            "{format:?} has no single copy size (depth-stencil?)"
        ))
    })?);
    let size = texture.size().mip_level_size(level, texture.dimension());
    let (width, height) = (size.width, size.height);
    let row = u64::from(width) * texel;
    let padded = row.next_multiple_of(u64::from(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT));
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback::texture"),
        size: padded * u64::from(height),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            mip_level: level,
            ..texture.as_image_copy()
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &staging,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded as u32),
                rows_per_image: Some(height),
            },
        },
        size,
    );
    queue.submit([encoder.finish()]);
    let bytes = map_and_read(device, &staging)?;
    Ok(bytes
        .chunks_exact(padded as usize)
        .flat_map(|r| &r[..row as usize])
        .copied()
        .collect())
}

/// The whole contents of a buffer that has `COPY_SRC` usage.
pub fn read_buffer(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    buffer: &wgpu::Buffer,
) -> Result<Vec<u8>> {
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback::buffer"),
        size: buffer.size(),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, None);
    queue.submit([encoder.finish()]);
    map_and_read(device, &staging)
}

fn map_and_read(device: &wgpu::Device, staging: &wgpu::Buffer) -> Result<Vec<u8>> {
    let (sender, receiver) = std::sync::mpsc::channel();
    staging.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = sender.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| Error::Readback(e.to_string()))?;
    receiver
        .recv()
        .map_err(|e| Error::Readback(e.to_string()))?
        .map_err(|e| Error::Readback(e.to_string()))?;
    let bytes = staging
        .slice(..)
        .get_mapped_range()
        .map_err(|e| Error::Readback(e.to_string()))?
        .to_vec();
    staging.unmap();
    Ok(bytes)
}

/// Decodes tightly packed RGBA16Float texels.
pub fn f16_texels(bytes: &[u8]) -> Vec<[f32; 4]> {
    bytemuck::cast_slice::<u8, [half::f16; 4]>(bytes)
        .iter()
        .map(|t| t.map(half::f16::to_f32))
        .collect()
}

/// Decodes tightly packed RGBA32Float texels.
pub fn f32_texels(bytes: &[u8]) -> Vec<[f32; 4]> {
    bytemuck::pod_collect_to_vec(bytes)
}

/// The G-buffer as the lighting pass reads it: every sample, sample-major (the first
/// `width * height` entries are every pixel's first sample, row-major, then the second...).
#[derive(Debug, Clone)]
pub struct GBufferImage {
    pub width: u32,
    pub height: u32,
    /// Samples a pixel.
    pub samples: u32,
    /// World position rebuilt from depth, and a geometry flag (w > 0 where there is geometry).
    pub position: Vec<[f32; 4]>,
    /// Normal and specular intensity (metalness under the metallic-roughness model).
    pub normal: Vec<[f32; 4]>,
    /// Linear albedo and shininess (perceptual roughness under the metallic-roughness model).
    pub albedo: Vec<[f32; 4]>,
    /// Emitted radiance and ambient occlusion.
    pub emission: Vec<[f32; 4]>,
    /// The view depth of the surface's plane at the pixel centre: where a pixel of one surface
    /// is shaded, and what the edge test compares.
    pub surface_depth: Vec<f32>,
}

/// The shadows of the last frame as the shaders saw them: the atlas's depth (rows top first),
/// every view's record, each light's shadow word and the camera's view matrix (which picks a
/// directional light's cascade).
#[derive(Debug, Clone)]
pub struct ShadowImage {
    pub side: u32,
    pub depth: Vec<f32>,
    pub views: Vec<GpuShadowView>,
    pub light_words: Vec<u32>,
    pub camera_view: glam::Mat4,
}

/// The HDR output of the lighting pass, with its raw half-float bits for ULP comparisons.
#[derive(Debug, Clone)]
pub struct HdrImage {
    pub width: u32,
    pub height: u32,
    pub bits: Vec<[u16; 4]>,
}

impl HdrImage {
    pub fn from_bytes(width: u32, height: u32, bytes: &[u8]) -> Self {
        Self {
            width,
            height,
            bits: bytemuck::pod_collect_to_vec(bytes),
        }
    }

    pub fn pixel(&self, x: u32, y: u32) -> [f32; 4] {
        self.bits[(y * self.width + x) as usize].map(|b| half::f16::from_bits(b).to_f32())
    }

    pub fn pixels(&self) -> impl Iterator<Item = [f32; 4]> + '_ {
        self.bits
            .iter()
            .map(|t| t.map(|b| half::f16::from_bits(b).to_f32()))
    }
}

/// Culling statistics of the last frame, per tile, row-major, as the lighting pass wrote them.
#[derive(Debug, Clone, PartialEq)]
pub struct TileStats {
    pub tiles_x: u32,
    pub tiles_y: u32,
    pub tile_pixels: u32,
    /// Lights in each tile's list (those that can reach some part of the tile).
    pub lights: Vec<u32>,
    /// Lights each 8x8-pixel cell shades, `cells` a tile, row-major within the tile: what
    /// every pixel of that cell evaluates.
    pub cell_lights: Vec<u32>,
    pub cells: u32,
    /// Whether the tile has any geometry (background-only tiles shade nothing).
    pub has_geometry: Vec<bool>,
    /// The class each tile was shaded as, in a frame that classes its tiles.
    pub class: Vec<Option<TileClass>>,
    /// Whether a classed tile was shaded by its class's pipeline with the shadow lookup: some
    /// light with shadow views may reach it.
    pub shadowed: Vec<bool>,
}

impl TileStats {
    /// Decodes the shader's words (shaders/tile_stats.wgsl): per tile a header (the list
    /// length, `TILE_STATS_SHADOWED`, the class bits from `TILE_STATS_CLASS_SHIFT`, bit 31 set
    /// when the tile has geometry), then the count of each cell.
    pub fn from_raw(tiles_x: u32, tiles_y: u32, tile: TileSize, raw: &[u32]) -> Self {
        let words = raw.chunks_exact(tile.stats_words() as usize);
        let header = TILE_STATS_HEADER_WORDS as usize;
        let length = TILE_STATS_SHADOWED - 1;
        let class = |w: &[u32]| {
            let bits = (w[0] & !TILE_STATS_GEOMETRY) >> TILE_STATS_CLASS_SHIFT;
            bits.checked_sub(1)
                .and_then(|id| TileClass::ALL.get(id as usize).copied())
        };
        Self {
            tiles_x,
            tiles_y,
            tile_pixels: tile.pixels(),
            lights: words.clone().map(|w| w[0] & length).collect(),
            cell_lights: words.clone().flat_map(|w| w[header..].to_vec()).collect(),
            cells: tile.stats_words() - TILE_STATS_HEADER_WORDS,
            has_geometry: words
                .clone()
                .map(|w| w[0] & TILE_STATS_GEOMETRY != 0)
                .collect(),
            shadowed: words
                .clone()
                .map(|w| w[0] & TILE_STATS_SHADOWED != 0)
                .collect(),
            class: words.map(class).collect(),
        }
    }

    /// The tiles of each class, for reports: `tile classes: ambient 120, few 30, many 4`
    /// (classes without tiles left out); None in a frame whose tiles are not classed.
    pub fn class_line(&self) -> Option<String> {
        let counts = self.class_counts();
        if counts.iter().all(|&n| n == 0) {
            return None;
        }
        let classes: Vec<String> = TileClass::ALL
            .iter()
            .zip(counts)
            .filter(|(_, n)| *n > 0)
            .map(|(class, n)| format!("{} {n}", class.name()))
            .collect();
        Some(format!("tile classes: {}", classes.join(", ")))
    }

    /// How many tiles each class holds, in [`TileClass::ALL`] order (all 0 in a frame whose
    /// tiles are not classed).
    pub fn class_counts(&self) -> [u32; TileClass::ALL.len()] {
        let mut counts = [0; TileClass::ALL.len()];
        for class in self.class.iter().flatten() {
            counts[class.shader_id() as usize] += 1;
        }
        counts
    }

    /// How many lights pixel (x, y) evaluates: the count of its cell of its tile.
    pub fn at_pixel(&self, x: u32, y: u32) -> u32 {
        let t = self.tile_pixels;
        let tile = (y / t) * self.tiles_x + x / t;
        let cells_per_side = t / CELL_SIZE;
        let cell = ((y % t) / CELL_SIZE) * cells_per_side + (x % t) / CELL_SIZE;
        self.cell_lights[(tile * self.cells + cell) as usize]
    }

    /// A round top for the heatmap's scale: the most lights any cell shades, rounded up to 1,
    /// 2 or 5 times a power of ten.
    pub fn heatmap_scale(&self) -> u32 {
        round_scale(self.cell_lights.iter().copied().max().unwrap_or(0))
    }

    /// Mean and maximum list length over the tiles with geometry ((0, 0) when there are none).
    pub fn mean_max(&self) -> (f64, u32) {
        let lit: Vec<u32> = self
            .lights
            .iter()
            .zip(&self.has_geometry)
            .filter(|(_, &g)| g)
            .map(|(&c, _)| c)
            .collect();
        if lit.is_empty() {
            return (0.0, 0);
        }
        let sum: u64 = lit.iter().map(|&c| u64::from(c)).sum();
        (
            sum as f64 / lit.len() as f64,
            lit.iter().copied().max().unwrap_or(0),
        )
    }
}

/// The least of 1, 2, 5, 10, 20, 50, ... at or above `most`: a heatmap scale whose top is
/// a round number.
pub fn round_scale(most: u32) -> u32 {
    let most = most.max(1);
    let mut step = 1u32;
    loop {
        for nice in [step, 2 * step, 5 * step] {
            if nice >= most {
                return nice;
            }
        }
        step = step.saturating_mul(10);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two 16-pixel tiles side by side, as the lighting pass writes them.
    fn two_tiles() -> TileStats {
        let raw = [
            0x8000_0000 | (4 << TILE_STATS_CLASS_SHIFT) | 7, // geometry, class Many, 7 listed
            1,
            2,
            3,
            4, // tile 0: cells 1..4
            0,
            0,
            0,
            0,
            0, // tile 1: background only, not classed
        ];
        TileStats::from_raw(2, 1, TileSize::Px16, &raw)
    }

    #[test]
    fn tile_statistics_decode() {
        let stats = two_tiles();
        assert_eq!(stats.lights, vec![7, 0]);
        assert_eq!(stats.has_geometry, vec![true, false]);
        assert_eq!(stats.class, vec![Some(TileClass::Many), None]);
        assert_eq!(stats.class_counts(), [0, 0, 0, 1, 0]);
        assert_eq!(stats.class_line().as_deref(), Some("tile classes: many 1"));
        assert_eq!(stats.cells, 4);
        assert_eq!(stats.at_pixel(0, 0), 1);
        assert_eq!(stats.at_pixel(8, 0), 2);
        assert_eq!(stats.at_pixel(0, 8), 3);
        assert_eq!(stats.at_pixel(15, 15), 4);
        assert_eq!(stats.at_pixel(16, 0), 0);
        assert_eq!(stats.mean_max(), (7.0, 7));
        assert_eq!(stats.heatmap_scale(), 5);
    }

    #[test]
    fn heatmap_scale_is_round() {
        let mut stats = two_tiles();
        stats.cell_lights[0] = 0;
        stats.cell_lights[1..4].fill(0);
        assert_eq!(stats.heatmap_scale(), 1);
        stats.cell_lights[2] = 130;
        assert_eq!(stats.heatmap_scale(), 200);
    }
}
