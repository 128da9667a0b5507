//! tilelight in a browser: the stress scene (or a dropped glTF file) with animated lights in a
//! canvas, on the browser's WebGPU. The page (index.html, main.js) drives it: one `frame` call
//! per animation frame, and setters for its controls. A frame counts as done when the GPU has
//! finished it, and at most two are in flight, so the frame time is the GPU's pace, not the
//! page's.

use std::sync::{Arc, Mutex};

use tilelight::render::{
    Brdf, Culling, DebugView, GpuScene, GpuTimer, PassTimes, RenderOptions, Renderer, Msaa, RendererConfig,
    Shadows,
    ShadingMode, TileClasses, TileSize,
};
use tilelight::scene::generated;
use tilelight::scene::gltf_import::{self, ImportOptions};
use tilelight::scene::stage::{LightSpread, Stage};
use wasm_bindgen::prelude::*;

/// The most animated lights the page offers (its control's limit).
#[wasm_bindgen]
pub fn max_lights() -> u32 {
    Stage::MAX_MOVING_LIGHTS as u32
}

fn js_error(e: impl std::fmt::Display) -> JsValue {
    JsValue::from_str(&e.to_string())
}

/// Frames submitted but not yet finished by the GPU, at most: more would only queue up behind
/// it, and the page would count frames the GPU has not drawn.
const MAX_FRAMES_IN_FLIGHT: u32 = 2;

/// What the GPU has finished: frames, when the latest finished, and the smoothed interval.
#[derive(Default)]
struct Completions {
    frames: u32,
    last_ms: Option<f64>,
    frame_ms: f64,
}

#[wasm_bindgen]
pub struct App {
    device: wgpu::Device,
    queue: wgpu::Queue,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    adapter_name: String,
    renderer: Renderer,
    stage: Stage,
    gpu_scene: GpuScene,
    options: RenderOptions,
    seed: u64,
    light_count: u32,
    /// Timestamp scopes where the adapter offers `timestamp-query`.
    timer: Option<GpuTimer>,
    last_times: Option<PassTimes>,
    submitted: u32,
    /// Filled in by the queue's work-done callbacks.
    completions: Arc<Mutex<Completions>>,
}

