//! A scene uploaded to the GPU: mesh buffers, instance and material records, textures, lights.

use wgpu::util::DeviceExt;

use crate::error::{Error, Result};
use crate::render::gpu_data::{GpuLight, InstanceData, MaterialData, Vertex};
use crate::render::layout::{entries, SceneLayouts};
use crate::render::mipmaps::{self, MipmapPass};
use crate::scene::{
    validate_ambient, validate_lights, Light, MipFilter, SamplerDesc, Scene, TextureImage, Wrap,
};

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
}

/// GPU copy of a [`Scene`]. Geometry and materials are fixed; lights can be replaced every
/// frame with [`GpuScene::set_lights`].
pub struct GpuScene {
    pub meshes: Vec<GpuMesh>,
    pub draws: Vec<Draw>,
    pub scene_bind_group: wgpu::BindGroup,
    pub material_bind_groups: Vec<wgpu::BindGroup>,
    lights: LightBuffer,
    ambient: glam::Vec3,
    // Kept alive for the bind groups that read them.
    _instances: wgpu::Buffer,
    _materials: wgpu::Buffer,
    /// The scene's textures, then the white and the flat-normal texel of materials without.
    textures: Vec<wgpu::Texture>,
}

/// Bytes of light data per light on the GPU.
pub const LIGHT_BYTES: u64 = std::mem::size_of::<GpuLight>() as u64;

impl GpuScene {
    /// Validates and uploads `scene` for a renderer's layouts (`Renderer::upload_scene`).
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layouts: &SceneLayouts,
        scene: &Scene,
    ) -> Result<Self> {
        scene.validate()?;
        check_device_limits(device, scene)?;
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
                        label: Some("GBufferPass::vertices"),
                        contents: bytemuck::cast_slice(&vertices),
                        usage: wgpu::BufferUsages::VERTEX,
                    }),
                    indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("GBufferPass::indices"),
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
        let instances = storage(
            "GBufferPass::instances",
            bytemuck::cast_slice(&instance_data),
        );
        let materials = storage(
            "GBufferPass::materials",
            bytemuck::cast_slice(&material_data),
        );
        let scene_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("GBufferPass::scene"),
            layout: &layouts.instances,
            entries: &entries([instances.as_entire_binding(), materials.as_entire_binding()]),
        });

        // Materials without a texture sample a 1x1 white texel, and without a normal map a
        // flat one (which the shader does not apply): one shader path for all.
        let texel = |name: &str, rgba8: [u8; 4], srgb| TextureImage {
            name: name.into(),
            width: 1,
            height: 1,
            rgba8: rgba8.to_vec(),
            srgb,
        };
        let white = texel("white", [255; 4], true);
        let flat = texel("flat normal", [128, 128, 255, 255], false);
        // Every texture gets its full mip chain, drawn level by level on the GPU.
        let mipmaps = [true, false].map(|srgb| MipmapPass::new(device, texture_format(srgb)));
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("MipmapPass::encoder"),
        });
        let textures: Vec<wgpu::Texture> = scene
            .textures
            .iter()
            .chain([&white, &flat])
            .map(|image| {
                let texture = upload_texture(device, queue, image);
                mipmaps[usize::from(!image.srgb)].encode(device, &mut encoder, &texture);
                texture
            })
            .collect();
        queue.submit([encoder.finish()]);
        let (white_index, flat_index) = (textures.len() - 2, textures.len() - 1);
        let views: Vec<wgpu::TextureView> = textures
            .iter()
            .map(|t| t.create_view(&Default::default()))
            .collect();
        let material_bind_groups = scene
            .materials
            .iter()
            .map(|material| {
                let (view, sampler) = match &material.base_color_texture {
                    Some(t) => (&views[t.texture], t.sampler),
                    None => (&views[white_index], TEXEL_SAMPLER),
                };
                let (normal_view, normal_sampler) = match &material.normal_texture {
                    Some(t) => (&views[t.texture], t.sampler),
                    None => (&views[flat_index], TEXEL_SAMPLER),
                };
                let sampler = create_sampler(device, &sampler);
                let normal_sampler = create_sampler(device, &normal_sampler);
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("GBufferPass::material"),
                    layout: &layouts.material,
                    entries: &entries([
                        wgpu::BindingResource::TextureView(view),
                        wgpu::BindingResource::Sampler(&sampler),
                        wgpu::BindingResource::TextureView(normal_view),
                        wgpu::BindingResource::Sampler(&normal_sampler),
                    ]),
                })
            })
            .collect();

        let draws = scene
            .instances
            .iter()
            .enumerate()
            .map(|(i, inst)| Draw {
                instance: i as u32,
                mesh: inst.mesh,
                material: inst.material,
            })
            .collect();

        let mut lights = LightBuffer::new(device, &layouts.lights, 0);
        lights.set(device, queue, &scene.lights)?;
        Ok(Self {
            meshes,
            draws,
            scene_bind_group,
            material_bind_groups,
            lights,
            ambient: scene.ambient,
            _instances: instances,
            _materials: materials,
            textures,
        })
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
        &self.textures[..self.textures.len() - 2]
    }

    pub fn lights_bind_group(&self) -> &wgpu::BindGroup {
        &self.lights.bind_group
    }
}

