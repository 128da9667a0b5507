//! The stress window's surface, which sets itself up again when it is lost, outdated or
//! suboptimal, and its frame counter.

use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use tilelight::gpu::GpuContext;

/// The window's surface and its configuration, set up again whenever it is lost, outdated or
/// suboptimal, and left alone while the window is minimised (0x0).
pub struct Surface {
    surface: wgpu::Surface<'static>,
    pub config: wgpu::SurfaceConfiguration,
    minimized: bool,
}

/// A surface texture to draw into, and whether the surface wants setting up again after it is
/// presented.
pub struct Frame {
    pub texture: wgpu::SurfaceTexture,
    reconfigure: bool,
}

impl Surface {
    pub fn new(
        surface: wgpu::Surface<'static>,
        gpu: &GpuContext,
        size: winit::dpi::PhysicalSize<u32>,
    ) -> anyhow::Result<Self> {
        let capabilities = surface.get_capabilities(&gpu.adapter);
        // Prefer an sRGB format: the hardware then encodes and the shader writes linear.
        let format = capabilities
            .formats
            .iter()
            .copied()
            .find(wgpu::TextureFormat::is_srgb)
            .or_else(|| capabilities.formats.first().copied())
            .context("the surface supports no format")?;
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: capabilities.alpha_modes[0],
            // The control panel draws through a view without sRGB encoding (egui blends in
            // gamma space).
            view_formats: vec![format.remove_srgb_suffix()],
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&gpu.device, &config);
        Ok(Self {
            surface,
            config,
            minimized: false,
        })
    }

    /// Follows a window resize; false while minimised.
    pub fn resize(&mut self, device: &wgpu::Device, width: u32, height: u32) -> bool {
        self.minimized = width == 0 || height == 0;
        if !self.minimized {
            self.config.width = width;
            self.config.height = height;
            self.surface.configure(device, &self.config);
        }
        !self.minimized
    }

    /// The next texture to draw into, or None when there is nothing to draw this time.
    pub fn acquire(&mut self, device: &wgpu::Device) -> anyhow::Result<Option<Frame>> {
        if self.minimized {
            return Ok(None);
        }
        match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(texture) => Ok(Some(Frame {
                texture,
                reconfigure: false,
            })),
            // Draw this frame, then set the surface up again once its texture is presented:
            // doing it while the texture is held crashes some drivers (lavapipe).
            wgpu::CurrentSurfaceTexture::Suboptimal(texture) => Ok(Some(Frame {
                texture,
                reconfigure: true,
            })),
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                Ok(None)
            }
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                // The surface changed under us (resize, display change): set it up again.
                self.surface.configure(device, &self.config);
                Ok(None)
            }
            other => bail!("the window surface failed: {other:?}"),
        }
    }

    pub fn present(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: Frame) {
        queue.present(frame.texture);
        if frame.reconfigure {
            self.surface.configure(device, &self.config);
        }
    }
}

/// Frames presented, and the rate over the last half second for the title.
pub struct FrameCounter {
    pub presented: u64,
    since: Instant,
    since_count: u32,
}

impl FrameCounter {
    pub fn new() -> Self {
        Self {
            presented: 0,
            since: Instant::now(),
            since_count: 0,
        }
    }

    /// Counts a frame; every half second, the frames per second since the last report.
    pub fn tick(&mut self) -> Option<f64> {
        self.presented += 1;
        self.since_count += 1;
        let elapsed = self.since.elapsed();
        if elapsed < Duration::from_millis(500) {
            return None;
        }
        let fps = f64::from(self.since_count) / elapsed.as_secs_f64();
        self.since = Instant::now();
        self.since_count = 0;
        Some(fps)
    }
}
