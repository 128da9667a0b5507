//! Light-marker pass: a small camera-facing disc at every point and spot light, depth-tested
//! against every sample of the G-buffer's depth and added into the HDR image before the
//! present pass, with one instanced draw however many lights there are. Off by default; off,
//! the image is untouched.

use crate::render::frame::{FrameContext, FramePass};
use crate::render::pipelines::pipeline_layout;
use crate::render::shaders::ShaderVariant;
use crate::render::targets::{self, RenderTargets, TargetBinding, TargetsGroup};
use crate::render::timing::Pass;
use crate::render::view::ViewBindings;

pub struct MarkerPass {
    pipeline: wgpu::RenderPipeline,
    /// Group 1: the G-buffer, whose depth the shader tests against.
    targets: TargetsGroup,
}

impl MarkerPass {
    /// Group 0 is the view (the lights), group 1 the G-buffer.
    pub fn new(device: &wgpu::Device, view: &ViewBindings, targets: &RenderTargets) -> Self {
        let msaa = targets.msaa;
        let targets = TargetsGroup::new(
            device,
            "MarkerPass::targets",
            wgpu::ShaderStages::FRAGMENT,
            &[TargetBinding::GBuffer],
            targets,
        );
        let layout = pipeline_layout(
            device,
            "MarkerPass::pipeline_layout",
            &[&view.layout, &targets.layout],
        );
        let module = ShaderVariant::Markers { msaa }.create_module(device);
        // Additive: markers add light, as the lights themselves do.
        let add = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::One,
            dst_factor: wgpu::BlendFactor::One,
            operation: wgpu::BlendOperation::Add,
        };
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("MarkerPass::pipeline"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            // Hidden behind geometry by the shader's own test; markers do not hide each other.
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: targets::HDR_FORMAT,
                    blend: Some(wgpu::BlendState {
                        color: add,
                        alpha: add,
                    }),
                    // The alpha channel holds the samples the lighting pass shaded.
                    write_mask: wgpu::ColorWrites::COLOR,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self { pipeline, targets }
    }

    /// Binds a new set of targets (after a resize).
    pub fn resize(&mut self, device: &wgpu::Device, targets: &RenderTargets) {
        self.targets.resize(device, targets);
    }
}

impl FramePass for MarkerPass {
    fn pass(&self) -> Pass {
        Pass::Markers
    }

    fn runs(&self, frame: &FrameContext) -> bool {
        frame.options.show_lights && frame.scene.light_count() > 0
    }

    /// Adds a marker for every light of the scene into the HDR image.
    fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let desc = wgpu::RenderPassDescriptor {
            label: Some(Pass::Markers.scope()),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &frame.targets.hdr.view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        };
        frame.render_pass(encoder, desc, |pass| {
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, frame.view, &[]);
            pass.set_bind_group(1, self.targets.group(), &[]);
            pass.draw(0..6, 0..frame.scene.light_count());
        });
    }
}
