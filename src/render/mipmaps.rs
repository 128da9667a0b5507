//! Mip-chain pass: fills every level of a texture from the level above it, at upload, so that
//! textures are sampled trilinearly (and anisotropically) instead of aliasing in the distance.

use crate::render::layout::{entries, sampler_entry, texture_entry};
use crate::render::pipelines::{fullscreen_pipeline, pipeline_layout};
use crate::render::shaders::ShaderVariant;

/// Levels of a full mip chain for a `width` x `height` texture (down to 1x1).
pub fn level_count(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

/// The pipeline that draws one level from the one above, for one texture format.
pub struct MipmapPass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
}

impl MipmapPass {
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("MipmapPass::layout"),
            entries: &[
                texture_entry(0, wgpu::ShaderStages::FRAGMENT, true),
                sampler_entry(1),
            ],
        });
        let pipeline_layout = pipeline_layout(device, "MipmapPass::pipeline_layout", &[&layout]);
        let module = ShaderVariant::Mipmap.create_module(device);
        let pipeline = fullscreen_pipeline(
            device,
            "MipmapPass::pipeline",
            &pipeline_layout,
            &module,
            "fs_main",
            format.into(),
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("MipmapPass::sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Self {
            pipeline,
            layout,
            sampler,
        }
    }

    /// Records the draws that fill levels 1.. of `texture` from its level 0 (which must hold
    /// the image; the texture needs `RENDER_ATTACHMENT` and `TEXTURE_BINDING`).
    pub fn encode(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
    ) {
        let level_view = |level| {
            texture.create_view(&wgpu::TextureViewDescriptor {
                label: Some("MipmapPass::level"),
                base_mip_level: level,
                mip_level_count: Some(1),
                ..Default::default()
            })
        };
        for level in 1..texture.mip_level_count() {
            let source = level_view(level - 1);
            let target = level_view(level);
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("MipmapPass::source"),
                layout: &self.layout,
                entries: &entries([
                    wgpu::BindingResource::TextureView(&source),
                    wgpu::BindingResource::Sampler(&self.sampler),
                ]),
            });
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("MipmapPass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_chains_end_at_one_texel() {
        assert_eq!(level_count(1, 1), 1);
        assert_eq!(level_count(2, 1), 2);
        assert_eq!(level_count(256, 256), 9);
        assert_eq!(level_count(300, 20), 9);
    }
}
