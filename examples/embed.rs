//! tilelight in a window of your own: a winit window that shows a glTF file, drawn with the
//! library's public API only (no `cli` feature).
//!
//! cargo run --example embed -- assets/colonnade.gltf [FRAMES]
//!
//! With FRAMES it closes after that many frames (for smoke tests).

use std::process::ExitCode;
use std::sync::Arc;

use tilelight::gpu::GpuContext;
use tilelight::render::{Brdf, GpuScene, Msaa, RenderOptions, Renderer, RendererConfig, TileSize};
use tilelight::scene::{generated, gltf_import};
use tilelight::Scene;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::{Window, WindowId};

type Failure = Box<dyn std::error::Error>;

/// The window and everything on the GPU that draws into it.
struct Viewer {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: GpuContext,
    renderer: Renderer,
    gpu_scene: GpuScene,
}

impl Viewer {
    fn new(event_loop: &ActiveEventLoop, scene: &Scene) -> Result<Self, Failure> {
        let window = Arc::new(event_loop.create_window(Window::default_attributes())?);
        let instance = wgpu::Instance::new(tilelight::gpu::instance_descriptor());
        let surface = instance.create_surface(window.clone())?;
        let gpu = pollster::block_on(GpuContext::from_instance(instance, Some(&surface)))?;
        let size = window.inner_size();
        let config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or("the window's surface does not work with this adapter")?;
        surface.configure(&gpu.device, &config);
        let renderer = Renderer::new(
            &gpu.device,
            RendererConfig {
                width: config.width,
                height: config.height,
                output_format: config.format,
                tile_size: TileSize::Px16,
                msaa: Msaa::X4,
            },
        )?;
        let gpu_scene = renderer.upload_scene(&gpu.device, &gpu.queue, scene)?;
        Ok(Self {
            window,
            surface,
            config,
            gpu,
            renderer,
            gpu_scene,
        })
    }

    fn resize(&mut self, width: u32, height: u32) -> tilelight::Result<()> {
        (self.config.width, self.config.height) = (width, height);
        self.surface.configure(&self.gpu.device, &self.config);
        self.renderer.resize(&self.gpu.device, width, height)
    }

    fn draw(&mut self, scene: &Scene) -> tilelight::Result<()> {
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(frame)
            | wgpu::CurrentSurfaceTexture::Suboptimal(frame) => frame,
            // Lost or outdated (a resize on the way): set it up again and draw next time.
            _ => {
                self.surface.configure(&self.gpu.device, &self.config);
                return Ok(());
            }
        };
        let view = frame.texture.create_view(&Default::default());
        let mut encoder = self.gpu.device.create_command_encoder(&Default::default());
        self.renderer.render(
            &self.gpu.queue,
            &mut encoder,
            &self.gpu_scene,
            &scene.camera,
            // A glTF file's materials and lights are written for the metallic-roughness model.
            &RenderOptions {
                brdf: Brdf::Pbr,
                ..Default::default()
            },
            &view,
            None,
        )?;
        self.gpu.queue.submit([encoder.finish()]);
        self.window.pre_present_notify();
        self.gpu.queue.present(frame);
        Ok(())
    }
}

struct App {
    scene: Scene,
    frames_left: Option<u64>,
    viewer: Option<Viewer>,
    error: Option<Failure>,
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.viewer.is_none() {
            match Viewer::new(event_loop, &self.scene) {
                Ok(viewer) => self.viewer = Some(viewer),
                Err(e) => {
                    self.error = Some(e);
                    event_loop.exit();
                }
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(viewer) = self.viewer.as_mut() else {
            return;
        };
        let result = match event {
            WindowEvent::CloseRequested | WindowEvent::Destroyed => return event_loop.exit(),
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                viewer.resize(size.width, size.height)
            }
            WindowEvent::RedrawRequested => {
                self.frames_left = self.frames_left.map(|n| n.saturating_sub(1));
                if self.frames_left == Some(0) {
                    event_loop.exit();
                }
                viewer.window.request_redraw();
                viewer.draw(&self.scene)
            }
            _ => Ok(()),
        };
        if let Err(e) = result {
            self.error = Some(e.into());
            event_loop.exit();
        }
    }
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("embed: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Failure> {
    let mut args = std::env::args().skip(1);
    let path = args.next().ok_or("usage: embed FILE.gltf [FRAMES]")?;
    let frames_left = args.next().map(|n| n.parse()).transpose()?;
    let mut scene = gltf_import::load(path.as_ref(), &Default::default())?;
    // A file without lights of its own gets a key light, a fill and some ambient.
    if scene.lights.is_empty() {
        if let Some((lights, ambient)) = generated::default_rig(&scene, Brdf::Pbr) {
            scene.lights = lights;
            scene.ambient = ambient;
        }
    }
    let mut app = App {
        scene,
        frames_left,
        viewer: None,
        error: None,
    };
    EventLoop::new()?.run_app(&mut app)?;
    app.error.map_or(Ok(()), Err)
}
