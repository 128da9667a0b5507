//! Light-binning pass (compute): each light marks the coarse screen tiles its range can reach
//! in per-coarse-tile bitmasks, which the lighting pass's tiles read instead of every light.

use crate::error::{Error, Result};
use crate::render::constants::{BINNING_GROUP_SIZE, LIGHTS_PER_ROUND};
use crate::render::frame::FrameContext;
use crate::render::layout::{entries, storage_entry, SceneLayouts};
use crate::render::limits::storage_limit;
use crate::render::readback;
use crate::render::shaders::ShaderVariant;
use crate::render::timing::scope;

/// Side of a coarse tile in pixels, unless the masks would not fit one storage binding; then
/// it doubles until they do (see [`BinningGrid::new`]). Unreal's light grid and HDRP
/// pre-cull on 64-pixel tiles too.
pub const COARSE_SIZE: u32 = 64;
/// Most workgroups along one dispatch dimension (the WebGPU limit).
const MAX_GROUPS_X: u32 = 65535;

/// The coarse grid and the layout of its masks for one size and light count: per coarse
/// tile, `summary_words` (a bit per round of `LIGHTS_PER_ROUND` lights) then `mask_words` (a
/// bit per light).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BinningGrid {
    pub coarse_size: u32,
    pub tiles_x: u32,
    pub tiles_y: u32,
    pub summary_words: u32,
    pub mask_words: u32,
}

impl BinningGrid {
    /// The grid for `width` x `height` and `lights`: 64-pixel coarse tiles, or larger ones
    /// where the masks would pass `limit` bytes (one storage binding). A single coarse tile
    /// needs only a bit a light, far less than the lights' own 64 bytes, so a grid always
    /// exists for lights that fit the device.
    pub fn new(width: u32, height: u32, lights: u32, limit: u64) -> Self {
        let summary_words = lights.div_ceil(32 * LIGHTS_PER_ROUND);
        let mask_words = lights.div_ceil(32);
        let mut coarse_size = COARSE_SIZE;
        loop {
            let grid = Self {
                coarse_size,
                tiles_x: width.div_ceil(coarse_size),
                tiles_y: height.div_ceil(coarse_size),
                summary_words,
                mask_words,
            };
            if grid.bytes() <= limit || (grid.tiles_x == 1 && grid.tiles_y == 1) {
                return grid;
            }
            coarse_size *= 2;
        }
    }

    pub fn coarse_tiles(&self) -> u64 {
        u64::from(self.tiles_x) * u64::from(self.tiles_y)
    }

    /// Bytes of masks the binning pass clears and fills each frame.
    pub fn bytes(&self) -> u64 {
        self.coarse_tiles() * u64::from(self.summary_words + self.mask_words) * 4
    }
}

/// The binning pipeline (long-lived; the masks it fills are the renderer's [`CoarseMasks`]).
pub struct BinningPass {
    pipeline: wgpu::ComputePipeline,
}

impl BinningPass {
    /// Group 0 is the frame, group 1 the masks (written), group 2 the scene's lights.
    pub fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        scene_layouts: &SceneLayouts,
        masks: &CoarseMasks,
    ) -> Self {
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("BinningPass::pipeline_layout"),
            bind_group_layouts: &[
                Some(frame_layout),
                Some(&masks.write_layout),
                Some(&scene_layouts.lights),
            ],
            immediate_size: 0,
        });
        let module = ShaderVariant::Binning.create_module(device);
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("BinningPass::pipeline"),
            layout: Some(&layout),
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        Self { pipeline }
    }

    /// Clears the masks of the frame's grid and bins the scene's lights into them.
    pub fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let masks = frame.masks;
        encoder.clear_buffer(&masks.buffer, 0, Some(frame.grid.bytes().max(4)));
        let groups = frame.scene.light_count().div_ceil(BINNING_GROUP_SIZE);
        frame.compute_pass(encoder, scope::BINNING, |pass| {
            if groups > 0 {
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, frame.frame, &[]);
                pass.set_bind_group(1, &masks.write_group, &[]);
                pass.set_bind_group(2, frame.scene.lights_bind_group(), &[]);
                pass.dispatch_workgroups(
                    groups.min(MAX_GROUPS_X),
                    groups.div_ceil(MAX_GROUPS_X),
                    1,
                );
            }
        });
    }
}

/// The light-binning masks: one buffer, which the binning pass writes (through
/// `write_layout`) and the cluster and lighting passes read (`ClusterLists` binds it beside
/// its lists). Grown as sizes and light counts need, never shrunk, and never reallocated per
/// frame once grown.
pub struct CoarseMasks {
    pub(crate) buffer: wgpu::Buffer,
    /// Group 1 of the binning pass.
    pub(crate) write_layout: wgpu::BindGroupLayout,
    write_group: wgpu::BindGroup,
    /// How many times the buffer has been allocated, so that its readers know to bind it again.
    pub(crate) generation: u64,
    /// The grid of the last frame prepared for binning.
    binned: Option<BinningGrid>,
}

