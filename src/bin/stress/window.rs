//! The stress test in a window: winit's event loop, a fly camera, a control panel and keys to
//! change the shading, view and light count, the frame rate and GPU times in the title and the
//! panel, and a new device when the old one is lost.

use std::collections::HashSet;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{bail, Context};
use glam::Vec2;
use tilelight::cli;
use tilelight::gpu::GpuContext;
use tilelight::render::{
    check_light_count, GpuScene, GpuTimer, Msaa, PassTimes, RenderOptions, Renderer, RendererConfig,
};
use tilelight::scene::stage::Stage;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

use crate::fly_camera::FlyCamera;
use crate::panel::{Action, Panel, Readout};
use crate::surface::{FrameCounter, Surface};
use crate::{update_lights, Args, FramePacer};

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
        app.state.as_ref().and_then(|s| s.graphics.timer.as_ref()),
        args.trace.as_deref(),
    )
}

struct App {
    args: Args,
    state: Option<WindowState>,
    error: Option<anyhow::Error>,
}

/// What lives on the GPU device: made again, whole, when the device is lost.
struct Graphics {
    surface: Surface,
    gpu: GpuContext,
    renderer: Renderer,
    gpu_scene: GpuScene,
    timer: Option<GpuTimer>,
    pacer: FramePacer,
    /// Draws the control panel.
    panel: egui_wgpu::Renderer,
}

impl Graphics {
    /// A device that can present to `window`, and its surface.
    fn connect(window: &Arc<Window>) -> anyhow::Result<(GpuContext, Surface)> {
        let instance = wgpu::Instance::new(tilelight::gpu::instance_descriptor());
        let surface = instance.create_surface(window.clone())?;
        let gpu = pollster::block_on(GpuContext::from_instance(instance, Some(&surface)))?;
        println!("adapter: {}", gpu.adapter_summary());
        let surface = Surface::new(surface, &gpu, window.inner_size())?;
        Ok((gpu, surface))
    }

    /// The renderer (at `msaa` samples a pixel) and the uploaded stage on `gpu`.
    fn new(
        gpu: GpuContext,
        surface: Surface,
        args: &Args,
        stage: &Stage,
        msaa: Msaa,
    ) -> anyhow::Result<Self> {
        check_light_count(&gpu.device, stage.light_count())?;
        let renderer = Renderer::new(
            &gpu.device,
            RendererConfig {
                width: surface.config.width,
                height: surface.config.height,
                output_format: surface.config.format,
                tile_size: args.frame.tile,
                msaa,
            },
        )?;
        let gpu_scene = renderer.upload_scene(&gpu.device, &gpu.queue, &stage.scene)?;
        let timer = cli::gpu_timer(&gpu.device, &gpu.queue, args.trace.as_deref());
        let panel = egui_wgpu::Renderer::new(
            &gpu.device,
            surface.config.format.remove_srgb_suffix(),
            egui_wgpu::RendererOptions::default(),
        );
        Ok(Self {
            panel,
            surface,
            gpu,
            renderer,
            gpu_scene,
            timer,
            pacer: FramePacer::default(),
        })
    }
}

impl Graphics {
    /// A renderer of `msaa` samples a pixel in place of the current one, and the stage
    /// uploaded to it (an upload belongs to the renderer that made it).
    fn set_msaa(&mut self, msaa: Msaa, stage: &Stage) -> anyhow::Result<()> {
        let mut config = *self.renderer.config();
        if config.msaa == msaa {
            return Ok(());
        }
        config.msaa = msaa;
        let renderer = Renderer::new(&self.gpu.device, config)?;
        self.gpu_scene = renderer.upload_scene(&self.gpu.device, &self.gpu.queue, &stage.scene)?;
        self.renderer = renderer;
        Ok(())
    }
}

