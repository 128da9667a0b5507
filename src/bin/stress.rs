//! `stress`: thousands of animated lights, in a window or headless, with per-pass GPU timings
//! and debug views.
//!
//! Window keys: WASD move, Q/E down/up, drag with the left mouse button to look, M switch tiled
//! and brute force, V cycle the debug views, Up/Down double/halve the light count, Esc quit.

mod shared;

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use clap::Parser;
use glam::{Vec2, Vec3};
use serde::Serialize;
use shared::{load_scene, write_png, FrameArgs, Mode};
use tilelight::gpu::GpuContext;
use tilelight::render::{
    max_lights, DebugView, GpuScene, GpuTimer, OffscreenTarget, PassTimes, RenderOptions, Renderer,
    RendererConfig, ShadingMode, OFFSCREEN_FORMAT,
};
use tilelight::scene::animation::LightAnimation;
use tilelight::scene::gltf_import::ImportOptions;
use tilelight::{Camera, Light, Scene};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

#[derive(Parser, Clone)]
#[command(
    name = "stress",
    version,
    about = "Thousands of animated lights: window or headless"
)]
struct Args {
    #[command(flatten)]
    frame: FrameArgs,
    /// Animated point and spot lights added to the scene's own.
    #[arg(long, default_value_t = 4096)]
    lights: usize,
    /// builtin:NAME (see `tilelight scenes`) or a glTF file.
    #[arg(long, default_value = "builtin:boxes")]
    scene: String,
    /// Frames to render (headless default 120; a window runs until closed).
    #[arg(long)]
    frames: Option<u64>,
    /// Render offscreen and print a timing table instead of opening a window.
    #[arg(long)]
    headless: bool,
    /// Write the figures as JSON (headless).
    #[arg(long)]
    json: Option<PathBuf>,
    /// Save the last frame as a PNG (headless).
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Window: ask for a 3/4-size window at this frame (for smoke tests).
    #[arg(long)]
    resize_at: Option<u64>,
}

