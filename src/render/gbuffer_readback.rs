//! G-buffer readback (compute): every sample of the G-buffer into a buffer, with world
//! positions rebuilt from depth as the lighting pass rebuilds them, for tests and the CPU
//! reference. Not part of a frame; multisampled textures cannot be copied out directly.

use crate::error::Result;
use crate::render::layout::{entries, gbuffer_entries, storage_entry};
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
            entries: &[storage_entry(0, compute, false)],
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
    /// uniforms in `frame` (those of the frame that drew it).
    pub fn read(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &wgpu::BindGroup,
        targets: &RenderTargets,
    ) -> Result<GBufferImage> {
        let samples = targets.msaa.samples();
        let records = targets.width as usize * targets.height as usize * samples as usize;
        let output = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("GBufferReadback::output"),
            size: (records * FLOATS_PER_SAMPLE * 4) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let targets_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("GBufferReadback::targets"),
            layout: &self.targets_layout,
            entries: &entries(targets.gbuffer_views()),
        });
        let output_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("GBufferReadback::output"),
            layout: &self.output_layout,
            entries: &entries([output.as_entire_binding()]),
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, frame, &[]);
            pass.set_bind_group(1, &targets_group, &[]);
            pass.set_bind_group(2, &output_group, &[]);
            pass.dispatch_workgroups(targets.width.div_ceil(8), targets.height.div_ceil(8), 1);
        }
        queue.submit([encoder.finish()]);
        let floats: Vec<[f32; 4]> =
            bytemuck::pod_collect_to_vec(&readback::read_buffer(device, queue, &output)?);
        let field = |k: usize| floats.iter().skip(k).step_by(4).copied().collect();
        Ok(GBufferImage {
            width: targets.width,
            height: targets.height,
            samples,
            position: field(0),
            normal: field(1),
            albedo: field(2),
            surface_depth: floats.iter().skip(3).step_by(4).map(|v| v[0]).collect(),
        })
    }
}
