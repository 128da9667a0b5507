//! Lighting pass (compute): per-tile light culling and Lambert + Phong shading into HDR.

use crate::render::shaders::ShaderVariant;
use crate::render::targets::{self, RenderTargets};
use crate::render::{storage_entry, texture_entry};

/// Tiled (culled) shading or the brute-force reference, which runs the same shader code with
/// culling compiled out: every pixel visits every light.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ShadingMode {
    #[default]
    Tiled,
    BruteForce,
}

/// Side of a screen tile in pixels. A tile of 8 or 16 is one invocation per pixel; a tile of
/// 32 is a 16x16 workgroup with 2x2 pixels per invocation (256 invocations is the WebGPU limit).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum TileSize {
    Px8,
    #[default]
    Px16,
    Px32,
}

impl TileSize {
    pub const ALL: [Self; 3] = [Self::Px8, Self::Px16, Self::Px32];

    pub fn pixels(self) -> u32 {
        match self {
            Self::Px8 => 8,
            Self::Px16 => 16,
            Self::Px32 => 32,
        }
    }

    /// Invocations per workgroup side.
    pub fn group_size(self) -> u32 {
        self.pixels().min(16)
    }

    /// 8x8-pixel cells along a tile side: pixels skip lights at this granularity.
    pub fn cells_per_side(self) -> u32 {
        self.pixels() / 8
    }

    /// Words a tile of the lighting pass's statistics takes (`STATS_WORDS` in lighting.wgsl):
    /// the list length, then a count per cell.
    pub fn stats_words(self) -> u32 {
        1 + self.cells_per_side() * self.cells_per_side()
    }

    pub fn from_pixels(pixels: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.pixels() == pixels)
    }
}

/// Pipelines and layouts of the lighting pass for one tile size.
pub struct LightingPass {
    tile: TileSize,
    tiled: wgpu::ComputePipeline,
    brute_force: wgpu::ComputePipeline,
    /// Group 0: G-buffer inputs, HDR output, per-tile counts.
    pub targets_layout: wgpu::BindGroupLayout,
    /// Group 2: the scene's light records.
    pub lights_layout: wgpu::BindGroupLayout,
}

impl LightingPass {
    pub fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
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
        let lights_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("LightingPass::lights_layout"),
            entries: &[storage_entry(0, compute, true)],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("LightingPass::pipeline_layout"),
            bind_group_layouts: &[
                Some(&targets_layout),
                Some(frame_layout),
                Some(&lights_layout),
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
            tile,
            tiled: pipeline(ShadingMode::Tiled),
            brute_force: pipeline(ShadingMode::BruteForce),
            targets_layout,
            lights_layout,
        }
    }

    pub fn tile_size(&self) -> TileSize {
        self.tile
    }

    /// The group-0 bind group for a set of targets (rebuilt on resize, never per frame).
    pub fn bind_targets(&self, device: &wgpu::Device, targets: &RenderTargets) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("LightingPass::targets"),
            layout: &self.targets_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&targets.position.view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&targets.normal.view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&targets.albedo.view),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&targets.hdr.view),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: targets.tile_stats.as_entire_binding(),
                },
            ],
        })
    }

    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        targets: &RenderTargets,
        targets_bind_group: &wgpu::BindGroup,
        frame: &wgpu::BindGroup,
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
        pass.set_bind_group(0, targets_bind_group, &[]);
        pass.set_bind_group(1, frame, &[]);
        pass.set_bind_group(2, lights, &[]);
        pass.dispatch_workgroups(targets.tiles_x, targets.tiles_y, 1);
    }
}