impl CoarseMasks {
    pub fn new(device: &wgpu::Device) -> Self {
        let compute = wgpu::ShaderStages::COMPUTE;
        let write_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("CoarseMasks::write_layout"),
            entries: &[storage_entry(0, compute, false)],
        });
        let (buffer, write_group) = Self::allocate(device, &write_layout, 4);
        Self {
            buffer,
            write_layout,
            write_group,
            generation: 0,
            binned: None,
        }
    }

    fn allocate(
        device: &wgpu::Device,
        write_layout: &wgpu::BindGroupLayout,
        bytes: u64,
    ) -> (wgpu::Buffer, wgpu::BindGroup) {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("CoarseMasks::buffer"),
            size: bytes.max(4),
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_DST
                | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let write_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("CoarseMasks::write_group"),
            layout: write_layout,
            entries: &entries([buffer.as_entire_binding()]),
        });
        (buffer, write_group)
    }

    /// Makes room for `grid`, the grid of `lights` lights, growing by half as much again so
    /// that a slowly growing light count does not reallocate every frame.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        grid: &BinningGrid,
        lights: u32,
    ) -> Result<()> {
        let limit = storage_limit(device);
        if grid.bytes() > limit {
            return Err(Error::ExceedsDevice {
                what: format!("the light-binning masks of {lights} lights"),
                size: grid.bytes(),
                limit,
                unit: "bytes",
            });
        }
        if grid.bytes() > self.buffer.size() {
            let bytes = grown_size(grid.bytes(), limit);
            (self.buffer, self.write_group) = Self::allocate(device, &self.write_layout, bytes);
            self.generation += 1;
        }
        self.binned = Some(*grid);
        Ok(())
    }

    /// The masks of the last frame binned (None before one), read back.
    pub fn read(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Option<BinningMasks>> {
        let Some(grid) = self.binned else {
            return Ok(None);
        };
        let bytes = readback::read_buffer(device, queue, &self.buffer)?;
        let mut words: Vec<u32> = bytemuck::pod_collect_to_vec(&bytes);
        words.truncate((grid.bytes() / 4) as usize);
        Ok(Some(BinningMasks { grid, words }))
    }
}

/// The binning masks of a frame, read back: which lights each coarse tile holds.
#[derive(Debug, Clone, PartialEq)]
pub struct BinningMasks {
    pub grid: BinningGrid,
    /// Per coarse tile, row-major: `summary_words` then `mask_words`.
    pub words: Vec<u32>,
}

impl BinningMasks {
    fn tile(&self, x: u32, y: u32) -> &[u32] {
        let stride = (self.grid.summary_words + self.grid.mask_words) as usize;
        let start = (y * self.grid.tiles_x + x) as usize * stride;
        &self.words[start..start + stride]
    }

    /// The lights binned into coarse tile (x, y), ascending.
    pub fn lights(&self, x: u32, y: u32) -> Vec<u32> {
        let masks = &self.tile(x, y)[self.grid.summary_words as usize..];
        bits(masks).collect()
    }

    /// The rounds of `LIGHTS_PER_ROUND` lights whose summary bit coarse tile (x, y) has set,
    /// ascending.
    pub fn rounds(&self, x: u32, y: u32) -> Vec<u32> {
        bits(&self.tile(x, y)[..self.grid.summary_words as usize]).collect()
    }
}

/// The size a mask buffer grows to for `bytes`: half as much again, in whole words (a
/// storage binding's size is a multiple of 4), within `limit`.
pub(crate) fn grown_size(bytes: u64, limit: u64) -> u64 {
    (bytes + bytes / 2).next_multiple_of(4).min(limit & !3)
}

/// The indices of the set bits of `words`, low bit of word 0 first.
fn bits(words: &[u32]) -> impl Iterator<Item = u32> + '_ {
    words.iter().enumerate().flat_map(|(w, &word)| {
        (0..32)
            .filter(move |b| word & (1 << b) != 0)
            .map(move |b| w as u32 * 32 + b)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coarse_tiles_grow_until_the_masks_fit() {
        let grid = BinningGrid::new(1280, 720, 65536, 128 << 20);
        assert_eq!((grid.coarse_size, grid.tiles_x, grid.tiles_y), (64, 20, 12));
        assert_eq!((grid.summary_words, grid.mask_words), (2, 2048));
        assert_eq!(grid.bytes(), 240 * 2050 * 4);
        let small = BinningGrid::new(1280, 720, 65536, 1 << 20);
        // 64-pixel tiles would need 1.9 MiB; 128-pixel ones need 492 KiB.
        assert_eq!(small.coarse_size, 128);
        assert!(small.bytes() <= 1 << 20);
        let none = BinningGrid::new(640, 360, 0, 1 << 20);
        assert_eq!(none.bytes(), 0);
    }

    #[test]
    fn the_mask_buffer_grows_in_whole_words() {
        // 135 words: half again is 202.5 words, bound as 203.
        assert_eq!(grown_size(540, 1 << 20), 812);
        assert_eq!(grown_size(1 << 20, 1 << 20), 1 << 20);
        assert_eq!(grown_size(1000, 1203), 1200);
    }
}
