//! Light-binning pass (compute): each light marks the coarse screen tiles its range can reach
//! in per-coarse-tile bitmasks, which the lighting pass's tiles read instead of every light.

use crate::error::{Error, Result};
use crate::render::constants::BINNING_GROUP_SIZE;
use crate::render::frame::{FrameContext, FramePass};
use crate::render::grids::{grown_size, BinningGrid};
use crate::render::layout::{entries, storage_entry};
use crate::render::limits::storage_limit;
use crate::render::pipelines::{
    compute_pipeline, dispatch_shape, pipeline_layout, WorkgroupMemory,
};
use crate::render::readback;
use crate::render::shaders::ShaderVariant;
use crate::render::timing::Pass;
use crate::render::view::ViewBindings;

/// The binning pipeline and the masks it fills.
pub struct BinningPass {
    pipeline: wgpu::ComputePipeline,
    pub(crate) masks: CoarseMasks,
}

impl BinningPass {
    /// Group 0 is the view (its culling group), group 1 the masks, written.
    pub fn new(device: &wgpu::Device, view: &ViewBindings) -> Self {
        let masks = CoarseMasks::new(device);
        let layout = pipeline_layout(
            device,
            "BinningPass::pipeline_layout",
            &[&view.layout, &masks.write_layout],
        );
        let module = ShaderVariant::Binning.create_module(device);
        let pipeline = compute_pipeline(
            device,
            "BinningPass::pipeline",
            &layout,
            &module,
            "main",
            WorkgroupMemory::Zeroed,
        );
        Self { pipeline, masks }
    }
}

impl FramePass for BinningPass {
    fn pass(&self) -> Pass {
        Pass::Binning
    }

    fn runs(&self, frame: &FrameContext) -> bool {
        frame.plan.bins
    }

    /// Clears the masks of the frame's grid and bins the scene's lights into them.
    fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let masks = &self.masks;
        let bytes = masks.binned.map_or(0, |grid| grid.bytes());
        encoder.clear_buffer(&masks.buffer, 0, Some(bytes.max(4)));
        let groups = frame.scene.light_count().div_ceil(BINNING_GROUP_SIZE);
        frame.compute_pass(encoder, Pass::Binning.scope(), |pass| {
            if groups > 0 {
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, frame.culling_view, &[]);
                pass.set_bind_group(1, &masks.write_group, &[]);
                let (x, y) = dispatch_shape(groups);
                pass.dispatch_workgroups(x, y, 1);
            }
        });
    }
}

/// The light-binning masks: one buffer, which the binning pass writes (through
/// `write_layout`) and the cluster pass (through its own group) and the shading passes
/// (through the view group) read. Grown as sizes and light counts need, never shrunk, and never reallocated per
/// frame once grown.
pub struct CoarseMasks {
    pub(crate) buffer: wgpu::Buffer,
    /// Group 1 of the binning pass.
    pub(crate) write_layout: wgpu::BindGroupLayout,
    write_group: wgpu::BindGroup,
    /// The grid of the last frame prepared for binning.
    pub(crate) binned: Option<BinningGrid>,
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

/// The indices of the set bits of `words`, low bit of word 0 first.
fn bits(words: &[u32]) -> impl Iterator<Item = u32> + '_ {
    words.iter().enumerate().flat_map(|(w, &word)| {
        (0..32)
            .filter(move |b| word & (1 << b) != 0)
            .map(move |b| w as u32 * 32 + b)
    })
}
