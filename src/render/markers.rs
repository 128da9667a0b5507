//! Light-marker pass: a small camera-facing disc at every point and spot light, depth-tested
//! against the G-buffer's depth and added into the HDR image before the present pass, with one
//! instanced draw however many lights there are. Off by default; off, the image is untouched.

use crate::render::frame::FrameContext;
use crate::render::layout::SceneLayouts;
use crate::render::shaders::ShaderVariant;
use crate::render::targets;
use crate::render::timing::scope;

pub struct MarkerPass {
    pipeline: wgpu::RenderPipeline,
}

impl MarkerPass {
    /// Group 0 is the frame, group 1 the scene's lights.
    pub fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        scene_layouts: &SceneLayouts,
    ) -> Self {
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("MarkerPass::pipeline_layout"),
            bind_group_layouts: &[Some(frame_layout), Some(&scene_layouts.lights)],
            immediate_size: 0,
        });
        let module = ShaderVariant::Markers.create_module(device);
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
            // Hidden behind geometry; markers do not hide each other.
            depth_stencil: Some(wgpu::DepthStencilState {
                format: targets::DEPTH_FORMAT,
                depth_write_enabled: Some(false),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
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
                    write_mask: wgpu::ColorWrites::COLOR,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self { pipeline }
    }

    /// Adds a marker for every light of the scene into the HDR image.
    pub fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let targets = frame.targets;
        let desc = wgpu::RenderPassDescriptor {
            label: Some(scope::MARKERS),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &targets.hdr.view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth.view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        };
        frame.render_pass(encoder, desc, |pass| {
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, frame.frame, &[]);
            pass.set_bind_group(1, frame.scene.lights_bind_group(), &[]);
            pass.draw(0..6, 0..frame.scene.light_count());
        });
    }
}