#[wasm_bindgen]
impl App {
    /// Sets up WebGPU on `canvas` and the stress scene with `lights` animated lights.
    pub async fn create(
        canvas: web_sys::HtmlCanvasElement,
        lights: u32,
        seed: u32,
    ) -> Result<App, JsValue> {
        console_error_panic_hook::set_once();
        let (width, height) = (canvas.width().max(1), canvas.height().max(1));
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::BROWSER_WEBGPU,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let surface = instance
            .create_surface(wgpu::SurfaceTarget::Canvas(canvas))
            .map_err(js_error)?;
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                compatible_surface: Some(&surface),
                ..Default::default()
            })
            .await
            .map_err(|e| js_error(format!("this browser offers no WebGPU adapter ({e})")))?;
        let (device, queue) = tilelight::gpu::request_device(&adapter)
            .await
            .map_err(js_error)?;
        let capabilities = surface.get_capabilities(&adapter);
        let format = capabilities
            .formats
            .first()
            .copied()
            .ok_or_else(|| js_error("the canvas supports no format"))?;
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width,
            height,
            present_mode: wgpu::PresentMode::Fifo,
            desired_maximum_frame_latency: 2,
            alpha_mode: wgpu::CompositeAlphaMode::Opaque,
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&device, &config);
        let renderer = Renderer::new(
            &device,
            RendererConfig {
                width,
                height,
                output_format: format,
                tile_size: TileSize::Px16,
                // Anti-aliased by default; `set_msaa` changes it.
                msaa: Msaa::X4,
            },
        )
        .map_err(js_error)?;
        let scene = generated::boxes();
        let gpu_scene = renderer
            .upload_scene(&device, &queue, &scene)
            .map_err(js_error)?;
        let mut app = App {
            adapter_name: match adapter.get_info().name {
                name if name.is_empty() => "WebGPU adapter".into(),
                name => name,
            },
            device,
            queue,
            surface,
            config,
            renderer,
            gpu_scene,
            stage: Stage::new(scene, 0, LightSpread::Benchmark, u64::from(seed), Brdf::Phong),
            options: RenderOptions {
                show_lights: true,
                ..Default::default()
            },
            seed: u64::from(seed),
            light_count: 0,
            timer: None,
            last_times: None,
            submitted: 0,
            completions: Arc::default(),
        };
        app.timer = GpuTimer::new(&app.device, &app.queue);
        app.set_light_count(lights)?;
        Ok(app)
    }

    pub fn adapter(&self) -> String {
        self.adapter_name.clone()
    }

    /// Whether the adapter offers timestamp queries (their results arrive frames late).
    pub fn has_gpu_timer(&self) -> bool {
        self.timer.is_some()
    }

    /// The latest frame's GPU time per pass, where the adapter has timestamp queries.
    pub fn gpu_times(&self) -> Option<String> {
        Some(format!("GPU: {}", self.last_times?))
    }

    /// The latest timed frame's GPU milliseconds over all passes.
    pub fn gpu_total_ms(&self) -> Option<f64> {
        Some(self.last_times?.total_ms())
    }

    /// The interval between frames the GPU finished, in milliseconds, smoothed; 0 until two
    /// have finished.
    pub fn frame_ms(&self) -> f64 {
        self.completions.lock().map_or(0.0, |c| c.frame_ms)
    }

    /// Frames the GPU has finished.
    pub fn frames_done(&self) -> u32 {
        self.completions.lock().map_or(0, |c| c.frames)
    }

    /// Destroys the device, as a driver reset or a lost GPU would: the next frame fails with
    /// the renderer's device-lost error (for the page's recovery test). The GPU timer goes
    /// first: a frame whose timestamp buffers had mapped before the destroy unmaps them, and
    /// wgpu-profiler's readback of it then panics (one run in four of the browser test).
    pub fn lose_device(&mut self) {
        self.timer = None;
        self.device.destroy();
    }

    /// Draws the frame of time `t` (seconds) into the canvas; false when nothing was drawn this
    /// time: two frames are still in flight, or the canvas had no texture (it is set up again
    /// for the next).
    pub fn frame(&mut self, t: f32) -> Result<bool, JsValue> {
        if let Some(why) = self.renderer.device_lost() {
            return Err(js_error(tilelight::Error::DeviceLost(why)));
        }
        if self.submitted - self.frames_done() >= MAX_FRAMES_IN_FLIGHT {
            return Ok(false);
        }
        self.gpu_scene
            .set_lights(&self.device, &self.queue, self.stage.lights_at(t))
            .map_err(js_error)?;
        let texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            _ => {
                self.surface.configure(&self.device, &self.config);
                return Ok(false);
            }
        };
        let view = texture.texture.create_view(&Default::default());
        let mut encoder = self.device.create_command_encoder(&Default::default());
        self.renderer
            .render(
                &self.queue,
                &mut encoder,
                &self.gpu_scene,
                &self.stage.scene.camera,
                &self.options,
                &view,
                self.timer.as_mut(),
            )
            .map_err(js_error)?;
        self.queue.submit([encoder.finish()]);
        self.submitted += 1;
        let completions = self.completions.clone();
        self.queue.on_submitted_work_done(move || {
            let now = js_sys::Date::now();
            if let Ok(mut c) = completions.lock() {
                if let Some(last) = c.last_ms {
                    let interval = now - last;
                    c.frame_ms = if c.frame_ms == 0.0 {
                        interval
                    } else {
                        0.9 * c.frame_ms + 0.1 * interval
                    };
                }
                c.last_ms = Some(now);
                c.frames += 1;
            }
        });
        if let Some(timer) = self.timer.as_mut() {
            // Results arrive a few frames late, as their buffers map; never waited for.
            self.last_times = timer.latest_after_submit(&self.device).or(self.last_times);
        }
        self.queue.present(texture);
        Ok(true)
    }

    /// Follows the canvas to a new size in pixels.
    pub fn resize(&mut self, width: u32, height: u32) -> Result<(), JsValue> {
        if width == 0 || height == 0 {
            return Ok(());
        }
        self.config.width = width;
        self.config.height = height;
        self.surface.configure(&self.device, &self.config);
        self.renderer
            .resize(&self.device, width, height)
            .map_err(js_error)
    }

    /// Replaces the animated lights with `count` new ones (at most `max_lights()`).
    pub fn set_light_count(&mut self, count: u32) -> Result<(), JsValue> {
        self.stage
            .set_moving_count((count as usize).min(Stage::MAX_MOVING_LIGHTS));
        self.light_count = self.stage.lights.moving_len() as u32;
        Ok(())
    }

    /// How to shade: `brute` (the brute-force reference), or tiled with a culling variant:
    /// `binned`, `binned-depth`, `flat` or `clustered`.
    pub fn set_shading(&mut self, name: &str) -> Result<(), JsValue> {
        if name == ShadingMode::BruteForce.name() {
            self.options.mode = ShadingMode::BruteForce;
        } else {
            self.options.culling = name.parse::<Culling>().map_err(js_error)?;
            self.options.mode = ShadingMode::Tiled;
        }
        Ok(())
    }

    /// Whether tiled frames with binned culling class their tiles: `off`, or the few-light
    /// threshold (a tile that at most this many lights reach shades them from its own list).
    pub fn set_classes(&mut self, name: &str) -> Result<(), JsValue> {
        self.options.tile_classes = name.parse::<TileClasses>().map_err(js_error)?;
        Ok(())
    }

    /// Which lights cast shadows: `off`, `marked` (a file's own lights and the default rig),
    /// `all`, or a count (the lights whose range covers the most of the screen).
    pub fn set_shadows(&mut self, name: &str) -> Result<(), JsValue> {
        self.options.shadows = name.parse::<Shadows>().map_err(js_error)?;
        Ok(())
    }

    /// A debug view by name: lit, heatmap, position, normal, albedo, shininess, edges, froxels.
    pub fn set_view(&mut self, name: &str) -> Result<(), JsValue> {
        self.options.debug_view = name.parse::<DebugView>().map_err(js_error)?;
        // The heatmap's scale: a hundred lights a pixel at most, or the count if fewer.
        self.options.heatmap_max = self.light_count.clamp(1, 100);
        Ok(())
    }

    /// G-buffer samples a pixel: 1, or 4 (edge pixels shaded at every sample). A new
    /// renderer, and the current scene uploaded to it.
    pub fn set_msaa(&mut self, samples: u32) -> Result<(), JsValue> {
        let msaa = samples.to_string().parse::<Msaa>().map_err(js_error)?;
        let mut config = *self.renderer.config();
        if config.msaa == msaa {
            return Ok(());
        }
        config.msaa = msaa;
        let renderer = Renderer::new(&self.device, config).map_err(js_error)?;
        self.gpu_scene = renderer
            .upload_scene(&self.device, &self.queue, &self.stage.scene)
            .map_err(js_error)?;
        self.renderer = renderer;
        Ok(())
    }

    /// The shading model by name: `phong` or `pbr` (glTF's metallic-roughness; a dropped
    /// file's default). The lights are converted to the model's units.
    pub fn set_brdf(&mut self, name: &str) -> Result<(), JsValue> {
        let brdf = name.parse::<Brdf>().map_err(js_error)?;
        self.options.brdf = brdf;
        self.stage.set_brdf(brdf);
        Ok(())
    }

    pub fn set_show_lights(&mut self, show: bool) {
        self.options.show_lights = show;
    }

    /// Replaces the scene with a glTF file's (.glb, or .gltf with embedded data); its own
    /// lights stay still, the animated ones are spread over it. A broken file changes nothing
    /// and returns the importer's message.
    pub fn load_gltf(&mut self, bytes: &[u8]) -> Result<(), JsValue> {
        let mut scene =
            gltf_import::load_slice(bytes, None, &ImportOptions::default()).map_err(js_error)?;
        if scene.lights.is_empty() {
            if let Some((lights, ambient)) = generated::default_rig(&scene, Brdf::Pbr) {
                scene.lights = lights;
                scene.ambient = ambient;
            }
        }
        let gpu_scene = self
            .renderer
            .upload_scene(&self.device, &self.queue, &scene)
            .map_err(js_error)?;
        let count = self.light_count as usize;
        // A file's materials and lights are written for glTF's metallic-roughness model.
        self.options.brdf = Brdf::Pbr;
        self.stage = Stage::new(scene, count, LightSpread::Scaled, self.seed, Brdf::Pbr);
        self.gpu_scene = gpu_scene;
        Ok(())
    }
}
