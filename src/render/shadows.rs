//! Shadow pass: draws each shadow view the frame's plan (`shadow_views.rs`) needs redrawn into
//! its tile of the shadow atlas, depth only, with only the casters whose bounds meet the view;
//! and owns the atlas and the view records the view group binds.
//!
//! A tile is kept from the frame before, not redrawn, while the scene is the same, the atlas
//! layout (every view's tile, in order) is the same and the view's matrix is bit for bit the
//! same (the matrix holds the light's position, direction, range and cone, and for a cascade
//! the camera's slice). Anything else redraws it: a moved light or camera slice, a resized
//! tile, a new scene or a new atlas.

use crate::error::{Error, Result};
use crate::render::config::RenderOptions;
use crate::render::constants::SHADOW_NONE;
use crate::render::frame::{FrameContext, FramePass};
use crate::render::gpu_data::{GpuLight, GpuShadowView, Vertex};
use crate::render::gpu_scene::GpuScene;
use crate::render::layout::SceneLayouts;
use crate::render::pipelines::pipeline_layout;
use crate::render::readback::{self, ShadowImage};
use crate::render::shaders::ShaderVariant;
use crate::render::shadow_views::{PlanInput, ShadowPlan, ViewKey};
use crate::render::timing::Pass;
use crate::scene::Camera;

/// The shadow atlas's format: 32-bit float depth, a WebGPU core format every device filters
/// in comparisons.
pub const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// What one frame's shadows took.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ShadowStats {
    /// Lights that cast a shadow this frame.
    pub lights: u32,
    /// Their views (cube faces, spot views and cascades).
    pub views: u32,
    /// Views the shadow pass redrew (the rest kept their tiles from an earlier frame).
    pub views_drawn: u32,
    /// Caster draws the shadow pass recorded.
    pub draws: u32,
    /// Lights asked to cast that reach the screen but did not fit the atlas at the smallest
    /// tile: they shade unshadowed.
    pub unfit: u32,
    /// Bytes of the shadow atlas (0 before the first frame that casts).
    pub atlas_bytes: u64,
    /// Atlas texels the views use.
    pub texels: u64,
}

/// The atlas texture and its view.
struct Atlas {
    side: u32,
    texture: wgpu::Texture,
    view: wgpu::TextureView,
}

/// A storage buffer of records that grows to fit.
struct Records {
    label: &'static str,
    buffer: wgpu::Buffer,
}

impl Records {
    fn new(device: &wgpu::Device, label: &'static str) -> Self {
        Self {
            label,
            buffer: Self::make(device, label, 256),
        }
    }

    fn make(device: &wgpu::Device, label: &str, size: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Writes `bytes` at the start, into a larger buffer first if they do not fit.
    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        if bytes.len() as u64 > self.buffer.size() {
            let size = (bytes.len() as u64).next_power_of_two();
            self.buffer = Self::make(device, self.label, size);
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
    }
}

/// The lights in the lighting order, which the view group binds in frames with shadow views:
/// the lights without views first, then those with, each part in the scene's order, each with
/// its shadow word. So every light loop of the lighting pass can split into a loop without the
/// lookup and one with it. Rewritten only when the scene, its lights or the words change.
struct OrderedLights {
    records: Records,
    /// The scene and its lights' version the records were made from, and the words.
    made_from: Option<(u64, u64)>,
    words: Vec<u32>,
    /// Per scene light, its index in the lighting order.
    slots: Vec<u32>,
    /// The first light with shadow views in the lighting order.
    first_shadowed: u32,
    staging: Vec<GpuLight>,
}

impl OrderedLights {
    fn new(device: &wgpu::Device) -> Self {
        Self {
            records: Records::new(device, "ShadowPass::ordered_lights"),
            made_from: None,
            words: Vec::new(),
            slots: Vec::new(),
            first_shadowed: 0,
            staging: Vec::new(),
        }
    }

