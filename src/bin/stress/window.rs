//! The stress test in a window: winit's event loop, a fly camera, keys to switch mode, view
//! and light count, and the frame rate and GPU times in the title.

use std::collections::HashSet;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{bail, Context};
use glam::Vec2;
use tilelight::cli;
use tilelight::gpu::GpuContext;
use tilelight::render::{
    check_light_count, GpuScene, GpuTimer, PassTimes, RenderOptions, Renderer, RendererConfig,
};
use tilelight::scene::stage::Stage;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

use crate::fly_camera::FlyCamera;
use crate::surface::{FrameCounter, Surface};
use crate::{stage, update_lights, Args, FramePacer};

pub fn run(args: &Args) -> anyhow::Result<()> {
    let event_loop = EventLoop::new()
        .context("opening a window needs a display (X11 or Wayland); use --headless without one")?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App {
        args: args.clone(),
        state: None,
        error: None,
    };
    event_loop.run_app(&mut app)?;
    if let Some(e) = app.error {
        return Err(e);
    }
    cli::write_trace(
        app.state.as_ref().and_then(|s| s.timer.as_ref()),
        args.trace.as_deref(),
    )
}

struct App {
    args: Args,
    state: Option<WindowState>,
    error: Option<anyhow::Error>,
}

struct WindowState {
    window: Arc<Window>,
    surface: Surface,
    gpu: GpuContext,
    renderer: Renderer,
    stage: Stage,
    gpu_scene: GpuScene,
    timer: Option<GpuTimer>,
    options: RenderOptions,
    fly: FlyCamera,
    keys: HashSet<KeyCode>,
    dragging: bool,
    cursor: Option<Vec2>,
    look: Vec2,
    started: Instant,
    last_frame: Instant,
    counter: FrameCounter,
    last_times: Option<PassTimes>,
    pacer: FramePacer,
}

impl WindowState {
    fn new(event_loop: &ActiveEventLoop, args: &Args) -> anyhow::Result<Self> {
        let attributes = Window::default_attributes()
            .with_title("tilelight stress")
            .with_inner_size(winit::dpi::PhysicalSize::new(
                args.frame.width,
                args.frame.height,
            ));
        let window = Arc::new(event_loop.create_window(attributes)?);
        let instance = wgpu::Instance::new(tilelight::gpu::instance_descriptor());
        let surface = instance.create_surface(window.clone())?;
        let gpu = pollster::block_on(GpuContext::from_instance(instance, Some(&surface)))?;
        println!("adapter: {}", gpu.adapter_summary());
        let surface = Surface::new(surface, &gpu, window.inner_size())?;
        let stage = stage(args, args.lights, &gpu.device)?;
        let renderer = Renderer::new(
            &gpu.device,
            RendererConfig {
                width: surface.config.width,
                height: surface.config.height,
                output_format: surface.config.format,
                tile_size: args.frame.tile,
            },
        )?;
        let gpu_scene = renderer.upload_scene(&gpu.device, &gpu.queue, &stage.scene)?;
        let size_of_scene = stage
            .scene
            .bounds()
            .map_or(10.0, |(lo, hi)| lo.distance(hi));
        let timer = cli::gpu_timer(&gpu.device, &gpu.queue, args.trace.as_deref());
        Ok(Self {
            fly: FlyCamera::new(stage.scene.camera, size_of_scene),
            timer,
            options: RenderOptions {
                show_lights: args.show_lights(),
                ..args.frame.render_options()
            },
            window,
            surface,
            gpu,
            renderer,
            stage,
            gpu_scene,
            keys: HashSet::new(),
            dragging: false,
            cursor: None,
            look: Vec2::ZERO,
            started: Instant::now(),
            last_frame: Instant::now(),
            counter: FrameCounter::new(),
            last_times: None,
            pacer: FramePacer::default(),
        })
    }

    fn resize(&mut self, width: u32, height: u32) -> anyhow::Result<()> {
        if self.surface.resize(&self.gpu.device, width, height) {
            self.renderer.resize(&self.gpu.device, width, height)?;
        }
        Ok(())
    }

    /// Replaces the moving lights with `count` new ones, within the stage's and the
    /// device's limits.
    fn set_light_count(&mut self, count: usize) {
        let count = count.min(Stage::MAX_MOVING_LIGHTS);
        let still = self.stage.light_count() - self.stage.lights.moving_len();
        match check_light_count(&self.gpu.device, still + count) {
            Ok(()) => {
                self.stage.set_moving_count(count);
                println!("{} lights", self.stage.light_count());
            }
            Err(e) => eprintln!("{e}"),
        }
    }

