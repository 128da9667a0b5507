//! Cluster pass (compute): for every froxel (a coarse tile of the binning grid by one of
//! `CLUSTER_SLICES` exponential depth slices), the lights that can reach it, in ascending
//! order and uncapped, counted, summed into offsets and filled into one buffer. The
//! clustered lighting variant shades each pixel from its froxel's list.

use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::error::{Error, Result};
use crate::render::binning::{grown_size, BinningGrid, CoarseMasks};
use crate::render::constants::{CLUSTER_SLICES, CLUSTER_TILE};
use crate::render::frame::FrameContext;
use crate::render::layout::{entries, storage_entry, SceneLayouts};
use crate::render::limits::storage_limit;
use crate::render::readback;
use crate::render::shaders::ShaderVariant;
use crate::render::timing::scope;

/// Light indices a froxel list holds before the buffer first grows: 16 a froxel.
const FIRST_CAPACITY_PER_FROXEL: u64 = 16;
/// Invocations of the count and fill entry points (one a froxel).
const GROUP: u32 = 64;
/// Most workgroups along one dispatch dimension (the WebGPU limit).
const MAX_GROUPS_X: u32 = 65535;

/// Froxels of a `width` x `height` frame: `CLUSTER_TILE`-pixel tiles by `CLUSTER_SLICES`.
pub fn froxels(width: u32, height: u32) -> u64 {
    u64::from(width.div_ceil(CLUSTER_TILE))
        * u64::from(height.div_ceil(CLUSTER_TILE))
        * u64::from(CLUSTER_SLICES)
}

/// The cluster lists: per froxel an offset into one buffer of light indices. The cluster pass
/// writes them (with the binning masks it reads, `write_layout`), the lighting and transparent
/// passes read all three (`read_layout`, their group 3, which every lighting variant binds). The offsets follow
/// the grid; the indices grow, by half as much again, to the total of the last frame whose
/// total came back, and never shrink: no allocation per frame once grown.
pub struct ClusterLists {
    offsets: wgpu::Buffer,
    indices: wgpu::Buffer,
    /// The list total of a frame, copied out and mapped when its commands are submitted.
    total: wgpu::Buffer,
    /// Set by the total's map callback; the next prepare reads it.
    total_ready: Arc<AtomicBool>,
    total_pending: Cell<bool>,
    pub(crate) write_layout: wgpu::BindGroupLayout,
    pub(crate) read_layout: wgpu::BindGroupLayout,
    write_group: wgpu::BindGroup,
    read_group: wgpu::BindGroup,
    /// The masks' allocation the groups bind.
    masks_generation: u64,
    /// The binning grid and size of the last clustered frame.
    grid: Option<(BinningGrid, (u32, u32))>,
}

