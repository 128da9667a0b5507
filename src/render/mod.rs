//! The renderer: G-buffer pass, light binning, tiled lighting pass and present pass, driven
//! on the caller's device, queue and encoder into the caller's texture view.

pub mod binning;
pub mod config;
pub mod gbuffer;
pub mod gpu_data;
pub mod gpu_scene;
pub mod layout;
pub mod lighting;
pub mod markers;
pub mod mipmaps;
pub mod offscreen;
pub mod present;
pub mod readback;
pub mod shaders;
pub mod targets;
pub mod timing;

use crate::error::{Error, Result};
use crate::scene::{Camera, Scene};

pub use binning::{BinningGrid, BinningMasks, BinningPass};
pub use config::{
    Culling, DebugView, RenderOptions, RendererConfig, ShadingMode, TileSize, Tonemap, CELL_SIZE,
};
pub use gbuffer::GBufferPass;
pub use gpu_scene::{check_light_count, max_lights, GpuScene, LIGHT_BYTES};
pub use layout::SceneLayouts;
pub use lighting::LightingPass;
pub use markers::MarkerPass;
pub use offscreen::{OffscreenTarget, OFFSCREEN_FORMAT};
pub use present::PresentPass;
pub use readback::{GBufferImage, HdrImage, TileStats};
pub use targets::RenderTargets;
pub use timing::{GpuTimer, PassTimes, Spread};

use gpu_data::FrameUniforms;

/// The passes, their size-dependent targets and the per-frame uniform buffer.
pub struct Renderer {
    device: wgpu::Device,
    config: RendererConfig,
    scene_layouts: SceneLayouts,
    gbuffer: GBufferPass,
    binning: BinningPass,
    lighting: LightingPass,
    markers: MarkerPass,
    present: PresentPass,
    targets: RenderTargets,
    frame_uniforms: wgpu::Buffer,
    frame_bind_group: wgpu::BindGroup,
    lighting_targets: wgpu::BindGroup,
    present_targets: wgpu::BindGroup,
}

