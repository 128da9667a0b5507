//! G-buffer readback (compute): every sample of the G-buffer into a buffer, with world
//! positions rebuilt from depth as the lighting pass rebuilds an edge sample's, for tests and
//! the CPU reference. Not part of a frame; multisampled textures cannot be copied out directly.

use wgpu::util::DeviceExt;

use crate::error::{Error, Result};
use crate::render::constants::{READBACK_GROUP_SIZE, READBACK_VEC4S_PER_SAMPLE};
use crate::render::layout::{entries, storage_entry};
use crate::render::limits::storage_limit;
use crate::render::pipelines::{compute_pipeline, pipeline_layout, WorkgroupMemory};
use crate::render::readback::{self, GBufferImage};
use crate::render::shaders::ShaderVariant;
use crate::render::targets::{RenderTargets, TargetBinding, TargetsGroup};
use crate::render::view::ViewBindings;

/// Floats a sample takes in the copy.
const FLOATS_PER_SAMPLE: usize = READBACK_VEC4S_PER_SAMPLE as usize * 4;

pub struct GBufferReadback {
    pipeline: wgpu::ComputePipeline,
    /// Group 1: the G-buffer.
    targets: TargetsGroup,
    output_layout: wgpu::BindGroupLayout,
}

impl GBufferReadback {
    /// For G-buffers of `targets`' sample count; group 0 is the view (the camera that drew
    /// the G-buffer).
    pub fn new(device: &wgpu::Device, view: &ViewBindings, targets: &RenderTargets) -> Self {
        let compute = wgpu::ShaderStages::COMPUTE;
        let msaa = targets.msaa;
        let targets = TargetsGroup::new(
            device,
            "GBufferReadback::targets",
            compute,
            &[TargetBinding::GBuffer],
            targets,
        );
        let output_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("GBufferReadback::output_layout"),
            entries: &[
                storage_entry(0, compute, false),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: compute,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
            ],
        });
        let layout = pipeline_layout(
            device,
            "GBufferReadback::pipeline_layout",
            &[&view.layout, &targets.layout, &output_layout],
        );
        let variant = ShaderVariant::GBufferReadback { msaa };
        let module = variant.create_module(device);
        let pipeline = compute_pipeline(
            device,
            &variant.label(),
            &layout,
            &module,
            "main",
            WorkgroupMemory::Zeroed,
        );
        Self {
            pipeline,
            targets,
            output_layout,
        }
    }

    /// Binds a new set of targets (after a resize).
    pub fn resize(&mut self, device: &wgpu::Device, targets: &RenderTargets) {
        self.targets.resize(device, targets);
    }

    /// Every sample of `targets`' G-buffer as the lighting pass reads it, under the view group
    /// `view` (that of the frame that drew it). Copied out in bands of rows that
    /// each fit one storage binding.
    pub fn read(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: &wgpu::BindGroup,
        targets: &RenderTargets,
    ) -> Result<GBufferImage> {
        let samples = targets.msaa.samples();
        let (width, height) = (targets.width as usize, targets.height as usize);
        let row_bytes = (width * samples as usize * FLOATS_PER_SAMPLE * 4) as u64;
        let limit = storage_limit(device);
        if row_bytes > limit {
            return Err(Error::ExceedsDevice {
                what: format!("one row of a {width}-pixel G-buffer read back"),
                size: row_bytes,
                limit,
                unit: "bytes",
            });
        }
        let band_rows = ((limit / row_bytes) as usize).min(height);
        let records = width * height * samples as usize;
        let mut image = GBufferImage {
            width: targets.width,
            height: targets.height,
            samples,
            position: vec![[0.0; 4]; records],
            normal: vec![[0.0; 4]; records],
            albedo: vec![[0.0; 4]; records],
            emission: vec![[0.0; 4]; records],
            surface_depth: vec![0.0; records],
        };
        for first in (0..height).step_by(band_rows) {
            let rows = band_rows.min(height - first);
            let floats = self.read_band(device, queue, view, targets, first, rows)?;
            // Band record (s * rows + y) * width + x is image record (s * height + first + y)
            // * width + x.
            for (i, record) in floats
                .chunks_exact(READBACK_VEC4S_PER_SAMPLE as usize)
                .enumerate()
            {
                let (s, within) = (i / (rows * width), i % (rows * width));
                let to = (s * height + first) * width + within;
                image.position[to] = record[0];
                image.normal[to] = record[1];
                image.albedo[to] = record[2];
                image.surface_depth[to] = record[3][0];
                image.emission[to] = record[4];
            }
        }
        Ok(image)
    }

    fn read_band(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: &wgpu::BindGroup,
        targets: &RenderTargets,
        first: usize,
        rows: usize,
    ) -> Result<Vec<[f32; 4]>> {
        let records = targets.width as usize * rows * targets.msaa.samples() as usize;
        let output = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("GBufferReadback::output"),
            size: (records * FLOATS_PER_SAMPLE * 4) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let band = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("GBufferReadback::band"),
            contents: bytemuck::cast_slice(&[first as u32, rows as u32, 0, 0]),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let output_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("GBufferReadback::output"),
            layout: &self.output_layout,
            entries: &entries([output.as_entire_binding(), band.as_entire_binding()]),
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, view, &[]);
            pass.set_bind_group(1, self.targets.group(), &[]);
            pass.set_bind_group(2, &output_group, &[]);
            pass.dispatch_workgroups(
                targets.width.div_ceil(READBACK_GROUP_SIZE),
                (rows as u32).div_ceil(READBACK_GROUP_SIZE),
                1,
            );
        }
        queue.submit([encoder.finish()]);
        Ok(bytemuck::pod_collect_to_vec(&readback::read_buffer(
            device, queue, &output,
        )?))
    }
}
