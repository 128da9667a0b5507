//! Light-marker pass: a small camera-facing disc at every point and spot light, depth-tested
//! against every sample of the G-buffer's depth and added into the HDR image before the
//! present pass, with one instanced draw however many lights there are. Off by default; off,
//! the image is untouched.

use crate::render::frame::FrameContext;
use crate::render::layout::{entries, gbuffer_entries, SceneLayouts};
use crate::render::shaders::ShaderVariant;
use crate::render::targets::{self, RenderTargets};
use crate::render::timing::scope;

pub struct MarkerPass {
    pipeline: wgpu::RenderPipeline,
    /// Group 1: the G-buffer, whose depth the shader tests against (rebuilt on resize).
    targets_layout: wgpu::BindGroupLayout,
    targets_group: wgpu::BindGroup,
}

impl MarkerPass {
    /// Group 0 is the frame, group 1 the G-buffer, group 2 the scene's lights.
    pub fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        scene_layouts: &SceneLayouts,
        targets: &RenderTargets,
    ) -> Self {
        let targets_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("MarkerPass::targets_layout"),
            entries: &gbuffer_entries(0, wgpu::ShaderStages::FRAGMENT, targets.msaa),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("MarkerPass::pipeline_layout"),
            bind_group_layouts: &[
                Some(frame_layout),
                Some(&targets_layout),
                Some(&scene_layouts.lights),
            ],
            immediate_size: 0,
        });
        let module = ShaderVariant::Markers { msaa: targets.msaa }.create_module(device);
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
        let targets_group = bind_targets(device, &targets_layout, targets);
        Self {
            pipeline,
            targets_layout,
            targets_group,
        }
    }

    /// Binds a new set of targets (after a resize).
    pub fn resize(&mut self, device: &wgpu::Device, targets: &RenderTargets) {
        self.targets_group = bind_targets(device, &self.targets_layout, targets);
    }

    /// Adds a marker for every light of the scene into the HDR image.
    pub fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let desc = wgpu::RenderPassDescriptor {
            label: Some(scope::MARKERS),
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
            pass.set_bind_group(0, frame.frame, &[]);
            pass.set_bind_group(1, &self.targets_group, &[]);
            pass.set_bind_group(2, frame.scene.lights_bind_group(), &[]);
            pass.draw(0..6, 0..frame.scene.light_count());
        });
    }
}

fn bind_targets(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    targets: &RenderTargets,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("MarkerPass::targets"),
        layout,
        entries: &entries(targets.gbuffer_views()),
    })
}
