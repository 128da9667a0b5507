//! The renderer: G-buffer pass, tiled lighting pass and present pass, driven on the caller's
//! device, queue and encoder into the caller's texture view.

pub mod gbuffer;
pub mod gpu_data;
pub mod gpu_scene;
pub mod lighting;
pub mod offscreen;
pub mod present;
pub mod readback;
pub mod shaders;
pub mod targets;
pub mod timing;

use crate::error::{Error, Result};
use crate::scene::{Camera, Scene};

pub use gbuffer::GBufferPass;
pub use gpu_scene::{max_lights, GpuScene, LIGHT_BYTES};
pub use lighting::{LightingPass, ShadingMode, TileSize};
pub use offscreen::{OffscreenTarget, OFFSCREEN_FORMAT};
pub use present::{PresentPass, Tonemap};
pub use readback::{GBufferImage, HdrImage, TileStats};
pub use targets::RenderTargets;
pub use timing::{GpuTimer, PassTimes};

use gpu_data::FrameUniforms;

/// What a renderer is built for: its size, tile size and the format of the views it renders
/// into (a surface format or an offscreen one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RendererConfig {
    pub width: u32,
    pub height: u32,
    pub output_format: wgpu::TextureFormat,
    pub tile_size: TileSize,
}

/// Per-frame choices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    pub mode: ShadingMode,
    pub tonemap: Tonemap,
    /// Multiplies the HDR radiance before the tonemap; > 0.
    pub exposure: f32,
    /// Tint specular highlights by the surface colour (off: white highlights).
    pub specular_tint: bool,
    pub debug_view: DebugView,
    /// Lights per pixel at the top of the heatmap's scale; 0 means the scene's light count.
    pub heatmap_max: u32,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            mode: ShadingMode::Tiled,
            tonemap: Tonemap::Aces,
            exposure: 1.0,
            specular_tint: false,
            debug_view: DebugView::Lit,
            heatmap_max: 0,
        }
    }
}

/// What the present pass shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DebugView {
    /// The lit image.
    #[default]
    Lit,
    /// Lights each pixel evaluates (its 8x8 cell's), on a colour scale with a legend.
    Heatmap,
    /// World position, as a 4-unit colour grid.
    Position,
    /// Normal, mapped from -1..1 to 0..1.
    Normal,
    /// Surface colour (linear, shown sRGB-encoded).
    Albedo,
    /// Phong shininess, log2 scaled: black 1, white 4096.
    Shininess,
}

impl DebugView {
    pub const ALL: [Self; 6] = [
        Self::Lit,
        Self::Heatmap,
        Self::Position,
        Self::Normal,
        Self::Albedo,
        Self::Shininess,
    ];

    fn shader_id(self) -> u32 {
        self as u32
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Lit => "lit",
            Self::Heatmap => "heatmap",
            Self::Position => "position",
            Self::Normal => "normal",
            Self::Albedo => "albedo",
            Self::Shininess => "shininess",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == name)
    }

    /// The view after this one, wrapping round.
    pub fn next(self) -> Self {
        Self::ALL[(self as usize + 1) % Self::ALL.len()]
    }
}

/// The three passes, their size-dependent targets and the per-frame uniform buffer.
pub struct Renderer {
    config: RendererConfig,
    pub gbuffer: GBufferPass,
    pub lighting: LightingPass,
    pub present: PresentPass,
    targets: RenderTargets,
    frame_uniforms: wgpu::Buffer,
    frame_bind_group: wgpu::BindGroup,
    lighting_targets: wgpu::BindGroup,
    present_targets: wgpu::BindGroup,
}

/// A layout entry for a 2D float texture (read with textureLoad unless `filterable`).
pub(crate) fn texture_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    filterable: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// A layout entry for a storage buffer.
pub(crate) fn storage_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    read_only: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn frame_layout_entry(visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding: 0,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<FrameUniforms>() as u64),
        },
        count: None,
    }
}

