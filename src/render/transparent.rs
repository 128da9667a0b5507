//! Transparent pass: the alpha-blended (BLEND) draws, sorted back to front and blended
//! premultiplied "over" the lit HDR image, each fragment shaded with its froxel's light list
//! (every light in brute force), depth-tested against the G-buffer's depth without writing it.
//! At four samples the draws go into a multisampled layer, resolved and then composited.

use crate::render::config::{Msaa, ShadingMode};
use crate::render::frame::{FrameContext, FramePass};
use crate::render::gbuffer::scene_pipeline;
use crate::render::gpu_scene::GpuScene;
use crate::render::layout::{texture_entry, SceneLayouts};
use crate::render::pipelines::{fullscreen_pipeline, pipeline_layout};
use crate::render::shaders::ShaderVariant;
use crate::render::targets::{self, Target};
use crate::render::timing::Pass;
use crate::render::view::ViewBindings;
use crate::scene::Camera;

/// Premultiplied "over": `source + destination * (1 - source alpha)`.
const OVER: wgpu::BlendComponent = wgpu::BlendComponent {
    src_factor: wgpu::BlendFactor::One,
    dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
    operation: wgpu::BlendOperation::Add,
};

/// The four-sample layer the draws blend into, and its one-sample resolve, which the
/// composite reads.
struct Layer {
    samples: Target,
    resolved: Target,
    group: wgpu::BindGroup,
}

pub struct TransparentPass {
    msaa: Msaa,
    tiled: wgpu::RenderPipeline,
    brute_force: wgpu::RenderPipeline,
    /// Four samples: blends the resolved layer over the HDR image.
    composite: Option<wgpu::RenderPipeline>,
    composite_layout: wgpu::BindGroupLayout,
    /// Made by the first four-sample frame with transparent draws, and again after a resize.
    layer: Option<Layer>,
    /// The frame's transparent draws, farthest first: each one's view depth and its index in
    /// `GpuScene::transparent_draws`.
    order: Vec<(f32, usize)>,
}

impl TransparentPass {
    /// Group 0 is the view (lights, binning masks, cluster lists), group 1 the scene's
    /// instances and materials, group 2 each material.
    pub fn new(
        device: &wgpu::Device,
        view: &ViewBindings,
        scene_layouts: &SceneLayouts,
        msaa: Msaa,
    ) -> Self {
        let layout = pipeline_layout(
            device,
            "TransparentPass::pipeline_layout",
            &[
                &view.layout,
                &scene_layouts.instances,
                &scene_layouts.material,
            ],
        );
        // At one sample the draws blend straight into the HDR image, whose alpha holds the
        // samples the lighting pass shaded; the four-sample layer keeps its coverage in alpha.
        let write_mask = match msaa {
            Msaa::X1 => wgpu::ColorWrites::COLOR,
            Msaa::X4 => wgpu::ColorWrites::ALL,
        };
        let target = [Some(wgpu::ColorTargetState {
            format: targets::HDR_FORMAT,
            blend: Some(wgpu::BlendState {
                color: OVER,
                alpha: OVER,
            }),
            write_mask,
        })];
        let pipeline = |mode| {
            let variant = ShaderVariant::Transparent { mode };
            let module = variant.create_module(device);
            // Depth tested against the opaque surfaces, never written.
            scene_pipeline(
                device,
                &variant.label(),
                &layout,
                &module,
                msaa,
                false,
                &target,
            )
        };
        let composite_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("TransparentPass::composite_layout"),
            entries: &[texture_entry(3, wgpu::ShaderStages::FRAGMENT, false)],
        });
        let composite =
            (msaa == Msaa::X4).then(|| composite_pipeline(device, view, &composite_layout));
        Self {
            msaa,
            tiled: pipeline(ShadingMode::Tiled),
            brute_force: pipeline(ShadingMode::BruteForce),
            composite,
            composite_layout,
            layer: None,
            order: Vec::new(),
        }
    }

    /// Sorts the scene's transparent draws back to front for `camera`: by the view depth of
    /// each draw's bounds centre, ties in scene order. At four samples, makes the layer when
    /// the frame has transparent draws and no layer exists (`resize` forgets the old one).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        scene: &GpuScene,
        camera: &Camera,
        size: (u32, u32),
    ) {
        let view = camera.view();
        self.order.clear();
        self.order.extend(
            scene
                .transparent_draws
                .iter()
                .enumerate()
                .map(|(i, draw)| (view.transform_point3(draw.centre).z, i)),
        );
        // View space looks down -z: the farthest has the smallest z; equal depths keep scene
        // order. An unstable sort with the index as the tie-break allocates nothing.
        self.order
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        if self.msaa == Msaa::X4 && !self.order.is_empty() && self.layer.is_none() {
            self.layer = Some(self.new_layer(device, size));
        }
    }

    /// Forgets the layer of the old size (`Renderer::resize`).
    pub fn resize(&mut self) {
        self.layer = None;
    }

    fn new_layer(&self, device: &wgpu::Device, size: (u32, u32)) -> Layer {
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let samples = Target::new(
            device,
            "TransparentPass::layer",
            size,
            self.msaa.samples(),
            targets::HDR_FORMAT,
            usage,
        );
        let resolved = Target::new(
            device,
            "TransparentPass::resolved_layer",
            size,
            1,
            targets::HDR_FORMAT,
            usage | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("TransparentPass::composite"),
            layout: &self.composite_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 3,
                resource: wgpu::BindingResource::TextureView(&resolved.view),
            }],
        });
        Layer {
            samples,
            resolved,
            group,
        }
    }
}