fn main() -> ExitCode {
    shared::init_logging();
    let args: Args = match shared::parse_args() {
        Ok(args) => args,
        Err(code) => return code,
    };
    let result = if args.headless {
        headless(&args)
    } else {
        windowed(&args)
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// The scene without its animated lights, and the animated ones.
struct Stage {
    scene: Scene,
    /// The scene's own lights (they stay still).
    fixed: Vec<Light>,
    animation: LightAnimation,
    /// The lights of the current frame, reused from frame to frame.
    frame_lights: Vec<Light>,
}

impl Stage {
    fn new(args: &Args, count: usize, device: &wgpu::Device) -> anyhow::Result<Self> {
        let limit = max_lights(device);
        let mut scene = load_scene(&args.scene, 0, args.frame.seed, &ImportOptions::default())?;
        if (scene.lights.len() + count) as u64 > limit {
            bail!(
                "{} lights is more than this device holds: its storage buffer limit of {} bytes \
                 allows at most {limit} lights of {} bytes",
                scene.lights.len() + count,
                device.limits().max_storage_buffer_binding_size,
                tilelight::render::LIGHT_BYTES
            );
        }
        let fixed = std::mem::take(&mut scene.lights);
        let mut random = scene.clone();
        tilelight::scene::generated::add_random_lights(&mut random, count, args.frame.seed);
        Ok(Self {
            animation: LightAnimation::new(random.lights, args.frame.seed),
            scene,
            fixed,
            frame_lights: Vec::new(),
        })
    }

    fn light_count(&self) -> usize {
        self.fixed.len() + self.animation.len()
    }

    /// Moves the lights to time `t` and uploads them; returns the CPU milliseconds it took.
    fn update(
        &mut self,
        t: f32,
        gpu: &GpuContext,
        gpu_scene: &mut GpuScene,
    ) -> anyhow::Result<f64> {
        let start = Instant::now();
        self.animation.lights_at(t, &mut self.frame_lights);
        self.frame_lights.extend_from_slice(&self.fixed);
        gpu_scene.set_lights(&gpu.device, &gpu.queue, &self.frame_lights)?;
        Ok(start.elapsed().as_secs_f64() * 1e3)
    }
}

#[derive(Debug, Clone, Copy, Default, Serialize)]
struct Spread {
    median: f64,
    p95: f64,
}

fn spread(mut values: Vec<f64>) -> Spread {
    if values.is_empty() {
        return Spread::default();
    }
    values.sort_by(f64::total_cmp);
    let at = |q: f64| values[((values.len() - 1) as f64 * q).round() as usize];
    Spread {
        median: at(0.5),
        p95: at(0.95),
    }
}

#[derive(Serialize)]
struct Report {
    adapter: String,
    scene: String,
    lights: usize,
    width: u32,
    height: u32,
    mode: &'static str,
    tile: u32,
    frames: u64,
    /// "gpu timestamps", or "cpu wall time" where the adapter has no timestamp queries.
    timing_source: &'static str,
    gbuffer_ms: Option<Spread>,
    lighting_ms: Option<Spread>,
    present_ms: Option<Spread>,
    frame_ms: Spread,
    light_update_ms: Spread,
    lights_per_tile_mean: f64,
    lights_per_tile_max: u32,
}

fn headless(args: &Args) -> anyhow::Result<()> {
    let gpu = GpuContext::new_headless()?;
    println!("adapter: {}", gpu.adapter_summary());
    let mut stage = Stage::new(args, args.lights, &gpu.device)?;
    let config = RendererConfig {
        width: args.frame.width,
        height: args.frame.height,
        output_format: OFFSCREEN_FORMAT,
        tile_size: args.frame.tile,
    };
    let renderer = Renderer::new(&gpu.device, config)?;
    let mut gpu_scene = renderer.upload_scene(&gpu.device, &gpu.queue, &stage.scene)?;
    let output = OffscreenTarget::new(&gpu.device, args.frame.width, args.frame.height)?;
    let mut timer = GpuTimer::new(&gpu.device, &gpu.queue);
    let mut options = RenderOptions {
        mode: args.frame.mode.into(),
        debug_view: args.frame.view,
        ..Default::default()
    };
    let frames = args.frames.unwrap_or(120).max(1);
    let progress = indicatif::ProgressBar::new(frames);
    progress.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} frames {elapsed} (eta {eta})",
        )
        .expect("progress template"),
    );

    let (mut pass_times, mut frame_ms, mut update_ms) = (Vec::new(), Vec::new(), Vec::new());
    let mut in_flight = std::collections::VecDeque::new();
    // Frame time: the interval between one frame's completion and the next.
    let mut last_completion: Option<Instant> = None;
    let camera = stage.scene.camera;
    let render_frame =
        |gpu_scene: &GpuScene, options: &RenderOptions, timer: Option<&mut GpuTimer>| {
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            renderer.render(
                &gpu.queue,
                &mut encoder,
                gpu_scene,
                &camera,
                options,
                &output.view,
                timer,
            )?;
            anyhow::Ok(gpu.queue.submit([encoder.finish()]))
        };
    for frame in 0..frames {
        update_ms.push(stage.update(frame as f32 / 60.0, &gpu, &mut gpu_scene)?);
        let submission = render_frame(&gpu_scene, &options, timer.as_mut())?;
        if let Some(t) = timer.as_mut() {
            t.after_submit();
            pass_times.extend(t.collect(&gpu.device, false));
        }
        // Two frames in flight: wait for the one before last, never for this one.
        in_flight.push_back(submission);
        if in_flight.len() > 2 {
            let oldest = in_flight.pop_front().expect("a frame in flight");
            gpu.device
                .poll(wgpu::PollType::Wait {
                    submission_index: Some(oldest),
                    timeout: None,
                })
                .map_err(|e| anyhow::anyhow!("waiting for the GPU: {e}"))?;
            let now = Instant::now();
            if let Some(previous) = last_completion.replace(now) {
                frame_ms.push((now - previous).as_secs_f64() * 1e3);
            }
        }
        progress.inc(1);
    }
    gpu.finish()?;
    progress.finish_and_clear();
    if let Some(t) = timer.as_mut() {
        pass_times.extend(t.collect(&gpu.device, true));
    }
    // Culling statistics from one more frame, outside the timed ones.
    let stats = {
        render_frame(&gpu_scene, &options, None)?;
        renderer.read_tile_stats(&gpu.device, &gpu.queue)?
    };
    if let Some(path) = &args.screenshot {
        if args.frame.view == DebugView::Heatmap {
            options.heatmap_max = stats.heatmap_scale();
        }
        render_frame(&gpu_scene, &options, None)?;
        write_png(&output.read(&gpu.device, &gpu.queue)?, path)?;
        println!("wrote {}", path.display());
    }
    gpu.finish()?;

    let (mean, max) = stats.mean_max();
    let pick = |f: fn(&PassTimes) -> f64| {
        (!pass_times.is_empty()).then(|| spread(pass_times.iter().map(f).collect()))
    };
    let report = Report {
        adapter: gpu.adapter_summary(),
        scene: args.scene.clone(),
        lights: stage.light_count(),
        width: args.frame.width,
        height: args.frame.height,
        mode: if args.frame.mode == Mode::Tiled {
            "tiled"
        } else {
            "brute"
        },
        tile: args.frame.tile.pixels(),
        frames,
        timing_source: if pass_times.is_empty() {
            "cpu wall time"
        } else {
            "gpu timestamps"
        },
        gbuffer_ms: pick(|t| t.gbuffer_ms),
        lighting_ms: pick(|t| t.lighting_ms),
        present_ms: pick(|t| t.present_ms),
        frame_ms: spread(frame_ms),
        light_update_ms: spread(update_ms),
        lights_per_tile_mean: mean,
        lights_per_tile_max: max,
    };
    print_table(&report);
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&report)?)
            .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn print_table(r: &Report) {
    println!(
        "{} lights, {}x{}, {} mode, {}px tiles, {} frames, {}",
        r.lights, r.width, r.height, r.mode, r.tile, r.frames, r.scene
    );
    println!("{:<22} {:>10} {:>10}", "", "median", "p95");
    let row = |name: &str, s: Option<Spread>| match s {
        Some(s) => println!("{name:<22} {:>8.2}ms {:>8.2}ms", s.median, s.p95),
        None => println!("{name:<22} {:>10} {:>10}", "n/a", "n/a"),
    };
    row("G-buffer (GPU)", r.gbuffer_ms);
    row("lighting (GPU)", r.lighting_ms);
    row("present (GPU)", r.present_ms);
    row(
        &format!(
            "frame ({})",
            if r.gbuffer_ms.is_some() {
                "wall"
            } else {
                "cpu wall time"
            }
        ),
        Some(r.frame_ms),
    );
    row("light update (CPU)", Some(r.light_update_ms));
    println!(
        "lights per tile: mean {:.1}, max {}",
        r.lights_per_tile_mean, r.lights_per_tile_max
    );
}