struct WindowState {
    window: Arc<Window>,
    graphics: Graphics,
    stage: Stage,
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
    /// How many lost devices the window has come back from.
    recoveries: u32,
    panel: Panel,
    lights_per_tile: Option<(f64, u32)>,
    tile_classes: Option<String>,
    /// What the last frame drew, as printed when it changes ("1024 lights, tiled/binned").
    drawn: String,
    /// The frame whose `--panel-action`s were applied last.
    actions_applied_at: Option<u64>,
    /// Set when the window turned out to be destroyed from outside mid-frame.
    window_gone: bool,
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
        let (gpu, surface) = Graphics::connect(&window)?;
        let stage = args
            .frame
            .load_stage(&args.scene, args.lights, &gpu.device)?;
        let graphics = Graphics::new(gpu, surface, args, &stage, args.frame.msaa)?;
        let max_texture_side = graphics.gpu.device.limits().max_texture_dimension_2d as usize;
        let panel = Panel::new(&window, max_texture_side, !args.no_panel);
        let size_of_scene = stage
            .scene
            .bounds()
            .map_or(10.0, |(lo, hi)| lo.distance(hi));
        Ok(Self {
            fly: FlyCamera::new(stage.scene.camera, size_of_scene),
            options: RenderOptions {
                show_lights: args.show_lights(),
                ..args.frame.render_options(&args.scene)
            },
            window,
            graphics,
            stage,
            keys: HashSet::new(),
            dragging: false,
            cursor: None,
            look: Vec2::ZERO,
            started: Instant::now(),
            last_frame: Instant::now(),
            counter: FrameCounter::new(),
            last_times: None,
            recoveries: 0,
            panel,
            lights_per_tile: None,
            tile_classes: None,
            drawn: String::new(),
            actions_applied_at: None,
            window_gone: false,
        })
    }

    /// Carries out a change asked for by the panel, a key or `--panel-action`.
    fn apply(&mut self, action: Action) {
        let options = &mut self.options;
        match action {
            Action::Lights(count) => self.set_light_count(count),
            Action::Mode(mode) => options.mode = mode,
            Action::Culling(culling) => options.culling = culling,
            Action::Classes(classes) => options.tile_classes = classes,
            Action::Brdf(brdf) => {
                options.brdf = brdf;
                self.stage.set_brdf(brdf);
            }
            Action::Shadows(shadows) => options.shadows = shadows,
            Action::Msaa(msaa) => {
                if let Err(e) = self.graphics.set_msaa(msaa, &self.stage) {
                    eprintln!("error: switching to {} samples: {e:#}", msaa.name());
                }
            }
            Action::Tonemap(tonemap) => options.tonemap = tonemap,
            Action::Exposure(exposure) => {
                options.exposure = exposure.clamp(
                    *RenderOptions::EXPOSURE.start(),
                    *RenderOptions::EXPOSURE.end(),
                );
            }
            Action::View(view) => options.debug_view = view,
            Action::Markers(show) => options.show_lights = show,
        }
    }

    /// Why the device was lost, if `error` (or the renderer) says it was.
    fn device_lost(&self, error: &anyhow::Error) -> Option<String> {
        match error.downcast_ref::<tilelight::Error>() {
            Some(tilelight::Error::DeviceLost(why)) => Some(why.clone()),
            _ => self.graphics.renderer.device_lost(),
        }
    }

    /// A new adapter, device, surface, renderer and scene upload; the stage, the camera and
    /// the options carry on.
    fn recover(&mut self, args: &Args, why: &str) -> anyhow::Result<()> {
        let (gpu, surface) = Graphics::connect(&self.window)?;
        let msaa = self.graphics.renderer.config().msaa;
        self.graphics = Graphics::new(gpu, surface, args, &self.stage, msaa)?;
        let max_texture_side = self.graphics.gpu.device.limits().max_texture_dimension_2d;
        self.panel
            .on_new_device(&self.window, max_texture_side as usize);
        self.recoveries += 1;
        self.last_times = None;
        println!("recovered from a lost device ({why})");
        Ok(())
    }

    fn resize(&mut self, width: u32, height: u32) -> anyhow::Result<()> {
        let g = &mut self.graphics;
        if g.surface.resize(&g.gpu.device, width, height) {
            g.renderer.resize(&g.gpu.device, width, height)?;
        }
        Ok(())
    }

    /// Replaces the moving lights with `count` new ones, within the stage's and the
    /// device's limits.
    fn set_light_count(&mut self, count: usize) {
        let count = count.min(Stage::MAX_MOVING_LIGHTS);
        let still = self.stage.light_count() - self.stage.lights.moving_len();
        match check_light_count(&self.graphics.gpu.device, still + count) {
            Ok(()) => {
                self.stage.set_moving_count(count);
                println!("{} lights", self.stage.light_count());
            }
            Err(e) => eprintln!("{e}"),
        }
    }

    /// Draws and presents one frame; false when nothing was presented.
    fn frame(&mut self, args: &Args) -> anyhow::Result<bool> {
        let presented = self.counter.presented;
        if args.lose_device_at == Some(presented) && self.recoveries == 0 {
            self.graphics.gpu.device.destroy();
        }
        // Once a frame number: a frame that draws nothing comes round with the same number.
        if self.actions_applied_at != Some(presented) {
            self.actions_applied_at = Some(presented);
            for &(_, action) in args.panel_action.iter().filter(|(at, _)| *at == presented) {
                self.apply(action);
            }
        }
        let g = &mut self.graphics;
        let Some(frame) = g.surface.acquire(&g.gpu.device)? else {
            return Ok(false);
        };
        let now = Instant::now();
        let interval = now - self.last_frame;
        let dt = interval.as_secs_f32().min(0.1);
        self.last_frame = now;
        self.fly
            .update(&self.keys, std::mem::take(&mut self.look), dt);
        update_lights(
            &mut self.stage,
            self.started.elapsed().as_secs_f32(),
            &g.gpu,
            &mut g.gpu_scene,
        )?;
        let texture = &frame.texture.texture;
        let size = [texture.width(), texture.height()];
        if (size[0], size[1]) != (g.renderer.config().width, g.renderer.config().height) {
            g.renderer.resize(&g.gpu.device, size[0], size[1])?;
        }
        let view = texture.create_view(&Default::default());
        let mut encoder = g.gpu.device.create_command_encoder(&Default::default());
        let mut camera = self.fly.camera;
        camera.far = camera.far.max(self.stage.scene.camera.far);
        g.renderer.render(
            &g.gpu.queue,
            &mut encoder,
            &g.gpu_scene,
            &camera,
            &self.options,
            &view,
            g.timer.as_mut(),
        )?;
        let drawn = format!(
            "{} lights, {}, classes {}, shadows {}",
            self.stage.light_count(),
            cli::shading_name(&self.options),
            self.options.tile_classes,
            self.options.shadows.name()
        );
        let actions = if self.panel.visible {
            let panel_view = texture.create_view(&wgpu::TextureViewDescriptor {
                format: Some(texture.format().remove_srgb_suffix()),
                ..Default::default()
            });
            let readout = Readout {
                moving_lights: self.stage.lights.moving_len(),
                total_lights: self.stage.light_count(),
                lights_per_tile: self.lights_per_tile,
                tile_classes: self.tile_classes.clone(),
                recoveries: self.recoveries,
                msaa: g.renderer.config().msaa,
                shadows: g.renderer.shadow_stats(),
            };
            let drawn = self.panel.draw(
                &self.window,
                &mut g.panel,
                &g.gpu.device,
                &g.gpu.queue,
                &mut encoder,
                &panel_view,
                size,
                &self.options,
                &readout,
            );
            let Some(actions) = drawn else {
                // Destroyed from outside: nothing to present to.
                self.window_gone = true;
                return Ok(false);
            };
            actions
        } else {
            Vec::new()
        };
        let submission = g.gpu.queue.submit([encoder.finish()]);
        g.pacer.submitted(&g.gpu.device, submission)?;
        if let Some(t) = g.timer.as_mut() {
            self.last_times = t.latest_after_submit(&g.gpu.device).or(self.last_times);
        }
        self.window.pre_present_notify();
        g.surface.present(&g.gpu.device, &g.gpu.queue, frame);
        let errors = g.gpu.errors.take();
        if !errors.is_empty() {
            bail!("GPU validation error: {}", errors.join("\n"));
        }
        // The panel's statistics, once a second or so: reading them back waits for the GPU.
        let tiled = self.options.mode == tilelight::render::ShadingMode::Tiled;
        if self.panel.visible && presented % 60 == 0 {
            let stats = match tiled {
                true => Some(g.renderer.read_tile_stats(&g.gpu.device, &g.gpu.queue)?),
                false => None,
            };
            self.lights_per_tile = stats.as_ref().map(|s| s.mean_max());
            self.tile_classes = stats.and_then(|s| s.class_line());
        }
        if drawn != self.drawn {
            println!("frame {presented}: {drawn}");
            self.drawn = drawn;
        }
        self.panel
            .record(interval.as_secs_f64() * 1e3, self.last_times);
        for action in actions {
            self.apply(action);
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
        let recovered = match self.recoveries {
            0 => String::new(),
            n => format!(" - recovered from {n} lost device(s)"),
        };
        self.window.set_title(&format!(
            "tilelight stress - {} lights - {} {}px - msaa {} - {} - {fps:.1} fps - {times}{recovered}",
            self.stage.light_count(),
            cli::shading_name(&self.options),
            self.graphics.renderer.config().tile_size.pixels(),
            self.graphics.renderer.config().msaa.name(),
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
        if state.panel.on_window_event(&state.window, &event) {
            return;
        }
        match event {
            // A close request, or the window destroyed from outside (XDestroyWindow): either
            // ends the process, which has nothing left to draw into.
            WindowEvent::CloseRequested | WindowEvent::Destroyed => event_loop.exit(),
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
                let options = state.options;
                let action = match key {
                    KeyCode::Escape => return event_loop.exit(),
                    KeyCode::KeyP => {
                        state.panel.visible = !state.panel.visible;
                        return;
                    }
                    KeyCode::KeyM => Action::Mode(options.mode.toggled()),
                    KeyCode::KeyC => Action::Culling(options.culling.next()),
                    KeyCode::KeyA => Action::Msaa(state.graphics.renderer.config().msaa.next()),
                    KeyCode::KeyV => Action::View(options.debug_view.next()),
                    KeyCode::KeyL => Action::Markers(!options.show_lights),
                    KeyCode::ArrowUp => {
                        Action::Lights((state.stage.lights.moving_len() * 2).max(1))
                    }
                    KeyCode::ArrowDown => Action::Lights(state.stage.lights.moving_len() / 2),
                    _ => return,
                };
                state.apply(action);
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
                match state.frame(&self.args) {
                    Ok(true) => {}
                    Ok(false) if state.window_gone => return event_loop.exit(),
                    Ok(false) => return,
                    Err(e) => {
                        let Some(why) = state.device_lost(&e) else {
                            return self.fail(event_loop, e);
                        };
                        if let Err(e) = state.recover(&self.args, &why) {
                            return self
                                .fail(event_loop, e.context("recovering from a lost device"));
                        }
                        return;
                    }
                }
                let presented = state.counter.presented;
                if self.args.resize_at == Some(presented) {
                    let config = &state.graphics.surface.config;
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