impl Renderer {
    pub fn new(device: &wgpu::Device, config: RendererConfig) -> Result<Self> {
        let targets = RenderTargets::new(device, config.width, config.height, config.tile_size)?;
        let frame_layout = layout::frame_layout(device);
        let scene_layouts = SceneLayouts::new(device);
        let frame_uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("Renderer::frame_uniforms"),
            size: std::mem::size_of::<FrameUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("Renderer::frame"),
            layout: &frame_layout,
            entries: &layout::entries([frame_uniforms.as_entire_binding()]),
        });
        let gbuffer = GBufferPass::new(device, &frame_layout, &scene_layouts);
        let lighting = LightingPass::new(device, &frame_layout, &scene_layouts, config.tile_size);
        let binning = BinningPass::new(
            device,
            &frame_layout,
            &scene_layouts.lights,
            lighting.coarse_masks_layout(),
        );
        let markers = MarkerPass::new(device, &frame_layout, &scene_layouts);
        let present = PresentPass::new(device, &frame_layout, config.output_format);
        let lighting_targets = lighting.bind_targets(device, &targets);
        let present_targets = present.bind_targets(device, &targets);
        Ok(Self {
            device: device.clone(),
            config,
            scene_layouts,
            gbuffer,
            binning,
            lighting,
            markers,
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
        self.present_targets = self.present.bind_targets(device, &self.targets);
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
        GpuScene::new(device, queue, &self.scene_layouts, scene)
    }

    /// The coarse grid light binning uses at this size for `lights` lights, and so the bytes
    /// of masks a binned frame clears and fills.
    pub fn binning_grid(&self, lights: u32) -> BinningGrid {
        let limit = gpu_scene::storage_limit(&self.device);
        BinningGrid::new(self.config.width, self.config.height, lights, limit)
    }

    /// Records one frame into `encoder`: light binning (tiled shading with binned culling),
    /// G-buffer, lighting, then present into `output`, a view of this renderer's size and
    /// output format. The frame uniforms are written through `queue` and take effect at the
    /// next submit. Grows the binning masks when the size or light count needs more.
    #[allow(clippy::too_many_arguments)]
    pub fn render(
        &mut self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        camera: &Camera,
        options: &RenderOptions,
        output: &wgpu::TextureView,
        timer: Option<&mut GpuTimer>,
    ) -> Result<()> {
        options.validate().map_err(Error::InvalidOptions)?;
        camera.validate().map_err(Error::InvalidCamera)?;
        let aspect = self.config.width as f32 / self.config.height as f32;
        let (view_proj, view, eye) = gpu_data::camera_matrices(camera, aspect);
        let projection = camera.projection(aspect);
        let binned = options.mode == ShadingMode::Tiled && options.culling.binned();
        let grid = self.binning_grid(scene.light_count());
        // Only a binned frame needs the masks to hold its lights.
        if binned {
            self.binning
                .prepare(&self.device, &grid, scene.light_count())?;
        }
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
            viewport_width: self.config.width,
            viewport_height: self.config.height,
            near: camera.near,
            projection_scale: [projection.x_axis.x, projection.y_axis.y],
            coarse_size: grid.coarse_size,
            coarse_tiles_x: grid.tiles_x,
            coarse_tiles_y: grid.tiles_y,
            summary_words: grid.summary_words,
            mask_words: grid.mask_words,
            _pad0: 0,
        };
        queue.write_buffer(&self.frame_uniforms, 0, bytemuck::bytes_of(&uniforms));

        let begin = |timer: &Option<&mut GpuTimer>, scope, encoder: &mut _| {
            timer.as_ref().map(|t| t.begin_pass(scope, encoder))
        };
        let end = |timer: &Option<&mut GpuTimer>, query, encoder: &mut _| {
            if let (Some(t), Some(query)) = (timer, query) {
                t.end_pass(encoder, query);
            }
        };
        // Binning needs only the lights and the camera, not the G-buffer, so it goes first
        // (where a GPU could overlap it with the raster work). Right before the lighting
        // pass, two compute passes in a row, it made SwiftShader's lighting pass 10 to 20%
        // slower.
        if binned {
            let query = begin(&timer, timing::BINNING_SCOPE, encoder);
            self.binning.encode(
                encoder,
                &grid,
                &self.frame_bind_group,
                scene.lights_bind_group(),
                scene.light_count(),
                query
                    .as_ref()
                    .and_then(|q| q.compute_pass_timestamp_writes()),
            );
            end(&timer, query, encoder);
        }
        let query = begin(&timer, timing::SCOPES[0], encoder);
        self.gbuffer.encode(
            encoder,
            &self.targets,
            &self.frame_bind_group,
            scene,
            options.show_lights,
            query
                .as_ref()
                .and_then(|q| q.render_pass_timestamp_writes()),
        );
        end(&timer, query, encoder);
        let query = begin(&timer, timing::SCOPES[1], encoder);
        self.lighting.encode(
            encoder,
            &self.targets,
            &self.frame_bind_group,
            &self.lighting_targets,
            scene.lights_bind_group(),
            self.binning.read_group(),
            options.mode,
            options.culling,
            query
                .as_ref()
                .and_then(|q| q.compute_pass_timestamp_writes()),
        );
        end(&timer, query, encoder);
        if options.show_lights && scene.light_count() > 0 {
            let query = begin(&timer, timing::MARKER_SCOPE, encoder);
            self.markers.encode(
                encoder,
                &self.targets,
                &self.frame_bind_group,
                scene.lights_bind_group(),
                scene.light_count(),
                query
                    .as_ref()
                    .and_then(|q| q.render_pass_timestamp_writes()),
            );
            end(&timer, query, encoder);
        }
        let query = begin(&timer, timing::SCOPES[2], encoder);
        self.present.encode(
            encoder,
            &self.frame_bind_group,
            &self.present_targets,
            output,
            options.debug_view,
            query
                .as_ref()
                .and_then(|q| q.render_pass_timestamp_writes()),
        );
        end(&timer, query, encoder);
        if let Some(t) = timer {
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

    /// Reads back the light-binning masks of the last binned frame (None before one).
    pub fn read_binning_masks(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Option<BinningMasks>> {
        self.binning.read(device, queue)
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
