//! The renderer: light binning, cluster, shadow, G-buffer, tile classification, tiled
//! lighting, transparent, light marker and present passes, driven on the caller's device, queue and encoder into the caller's
//! texture view.

pub mod binning;
pub mod classify;
pub mod clusters;
pub mod config;
pub mod constants;
pub mod frame;
pub mod gbuffer;
pub mod gbuffer_readback;
pub mod gpu_data;
pub mod gpu_scene;
pub mod grids;
pub mod layout;
pub mod lighting;
pub mod limits;
pub mod markers;
pub mod mipmaps;
pub mod offscreen;
pub mod pipelines;
pub mod present;
pub mod readback;
pub mod shaders;
pub mod shadow_views;
pub mod shadows;
pub mod targets;
pub mod textures;
pub mod timing;
pub mod transparent;
pub mod view;

use std::sync::{Arc, Mutex};

use crate::error::{Error, Result};
use crate::scene::{Camera, Scene};

pub use binning::{BinningMasks, BinningPass, CoarseMasks};
pub use classify::ClassifyPass;
pub use clusters::{ClusterData, ClusterLists, ClusterPass};
pub use config::{
    Brdf, ClassList, Culling, DebugView, Msaa, RenderOptions, RendererConfig, ShadingMode, Shadows,
    TileClass, TileClasses, TileSize, Tonemap,
};
pub use constants::{CELL_SIZE, TILE_LIGHT_SLOTS};
pub use frame::{FrameContext, FramePass, FramePlan};
pub use gbuffer::GBufferPass;
pub use gbuffer_readback::GBufferReadback;
pub use gpu_data::LIGHT_BYTES;
pub use gpu_scene::GpuScene;
pub use grids::BinningGrid;
pub use layout::SceneLayouts;
pub use lighting::LightingPass;
pub use limits::{check_light_count, max_lights};
pub use markers::MarkerPass;
pub use offscreen::{OffscreenTarget, OFFSCREEN_FORMAT};
pub use present::PresentPass;
pub use readback::{GBufferImage, HdrImage, ShadowImage, TileStats};
pub use shadow_views::ShadowPlan;
pub use shadows::{ShadowPass, ShadowStats, SHADOW_FORMAT};
pub use targets::RenderTargets;
pub use timing::{GpuTimer, Pass, PassTimes, Spread};
pub use transparent::TransparentPass;
pub use view::{ViewBinding, ViewBindings, VIEW_GROUP};

use gpu_data::FrameUniforms;
use timing::LossRecord;
use view::ViewBuffers;

/// The passes (each owning what it alone writes), the frame's targets and the view group.
pub struct Renderer {
    device: wgpu::Device,
    config: RendererConfig,
    scene_layouts: SceneLayouts,
    view: ViewBindings,
    /// Bins the lights into the coarse masks it owns.
    binning: BinningPass,
    /// Lists each froxel's lights into the cluster lists it owns.
    clusters: ClusterPass,
    /// Draws the shadow views into the shadow atlas it owns.
    shadows: ShadowPass,
    gbuffer: GBufferPass,
    classify: ClassifyPass,
    lighting: LightingPass,
    transparent: TransparentPass,
    markers: MarkerPass,
    present: PresentPass,
    gbuffer_readback: GBufferReadback,
    targets: RenderTargets,
    /// Why the device was lost, once wgpu's device-lost callback has said so.
    lost: LossRecord,
}

