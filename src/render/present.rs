//! Present pass: exposure, tonemap and sRGB encoding into a surface or offscreen texture, or
//! one of the debug views.

use crate::render::shaders::ShaderVariant;
use crate::render::targets::RenderTargets;
use crate::render::{storage_entry, texture_entry};

/// The operator that maps HDR radiance into the displayable range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Tonemap {
    /// Clamp to 0..1.
    None,
    /// `c / (1 + c)` per channel.
    Reinhard,
    /// Narkowicz's fit of the ACES filmic curve.
    #[default]
    Aces,
}

impl Tonemap {
    pub const ALL: [Self; 3] = [Self::None, Self::Reinhard, Self::Aces];

    /// The number the shader switches on.
    pub fn shader_id(self) -> u32 {
        self as u32
    }
}

/// Pipeline of the present pass for one output format.
pub struct PresentPass {
    pipeline: wgpu::RenderPipeline,
    pub layout: wgpu::BindGroupLayout,
    format: wgpu::TextureFormat,
}

impl PresentPass {
    pub fn new(
        device: &wgpu::Device,
        frame_layout_entry: wgpu::BindGroupLayoutEntry,
        format: wgpu::TextureFormat,
    ) -> Self {
        let fragment = wgpu::ShaderStages::FRAGMENT;
        let texture = |binding| texture_entry(binding, fragment, false);
        // The HDR image and the frame uniforms, plus the G-buffer and the tile statistics for
        // the debug views.
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("PresentPass::layout"),
            entries: &[
                texture(0),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    ..frame_layout_entry
                },
                texture(2),
                texture(3),
                texture(4),
                storage_entry(5, fragment, true),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("PresentPass::pipeline_layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        // A format that is not sRGB stores what the shader writes: encode in the shader.
        let variant = ShaderVariant::Present {
            encode_srgb: !format.is_srgb(),
        };
        let module = variant.create_module(device);
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("PresentPass::pipeline"),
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
        });
        Self {
            pipeline,
            layout,
            format,
        }
    }

    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// The bind group reading a set of targets (rebuilt on resize, never per frame).
    pub fn bind_targets(
        &self,
        device: &wgpu::Device,
        targets: &RenderTargets,
        frame_uniforms: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("PresentPass::targets"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&targets.hdr.view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: frame_uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&targets.position.view),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&targets.normal.view),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::TextureView(&targets.albedo.view),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: targets.tile_stats.as_entire_binding(),
                },
            ],
        })
    }

    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        bind_group: &wgpu::BindGroup,
        output: &wgpu::TextureView,
        timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("PresentPass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: output,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
