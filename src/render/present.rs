//! Present pass: exposure, tonemap and sRGB encoding into a surface or offscreen texture, or
//! one of the debug views.

use crate::render::config::{DebugView, TileSize};
use crate::render::frame::FrameContext;
use crate::render::layout::{entries, gbuffer_entries, storage_entry, texture_entry};
use crate::render::shaders::ShaderVariant;
use crate::render::targets::RenderTargets;
use crate::render::timing::scope;

/// The heatmap's colour scale in linear RGB, from no lights to its top, at five even stops;
/// above the top it is white. The shader gets these as `HEAT_STOPS`, and [`heat_colour`] is the
/// same scale for a legend drawn elsewhere (the stress window's panel).
pub const HEAT_STOPS: [[f32; 3]; 5] = [
    [0.02, 0.02, 0.25],
    [0.0, 0.35, 1.0],
    [0.0, 0.85, 0.2],
    [1.0, 0.85, 0.0],
    [1.0, 0.05, 0.0],
];

/// The heatmap's colour at `t` (0 no lights, 1 the scale's top), as the shader's `heat`.
pub fn heat_colour(t: f32) -> [f32; 3] {
    if t > 1.0 {
        return [1.0; 3];
    }
    let x = t.clamp(0.0, 1.0) * 4.0;
    let i = (x as usize).min(3);
    let f = x - i as f32;
    std::array::from_fn(|c| HEAT_STOPS[i][c] + (HEAT_STOPS[i + 1][c] - HEAT_STOPS[i][c]) * f)
}

/// Pipelines of the present pass for one output format: the lit image, and the debug views.
/// Two pipelines, not a branch: devices that run both sides of a branch (SwiftShader) paid
/// for the debug views in every lit frame, three times the cost of the pass.
pub struct PresentPass {
    lit: wgpu::RenderPipeline,
    debug: wgpu::RenderPipeline,
    /// Group 1: the G-buffer, the HDR image and the tile statistics (group 0 is the frame).
    targets_layout: wgpu::BindGroupLayout,
    /// Group 1 over the renderer's current targets (rebuilt on resize, never per frame).
    targets_group: wgpu::BindGroup,
}

impl PresentPass {
    /// For views of `format`, reading the statistics of lighting tiles of `tile`.
    pub fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        targets: &RenderTargets,
        format: wgpu::TextureFormat,
        tile: TileSize,
    ) -> Self {
        let fragment = wgpu::ShaderStages::FRAGMENT;
        let msaa = targets.msaa;
        let [depth, normal, albedo, surface] = gbuffer_entries(0, fragment, msaa);
        // The G-buffer and the tile statistics for the debug views, and the HDR image.
        let targets_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("PresentPass::targets_layout"),
            entries: &[
                depth,
                normal,
                albedo,
                surface,
                texture_entry(4, fragment, false),
                storage_entry(5, fragment, true),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("PresentPass::pipeline_layout"),
            bind_group_layouts: &[Some(frame_layout), Some(&targets_layout)],
            immediate_size: 0,
        });
        let pipeline = |debug_views| {
            // A format that is not sRGB stores what the shader writes: encode in the shader.
            let variant = ShaderVariant::Present {
                tile,
                msaa,
                encode_srgb: !format.is_srgb(),
                debug_views,
            };
            let module = variant.create_module(device);
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(&variant.label()),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: Default::default(),
                depth_stencil: None,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(format.into())],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let targets_group = bind_targets(device, &targets_layout, targets);
        Self {
            lit: pipeline(false),
            debug: pipeline(true),
            targets_layout,
            targets_group,
        }
    }

    /// Binds a new set of targets (after a resize).
    pub fn resize(&mut self, device: &wgpu::Device, targets: &RenderTargets) {
        self.targets_group = bind_targets(device, &self.targets_layout, targets);
    }

    /// Draws the lit image, or the frame's debug view, into the frame's output.
    pub fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let desc = wgpu::RenderPassDescriptor {
            label: Some(scope::PRESENT),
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
            pass.set_bind_group(0, frame.frame, &[]);
            pass.set_bind_group(1, &self.targets_group, &[]);
            pass.draw(0..3, 0..1);
        });
    }
}

/// The G-buffer and the tile statistics for the debug views, and the HDR image.
fn bind_targets(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    targets: &RenderTargets,
) -> wgpu::BindGroup {
    let [depth, normal, albedo, surface] = targets.gbuffer_views();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("PresentPass::targets"),
        layout,
        entries: &entries([
            depth,
            normal,
            albedo,
            surface,
            wgpu::BindingResource::TextureView(&targets.hdr.view),
            targets.tile_stats.as_entire_binding(),
        ]),
    })
}
