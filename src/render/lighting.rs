//! Lighting pass (compute): per-tile light culling and Lambert + Phong shading into HDR.

use crate::render::config::{Culling, Msaa, ShadingMode, TileSize};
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

/// The pipelines of one shading choice: brute force, then tiled in `Culling::ALL` order.
type Pipelines = [Option<wgpu::ComputePipeline>; 1 + Culling::ALL.len()];

/// Pipelines and layouts of the lighting pass for one tile size and sample count.
pub struct LightingPass {
    /// Without and with the shadow lookup, each made at the first frame that shades so: a
    /// renderer compiles only the variants it draws with (compiling all five was most of what
    /// making a renderer cost on the CPU drivers).
    unshadowed: Pipelines,
    shadowed: Pipelines,
    layout: wgpu::PipelineLayout,
    tile: TileSize,
    msaa: Msaa,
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
        Self {
            unshadowed: Default::default(),
            shadowed: Default::default(),
            layout,
            tile,
            msaa,
            targets,
        }
    }

    /// Where a pipeline of `mode` and `culling` goes in a `Pipelines`.
    fn slot(mode: ShadingMode, culling: Culling) -> usize {
        match mode {
            ShadingMode::BruteForce => 0,
            ShadingMode::Tiled => 1 + culling as usize,
        }
    }

    /// Makes the pipeline a frame of `mode`, `culling` and `shadows` needs, unless it exists.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        mode: ShadingMode,
        culling: Culling,
        shadows: bool,
    ) {
        let pipelines = match shadows {
            false => &mut self.unshadowed,
            true => &mut self.shadowed,
        };
        let slot = &mut pipelines[Self::slot(mode, culling)];
        if slot.is_some() {
            return;
        }
        let culling = match mode {
            ShadingMode::BruteForce => Culling::Flat,
            ShadingMode::Tiled => culling,
        };
        let variant = ShaderVariant::Lighting {
            tile: self.tile,
            msaa: self.msaa,
            mode,
            culling,
            shadows,
        };
        let module = variant.create_module(device);
        // One entry point a variant (lighting.wgsl).
        let entry = match (mode, culling) {
            (ShadingMode::BruteForce, _) => "brute_force",
            (ShadingMode::Tiled, Culling::Clustered) => "clustered",
            (ShadingMode::Tiled, _) => "tiled",
        };
        // The tiled variant writes every workgroup variable before reading it; the others
        // have none.
        *slot = Some(compute_pipeline(
            device,
            &variant.label(),
            &self.layout,
            &module,
            entry,
            WorkgroupMemory::WrittenFirst,
        ));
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
        let pipelines = match frame.plan.shadows {
            false => &self.unshadowed,
            true => &self.shadowed,
        };
        let Some(pipeline) = &pipelines[Self::slot(options.mode, options.culling)] else {
            unreachable!("Renderer::render prepares the frame's lighting pipeline");
        };
        frame.compute_pass(encoder, Pass::Lighting.scope(), |pass| {
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, frame.view, &[]);
            pass.set_bind_group(1, self.targets.group(), &[]);
            pass.dispatch_workgroups(frame.targets.tiles_x, frame.targets.tiles_y, 1);
        });
    }
}
