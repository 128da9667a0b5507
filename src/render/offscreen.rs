//! An offscreen output texture for headless rendering, read back as an 8-bit sRGB image.

use crate::error::{Error, Result};
use crate::render::readback;
use crate::render::targets::{check_size, Target};

/// 8-bit sRGB, as PNG stores it: the hardware encodes, the present shader writes linear.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// A texture the present pass can render into and that can be copied back.
pub struct OffscreenTarget {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

impl OffscreenTarget {
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Result<Self> {
        check_size(device, width, height)?;
        let Target { texture, view } = Target::new(
            device,
            "PresentPass::offscreen",
            (width, height),
            1,
            OFFSCREEN_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        Ok(Self { texture, view })
    }

    /// The rendered image as sRGB-encoded RGBA8.
    pub fn read(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<image::RgbaImage> {
        let bytes = readback::read_texture(device, queue, &self.texture)?;
        let (w, h) = (self.texture.width(), self.texture.height());
        image::RgbaImage::from_raw(w, h, bytes)
            .ok_or_else(|| Error::Readback(format!("{w}x{h} RGBA8 readback has the wrong size")))
    }
}