/// Every buffer and texture of `scene` against this device's limits, before anything is
/// uploaded, so that a scene too big for the device is an error naming the part and the limit.
fn check_device_limits(device: &wgpu::Device, scene: &Scene) -> Result<()> {
    let limits = device.limits();
    let exceeds = |what: String, size: u64, limit: u64, unit| {
        if size > limit {
            Err(Error::ExceedsDevice {
                what,
                size,
                limit,
                unit,
            })
        } else {
            Ok(())
        }
    };
    let max_side = u64::from(limits.max_texture_dimension_2d);
    for texture in &scene.textures {
        let side = u64::from(texture.width.max(texture.height));
        exceeds(
            format!(
                "texture {} ({}x{})",
                texture.name, texture.width, texture.height
            ),
            side,
            max_side,
            "pixels a side",
        )?;
    }
    let storage = storage_limit(device);
    let bytes = |count: usize, each: usize| (count as u64).saturating_mul(each as u64);
    exceeds(
        format!(
            "the instance records of {} instances",
            scene.instances.len()
        ),
        bytes(scene.instances.len(), std::mem::size_of::<InstanceData>()),
        storage,
        "bytes",
    )?;
    exceeds(
        format!("the records of {} materials", scene.materials.len()),
        bytes(scene.materials.len(), std::mem::size_of::<MaterialData>()),
        storage,
        "bytes",
    )?;
    for mesh in &scene.meshes {
        exceeds(
            format!("the vertex buffer of mesh '{}'", mesh.name),
            bytes(mesh.positions.len(), std::mem::size_of::<Vertex>()),
            limits.max_buffer_size,
            "bytes",
        )?;
        exceeds(
            format!("the index buffer of mesh '{}'", mesh.name),
            bytes(mesh.indices.len(), 4),
            limits.max_buffer_size,
            "bytes",
        )?;
    }
    Ok(())
}

/// The most bytes one storage binding of this device can hold.
pub(crate) fn storage_limit(device: &wgpu::Device) -> u64 {
    let limits = device.limits();
    limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size)
}

/// The most lights one storage binding of this device can hold.
pub fn max_lights(device: &wgpu::Device) -> u64 {
    storage_limit(device) / LIGHT_BYTES
}

/// Whether `count` lights fit this device: checked before anything of that size is allocated.
pub fn check_light_count(device: &wgpu::Device, count: usize) -> Result<()> {
    let max = max_lights(device).min(u64::from(u32::MAX));
    if count as u64 <= max {
        return Ok(());
    }
    Err(Error::TooManyLights {
        count,
        bytes: (count as u64).saturating_mul(LIGHT_BYTES),
        limit: storage_limit(device),
        max_lights: max,
    })
}

struct LightBuffer {
    buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    layout: wgpu::BindGroupLayout,
    capacity: usize,
    count: u32,
    // Reused conversion space: updating lights every frame allocates nothing.
    staging: Vec<GpuLight>,
}