impl Renderer {
    /// Builds the passes and targets on `device`. The renderer installs the device's lost
    /// callback: after a loss, [`Renderer::render`] and [`Renderer::upload_scene`] return
    /// [`Error::DeviceLost`], and [`Renderer::device_lost`] says why. wgpu keeps one callback
    /// a device, so of several renderers on one device the one made last hears of a loss, and
    /// a callback the caller sets later takes its place. (wgpu's device identity cannot tell
    /// devices of different instances apart, so the renderers cannot share one record.)
    pub fn new(device: &wgpu::Device, config: RendererConfig) -> Result<Self> {
        let lost = Arc::new(Mutex::new(None));
        let slot = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            let why = if message.is_empty() {
                format!("{reason:?}")
            } else {
                format!("{reason:?}: {message}")
            };
            *slot.lock().unwrap_or_else(|e| e.into_inner()) = Some(why);
        });
        let targets = RenderTargets::new(
            device,
            (config.width, config.height),
            config.tile_size,
            config.msaa,
        )?;
        let view = ViewBindings::new(device);
        let scene_layouts = SceneLayouts::new(device);
        let binning = BinningPass::new(device, &view);
        let clusters = ClusterPass::new(device, &view, &binning.masks);
        let tile = config.tile_size;
        Ok(Self {
            device: device.clone(),
            config,
            shadows: ShadowPass::new(device, &scene_layouts),
            gbuffer: GBufferPass::new(device, &view, &scene_layouts, config.msaa),
            classify: ClassifyPass::new(device, &view, &targets, tile),
            lighting: LightingPass::new(device, &view, &targets, tile),
            transparent: TransparentPass::new(device, &view, &scene_layouts, config.msaa),
            markers: MarkerPass::new(device, &view, &targets),
            present: PresentPass::new(device, &view, &targets, config.output_format, tile),
            gbuffer_readback: GBufferReadback::new(device, &view, &targets),
            binning,
            clusters,
            view,
            scene_layouts,
            targets,
            lost,
        })
    }

    /// Why the device was lost, if it was. A non-blocking poll first lets wgpu deliver a loss
    /// it has noticed.
    pub fn device_lost(&self) -> Option<String> {
        let _ = self.device.poll(wgpu::PollType::Poll);
        self.recorded_loss()
    }

    fn recorded_loss(&self) -> Option<String> {
        self.lost.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Fails with [`Error::DeviceLost`] once the device is gone. No poll of its own: wgpu
    /// delivers a loss at every submit and poll, and a frame should not pay for another.
    fn check_device(&self) -> Result<()> {
        self.recorded_loss()
            .map_or(Ok(()), |why| Err(Error::DeviceLost(why)))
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
        self.targets = RenderTargets::new(
            device,
            (width, height),
            self.config.tile_size,
            self.config.msaa,
        )?;
        self.classify.resize(device, &self.targets);
        self.lighting.resize(device, &self.targets);
        self.transparent.resize();
        self.markers.resize(device, &self.targets);
        self.present.resize(device, &self.targets);
        self.gbuffer_readback.resize(device, &self.targets);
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
        self.check_device()?;
        GpuScene::new(device, queue, &self.scene_layouts, scene)
    }

    /// The coarse grid light binning uses at this size for `lights` lights, and so the bytes
    /// of masks a binned frame clears and fills.
    pub fn binning_grid(&self, lights: u32) -> BinningGrid {
        let limit = limits::storage_limit(&self.device);
        BinningGrid::new(self.config.width, self.config.height, lights, limit)
    }

    /// Records one frame into `encoder`, into `output`, a view of this renderer's size and
    /// output format. The frame uniforms are written through `queue` and take effect at the
    /// next submit. A binned frame first grows the binning masks if it needs more, and a frame
    /// with cluster lists (clustered culling, or tiled shading of alpha-blended draws) them.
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
        self.check_device()?;
        options.validate().map_err(Error::InvalidOptions)?;
        camera.validate().map_err(Error::InvalidCamera)?;
        let (lights, size) = (scene.light_count(), (self.config.width, self.config.height));
        let grid = self.binning_grid(lights);
        self.transparent.prepare(&self.device, scene, camera, size);
        self.shadows
            .prepare(&self.device, queue, scene, camera, options, size)?;
        let shadowed = !self.shadows.plan().views.is_empty();
        let plan = FramePlan::new(options, !scene.transparent_draws.is_empty(), shadowed);
        self.lighting.prepare(&self.device, options, plan);
        let masks = &mut self.binning.masks;
        if plan.bins {
            masks.prepare(&self.device, &grid, lights)?;
            let lists = plan.lists.then_some((&grid, size));
            self.clusters.lists.prepare(&self.device, lists, masks)?;
        }
        let uniforms = FrameUniforms {
            shadow_views: self.shadows.plan().views.len() as u32,
            first_shadowed: self.shadows.first_shadowed(lights),
            ..FrameUniforms::new(camera, size, lights, scene.ambient(), options, &grid)
        };
        queue.write_buffer(&self.view.uniforms, 0, bytemuck::bytes_of(&uniforms));
        let no_atlas = self.view.no_atlas.clone();
        self.view.prepare(
            &self.device,
            ViewBuffers {
                lights: self
                    .shadows
                    .ordered_lights()
                    .unwrap_or(scene.lights_buffer()),
                coarse_masks: &masks.buffer,
                cluster_offsets: &self.clusters.lists.offsets,
                cluster_indices: &self.clusters.lists.indices,
                shadow_atlas: self.shadows.atlas_view().unwrap_or(&no_atlas),
                shadow_views: self.shadows.views_buffer(),
            },
        );
        let frame = FrameContext {
            view: self.view.shading(),
            culling_view: self.view.culling(),
            scene,
            options,
            plan,
            targets: &self.targets,
            output,
            timer: timer.as_deref(),
        };
        for pass in self.passes() {
            if pass.runs(&frame) {
                pass.encode(&frame, encoder);
            }
        }
        if let Some(timer) = timer {
            timer.end_frame(encoder, &self.lost);
        }
        Ok(())
    }

    /// The pass list, in [`Pass::ALL`] order. Binning needs only the lights and the camera, so
    /// it goes first, where a GPU can overlap it with the raster work (right before the
    /// lighting pass, two compute passes in a row, it also slowed SwiftShader's lighting pass).
    fn passes(&self) -> [&dyn FramePass; Pass::ALL.len()] {
        [
            &self.binning,
            &self.clusters,
            &self.shadows,
            &self.gbuffer,
            &self.classify,
            &self.lighting,
            &self.transparent,
            &self.markers,
            &self.present,
        ]
    }

    /// Reads back every sample of the G-buffer of the last frame rendered, with world
    /// positions rebuilt from depth as the lighting pass rebuilds an edge sample's.
    pub fn read_gbuffer(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<GBufferImage> {
        self.gbuffer_readback
            .read(device, queue, self.view.shading(), &self.targets)
    }

    /// Reads back the HDR output of the last frame's lighting pass.
    pub fn read_hdr(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<HdrImage> {
        let t = &self.targets;
        let bytes = readback::read_texture(device, queue, &t.hdr.texture)?;
        Ok(HdrImage::from_bytes(t.width, t.height, &bytes))
    }

    /// Reads back the light-binning masks of the last binned frame (None before one). They,
    /// and the cluster lists, name lights by their index in the lighting order: the scene's,
    /// but in a frame with shadow views the lights that have views come after the rest.
    pub fn read_binning_masks(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Option<BinningMasks>> {
        self.binning.masks.read(device, queue)
    }

    /// Reads back the cluster lists of the last frame that made them (None before one).
    pub fn read_cluster_lists(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Option<ClusterData>> {
        self.clusters.lists.read(device, queue)
    }

    /// What the last frame's shadows took: lights and views, views redrawn, caster draws,
    /// lights that did not fit, atlas bytes.
    pub fn shadow_stats(&self) -> ShadowStats {
        self.shadows.stats()
    }

    /// The last frame's shadow plan: every view with its tile, and each light's word.
    pub fn shadow_plan(&self) -> &ShadowPlan {
        self.shadows.plan()
    }

    /// Reads back the last frame's shadow atlas with its views and the lights' words, as the
    /// CPU reference looks shadows up in them (None before the first frame that casts).
    pub fn read_shadows(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Option<ShadowImage>> {
        self.shadows.read(device, queue)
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
