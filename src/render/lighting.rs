//! Lighting pass (compute): per-tile light culling and Lambert + Phong shading into HDR.

use crate::render::config::{ShadingMode, TileSize};
use crate::render::layout::{entries, storage_entry, texture_entry, SceneLayouts};
use crate::render::shaders::ShaderVariant;
use crate::render::targets::{self, RenderTargets};

/// Pipelines and layouts of the lighting pass for one tile size.
pub struct LightingPass {
    tiled: wgpu::ComputePipeline,
    brute_force: wgpu::ComputePipeline,
    /// Group 1: G-buffer inputs, HDR output, per-tile counts (group 0 is the frame, group 2
    /// the scene's lights).
    targets_layout: wgpu::BindGroupLayout,
}

impl LightingPass {
    pub fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        scene_layouts: &SceneLayouts,
        tile: TileSize,
    ) -> Self {
        let compute = wgpu::ShaderStages::COMPUTE;
        let gbuffer_texture = |binding| texture_entry(binding, compute, false);
        let targets_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("LightingPass::targets_layout"),
            entries: &[
                gbuffer_texture(0),
                gbuffer_texture(1),
                gbuffer_texture(2),
                wgpu::BindGroupLayoutEntry {
                    binding: 3,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::StorageTexture {
                        access: wgpu::StorageTextureAccess::WriteOnly,
                        format: targets::HDR_FORMAT,
                        view_dimension: wgpu::TextureViewDimension::D2,
                    },
                    count: None,
                },
                storage_entry(4, compute, false),
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("LightingPass::pipeline_layout"),
            bind_group_layouts: &[
                Some(frame_layout),
                Some(&targets_layout),
                Some(&scene_layouts.lights),
            ],
            immediate_size: 0,
        });
        let pipeline = |mode| {
            let variant = ShaderVariant::Lighting { tile, mode };
            let module = variant.create_module(device);
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(&variant.label()),
                layout: Some(&layout),
                module: &module,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        Self {
            tiled: pipeline(ShadingMode::Tiled),
            brute_force: pipeline(ShadingMode::BruteForce),
            targets_layout,
        }
    }

    /// The group-1 bind group for a set of targets (rebuilt on resize, never per frame).
    pub fn bind_targets(&self, device: &wgpu::Device, targets: &RenderTargets) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("LightingPass::targets"),
            layout: &self.targets_layout,
            entries: &entries([
                wgpu::BindingResource::TextureView(&targets.position.view),
                wgpu::BindingResource::TextureView(&targets.normal.view),
                wgpu::BindingResource::TextureView(&targets.albedo.view),
                wgpu::BindingResource::TextureView(&targets.hdr.view),
                targets.tile_stats.as_entire_binding(),
            ]),
        })
    }

    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &RenderTargets,
        frame: &wgpu::BindGroup,
        targets_bind_group: &wgpu::BindGroup,
        lights: &wgpu::BindGroup,
        mode: ShadingMode,
        timestamp_writes: Option<wgpu::ComputePassTimestampWrites<'_>>,
    ) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("LightingPass"),
            timestamp_writes,
        });
        pass.set_pipeline(match mode {
            ShadingMode::Tiled => &self.tiled,
            ShadingMode::BruteForce => &self.brute_force,
        });
        pass.set_bind_group(0, frame, &[]);
        pass.set_bind_group(1, targets_bind_group, &[]);
        pass.set_bind_group(2, lights, &[]);
        pass.dispatch_workgroups(targets.tiles_x, targets.tiles_y, 1);
    }
}