    /// Orders `scene`'s lights by `words` (one a light, `SHADOW_NONE` for a light without
    /// views), unless they are ordered so already.
    fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        words: &[u32],
    ) {
        let from = (scene.id(), scene.lights_version());
        if self.made_from == Some(from) && self.words == words {
            return;
        }
        let lights = scene.lights();
        self.staging.clear();
        self.slots.clear();
        self.slots.resize(lights.len(), 0);
        for casting in [false, true] {
            if casting {
                self.first_shadowed = self.staging.len() as u32;
            }
            for (i, (light, &shadow)) in lights.iter().zip(words).enumerate() {
                if (shadow != SHADOW_NONE) == casting {
                    self.slots[i] = self.staging.len() as u32;
                    self.staging.push(GpuLight {
                        shadow,
                        ..GpuLight::from(light)
                    });
                }
            }
        }
        self.records
            .write(device, queue, bytemuck::cast_slice(&self.staging));
        self.made_from = Some(from);
        self.words.clear();
        self.words.extend_from_slice(words);
    }
}

/// One view to redraw: its tile and the range of `ShadowPass::casters` it draws.
struct Redraw {
    tile: [u32; 3],
    casters: std::ops::Range<usize>,
}

pub struct ShadowPass {
    clear: wgpu::RenderPipeline,
    opaque: wgpu::RenderPipeline,
    cutout: wgpu::RenderPipeline,
    view_layout: wgpu::BindGroupLayout,
    /// Per redrawn view, its matrix at a multiple of `slot` bytes, bound at a dynamic offset.
    matrices: wgpu::Buffer,
    matrices_group: wgpu::BindGroup,
    slot: u64,
    atlas: Option<Atlas>,
    /// Whether this frame's pass first clears the whole atlas (it is new): texels no view has
    /// drawn then read as far, not as zero.
    clear_atlas: bool,
    views: Records,
    ordered: OrderedLights,
    plan: ShadowPlan,
    /// The camera of the last frame (its view matrix picks the cascades).
    camera_view: glam::Mat4,
    /// What each tile held after the last frame, in plan order, and of which scene.
    held: Vec<ViewKey>,
    held_scene: Option<u64>,
    redraws: Vec<Redraw>,
    casters: Vec<u32>,
    stats: ShadowStats,
    // Reused space: a still frame allocates nothing.
    gpu_views: Vec<GpuShadowView>,
    keys: Vec<ViewKey>,
    matrix_bytes: Vec<u8>,
}

