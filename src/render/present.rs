//! Present pass: exposure, tonemap and sRGB encoding into a surface or offscreen texture, or
//! one of the debug views.

use crate::render::config::{DebugView, TileSize};
use crate::render::frame::{FrameContext, FramePass};
use crate::render::pipelines::{fullscreen_pipeline, pipeline_layout};
use crate::render::shaders::ShaderVariant;
use crate::render::targets::{RenderTargets, TargetBinding, TargetsGroup};
use crate::render::timing::Pass;
use crate::render::view::ViewBindings;

/// What the present pass reads of the targets (group 1): the G-buffer and the tile
/// statistics for the debug views, and the HDR image.
const TARGETS: &[TargetBinding] = &[
    TargetBinding::GBuffer,
    TargetBinding::HdrImage,
    TargetBinding::TileStats { writable: false },
];

/// Pipelines of the present pass for one output format: the lit image, and the debug views.
/// Two pipelines, not a branch: devices that run both sides of a branch (SwiftShader) paid
/// for the debug views in every lit frame, three times the cost of the pass.
pub struct PresentPass {
    lit: wgpu::RenderPipeline,
    debug: wgpu::RenderPipeline,
    /// Group 1: the G-buffer, the HDR image and the tile statistics (group 0 is the view).
    targets: TargetsGroup,
}

impl PresentPass {
    /// For views of `format`, reading the statistics of lighting tiles of `tile`.
    pub fn new(
        device: &wgpu::Device,
        view: &ViewBindings,
        targets: &RenderTargets,
        format: wgpu::TextureFormat,
        tile: TileSize,
    ) -> Self {
        let msaa = targets.msaa;
        let targets = TargetsGroup::new(
            device,
            "PresentPass::targets",
            wgpu::ShaderStages::FRAGMENT,
            TARGETS,
            targets,
        );
        let layout = pipeline_layout(
            device,
            "PresentPass::pipeline_layout",
            &[&view.layout, &targets.layout],
        );
        let pipeline = |debug_views| {
            // A format that is not sRGB stores what the shader writes: encode in the shader.
            let variant = ShaderVariant::Present {
                tile,
                msaa,
                encode_srgb: !format.is_srgb(),
                debug_views,
            };
            let module = variant.create_module(device);
            fullscreen_pipeline(
                device,
                &variant.label(),
                &layout,
                &module,
                "fs_main",
                format.into(),
            )
        };
        Self {
            lit: pipeline(false),
            debug: pipeline(true),
            targets,
        }
    }

    /// Binds a new set of targets (after a resize).
    pub fn resize(&mut self, device: &wgpu::Device, targets: &RenderTargets) {
        self.targets.resize(device, targets);
    }
}

impl FramePass for PresentPass {
    fn pass(&self) -> Pass {
        Pass::Present
    }

    /// Draws the lit image, or the frame's debug view, into the frame's output.
    fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let desc = wgpu::RenderPassDescriptor {
            label: Some(Pass::Present.scope()),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: frame.output,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        };
        frame.render_pass(encoder, desc, |pass| {
            pass.set_pipeline(if frame.options.debug_view == DebugView::Lit {
                &self.lit
            } else {
                &self.debug
            });
            pass.set_bind_group(0, frame.view, &[]);
            pass.set_bind_group(1, self.targets.group(), &[]);
            pass.draw(0..3, 0..1);
        });
    }
}
