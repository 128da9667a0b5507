//! Cluster pass (compute): for every froxel (a coarse tile of the binning grid by one of
//! `CLUSTER_SLICES` exponential depth slices), the lights that can reach it, in ascending
//! order and uncapped, counted, summed into offsets and filled into one buffer. The
//! clustered lighting variant shades each pixel from its froxel's list.

use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::error::{Error, Result};
use crate::render::binning::CoarseMasks;
use crate::render::constants::{CLUSTER_GROUP_SIZE, CLUSTER_TILE};
use crate::render::frame::{FrameContext, FramePass};
use crate::render::grids::{froxels, grown_size, BinningGrid};
use crate::render::layout::{entries, storage_entry};
use crate::render::limits::storage_limit;
use crate::render::pipelines::{
    compute_pipeline, dispatch_shape, pipeline_layout, WorkgroupMemory,
};
use crate::render::readback;
use crate::render::shaders::ShaderVariant;
use crate::render::timing::Pass;
use crate::render::view::ViewBindings;

/// Light indices a froxel list holds before the buffer first grows: 16 a froxel.
const FIRST_CAPACITY_PER_FROXEL: u64 = 16;

/// The cluster lists: per froxel an offset into one buffer of light indices. The cluster pass
/// writes them (with the binning masks it reads, `write_layout`), the lighting and
/// transparent passes read them through the view group. The offsets follow the grid; the
/// indices grow, by half as much again, to the total of the last frame whose total came back,
/// and never shrink: no allocation per frame once grown.
pub struct ClusterLists {
    pub(crate) offsets: wgpu::Buffer,
    pub(crate) indices: wgpu::Buffer,
    /// The list total of a frame, copied out and mapped when its commands are submitted.
    total: wgpu::Buffer,
    /// Set by the total's map callback; the next prepare reads it.
    total_ready: Arc<AtomicBool>,
    total_pending: Cell<bool>,
    pub(crate) write_layout: wgpu::BindGroupLayout,
    write_group: wgpu::BindGroup,
    /// The masks' buffer the group binds.
    bound_masks: wgpu::Buffer,
    /// The binning grid and size of the last clustered frame.
    grid: Option<(BinningGrid, (u32, u32))>,
}

impl ClusterLists {
    pub fn new(device: &wgpu::Device, masks: &CoarseMasks) -> Self {
        let compute = wgpu::ShaderStages::COMPUTE;
        let write_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ClusterLists::write_layout"),
            entries: &[
                storage_entry(0, compute, true),
                storage_entry(1, compute, false),
                storage_entry(2, compute, false),
            ],
        });
        let offsets = buffer(device, "ClusterLists::offsets", 8);
        let indices = buffer(device, "ClusterLists::indices", 4);
        let write_group = bind(device, &write_layout, &masks.buffer, &offsets, &indices);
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
            write_group,
            bound_masks: masks.buffer.clone(),
            grid: None,
        }
    }

    /// Binds the masks again when they were reallocated, and for a clustered frame of `grid`
    /// makes room: offsets for its
    /// froxels, and indices for the largest total a frame has reported (at first 16 a froxel).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        clustered: Option<(&BinningGrid, (u32, u32))>,
        masks: &CoarseMasks,
    ) -> Result<()> {
        let limit = storage_limit(device) & !3;
        let mut rebind = masks.buffer != self.bound_masks;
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
        self.write_group = bind(
            device,
            &self.write_layout,
            &masks.buffer,
            &self.offsets,
            &self.indices,
        );
        self.bound_masks = masks.buffer.clone();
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

/// The cluster pass's group 1: the masks it reads, the lists it writes.
fn bind(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    masks: &wgpu::Buffer,
    offsets: &wgpu::Buffer,
    indices: &wgpu::Buffer,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("ClusterLists::write_group"),
        layout,
        entries: &entries([
            masks.as_entire_binding(),
            offsets.as_entire_binding(),
            indices.as_entire_binding(),
        ]),
    })
}

/// The cluster pass's pipelines (count, scan, fill) and the lists they fill.
pub struct ClusterPass {
    count: wgpu::ComputePipeline,
    scan: wgpu::ComputePipeline,
    fill: wgpu::ComputePipeline,
    pub(crate) lists: ClusterLists,
}

impl ClusterPass {
    /// Group 0 is the view (its culling group), group 1 the masks and the lists.
    pub fn new(device: &wgpu::Device, view: &ViewBindings, masks: &CoarseMasks) -> Self {
        let lists = ClusterLists::new(device, masks);
        let layout = pipeline_layout(
            device,
            "ClusterPass::pipeline_layout",
            &[&view.layout, &lists.write_layout],
        );
        let module = ShaderVariant::Clusters.create_module(device);
        let pipeline = |entry| {
            let label = format!("ClusterPass::{entry}");
            compute_pipeline(
                device,
                &label,
                &layout,
                &module,
                entry,
                WorkgroupMemory::Zeroed,
            )
        };
        Self {
            count: pipeline("count"),
            scan: pipeline("scan"),
            fill: pipeline("fill"),
            lists,
        }
    }
}

impl FramePass for ClusterPass {
    fn pass(&self) -> Pass {
        Pass::Clusters
    }

    fn runs(&self, frame: &FrameContext) -> bool {
        frame.plan.lists
    }

    /// Lists the lights of every froxel of the frame's grid, after binning.
    fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let lists = &self.lists;
        let froxels = froxels(frame.targets.width, frame.targets.height);
        let (x, y) = dispatch_shape((froxels as u32).div_ceil(CLUSTER_GROUP_SIZE));
        frame.compute_pass(encoder, Pass::Clusters.scope(), |pass| {
            pass.set_bind_group(0, frame.culling_view, &[]);
            pass.set_bind_group(1, &lists.write_group, &[]);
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