impl ShadowPass {
    pub fn new(device: &wgpu::Device, scene_layouts: &SceneLayouts) -> Self {
        let slot = u64::from(device.limits().min_uniform_buffer_offset_alignment).max(64);
        let view_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ShadowPass::view_layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(64),
                },
                count: None,
            }],
        });
        let layout = pipeline_layout(
            device,
            "ShadowPass::pipeline_layout",
            &[
                &view_layout,
                &scene_layouts.instances,
                &scene_layouts.material,
            ],
        );
        // The clear binds nothing, so it may run before any group is set.
        let clear_layout = pipeline_layout(device, "ShadowPass::clear_layout", &[]);
        let module = ShaderVariant::ShadowCasters.create_module(device);
        let pipeline = |label,
                        vertex: &str,
                        buffers: &[Option<wgpu::VertexBufferLayout>],
                        fragment: Option<&str>,
                        clear: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(if clear { &clear_layout } else { &layout }),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some(vertex),
                    compilation_options: Default::default(),
                    buffers,
                },
                // Both faces cast: a single-sided floor or leaf shadows from either side.
                primitive: wgpu::PrimitiveState {
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: SHADOW_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(if clear {
                        wgpu::CompareFunction::Always
                    } else {
                        wgpu::CompareFunction::Less
                    }),
                    stencil: Default::default(),
                    // Slope-scaled: a caster's depth moves away from the light by how steeply
                    // it slopes in the view, where one texel spans the most depth.
                    bias: if clear {
                        Default::default()
                    } else {
                        wgpu::DepthBiasState {
                            constant: 0,
                            slope_scale: 1.5,
                            clamp: 0.0,
                        }
                    },
                }),
                multisample: Default::default(),
                fragment: fragment.map(|entry| wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    targets: &[],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let vertices = [Some(Vertex::layout())];
        let clear = pipeline("ShadowPass::clear", "vs_fullscreen", &[], None, true);
        let opaque = pipeline("ShadowPass::opaque", "vs_caster", &vertices, None, false);
        let cutout = pipeline(
            "ShadowPass::cutout",
            "vs_caster",
            &vertices,
            Some("fs_cutout"),
            false,
        );
        let (matrices, matrices_group) = Self::matrix_slots(device, &view_layout, slot, 64);
        Self {
            clear,
            opaque,
            cutout,
            view_layout,
            matrices,
            matrices_group,
            slot,
            atlas: None,
            clear_atlas: false,
            views: Records::new(device, "ShadowPass::views"),
            ordered: OrderedLights::new(device),
            plan: ShadowPlan::default(),
            camera_view: glam::Mat4::IDENTITY,
            held: Vec::new(),
            held_scene: None,
            redraws: Vec::new(),
            casters: Vec::new(),
            stats: ShadowStats::default(),
            gpu_views: Vec::new(),
            keys: Vec::new(),
            matrix_bytes: Vec::new(),
        }
    }

    fn matrix_slots(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        slot: u64,
        slots: u64,
    ) -> (wgpu::Buffer, wgpu::BindGroup) {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ShadowPass::matrices"),
            size: slot * slots,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ShadowPass::matrices"),
            layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(64),
                }),
            }],
        });
        (buffer, group)
    }

    /// Plans the frame's shadows, makes the atlas at the first frame that casts (or when its
    /// size changes), writes the view records, and picks the views to redraw with their
    /// casters.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        camera: &Camera,
        options: &RenderOptions,
        size: (u32, u32),
    ) -> Result<()> {
        let limit = device.limits().max_texture_dimension_2d;
        if options.shadow_atlas > limit {
            return Err(Error::ExceedsDevice {
                what: "the shadow atlas".into(),
                size: options.shadow_atlas.into(),
                limit: limit.into(),
                unit: "texels a side",
            });
        }
        self.plan.plan(&PlanInput {
            lights: scene.lights(),
            shadows: options.shadows,
            camera,
            size,
            atlas: options.shadow_atlas,
            bounds: scene.bounds(),
        });
        self.camera_view = camera.view();
        self.redraws.clear();
        self.casters.clear();
        let views = &self.plan.views;
        self.clear_atlas =
            !views.is_empty() && self.atlas.as_ref().map(|a| a.side) != Some(options.shadow_atlas);
        if self.clear_atlas {
            self.atlas = Some(Self::make_atlas(device, options.shadow_atlas));
            self.held.clear();
        }
        self.keys.clear();
        self.keys.extend(views.iter().map(|v| v.key()));
        let same_layout = self.held_scene == Some(scene.id())
            && self.held.len() == self.keys.len()
            && self.held.iter().zip(&self.keys).all(|(a, b)| a.1 == b.1);
        self.matrix_bytes.clear();
        let slot = self.slot as usize;
        for (i, view) in views.iter().enumerate() {
            if same_layout && self.held[i] == self.keys[i] {
                continue;
            }
            let start = self.casters.len();
            self.casters.extend(
                scene
                    .draws
                    .iter()
                    .enumerate()
                    .filter(|(_, d)| view.meets(d.bounds))
                    .map(|(k, _)| k as u32),
            );
            self.redraws.push(Redraw {
                tile: view.tile,
                casters: start..self.casters.len(),
            });
            // Each redrawn view's matrix at the start of its slot.
            let at = self.matrix_bytes.len();
            self.matrix_bytes.resize(at + slot, 0);
            self.matrix_bytes[at..at + 64].copy_from_slice(bytemuck::bytes_of(&view.gpu.view_proj));
        }
        if !self.matrix_bytes.is_empty() {
            let needed = self.matrix_bytes.len() as u64;
            if needed > self.matrices.size() {
                let slots = (needed / self.slot).next_power_of_two();
                (self.matrices, self.matrices_group) =
                    Self::matrix_slots(device, &self.view_layout, self.slot, slots);
            }
            queue.write_buffer(&self.matrices, 0, &self.matrix_bytes);
        }
        std::mem::swap(&mut self.held, &mut self.keys);
        self.held_scene = Some(scene.id());
        if !views.is_empty() {
            self.ordered
                .update(device, queue, scene, &self.plan.light_words);
        }
        // The records name each view's light by its index in the lighting order.
        let slots = &self.ordered.slots;
        self.gpu_views.clear();
        self.gpu_views.extend(views.iter().map(|v| GpuShadowView {
            light: slots[v.gpu.light as usize],
            ..v.gpu
        }));
        self.views
            .write(device, queue, bytemuck::cast_slice(&self.gpu_views));
        self.stats = ShadowStats {
            lights: self
                .plan
                .light_words
                .iter()
                .filter(|&&w| w != SHADOW_NONE)
                .count() as u32,
            views: views.len() as u32,
            views_drawn: self.redraws.len() as u32,
            draws: self.casters.len() as u32,
            unfit: self.plan.unfit,
            atlas_bytes: self
                .atlas
                .as_ref()
                .map_or(0, |a| u64::from(a.side).pow(2) * 4),
            texels: views.iter().map(|v| u64::from(v.tile[2]).pow(2)).sum(),
        };
        Ok(())
    }

    fn make_atlas(device: &wgpu::Device, side: u32) -> Atlas {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("ShadowPass::atlas"),
            size: wgpu::Extent3d {
                width: side,
                height: side,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: SHADOW_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        Atlas {
            side,
            texture,
            view,
        }
    }

    /// What the last frame's shadows took.
    pub fn stats(&self) -> ShadowStats {
        self.stats
    }

    /// The atlas view the view group binds, once there is one.
    pub(crate) fn atlas_view(&self) -> Option<&wgpu::TextureView> {
        self.atlas.as_ref().map(|a| &a.view)
    }

    /// Reads back the last frame's atlas with the records the shaders read it by (None
    /// before the first frame that casts).
    pub fn read(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Option<ShadowImage>> {
        let Some(atlas) = &self.atlas else {
            return Ok(None);
        };
        let bytes = readback::read_texture(device, queue, &atlas.texture)?;
        Ok(Some(ShadowImage {
            side: atlas.side,
            depth: bytemuck::pod_collect_to_vec(&bytes),
            views: self.gpu_views.clone(),
            light_words: self.plan.light_words.clone(),
            camera_view: self.camera_view,
        }))
    }

    pub(crate) fn views_buffer(&self) -> &wgpu::Buffer {
        &self.views.buffer
    }

    /// The lights the view group binds in the lighting order, when the last frame had shadow
    /// views (the scene's own records are in that order otherwise).
    pub(crate) fn ordered_lights(&self) -> Option<&wgpu::Buffer> {
        (!self.plan.views.is_empty()).then_some(&self.ordered.records.buffer)
    }

    /// Where the lights with shadow views start in the last frame's lighting order: `lights`,
    /// the light count, in a frame without shadow views.
    pub fn first_shadowed(&self, lights: u32) -> u32 {
        if self.plan.views.is_empty() {
            lights
        } else {
            self.ordered.first_shadowed
        }
    }

    /// The last frame's plan: its views and the lights' words.
    pub fn plan(&self) -> &ShadowPlan {
        &self.plan
    }
}

impl FramePass for ShadowPass {
    fn pass(&self) -> Pass {
        Pass::Shadows
    }

    fn runs(&self, _frame: &FrameContext) -> bool {
        !self.redraws.is_empty()
    }

    /// Clears and redraws each view to redraw, in one render pass over the atlas that keeps
    /// the other tiles.
    fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder) {
        let Some(atlas) = &self.atlas else {
            return;
        };
        let desc = wgpu::RenderPassDescriptor {
            label: Some(Pass::Shadows.scope()),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &atlas.view,
                depth_ops: Some(wgpu::Operations {
                    load: if self.clear_atlas {
                        wgpu::LoadOp::Clear(1.0)
                    } else {
                        wgpu::LoadOp::Load
                    },
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        };
        let scene = frame.scene;
        frame.render_pass(encoder, desc, |pass| {
            pass.set_bind_group(1, &scene.scene_bind_group, &[]);
            for (slot, redraw) in self.redraws.iter().enumerate() {
                let [x, y, side] = redraw.tile;
                let (xf, yf, sf) = (x as f32, y as f32, side as f32);
                let offset = (slot as u64 * self.slot) as u32;
                pass.set_bind_group(0, &self.matrices_group, &[offset]);
                pass.set_scissor_rect(x, y, side, side);
                // The fullscreen triangle at depth 0, squeezed to depth 1: the tile's clear.
                pass.set_viewport(xf, yf, sf, sf, 1.0, 1.0);
                pass.set_pipeline(&self.clear);
                pass.draw(0..3, 0..1);
                pass.set_viewport(xf, yf, sf, sf, 0.0, 1.0);
                let mut cutout = None;
                for &k in &self.casters[redraw.casters.clone()] {
                    let draw = &scene.draws[k as usize];
                    if cutout != Some(draw.cutout) {
                        pass.set_pipeline(if draw.cutout {
                            &self.cutout
                        } else {
                            &self.opaque
                        });
                        cutout = Some(draw.cutout);
                    }
                    scene.record(pass, draw);
                }
            }
        });
    }
}
