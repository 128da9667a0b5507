//! G-buffer pass: rasterises the scene into depth, normal, material and surface targets, at
//! one or four samples a pixel.

use crate::render::config::Msaa;
use crate::render::frame::{FrameContext, FramePass};
use crate::render::gpu_data::Vertex;
use crate::render::layout::SceneLayouts;
use crate::render::pipelines::pipeline_layout;
use crate::render::shaders::ShaderVariant;
use crate::render::targets;
use crate::render::timing::Pass;
use crate::render::view::ViewBindings;

/// The pipeline and layouts of the G-buffer pass (long-lived; per-frame data lives elsewhere).
pub struct GBufferPass {
    pipeline: wgpu::RenderPipeline,
}

impl GBufferPass {
    /// Group 0 is the view, groups 1 and 2 a scene's instances and each material.
    pub fn new(
        device: &wgpu::Device,
        view: &ViewBindings,
        scene_layouts: &SceneLayouts,
        msaa: Msaa,
    ) -> Self {
        let layout = pipeline_layout(
            device,
            "GBufferPass::pipeline_layout",
            &[
                &view.layout,
                &scene_layouts.instances,
                &scene_layouts.material,
            ],
        );
        let module = ShaderVariant::GBuffer.create_module(device);
        let color = |format| {
            Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })
        };
        let targets: Vec<_> = targets::GBUFFER_PLANES[1..]
            .iter()
            .map(|plane| color(plane.format))
            .collect();
        let pipeline = scene_pipeline(
            device,
            "GBufferPass::pipeline",
            &layout,
            &module,
            msaa,
            true,
            &targets,
        );
        Self { pipeline }
    }
}

impl FramePass for GBufferPass {
    fn pass(&self) -> Pass {
        Pass::GBuffer
    }

    /// Draws every instance of the scene into the G-buffer.
    fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let clear = |view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })
        };
        let targets = frame.targets;
        let colours: Vec<_> = targets
            .gbuffer_colours()
            .iter()
            .map(|t| clear(&t.view))
            .collect();
        let desc = wgpu::RenderPassDescriptor {
            label: Some(Pass::GBuffer.scope()),
            color_attachments: &colours,
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth().view,
                depth_ops: Some(wgpu::Operations {
                    // 1.0 marks background for every reader.
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        };
        let scene = frame.scene;
        frame.render_pass(encoder, desc, |pass| {
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, frame.view, &[]);
            pass.set_bind_group(1, &scene.scene_bind_group, &[]);
            for draw in &scene.draws {
                scene.record(pass, draw);
            }
        });
    }
}

/// A pipeline that rasterises a scene's meshes (`surface.wgsl`'s vertex stage, `fs_main` of
/// `module`) at `msaa` samples against the G-buffer's depth, writing depth or only testing it,
/// into `targets`. The G-buffer and transparent passes draw with it.
pub(crate) fn scene_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    msaa: Msaa,
    depth_write: bool,
    targets: &[Option<wgpu::ColorTargetState>],
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(Vertex::layout())],
        },
        // Back faces are dropped in the fragment shader, which knows the material's
        // double-sidedness and the instance's mirroring; the rasteriser culls nothing.
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: targets::DEPTH_FORMAT,
            depth_write_enabled: Some(depth_write),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: msaa.samples(),
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}
