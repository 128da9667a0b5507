//! Tile classification pass (compute): sorts the frame's tiles by their class (`TileClass`)
//! into the lists the lighting pass dispatches its pipelines over, and writes each list's
//! indirect dispatch.

use crate::render::config::{ClassList, Msaa, TileSize};
use crate::render::constants::CLASSIFY_GROUP_SIZE;
use crate::render::frame::{FrameContext, FramePass};
use crate::render::pipelines::{compute_pipeline, pipeline_layout, WorkgroupMemory};
use crate::render::shaders::ShaderVariant;
use crate::render::targets::{RenderTargets, TargetBinding, TargetsGroup};
use crate::render::timing::Pass;
use crate::render::view::ViewBindings;

/// What the classification binds of the targets (group 1): it reads the G-buffer and writes
/// the class lists and their dispatch arguments.
const TARGETS: &[TargetBinding] = &[
    TargetBinding::GBuffer,
    TargetBinding::ClassLists { writable: true },
    TargetBinding::ClassArguments,
];

/// The classification's three steps and its group of targets.
pub struct ClassifyPass {
    bound_tiles: wgpu::ComputePipeline,
    classify: wgpu::ComputePipeline,
    write_arguments: wgpu::ComputePipeline,
    targets: TargetsGroup,
}

impl ClassifyPass {
    pub fn new(
        device: &wgpu::Device,
        view: &ViewBindings,
        targets: &RenderTargets,
        tile: TileSize,
    ) -> Self {
        let msaa: Msaa = targets.msaa;
        let targets = TargetsGroup::new(
            device,
            "ClassifyPass::targets",
            wgpu::ShaderStages::COMPUTE,
            TARGETS,
            targets,
        );
        let layout = pipeline_layout(
            device,
            "ClassifyPass::pipeline_layout",
            &[&view.layout, &targets.layout],
        );
        let variant = ShaderVariant::Classify { tile, msaa };
        let module = variant.create_module(device);
        // No step has workgroup memory.
        let pipeline = |entry| {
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
            bound_tiles: pipeline("bound_tiles"),
            classify: pipeline("classify"),
            write_arguments: pipeline("write_arguments"),
            targets,
        }
    }

    /// Binds a new set of targets (after a resize).
    pub fn resize(&mut self, device: &wgpu::Device, targets: &RenderTargets) {
        self.targets.resize(device, targets);
    }
}

impl FramePass for ClassifyPass {
    fn pass(&self) -> Pass {
        Pass::Classify
    }

    fn runs(&self, frame: &FrameContext) -> bool {
        frame.plan.classes
    }

    /// Empties the lists' counts and the tiles' bounds, bounds each tile (an invocation a
    /// pixel column), classes each (an invocation a tile), then writes the dispatches.
    fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let targets = frame.targets;
        let counts = 4 * ClassList::SLOTS as u64;
        let bounds = targets.tile_bounds_bytes();
        encoder.clear_buffer(&targets.class_lists, 0, Some(counts));
        encoder.clear_buffer(
            &targets.class_lists,
            bounds.start,
            Some(bounds.end - bounds.start),
        );
        let group = u64::from(CLASSIFY_GROUP_SIZE);
        let tiles = u64::from(targets.tiles_x * targets.tiles_y);
        frame.compute_pass(encoder, Pass::Classify.scope(), |pass| {
            pass.set_bind_group(0, frame.view, &[]);
            pass.set_bind_group(1, self.targets.group(), &[]);
            pass.set_pipeline(&self.bound_tiles);
            pass.dispatch_workgroups(
                targets.width.div_ceil(CLASSIFY_GROUP_SIZE),
                targets.tiles_y,
                1,
            );
            pass.set_pipeline(&self.classify);
            pass.dispatch_workgroups(tiles.div_ceil(group) as u32, 1, 1);
            pass.set_pipeline(&self.write_arguments);
            pass.dispatch_workgroups(1, 1, 1);
        });
    }
}