impl ClusterLists {
    pub fn new(device: &wgpu::Device, masks: &CoarseMasks) -> Self {
        let layout = |label, read_only: bool, stages| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries: &[
                    storage_entry(0, stages, true),
                    storage_entry(1, stages, read_only),
                    storage_entry(2, stages, read_only),
                ],
            })
        };
        let compute = wgpu::ShaderStages::COMPUTE;
        let write_layout = layout("ClusterLists::write_layout", false, compute);
        // Read by the lighting pass and the transparent pass's fragments.
        let read_layout = layout(
            "ClusterLists::read_layout",
            true,
            compute | wgpu::ShaderStages::FRAGMENT,
        );
        let offsets = buffer(device, "ClusterLists::offsets", 8);
        let indices = buffer(device, "ClusterLists::indices", 4);
        let (write_group, read_group) = bind(
            device,
            &write_layout,
            &read_layout,
            masks,
            &offsets,
            &indices,
        );
        Self {
            offsets,
            indices,
            total: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("ClusterLists::total"),
                size: 4,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            total_ready: Arc::new(AtomicBool::new(false)),
            total_pending: Cell::new(false),
            write_layout,
            read_layout,
            write_group,
            read_group,
            masks_generation: masks.generation,
            grid: None,
        }
    }

    /// Binds the masks again when they were reallocated (every binned frame reads them through
    /// these groups), and for a clustered frame of `grid` makes room: offsets for its
    /// froxels, and indices for the largest total a frame has reported (at first 16 a froxel).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        clustered: Option<(&BinningGrid, (u32, u32))>,
        masks: &CoarseMasks,
    ) -> Result<()> {
        let limit = storage_limit(device) & !3;
        let mut rebind = masks.generation != self.masks_generation;
        let Some((grid, (width, height))) = clustered else {
            if rebind {
                self.rebind(device, masks);
            }
            return Ok(());
        };
        let froxels = froxels(width, height);
        let offsets = (froxels + 1) * 4;
        if offsets > limit {
            return Err(Error::ExceedsDevice {
                what: format!("the cluster offsets of a {width}x{height} frame"),
                size: offsets,
                limit,
                unit: "bytes",
            });
        }
        if offsets > self.offsets.size() {
            self.offsets = buffer(device, "ClusterLists::offsets", offsets);
            rebind = true;
        }
        let mut wanted = (froxels * FIRST_CAPACITY_PER_FROXEL * 4).min(limit);
        if self.total_ready.swap(false, Ordering::AcqRel) {
            let total = {
                let range = self.total.slice(..).get_mapped_range().ok();
                range.map_or(0, |r| u32::from_le_bytes([r[0], r[1], r[2], r[3]]))
            };
            self.total.unmap();
            self.total_pending.set(false);
            wanted = wanted.max((u64::from(total) * 4).min(limit));
        }
        if wanted > self.indices.size() {
            let bytes = grown_size(wanted, limit).max(wanted);
            self.indices = buffer(device, "ClusterLists::indices", bytes);
            rebind = true;
        }
        if rebind {
            self.rebind(device, masks);
        }
        self.grid = Some((*grid, (width, height)));
        Ok(())
    }

    fn rebind(&mut self, device: &wgpu::Device, masks: &CoarseMasks) {
        (self.write_group, self.read_group) = bind(
            device,
            &self.write_layout,
            &self.read_layout,
            masks,
            &self.offsets,
            &self.indices,
        );
        self.masks_generation = masks.generation;
    }

    /// Group 3 of the lighting and transparent passes.
    pub(crate) fn read_group(&self) -> &wgpu::BindGroup {
        &self.read_group
    }

    /// Light indices the buffer holds.
    pub fn capacity(&self) -> u64 {
        self.indices.size() / 4
    }

    /// Copies the frame's list total out for the next prepare, unless a copy is in flight; it
    /// is mapped when `encoder`'s commands are submitted.
    fn report_total(&self, encoder: &mut wgpu::CommandEncoder, froxels: u64) {
        if self.total_pending.get() {
            return;
        }
        encoder.copy_buffer_to_buffer(&self.offsets, froxels * 4, &self.total, 0, Some(4));
        let ready = self.total_ready.clone();
        encoder.map_buffer_on_submit(&self.total, wgpu::MapMode::Read, .., move |result| {
            ready.store(result.is_ok(), Ordering::Release);
        });
        self.total_pending.set(true);
    }

    /// The lists of the last clustered frame (None before one), read back.
    pub fn read(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Option<ClusterData>> {
        let Some((grid, (width, height))) = self.grid else {
            return Ok(None);
        };
        let words = |b: &wgpu::Buffer| -> Result<Vec<u32>> {
            Ok(bytemuck::pod_collect_to_vec(&readback::read_buffer(
                device, queue, b,
            )?))
        };
        let mut offsets = words(&self.offsets)?;
        offsets.truncate(froxels(width, height) as usize + 1);
        Ok(Some(ClusterData {
            grid,
            tiles_x: width.div_ceil(CLUSTER_TILE),
            tiles_y: height.div_ceil(CLUSTER_TILE),
            offsets,
            indices: words(&self.indices)?,
        }))
    }
}