impl LightBuffer {
    fn new(device: &wgpu::Device, layout: &wgpu::BindGroupLayout, capacity: usize) -> Self {
        // A storage binding may not be empty: keep room for at least one light.
        let capacity = capacity.max(1);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("LightingPass::lights"),
            size: capacity as u64 * LIGHT_BYTES,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("LightingPass::lights"),
            layout,
            entries: &entries([buffer.as_entire_binding()]),
        });
        Self {
            buffer,
            bind_group,
            layout: layout.clone(),
            capacity,
            count: 0,
            staging: Vec::new(),
        }
    }

    fn set(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, lights: &[Light]) -> Result<()> {
        check_light_count(device, lights.len())?;
        validate_lights(lights)?;
        if lights.len() > self.capacity {
            let grown = lights
                .len()
                .next_power_of_two()
                .min(max_lights(device) as usize);
            *self = Self::new(device, &self.layout, grown);
        }
        self.staging.clear();
        self.staging.extend(lights.iter().map(GpuLight::from));
        if !self.staging.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytemuck::cast_slice(&self.staging));
        }
        self.count = lights.len() as u32;
        Ok(())
    }
}

/// How the 1x1 stand-in textures are read: a single texel needs no filtering, and anisotropic
/// sampling costs some devices (lavapipe) dearly even then.
const TEXEL_SAMPLER: SamplerDesc = SamplerDesc {
    mag_linear: false,
    min_linear: false,
    mip_filter: MipFilter::None,
    wrap_u: Wrap::Repeat,
    wrap_v: Wrap::Repeat,
};

/// Colour is stored sRGB-encoded (sampling decodes it to linear), data such as normals as is.
fn texture_format(srgb: bool) -> wgpu::TextureFormat {
    if srgb {
        wgpu::TextureFormat::Rgba8UnormSrgb
    } else {
        wgpu::TextureFormat::Rgba8Unorm
    }
}

/// A texture with room for its full mip chain and the image in level 0.
fn upload_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    image: &TextureImage,
) -> wgpu::Texture {
    let size = wgpu::Extent3d {
        width: image.width,
        height: image.height,
        depth_or_array_layers: 1,
    };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("GBufferPass::base_color_texture"),
        size,
        mip_level_count: mipmaps::level_count(image.width, image.height),
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: texture_format(image.srgb),
        usage: wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::COPY_DST
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    queue.write_texture(
        texture.as_image_copy(),
        &image.rgba8,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(4 * image.width),
            rows_per_image: Some(image.height),
        },
        size,
    );
    texture
}

fn create_sampler(device: &wgpu::Device, desc: &SamplerDesc) -> wgpu::Sampler {
    let filter = |linear| {
        if linear {
            wgpu::FilterMode::Linear
        } else {
            wgpu::FilterMode::Nearest
        }
    };
    let wrap = |w| match w {
        Wrap::Repeat => wgpu::AddressMode::Repeat,
        Wrap::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
        Wrap::ClampToEdge => wgpu::AddressMode::ClampToEdge,
    };
    let all_linear = desc.mag_linear && desc.min_linear && desc.mip_filter == MipFilter::Linear;
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("GBufferPass::base_color_sampler"),
        address_mode_u: wrap(desc.wrap_u),
        address_mode_v: wrap(desc.wrap_v),
        mag_filter: filter(desc.mag_linear),
        min_filter: filter(desc.min_linear),
        mipmap_filter: match desc.mip_filter {
            MipFilter::Linear => wgpu::MipmapFilterMode::Linear,
            MipFilter::None | MipFilter::Nearest => wgpu::MipmapFilterMode::Nearest,
        },
        // Without a mip filter only level 0 is read (glTF's plain NEAREST and LINEAR).
        lod_max_clamp: if desc.mip_filter == MipFilter::None {
            0.0
        } else {
            32.0
        },
        // Anisotropic filtering needs every filter linear; 16 is the most WebGPU allows and
        // devices clamp it to what they support.
        anisotropy_clamp: if all_linear { 16 } else { 1 },
        ..Default::default()
    })
}
