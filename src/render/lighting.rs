//! Lighting pass (compute): per-tile light culling and Lambert + Phong shading into HDR.

use crate::render::config::{Culling, ShadingMode, TileSize};
use crate::render::layout::{entries, storage_entry, texture_entry, SceneLayouts};
use crate::render::shaders::ShaderVariant;
use crate::render::targets::{self, RenderTargets};

/// Pipelines and layouts of the lighting pass for one tile size.
pub struct LightingPass {
    /// Tiled shading, one pipeline per culling variant, in `Culling::ALL` order.
    tiled: Vec<wgpu::ComputePipeline>,
    brute_force: wgpu::ComputePipeline,
    /// Group 1: G-buffer inputs, HDR output, per-tile counts (group 0 is the frame, group 2
    /// the scene's lights).
    targets_layout: wgpu::BindGroupLayout,
    /// Group 3: the light-binning masks, read.
    coarse_masks_layout: wgpu::BindGroupLayout,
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
        let coarse_masks_layout =
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("LightingPass::coarse_masks_layout"),
                entries: &[storage_entry(0, compute, true)],
            });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("LightingPass::pipeline_layout"),
            bind_group_layouts: &[
                Some(frame_layout),
                Some(&targets_layout),
                Some(&scene_layouts.lights),
                Some(&coarse_masks_layout),
            ],
            immediate_size: 0,
        });
        let pipeline = |mode, culling| {
            let variant = ShaderVariant::Lighting {
                tile,
                mode,
                culling,
            };
            let module = variant.create_module(device);
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(&variant.label()),
                layout: Some(&layout),
                module: &module,
                entry_point: Some("main"),
                // The shader writes every workgroup variable before reading it; the implicit
                // zeroing cost SwiftShader more than the rest of an empty frame's pass.
                compilation_options: wgpu::PipelineCompilationOptions {
                    zero_initialize_workgroup_memory: false,
                    ..Default::default()
                },
                cache: None,
            })
        };
        Self {
            tiled: Culling::ALL
                .map(|culling| pipeline(ShadingMode::Tiled, culling))
                .to_vec(),
            brute_force: pipeline(ShadingMode::BruteForce, Culling::Flat),
            targets_layout,
            coarse_masks_layout,
        }
    }

    /// The layout of group 3, which the binning pass's masks are bound with.
    pub fn coarse_masks_layout(&self) -> &wgpu::BindGroupLayout {
        &self.coarse_masks_layout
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
        coarse_masks: &wgpu::BindGroup,
        mode: ShadingMode,
        culling: Culling,
        timestamp_writes: Option<wgpu::ComputePassTimestampWrites<'_>>,
    ) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("LightingPass"),
            timestamp_writes,
        });
        pass.set_pipeline(match mode {
            ShadingMode::Tiled => &self.tiled[culling as usize],
            ShadingMode::BruteForce => &self.brute_force,
        });
        pass.set_bind_group(0, frame, &[]);
        pass.set_bind_group(1, targets_bind_group, &[]);
        pass.set_bind_group(2, lights, &[]);
        pass.set_bind_group(3, coarse_masks, &[]);
        pass.dispatch_workgroups(targets.tiles_x, targets.tiles_y, 1);
    }
}
