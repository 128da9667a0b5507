//! A scene uploaded to the GPU: mesh buffers, instance and material records (with the
//! material bind groups over its textures) and the light buffer.

use wgpu::util::DeviceExt;

use crate::error::Result;
use crate::render::gpu_data::{GpuLight, InstanceData, MaterialData, Vertex, LIGHT_BYTES};
use crate::render::layout::{entries, SceneLayouts};
use crate::render::limits::{check_light_count, check_scene, max_lights};
use crate::render::textures::SceneTextures;
use crate::scene::{validate_ambient, validate_lights, AlphaMode, Light, Scene};

/// Vertex and index buffers of one mesh.
pub struct GpuMesh {
    pub vertices: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    pub index_count: u32,
}

/// One draw: an instance (its index in the instance buffer) of a mesh with a material.
pub struct Draw {
    pub instance: u32,
    pub mesh: usize,
    pub material: usize,
    /// The world-space centre of the mesh's bounds: the transparent pass sorts by its depth.
    pub centre: glam::Vec3,
    /// The instance's world-space bounds (min, max): the shadow pass culls casters by them.
    pub bounds: (glam::Vec3, glam::Vec3),
    /// Whether the material cuts out fragments by alpha (the shadow pass tests it too).
    pub cutout: bool,
}

/// GPU copy of a [`Scene`]. Geometry and materials are fixed; lights can be replaced every
/// frame with [`GpuScene::set_lights`].
pub struct GpuScene {
    pub meshes: Vec<GpuMesh>,
    /// The opaque and alpha-masked draws, which the G-buffer pass draws, in scene order.
    pub draws: Vec<Draw>,
    /// The alpha-blended draws, which the transparent pass sorts and draws.
    pub transparent_draws: Vec<Draw>,
    /// Instance and material records (group 1 of the G-buffer and transparent passes).
    pub scene_bind_group: wgpu::BindGroup,
    pub material_bind_groups: Vec<wgpu::BindGroup>,
    lights: LightBuffer,
    ambient: glam::Vec3,
    textures: SceneTextures,
    /// The bounds of every instance together (None without instances).
    bounds: Option<(glam::Vec3, glam::Vec3)>,
    /// Unique among the scenes of this process: shadow views drawn from another scene are
    /// stale.
    id: u64,
}

impl GpuScene {
    /// Validates and uploads `scene` for a renderer's layouts (`Renderer::upload_scene`).
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layouts: &SceneLayouts,
        scene: &Scene,
    ) -> Result<Self> {
        scene.validate()?;
        check_scene(device, scene)?;
        let meshes = scene
            .meshes
            .iter()
            .map(|mesh| {
                let vertices: Vec<Vertex> = (0..mesh.positions.len())
                    .map(|i| Vertex {
                        position: mesh.positions[i].to_array(),
                        normal: mesh.normals[i].to_array(),
                        uv: mesh.uvs.get(i).copied().unwrap_or_default().to_array(),
                        tangent: mesh
                            .tangents
                            .get(i)
                            .map_or([1.0, 0.0, 0.0, 1.0], |t| t.to_array()),
                        color: mesh.colors.get(i).map_or([1.0; 4], |c| c.to_array()),
                    })
                    .collect();
                GpuMesh {
                    vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("GpuScene::vertices"),
                        contents: bytemuck::cast_slice(&vertices),
                        usage: wgpu::BufferUsages::VERTEX,
                    }),
                    indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("GpuScene::indices"),
                        contents: bytemuck::cast_slice(&mesh.indices),
                        usage: wgpu::BufferUsages::INDEX,
                    }),
                    index_count: mesh.indices.len() as u32,
                }
            })
            .collect();

        // Storage bindings may not be empty: a scene without instances gets one unused record.
        let mut instance_data: Vec<InstanceData> =
            scene.instances.iter().map(InstanceData::from).collect();
        let mut material_data: Vec<MaterialData> =
            scene.materials.iter().map(MaterialData::from).collect();
        instance_data.resize(instance_data.len().max(1), bytemuck::Zeroable::zeroed());
        material_data.resize(material_data.len().max(1), bytemuck::Zeroable::zeroed());
        let storage = |label, contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        let instances = storage("GpuScene::instances", bytemuck::cast_slice(&instance_data));
        let materials = storage("GpuScene::materials", bytemuck::cast_slice(&material_data));

        let textures = SceneTextures::upload(device, queue, scene);
        let material_bind_groups = scene
            .materials
            .iter()
            .map(|material| {
                let bound = textures.for_material(device, material);
                let entries: Vec<wgpu::BindGroupEntry> = bound
                    .maps
                    .iter()
                    .flat_map(|(view, sampler)| {
                        [
                            wgpu::BindingResource::TextureView(view),
                            wgpu::BindingResource::Sampler(sampler),
                        ]
                    })
                    .enumerate()
                    .map(|(binding, resource)| wgpu::BindGroupEntry {
                        binding: binding as u32,
                        resource,
                    })
                    .collect();
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("GpuScene::material"),
                    layout: &layouts.material,
                    entries: &entries,
                })
            })
            .collect();

        let (transparent_draws, draws): (Vec<Draw>, Vec<Draw>) = scene
            .instances
            .iter()
            .enumerate()
            .map(|(i, inst)| {
                let (lo, hi) = scene.meshes[inst.mesh].bounds().unwrap_or_default();
                Draw {
                    instance: i as u32,
                    mesh: inst.mesh,
                    material: inst.material,
                    centre: inst.transform.transform_point3(0.5 * (lo + hi)),
                    bounds: world_bounds(inst.transform, lo, hi),
                    cutout: matches!(
                        scene.materials[inst.material].alpha_mode,
                        AlphaMode::Mask(_)
                    ),
                }
            })
            .partition(|draw: &Draw| scene.materials[draw.material].alpha_mode == AlphaMode::Blend);
        let bounds = draws
            .iter()
            .chain(&transparent_draws)
            .map(|d| d.bounds)
            .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)));

        let mut lights = LightBuffer::new(device, 0);
        lights.set(device, queue, &scene.lights)?;
        let scene_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("GpuScene::scene"),
            layout: &layouts.instances,
            entries: &entries([instances.as_entire_binding(), materials.as_entire_binding()]),
        });
        Ok(Self {
            meshes,
            draws,
            transparent_draws,
            scene_bind_group,
            material_bind_groups,
            lights,
            ambient: scene.ambient,
            textures,
            bounds,
            id: NEXT_SCENE_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        })
    }

    /// The bounds of every instance together, None without instances.
    pub fn bounds(&self) -> Option<(glam::Vec3, glam::Vec3)> {
        self.bounds
    }

    /// The lights as last set.
    pub fn lights(&self) -> &[Light] {
        &self.lights.lights
    }

    pub(crate) fn id(&self) -> u64 {
        self.id
    }

    /// How many times the lights were set: the shadow pass rewrites its ordered copy of them
    /// when this changes.
    pub(crate) fn lights_version(&self) -> u64 {
        self.lights.version
    }

    /// Replaces the lights (validated first: a bad light is an error naming it, and nothing
    /// changes). Grows the GPU buffer when needed; otherwise allocates nothing.
    pub fn set_lights(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        lights: &[Light],
    ) -> Result<()> {
        self.lights.set(device, queue, lights)
    }

    pub fn ambient(&self) -> glam::Vec3 {
        self.ambient
    }

    /// Replaces the ambient colour (finite and non-negative, else an error).
    pub fn set_ambient(&mut self, ambient: glam::Vec3) -> Result<()> {
        validate_ambient(ambient)?;
        self.ambient = ambient;
        Ok(())
    }

    pub fn light_count(&self) -> u32 {
        self.lights.count
    }

    /// The uploaded textures, in `Scene::textures` order, with their mip chains.
    pub fn textures(&self) -> &[wgpu::Texture] {
        self.textures.scene_textures()
    }

    /// The light records, which the view group binds.
    pub(crate) fn lights_buffer(&self) -> &wgpu::Buffer {
        &self.lights.buffer
    }

    /// Records `draw` into `pass`: its material's bind group (group 2), its mesh and its
    /// instance.
    pub fn record(&self, pass: &mut wgpu::RenderPass<'_>, draw: &Draw) {
        let mesh = &self.meshes[draw.mesh];
        pass.set_bind_group(2, &self.material_bind_groups[draw.material], &[]);
        pass.set_vertex_buffer(0, mesh.vertices.slice(..));
        pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..mesh.index_count, 0, draw.instance..draw.instance + 1);
    }
}

