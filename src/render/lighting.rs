//! Lighting pass (compute): per-tile light culling and Lambert + Phong shading into HDR.

use crate::render::clusters::ClusterLists;
use crate::render::config::{Culling, ShadingMode, TileSize};
use crate::render::frame::FrameContext;
use crate::render::layout::{entries, gbuffer_entries, storage_entry, SceneLayouts};
use crate::render::shaders::ShaderVariant;
use crate::render::targets::{self, RenderTargets};
use crate::render::timing::scope;

/// Pipelines and layouts of the lighting pass for one tile size and sample count.
pub struct LightingPass {
    /// Tiled shading, one pipeline per culling variant, in `Culling::ALL` order.
    tiled: Vec<wgpu::ComputePipeline>,
    brute_force: wgpu::ComputePipeline,
    /// Group 1: the G-buffer, HDR output, per-tile counts (group 0 is the frame, group 2
    /// the scene's lights, group 3 the binning masks).
    targets_layout: wgpu::BindGroupLayout,
    /// Group 1 over the renderer's current targets (rebuilt on resize, never per frame).
    targets_group: wgpu::BindGroup,
}

impl LightingPass {
    pub fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        scene_layouts: &SceneLayouts,
        clusters: &ClusterLists,
        targets: &RenderTargets,
        tile: TileSize,
    ) -> Self {
        let compute = wgpu::ShaderStages::COMPUTE;
        let msaa = targets.msaa;
        let [depth, normal, albedo, surface] = gbuffer_entries(0, compute, msaa);
        let targets_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("LightingPass::targets_layout"),
            entries: &[
                depth,
                normal,
                albedo,
                surface,
                wgpu::BindGroupLayoutEntry {
                    binding: 4,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::StorageTexture {
                        access: wgpu::StorageTextureAccess::WriteOnly,
                        format: targets::HDR_FORMAT,
                        view_dimension: wgpu::TextureViewDimension::D2,
                    },
                    count: None,
                },
                storage_entry(5, compute, false),
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("LightingPass::pipeline_layout"),
            bind_group_layouts: &[
                Some(frame_layout),
                Some(&targets_layout),
                Some(&scene_layouts.lights),
                Some(&clusters.read_layout),
            ],
            immediate_size: 0,
        });
        let pipeline = |mode, culling| {
            let variant = ShaderVariant::Lighting {
                tile,
                msaa,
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
        let targets_group = bind_targets(device, &targets_layout, targets);
        Self {
            tiled: Culling::ALL
                .map(|culling| pipeline(ShadingMode::Tiled, culling))
                .to_vec(),
            brute_force: pipeline(ShadingMode::BruteForce, Culling::Flat),
            targets_layout,
            targets_group,
        }
    }

    /// Binds a new set of targets (after a resize).
    pub fn resize(&mut self, device: &wgpu::Device, targets: &RenderTargets) {
        self.targets_group = bind_targets(device, &self.targets_layout, targets);
    }

    /// Culls and shades every tile of the frame, or shades every light (brute force).
    pub fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let options = frame.options;
        frame.compute_pass(encoder, scope::LIGHTING, |pass| {
            pass.set_pipeline(match options.mode {
                ShadingMode::Tiled => &self.tiled[options.culling as usize],
                ShadingMode::BruteForce => &self.brute_force,
            });
            pass.set_bind_group(0, frame.frame, &[]);
            pass.set_bind_group(1, &self.targets_group, &[]);
            pass.set_bind_group(2, frame.scene.lights_bind_group(), &[]);
            pass.set_bind_group(3, frame.clusters.read_group(), &[]);
            pass.dispatch_workgroups(frame.targets.tiles_x, frame.targets.tiles_y, 1);
        });
    }
}

fn bind_targets(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    targets: &RenderTargets,
) -> wgpu::BindGroup {
    let [depth, normal, albedo, surface] = targets.gbuffer_views();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("LightingPass::targets"),
        layout,
        entries: &entries([
            depth,
            normal,
            albedo,
            surface,
            wgpu::BindingResource::TextureView(&targets.hdr.view),
            targets.tile_stats.as_entire_binding(),
        ]),
    })
}
