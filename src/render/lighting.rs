//! Lighting pass (compute): per-tile light culling and shading into HDR, one pipeline for
//! every tile or one per tile class.

use std::collections::HashMap;

use crate::render::config::{ClassList, Culling, Msaa, RenderOptions, ShadingMode, TileSize};
use crate::render::frame::{FrameContext, FramePass, FramePlan};
use crate::render::pipelines::{compute_pipeline, pipeline_layout, WorkgroupMemory};
use crate::render::shaders::ShaderVariant;
use crate::render::targets::{RenderTargets, TargetBinding, TargetsGroup};
use crate::render::timing::{list_scope, Pass};
use crate::render::view::ViewBindings;

/// What the lighting pass binds of the targets (group 1): it reads the G-buffer and the tile
/// class lists and writes the HDR image and the tile statistics.
const TARGETS: &[TargetBinding] = &[
    TargetBinding::GBuffer,
    TargetBinding::HdrOutput,
    TargetBinding::TileStats { writable: true },
    TargetBinding::ClassLists { writable: false },
];

/// A lighting pipeline's choices: shading mode, culling (brute force: `Flat`), the shadow
/// lookup, and the list of classed tiles it shades (None: every tile).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct PipelineKey {
    mode: ShadingMode,
    culling: Culling,
    shadows: bool,
    class: Option<ClassList>,
}

/// Pipelines and layouts of the lighting pass for one tile size and sample count.
pub struct LightingPass {
    /// Each made at the first frame that shades with it: a renderer compiles only the variants
    /// it draws with (compiling them all was most of what making a renderer cost on the CPU
    /// drivers).
    pipelines: HashMap<PipelineKey, wgpu::ComputePipeline>,
    layout: wgpu::PipelineLayout,
    tile: TileSize,
    msaa: Msaa,
    /// Group 1: the G-buffer, the HDR output, the per-tile counts and the class lists (group 0
    /// is the view).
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
            pipelines: HashMap::new(),
            layout,
            tile,
            msaa,
            targets,
        }
    }

    /// The pipelines a frame of `options` and `plan` dispatches, in order: one for every tile,
    /// or one a list of classed tiles its sample count fills; with shadow views, a second
    /// one a lit list, with the lookup, over its tiles that a light with views may reach.
    fn keys(&self, options: &RenderOptions, plan: FramePlan) -> Vec<PipelineKey> {
        let key = |shadows, class| PipelineKey {
            mode: options.mode,
            culling: match options.mode {
                ShadingMode::BruteForce => Culling::Flat,
                ShadingMode::Tiled => options.culling,
            },
            shadows,
            class,
        };
        if plan.classes {
            let shadowed = plan.shadows.then_some(true);
            ClassList::of(self.msaa)
                .flat_map(|c| {
                    let lit = c != ClassList::Ambient;
                    let halves = std::iter::once(false).chain(shadowed.filter(|_| lit));
                    halves.map(move |shadows| key(shadows, Some(c)))
                })
                .collect()
        } else {
            vec![key(plan.shadows, None)]
        }
    }

    /// Makes the pipelines a frame of `options` and `plan` needs, unless they exist.
    pub fn prepare(&mut self, device: &wgpu::Device, options: &RenderOptions, plan: FramePlan) {
        for key in self.keys(options, plan) {
            if self.pipelines.contains_key(&key) {
                continue;
            }
            let variant = ShaderVariant::Lighting {
                tile: self.tile,
                msaa: self.msaa,
                mode: key.mode,
                culling: key.culling,
                shadows: key.shadows,
                class: key.class,
            };
            let module = variant.create_module(device);
            // The entry point (lighting.wgsl): culling into a shared list only where a tile
            // holds many lights and the variant culls so.
            let many = !matches!(key.class, Some(ClassList::PerPixel | ClassList::Ambient));
            let entry = match (key.mode, key.culling) {
                (ShadingMode::BruteForce, _) => "brute_force",
                (ShadingMode::Tiled, Culling::Clustered) => "per_pixel",
                (ShadingMode::Tiled, _) if many => "tiled",
                (ShadingMode::Tiled, _) => "per_pixel",
            };
            // The tiled entry point writes every workgroup variable before reading it; the
            // others have none.
            let pipeline = compute_pipeline(
                device,
                &variant.label(),
                &self.layout,
                &module,
                entry,
                WorkgroupMemory::WrittenFirst,
            );
            self.pipelines.insert(key, pipeline);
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

    /// Culls and shades every tile of the frame, or shades every light (brute force); a
    /// classed frame, each list of classed tiles with its own pipeline.
    fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let options = frame.options;
        let per_pixel = options.mode == ShadingMode::Tiled && options.culling == Culling::Clustered;
        if per_pixel || frame.plan.classes {
            // The per-pixel entry point raises the statistics to its longest lists.
            encoder.clear_buffer(&frame.targets.tile_stats, 0, None);
        }
        // A classed frame times each list in a GPU pass of its own (`list_scope`).
        for key in self.keys(options, frame.plan) {
            let Some(pipeline) = self.pipelines.get(&key) else {
                unreachable!("Renderer::render prepares the frame's lighting pipelines");
            };
            let scope = key
                .class
                .map_or_else(|| Pass::Lighting.scope().to_string(), list_scope);
            frame.compute_pass(encoder, &scope, |pass| {
                pass.set_bind_group(0, frame.view, &[]);
                pass.set_bind_group(1, self.targets.group(), &[]);
                pass.set_pipeline(pipeline);
                match key.class {
                    None => {
                        pass.dispatch_workgroups(frame.targets.tiles_x, frame.targets.tiles_y, 1)
                    }
                    Some(list) => {
                        let offset = 12 * u64::from(list.slot(key.shadows));
                        pass.dispatch_workgroups_indirect(&frame.targets.class_arguments, offset);
                    }
                }
            });
        }
    }
}