static NEXT_SCENE_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// The world-space bounds of the box (lo, hi) under `transform`: the box of its eight corners.
fn world_bounds(transform: glam::Mat4, lo: glam::Vec3, hi: glam::Vec3) -> (glam::Vec3, glam::Vec3) {
    (0..8)
        .map(|corner| {
            let pick = |bit: u32, a: f32, b: f32| if corner & bit == 0 { a } else { b };
            let local = glam::Vec3::new(
                pick(1, lo.x, hi.x),
                pick(2, lo.y, hi.y),
                pick(4, lo.z, hi.z),
            );
            transform.transform_point3(local)
        })
        .fold(
            (glam::Vec3::INFINITY, glam::Vec3::NEG_INFINITY),
            |(a, b), p| (a.min(p), b.max(p)),
        )
}

struct LightBuffer {
    buffer: wgpu::Buffer,
    capacity: usize,
    count: u32,
    /// The lights as set (the shadow planning reads them on the CPU).
    lights: Vec<Light>,
    /// Raised by every `set`.
    version: u64,
    // Reused conversion space: updating lights every frame allocates nothing.
    staging: Vec<GpuLight>,
}

impl LightBuffer {
    fn new(device: &wgpu::Device, capacity: usize) -> Self {
        // A storage binding may not be empty: keep room for at least one light.
        let capacity = capacity.max(1);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("GpuScene::lights"),
            size: capacity as u64 * LIGHT_BYTES,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            buffer,
            capacity,
            count: 0,
            lights: Vec::new(),
            version: 0,
            staging: Vec::new(),
        }
    }

    /// Uploads `lights`, into a larger buffer when they do not fit (the view group binds the
    /// new one at the next frame).
    fn set(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, lights: &[Light]) -> Result<()> {
        check_light_count(device, lights.len())?;
        validate_lights(lights)?;
        if lights.len() > self.capacity {
            let grown = lights
                .len()
                .next_power_of_two()
                .min(max_lights(device) as usize);
            *self = Self {
                version: self.version,
                ..Self::new(device, grown)
            };
        }
        self.staging.clear();
        self.staging.extend(lights.iter().map(GpuLight::from));
        if !self.staging.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytemuck::cast_slice(&self.staging));
        }
        self.count = lights.len() as u32;
        self.lights.clear();
        self.lights.extend_from_slice(lights);
        self.version += 1;
        Ok(())
    }
}