    /// Draws and presents one frame; false when nothing was presented.
    fn frame(&mut self) -> anyhow::Result<bool> {
        let Some(frame) = self.surface.acquire(&self.gpu.device)? else {
            return Ok(false);
        };
        let now = Instant::now();
        let dt = (now - self.last_frame).as_secs_f32().min(0.1);
        self.last_frame = now;
        self.fly
            .update(&self.keys, std::mem::take(&mut self.look), dt);
        update_lights(
            &mut self.stage,
            self.started.elapsed().as_secs_f32(),
            &self.gpu,
            &mut self.gpu_scene,
        )?;
        let texture = &frame.texture.texture;
        if (texture.width(), texture.height())
            != (self.renderer.config().width, self.renderer.config().height)
        {
            self.renderer
                .resize(&self.gpu.device, texture.width(), texture.height())?;
        }
        let view = texture.create_view(&Default::default());
        let mut encoder = self.gpu.device.create_command_encoder(&Default::default());
        let mut camera = self.fly.camera;
        camera.far = camera.far.max(self.stage.scene.camera.far);
        self.renderer.render(
            &self.gpu.queue,
            &mut encoder,
            &self.gpu_scene,
            &camera,
            &self.options,
            &view,
            self.timer.as_mut(),
        )?;
        let submission = self.gpu.queue.submit([encoder.finish()]);
        self.pacer.submitted(&self.gpu.device, submission)?;
        if let Some(t) = self.timer.as_mut() {
            self.last_times = t.latest_after_submit(&self.gpu.device).or(self.last_times);
        }
        self.window.pre_present_notify();
        self.surface
            .present(&self.gpu.device, &self.gpu.queue, frame);
        let errors = self.gpu.errors.take();
        if !errors.is_empty() {
            bail!("GPU validation error: {}", errors.join("\n"));
        }
        if let Some(fps) = self.counter.tick() {
            self.update_title(fps);
        }
        Ok(true)
    }

    fn update_title(&self, fps: f64) {
        let times = self
            .last_times
            .map_or("GPU times n/a".to_string(), |t| t.to_string());
        self.window.set_title(&format!(
            "tilelight stress - {} lights - {} {}px - {} - {fps:.1} fps - {times}",
            self.stage.light_count(),
            cli::shading_name(&self.options),
            self.renderer.config().tile_size.pixels(),
            self.options.debug_view.name(),
        ));
    }
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, error: anyhow::Error) {
        self.error = Some(error);
        event_loop.exit();
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_none() {
            match WindowState::new(event_loop, &self.args) {
                Ok(state) => self.state = Some(state),
                Err(e) => self.fail(event_loop, e),
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(state) = self.state.as_mut() else {
            return;
        };
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Err(e) = state.resize(size.width, size.height) {
                    return self.fail(event_loop, e);
                }
                if size.width > 0 && size.height > 0 {
                    println!("resized to {}x{}", size.width, size.height);
                }
            }
            WindowEvent::KeyboardInput { event, .. } => {
                let PhysicalKey::Code(key) = event.physical_key else {
                    return;
                };
                if event.state == ElementState::Released {
                    state.keys.remove(&key);
                    return;
                }
                state.keys.insert(key);
                if event.repeat {
                    return;
                }
                match key {
                    KeyCode::Escape => event_loop.exit(),
                    KeyCode::KeyM => state.options.mode = state.options.mode.toggled(),
                    KeyCode::KeyC => state.options.culling = state.options.culling.next(),
                    KeyCode::KeyV => state.options.debug_view = state.options.debug_view.next(),
                    KeyCode::KeyL => state.options.show_lights = !state.options.show_lights,
                    KeyCode::ArrowUp => {
                        let count = (state.stage.lights.moving_len() * 2).max(1);
                        state.set_light_count(count);
                    }
                    KeyCode::ArrowDown => {
                        let count = state.stage.lights.moving_len() / 2;
                        state.set_light_count(count);
                    }
                    _ => {}
                }
            }
            WindowEvent::MouseInput {
                state: pressed,
                button: MouseButton::Left,
                ..
            } => {
                state.dragging = pressed == ElementState::Pressed;
            }
            WindowEvent::CursorMoved { position, .. } => {
                let at = Vec2::new(position.x as f32, position.y as f32);
                if let (true, Some(last)) = (state.dragging, state.cursor) {
                    state.look += at - last;
                }
                state.cursor = Some(at);
            }
            WindowEvent::RedrawRequested => {
                match state.frame() {
                    Ok(true) => {}
                    Ok(false) => return,
                    Err(e) => return self.fail(event_loop, e),
                }
                let presented = state.counter.presented;
                if self.args.resize_at == Some(presented) {
                    let config = &state.surface.config;
                    let (w, h) = (config.width * 3 / 4, config.height * 3 / 4);
                    let _ = state
                        .window
                        .request_inner_size(winit::dpi::PhysicalSize::new(w.max(1), h.max(1)));
                }
                if self.args.frames.is_some_and(|n| presented >= n) {
                    println!("presented {presented} frames");
                    event_loop.exit();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(state) = &self.state {
            state.window.request_redraw();
        }
    }
}