/// The cluster lists of a frame, read back.
#[derive(Debug, Clone, PartialEq)]
pub struct ClusterData {
    /// The binning grid whose masks gave the candidates.
    pub grid: BinningGrid,
    /// Cluster tiles (`CLUSTER_TILE` pixels) across and down.
    pub tiles_x: u32,
    pub tiles_y: u32,
    /// Froxel f's list is `indices[offsets[f]..offsets[f + 1]]` where that fits `indices`;
    /// a froxel beyond it was shaded from its coarse tile's lights instead.
    pub offsets: Vec<u32>,
    pub indices: Vec<u32>,
}

impl ClusterData {
    /// The lights of froxel `f` (slice `f / tiles` of cluster tile `f % tiles`), or None where
    /// the list did not fit the buffer.
    pub fn list(&self, f: usize) -> Option<&[u32]> {
        let (start, end) = (self.offsets[f] as usize, self.offsets[f + 1] as usize);
        self.indices.get(start..end)
    }

    /// Bytes of lists and offsets the frame used, and the longest list.
    pub fn bytes_and_longest(&self) -> (u64, u32) {
        let total = u64::from(*self.offsets.last().unwrap_or(&0));
        let longest = self
            .offsets
            .windows(2)
            .map(|w| w[1] - w[0])
            .max()
            .unwrap_or(0);
        ((total + self.offsets.len() as u64) * 4, longest)
    }
}

fn buffer(device: &wgpu::Device, label: &str, bytes: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.max(4).next_multiple_of(4),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    })
}

fn bind(
    device: &wgpu::Device,
    write_layout: &wgpu::BindGroupLayout,
    read_layout: &wgpu::BindGroupLayout,
    masks: &CoarseMasks,
    offsets: &wgpu::Buffer,
    indices: &wgpu::Buffer,
) -> (wgpu::BindGroup, wgpu::BindGroup) {
    let group = |layout, label| {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout,
            entries: &entries([
                masks.buffer.as_entire_binding(),
                offsets.as_entire_binding(),
                indices.as_entire_binding(),
            ]),
        })
    };
    (
        group(write_layout, "ClusterLists::write_group"),
        group(read_layout, "ClusterLists::read_group"),
    )
}

/// The cluster pass's pipelines: count, scan, fill.
pub struct ClusterPass {
    count: wgpu::ComputePipeline,
    scan: wgpu::ComputePipeline,
    fill: wgpu::ComputePipeline,
}

impl ClusterPass {
    /// Group 0 is the frame, group 1 the lists with the masks, group 2 the scene's lights.
    pub fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        scene_layouts: &SceneLayouts,
        lists: &ClusterLists,
    ) -> Self {
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("ClusterPass::pipeline_layout"),
            bind_group_layouts: &[
                Some(frame_layout),
                Some(&lists.write_layout),
                Some(&scene_layouts.lights),
            ],
            immediate_size: 0,
        });
        let module = ShaderVariant::Clusters.create_module(device);
        let pipeline = |entry| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(&format!("ClusterPass::{entry}")),
                layout: Some(&layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        Self {
            count: pipeline("count"),
            scan: pipeline("scan"),
            fill: pipeline("fill"),
        }
    }

    /// Lists the lights of every froxel of the frame's grid, after binning.
    pub fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let lists = frame.clusters;
        let froxels = froxels(frame.targets.width, frame.targets.height);
        let groups = (froxels as u32).div_ceil(GROUP);
        frame.compute_pass(encoder, scope::CLUSTERS, |pass| {
            pass.set_bind_group(0, frame.frame, &[]);
            pass.set_bind_group(1, &lists.write_group, &[]);
            pass.set_bind_group(2, frame.scene.lights_bind_group(), &[]);
            let (x, y) = (groups.min(MAX_GROUPS_X), groups.div_ceil(MAX_GROUPS_X));
            pass.set_pipeline(&self.count);
            pass.dispatch_workgroups(x, y, 1);
            pass.set_pipeline(&self.scan);
            pass.dispatch_workgroups(1, 1, 1);
            pass.set_pipeline(&self.fill);
            pass.dispatch_workgroups(x, y, 1);
        });
        lists.report_total(encoder, froxels);
    }
}