fn windowed(args: &Args) -> anyhow::Result<()> {
    let event_loop = EventLoop::new()
        .context("opening a window needs a display (X11 or Wayland); use --headless without one")?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App {
        args: args.clone(),
        state: None,
        error: None,
    };
    event_loop.run_app(&mut app)?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

struct App {
    args: Args,
    state: Option<WindowState>,
    error: Option<anyhow::Error>,
}

/// A camera flown with WASD and the mouse.
struct FlyCamera {
    camera: Camera,
    yaw: f32,
    pitch: f32,
    speed: f32,
}

impl FlyCamera {
    fn new(camera: Camera, scene_size: f32) -> Self {
        let d = (camera.target - camera.eye).normalize();
        Self {
            camera,
            yaw: d.z.atan2(d.x),
            pitch: d.y.asin(),
            speed: scene_size.max(1.0) * 0.25,
        }
    }

    fn forward(&self) -> Vec3 {
        Vec3::new(
            self.pitch.cos() * self.yaw.cos(),
            self.pitch.sin(),
            self.pitch.cos() * self.yaw.sin(),
        )
    }

    fn update(&mut self, keys: &std::collections::HashSet<KeyCode>, look: Vec2, dt: f32) {
        self.yaw += look.x * 0.004;
        self.pitch = (self.pitch - look.y * 0.004).clamp(-1.5, 1.5);
        let forward = self.forward();
        let right = forward.cross(Vec3::Y).normalize_or(Vec3::X);
        let mut step = Vec3::ZERO;
        for (key, direction) in [
            (KeyCode::KeyW, forward),
            (KeyCode::KeyS, -forward),
            (KeyCode::KeyD, right),
            (KeyCode::KeyA, -right),
            (KeyCode::KeyE, Vec3::Y),
            (KeyCode::KeyQ, -Vec3::Y),
        ] {
            if keys.contains(&key) {
                step += direction;
            }
        }
        self.camera.eye += step * self.speed * dt;
        self.camera.target = self.camera.eye + forward;
    }
}

struct WindowState {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: GpuContext,
    renderer: Renderer,
    stage: Stage,
    gpu_scene: GpuScene,
    timer: Option<GpuTimer>,
    options: RenderOptions,
    fly: FlyCamera,
    keys: std::collections::HashSet<KeyCode>,
    dragging: bool,
    cursor: Option<Vec2>,
    look: Vec2,
    minimized: bool,
    started: Instant,
    last_frame: Instant,
    frames: u64,
    title_at: Instant,
    frames_since_title: u32,
    last_times: Option<PassTimes>,
    /// The previous frame's submission (the one before it is waited for).
    in_flight: Option<wgpu::SubmissionIndex>,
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
        let size = window.inner_size();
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
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&gpu.device, &config);
        let stage = Stage::new(args, args.lights, &gpu.device)?;
        let renderer = Renderer::new(
            &gpu.device,
            RendererConfig {
                width: config.width,
                height: config.height,
                output_format: format,
                tile_size: args.frame.tile,
            },
        )?;
        let gpu_scene = renderer.upload_scene(&gpu.device, &gpu.queue, &stage.scene)?;
        let size_of_scene = stage
            .scene
            .bounds()
            .map_or(10.0, |(lo, hi)| lo.distance(hi));
        Ok(Self {
            fly: FlyCamera::new(stage.scene.camera, size_of_scene),
            timer: GpuTimer::new(&gpu.device, &gpu.queue),
            options: RenderOptions {
                mode: args.frame.mode.into(),
                debug_view: args.frame.view,
                ..Default::default()
            },
            window,
            surface,
            config,
            gpu,
            renderer,
            stage,
            gpu_scene,
            keys: Default::default(),
            dragging: false,
            cursor: None,
            look: Vec2::ZERO,
            minimized: false,
            started: Instant::now(),
            last_frame: Instant::now(),
            frames: 0,
            title_at: Instant::now(),
            frames_since_title: 0,
            last_times: None,
            in_flight: None,
        })
    }

    fn resize(&mut self, width: u32, height: u32) -> anyhow::Result<()> {
        // A minimised window is 0x0: stop drawing until it comes back.
        self.minimized = width == 0 || height == 0;
        if self.minimized {
            return Ok(());
        }
        self.config.width = width;
        self.config.height = height;
        self.surface.configure(&self.gpu.device, &self.config);
        self.renderer.resize(&self.gpu.device, width, height)?;
        Ok(())
    }

    fn set_light_count(&mut self, args: &Args, count: usize) {
        match Stage::new(args, count, &self.gpu.device) {
            Ok(stage) => {
                self.stage.animation = stage.animation;
                println!("{} lights", self.stage.light_count());
            }
            Err(e) => eprintln!("{e:#}"),
        }
    }

    /// Draws and presents one frame; false when nothing was presented.
    fn frame(&mut self) -> anyhow::Result<bool> {
        if self.minimized {
            return Ok(false);
        }
        let now = Instant::now();
        let dt = (now - self.last_frame).as_secs_f32().min(0.1);
        self.last_frame = now;
        self.fly
            .update(&self.keys, std::mem::take(&mut self.look), dt);
        self.stage.update(
            self.started.elapsed().as_secs_f32(),
            &self.gpu,
            &mut self.gpu_scene,
        )?;

        let (surface_texture, suboptimal) = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) => (t, false),
            // Draw this frame, then set the surface up again once its texture is presented.
            wgpu::CurrentSurfaceTexture::Suboptimal(t) => (t, true),
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                return Ok(false)
            }
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                // The surface changed under us (resize, display change): set it up again.
                self.surface.configure(&self.gpu.device, &self.config);
                return Ok(false);
            }
            other => bail!("the window surface failed: {other:?}"),
        };
        if (
            surface_texture.texture.width(),
            surface_texture.texture.height(),
        ) != (self.renderer.config().width, self.renderer.config().height)
        {
            self.renderer.resize(
                &self.gpu.device,
                surface_texture.texture.width(),
                surface_texture.texture.height(),
            )?;
        }
        let view = surface_texture.texture.create_view(&Default::default());
        let mut encoder = self.gpu.device.create_command_encoder(&Default::default());
        let mut scene_camera = self.fly.camera;
        scene_camera.far = scene_camera.far.max(self.stage.scene.camera.far);
        self.renderer.render(
            &self.gpu.queue,
            &mut encoder,
            &self.gpu_scene,
            &scene_camera,
            &self.options,
            &view,
            self.timer.as_mut(),
        )?;
        let submission = self.gpu.queue.submit([encoder.finish()]);
        // At most two frames in flight: wait for the one before last before going on, so
        // the queue never grows without bound when presenting does not throttle.
        if let Some(oldest) = self.in_flight.replace(submission) {
            self.gpu
                .device
                .poll(wgpu::PollType::Wait {
                    submission_index: Some(oldest),
                    timeout: None,
                })
                .map_err(|e| anyhow::anyhow!("waiting for the GPU: {e}"))?;
        }
        if let Some(t) = self.timer.as_mut() {
            t.after_submit();
            if let Some(latest) = t.collect(&self.gpu.device, false).pop() {
                self.last_times = Some(latest);
            }
        }
        self.window.pre_present_notify();
        self.gpu.queue.present(surface_texture);
        if suboptimal {
            self.surface.configure(&self.gpu.device, &self.config);
        }
        let errors = self.gpu.errors.take();
        if !errors.is_empty() {
            bail!("GPU validation error: {}", errors.join("\n"));
        }
        self.frames += 1;
        self.frames_since_title += 1;
        self.update_title();
        Ok(true)
    }

    fn update_title(&mut self) {
        let elapsed = self.title_at.elapsed();
        if elapsed < Duration::from_millis(500) {
            return;
        }
        let fps = f64::from(self.frames_since_title) / elapsed.as_secs_f64();
        let times = self.last_times.map_or("GPU times n/a".to_string(), |t| {
            format!(
                "G {:.2} L {:.2} P {:.2} ms",
                t.gbuffer_ms, t.lighting_ms, t.present_ms
            )
        });
        let mode = match self.options.mode {
            ShadingMode::Tiled => "tiled",
            ShadingMode::BruteForce => "brute",
        };
        self.window.set_title(&format!(
            "tilelight stress - {} lights - {mode} {}px - {} - {fps:.1} fps - {times}",
            self.stage.light_count(),
            self.renderer.config().tile_size.pixels(),
            self.options.debug_view.name(),
        ));
        self.title_at = Instant::now();
        self.frames_since_title = 0;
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
                    KeyCode::KeyM => {
                        state.options.mode = match state.options.mode {
                            ShadingMode::Tiled => ShadingMode::BruteForce,
                            ShadingMode::BruteForce => ShadingMode::Tiled,
                        };
                    }
                    KeyCode::KeyV => state.options.debug_view = state.options.debug_view.next(),
                    KeyCode::ArrowUp => {
                        let count = (state.stage.animation.len() * 2).max(1);
                        state.set_light_count(&self.args, count);
                    }
                    KeyCode::ArrowDown => {
                        let count = state.stage.animation.len() / 2;
                        state.set_light_count(&self.args, count);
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
                if self.args.resize_at == Some(state.frames) {
                    let (w, h) = (state.config.width * 3 / 4, state.config.height * 3 / 4);
                    let _ = state
                        .window
                        .request_inner_size(winit::dpi::PhysicalSize::new(w.max(1), h.max(1)));
                }
                if self.args.frames.is_some_and(|n| state.frames >= n) {
                    println!("presented {} frames", state.frames);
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
