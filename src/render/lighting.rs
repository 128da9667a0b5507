//! Lighting pass (compute): per-tile light culling and Lambert + Phong shading into HDR.

use crate::render::config::{Culling, ShadingMode, TileSize};
use crate::render::frame::{FrameContext, FramePass};
use crate::render::pipelines::{compute_pipeline, pipeline_layout, WorkgroupMemory};
use crate::render::shaders::ShaderVariant;
use crate::render::targets::{RenderTargets, TargetBinding, TargetsGroup};
use crate::render::timing::Pass;
use crate::render::view::ViewBindings;

/// What the lighting pass binds of the targets (group 1): it reads the G-buffer and writes the
/// HDR image and the tile statistics.
const TARGETS: &[TargetBinding] = &[
    TargetBinding::GBuffer,
    TargetBinding::HdrOutput,
    TargetBinding::TileStats { writable: true },
];

/// Pipelines and layouts of the lighting pass for one tile size and sample count.
pub struct LightingPass {
    /// Tiled shading, one pipeline per culling variant, in `Culling::ALL` order.
    tiled: Vec<wgpu::ComputePipeline>,
    brute_force: wgpu::ComputePipeline,
    /// Group 1: the G-buffer, the HDR output and the per-tile counts (group 0 is the view).
    targets: TargetsGroup,
}

impl LightingPass {
    pub fn new(
        device: &wgpu::Device,
        view: &ViewBindings,
        targets: &RenderTargets,
        tile: TileSize,
    ) -> Self {
        let msaa = targets.msaa;
        let targets = TargetsGroup::new(
            device,
            "LightingPass::targets",
            wgpu::ShaderStages::COMPUTE,
            TARGETS,
            targets,
        );
        let layout = pipeline_layout(
            device,
            "LightingPass::pipeline_layout",
            &[&view.layout, &targets.layout],
        );
        let pipeline = |mode, culling| {
            let variant = ShaderVariant::Lighting {
                tile,
                msaa,
                mode,
                culling,
            };
            let module = variant.create_module(device);
            // One entry point a variant (lighting.wgsl).
            let entry = match (mode, culling) {
                (ShadingMode::BruteForce, _) => "brute_force",
                (ShadingMode::Tiled, Culling::Clustered) => "clustered",
                (ShadingMode::Tiled, _) => "tiled",
            };
            // The tiled variant writes every workgroup variable before reading it; the
            // others have none.
            compute_pipeline(
                device,
                &variant.label(),
                &layout,
                &module,
                entry,
                WorkgroupMemory::WrittenFirst,
            )
        };
        Self {
            tiled: Culling::ALL
                .map(|culling| pipeline(ShadingMode::Tiled, culling))
                .to_vec(),
            brute_force: pipeline(ShadingMode::BruteForce, Culling::Flat),
            targets,
        }
    }

    /// Binds a new set of targets (after a resize).
    pub fn resize(&mut self, device: &wgpu::Device, targets: &RenderTargets) {
        self.targets.resize(device, targets);
    }
}

impl FramePass for LightingPass {
    fn pass(&self) -> Pass {
        Pass::Lighting
    }

    /// Culls and shades every tile of the frame, or shades every light (brute force).
    fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let options = frame.options;
        if options.mode == ShadingMode::Tiled && options.culling == Culling::Clustered {
            // The clustered variant raises the statistics to its longest lists.
            encoder.clear_buffer(&frame.targets.tile_stats, 0, None);
        }
        frame.compute_pass(encoder, Pass::Lighting.scope(), |pass| {
            pass.set_pipeline(match options.mode {
                ShadingMode::Tiled => &self.tiled[options.culling as usize],
                ShadingMode::BruteForce => &self.brute_force,
            });
            pass.set_bind_group(0, frame.view, &[]);
            pass.set_bind_group(1, self.targets.group(), &[]);
            pass.dispatch_workgroups(frame.targets.tiles_x, frame.targets.tiles_y, 1);
        });
    }
}
