//! G-buffer readback (compute): every sample of the G-buffer into a buffer, with world
//! positions rebuilt from depth as the lighting pass rebuilds them, for tests and the CPU
//! reference. Not part of a frame; multisampled textures cannot be copied out directly.

use wgpu::util::DeviceExt;

use crate::error::{Error, Result};
use crate::render::layout::{entries, gbuffer_entries, storage_entry};
use crate::render::limits::storage_limit;
use crate::render::readback::{self, GBufferImage};
use crate::render::shaders::ShaderVariant;
use crate::render::targets::RenderTargets;

/// Floats a sample takes in the copy: four vec4s (see gbuffer_readback.wgsl).
const FLOATS_PER_SAMPLE: usize = 16;

pub struct GBufferReadback {
    pipeline: wgpu::ComputePipeline,
    targets_layout: wgpu::BindGroupLayout,
    output_layout: wgpu::BindGroupLayout,
}

impl GBufferReadback {
    /// For G-buffers of `targets`' sample count; group 0 is the frame (the camera that drew it).
    pub fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        targets: &RenderTargets,
    ) -> Self {
        let compute = wgpu::ShaderStages::COMPUTE;
        let targets_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("GBufferReadback::targets_layout"),
            entries: &gbuffer_entries(0, compute, targets.msaa),
        });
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
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("GBufferReadback::pipeline_layout"),
            bind_group_layouts: &[
                Some(frame_layout),
                Some(&targets_layout),
                Some(&output_layout),
            ],
            immediate_size: 0,
        });
        let variant = ShaderVariant::GBufferReadback { msaa: targets.msaa };
        let module = variant.create_module(device);
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(&variant.label()),
            layout: Some(&layout),
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        Self {
            pipeline,
            targets_layout,
            output_layout,
        }
    }

    /// Every sample of `targets`' G-buffer as the lighting pass reads it, under the frame
    /// uniforms in `frame` (those of the frame that drew it). Copied out in bands of rows that
    /// each fit one storage binding.
    pub fn read(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &wgpu::BindGroup,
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
        let targets_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("GBufferReadback::targets"),
            layout: &self.targets_layout,
            entries: &entries(targets.gbuffer_views()),
        });
        let records = width * height * samples as usize;
        let mut image = GBufferImage {
            width: targets.width,
            height: targets.height,
            samples,
            position: vec![[0.0; 4]; records],
            normal: vec![[0.0; 4]; records],
            albedo: vec![[0.0; 4]; records],
            surface_depth: vec![0.0; records],
        };
        for first in (0..height).step_by(band_rows) {
            let rows = band_rows.min(height - first);
            let floats =
                self.read_band(device, queue, frame, &targets_group, targets, first, rows)?;
            // Band record (s * rows + y) * width + x is image record (s * height + first + y)
            // * width + x.
            for (i, record) in floats.chunks_exact(4).enumerate() {
                let (s, within) = (i / (rows * width), i % (rows * width));
                let to = (s * height + first) * width + within;
                image.position[to] = record[0];
                image.normal[to] = record[1];
                image.albedo[to] = record[2];
                image.surface_depth[to] = record[3][0];
            }
        }
        Ok(image)
    }

    #[allow(clippy::too_many_arguments)]
    fn read_band(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &wgpu::BindGroup,
        targets_group: &wgpu::BindGroup,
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
            pass.set_bind_group(0, frame, &[]);
            pass.set_bind_group(1, targets_group, &[]);
            pass.set_bind_group(2, &output_group, &[]);
            pass.dispatch_workgroups(targets.width.div_ceil(8), (rows as u32).div_ceil(8), 1);
        }
        queue.submit([encoder.finish()]);
        Ok(bytemuck::pod_collect_to_vec(&readback::read_buffer(
            device, queue, &output,
        )?))
    }
}