impl Renderer {
    pub fn new(device: &wgpu::Device, config: RendererConfig) -> Result<Self> {
        let targets = RenderTargets::new(device, config.width, config.height, config.tile_size)?;
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("Renderer::frame_layout"),
            entries: &[frame_layout_entry(
                wgpu::ShaderStages::VERTEX_FRAGMENT | wgpu::ShaderStages::COMPUTE,
            )],
        });
        let frame_uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("Renderer::frame_uniforms"),
            size: std::mem::size_of::<FrameUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("Renderer::frame"),
            layout: &frame_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_uniforms.as_entire_binding(),
            }],
        });
        let gbuffer = GBufferPass::new(device, &frame_layout);
        let lighting = LightingPass::new(device, &frame_layout, config.tile_size);
        let present = PresentPass::new(
            device,
            frame_layout_entry(wgpu::ShaderStages::FRAGMENT),
            config.output_format,
        );
        let lighting_targets = lighting.bind_targets(device, &targets);
        let present_targets = present.bind_targets(device, &targets, &frame_uniforms);
        Ok(Self {
            config,
            gbuffer,
            lighting,
            present,
            targets,
            frame_uniforms,
            frame_bind_group,
            lighting_targets,
            present_targets,
        })
    }

    pub fn config(&self) -> &RendererConfig {
        &self.config
    }

    pub fn targets(&self) -> &RenderTargets {
        &self.targets
    }

    /// Rebuilds the size-dependent targets. A zero size is an error (a minimised window
    /// should skip rendering instead of resizing to 0x0).
    pub fn resize(&mut self, device: &wgpu::Device, width: u32, height: u32) -> Result<()> {
        if (width, height) == (self.config.width, self.config.height) {
            return Ok(());
        }
        self.targets = RenderTargets::new(device, width, height, self.config.tile_size)?;
        self.lighting_targets = self.lighting.bind_targets(device, &self.targets);
        self.present_targets =
            self.present
                .bind_targets(device, &self.targets, &self.frame_uniforms);
        self.config.width = width;
        self.config.height = height;
        Ok(())
    }

    /// Uploads a scene for this renderer.
    pub fn upload_scene(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
    ) -> Result<GpuScene> {
        GpuScene::new(device, queue, self, scene)
    }

    /// Records one frame into `encoder`: G-buffer, lighting, then present into `output`, a
    /// view of this renderer's size and output format. The frame uniforms are written through
    /// `queue` and take effect at the next submit.
    #[allow(clippy::too_many_arguments)]
    pub fn render(
        &self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        camera: &Camera,
        options: &RenderOptions,
        output: &wgpu::TextureView,
        mut timer: Option<&mut GpuTimer>,
    ) -> Result<()> {
        if !(options.exposure.is_finite() && options.exposure > 0.0) {
            return Err(Error::InvalidScene(format!(
                "exposure must be finite and positive, not {}",
                options.exposure
            )));
        }
        camera.validate().map_err(Error::InvalidScene)?;
        let aspect = self.config.width as f32 / self.config.height as f32;
        let (view_proj, view, eye) = gpu_data::camera_matrices(camera, aspect);
        let uniforms = FrameUniforms {
            view_proj: view_proj.to_cols_array_2d(),
            view: view.to_cols_array_2d(),
            camera_position: eye.to_array(),
            light_count: scene.light_count(),
            ambient: scene.ambient().to_array(),
            specular_tint: u32::from(options.specular_tint),
            exposure: options.exposure,
            tonemap: options.tonemap.shader_id(),
            debug_view: options.debug_view.shader_id(),
            heatmap_max: if options.heatmap_max == 0 {
                scene.light_count().max(1)
            } else {
                options.heatmap_max
            },
            tile_size: self.config.tile_size.pixels(),
            _pad0: 0,
            _pad1: 0,
            _pad2: 0,
        };
        queue.write_buffer(&self.frame_uniforms, 0, bytemuck::bytes_of(&uniforms));

        let timed = timer.as_mut().is_some_and(|t| t.begin_frame());
        let queries = if timed { timer.as_deref() } else { None };
        self.gbuffer.encode(
            encoder,
            &self.targets,
            &self.frame_bind_group,
            scene,
            queries.map(|t| t.render_writes(0)),
        );
        self.lighting.encode(
            encoder,
            &self.targets,
            &self.lighting_targets,
            &self.frame_bind_group,
            scene.lights_bind_group(),
            options.mode,
            queries.map(|t| t.compute_writes(1)),
        );
        self.present.encode(
            encoder,
            &self.present_targets,
            output,
            queries.map(|t| t.render_writes(2)),
        );
        if let Some(t) = timer.filter(|_| timed) {
            t.end_frame(encoder);
        }
        Ok(())
    }

    /// Reads back the G-buffer of the last frame rendered.
    pub fn read_gbuffer(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<GBufferImage> {
        let t = &self.targets;
        Ok(GBufferImage {
            width: t.width,
            height: t.height,
            position: readback::f32_texels(&readback::read_texture(
                device,
                queue,
                &t.position.texture,
            )?),
            normal: readback::f16_texels(&readback::read_texture(
                device,
                queue,
                &t.normal.texture,
            )?),
            albedo: readback::f16_texels(&readback::read_texture(
                device,
                queue,
                &t.albedo.texture,
            )?),
        })
    }

    /// Reads back the HDR output of the last frame's lighting pass.
    pub fn read_hdr(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<HdrImage> {
        let t = &self.targets;
        let bytes = readback::read_texture(device, queue, &t.hdr.texture)?;
        Ok(HdrImage::from_bytes(t.width, t.height, &bytes))
    }

    /// Reads back how many lights passed culling in each tile of the last frame.
    pub fn read_tile_stats(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<TileStats> {
        let bytes = readback::read_buffer(device, queue, &self.targets.tile_stats)?;
        Ok(TileStats::from_raw(
            self.targets.tiles_x,
            self.targets.tiles_y,
            self.config.tile_size,
            &bytemuck::pod_collect_to_vec(&bytes),
        ))
    }
}