impl FramePass for TransparentPass {
    fn pass(&self) -> Pass {
        Pass::Transparent
    }

    fn runs(&self, _frame: &FrameContext) -> bool {
        !self.order.is_empty()
    }

    /// Draws the sorted transparent draws over the HDR image (nothing without them).
    fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        if self.order.is_empty() {
            return;
        }
        let targets = frame.targets;
        // Only four-sample renderers make a layer.
        let layer = self.layer.as_ref();
        let colour = match layer {
            Some(layer) => wgpu::RenderPassColorAttachment {
                view: &layer.samples.view,
                depth_slice: None,
                resolve_target: Some(&layer.resolved.view),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Discard,
                },
            },
            None => load_hdr(&targets.hdr.view),
        };
        let desc = wgpu::RenderPassDescriptor {
            label: Some(Pass::Transparent.scope()),
            color_attachments: &[Some(colour)],
            // Tested against, never written: read-only.
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth().view,
                depth_ops: None,
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        };
        let scene = frame.scene;
        frame.render_pass(encoder, desc, |pass| {
            pass.set_pipeline(match frame.options.mode {
                ShadingMode::Tiled => &self.tiled,
                ShadingMode::BruteForce => &self.brute_force,
            });
            pass.set_bind_group(0, frame.view, &[]);
            pass.set_bind_group(1, &scene.scene_bind_group, &[]);
            for &(_, i) in &self.order {
                scene.record(pass, &scene.transparent_draws[i]);
            }
        });
        if let (Some(layer), Some(composite)) = (layer, &self.composite) {
            let desc = wgpu::RenderPassDescriptor {
                label: Some(Pass::Transparent.scope()),
                color_attachments: &[Some(load_hdr(&targets.hdr.view))],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            };
            frame.render_pass(encoder, desc, |pass| {
                pass.set_pipeline(composite);
                pass.set_bind_group(0, frame.view, &[]);
                pass.set_bind_group(1, &layer.group, &[]);
                pass.draw(0..3, 0..1);
            });
        }
    }
}

/// The HDR image as a colour attachment that keeps what the lighting pass wrote.
fn load_hdr(view: &wgpu::TextureView) -> wgpu::RenderPassColorAttachment<'_> {
    wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load: wgpu::LoadOp::Load,
            store: wgpu::StoreOp::Store,
        },
    }
}

/// The four-sample composite: a fullscreen triangle reading the resolved layer, blended over
/// the HDR image's colour (its alpha keeps the lighting pass's sample counts).
fn composite_pipeline(
    device: &wgpu::Device,
    view: &ViewBindings,
    composite_layout: &wgpu::BindGroupLayout,
) -> wgpu::RenderPipeline {
    let layout = pipeline_layout(
        device,
        "TransparentPass::composite_pipeline_layout",
        &[&view.layout, composite_layout],
    );
    let module = ShaderVariant::Transparent {
        mode: ShadingMode::Tiled,
    }
    .create_module(device);
    let target = wgpu::ColorTargetState {
        format: targets::HDR_FORMAT,
        blend: Some(wgpu::BlendState {
            color: OVER,
            alpha: OVER,
        }),
        write_mask: wgpu::ColorWrites::COLOR,
    };
    fullscreen_pipeline(
        device,
        "TransparentPass::composite",
        &layout,
        &module,
        "fs_composite",
        target,
    )
}
