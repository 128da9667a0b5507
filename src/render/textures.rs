//! Scene textures on the GPU: each image uploaded with its full mip chain (drawn on the GPU by
//! the mipmap pass), the 1x1 stand-ins of materials without a texture, and the samplers glTF's
//! sampler descriptions ask for.

use crate::render::layout::MATERIAL_MAPS;
use crate::render::mipmaps::{self, MipmapPass};
use crate::scene::{Material, MaterialTexture, MipFilter, SamplerDesc, Scene, TextureImage, Wrap};

/// The uploaded textures of a scene, then the stand-ins: the white colour texel, the
/// flat-normal texel and the white data texel.
pub(crate) struct SceneTextures {
    textures: Vec<wgpu::Texture>,
    views: Vec<wgpu::TextureView>,
}

/// What a material's bind group samples, in binding order (`layout::MATERIAL_MAPS`): its base
/// colour, normal, metallic-roughness, occlusion and emissive maps, each a view and a sampler.
pub(crate) struct MaterialTextures<'a> {
    pub maps: [(&'a wgpu::TextureView, wgpu::Sampler); MATERIAL_MAPS],
}

impl SceneTextures {
    /// Uploads every texture of `scene`, with its mip chain, and the two stand-ins.
    pub fn upload(device: &wgpu::Device, queue: &wgpu::Queue, scene: &Scene) -> Self {
        // Materials without a texture sample a 1x1 white texel (colour or data: factors times
        // 1, occlusion 1), and without a normal map a flat one (which the shader does not
        // apply): one shader path for all.
        let texel = |name: &str, rgba8: [u8; 4], srgb| TextureImage {
            name: name.into(),
            width: 1,
            height: 1,
            rgba8: rgba8.to_vec(),
            srgb,
        };
        let white = texel("white", [255; 4], true);
        let flat = texel("flat normal", [128, 128, 255, 255], false);
        let white_data = texel("white data", [255; 4], false);
        // Every texture gets its full mip chain, drawn level by level on the GPU.
        let mipmaps = [true, false].map(|srgb| MipmapPass::new(device, texture_format(srgb)));
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("MipmapPass::encoder"),
        });
        let textures: Vec<wgpu::Texture> = scene
            .textures
            .iter()
            .map(|image| (image, "SceneTextures::texture"))
            .chain([
                (&white, "SceneTextures::white"),
                (&flat, "SceneTextures::flat_normal"),
                (&white_data, "SceneTextures::white_data"),
            ])
            .map(|(image, label)| {
                let texture = upload_texture(device, queue, image, label);
                mipmaps[usize::from(!image.srgb)].encode(device, &mut encoder, &texture);
                texture
            })
            .collect();
        queue.submit([encoder.finish()]);
        let views = textures
            .iter()
            .map(|t| t.create_view(&Default::default()))
            .collect();
        Self { textures, views }
    }

    /// The scene's own textures, in `Scene::textures` order.
    pub fn scene_textures(&self) -> &[wgpu::Texture] {
        &self.textures[..self.textures.len() - STAND_INS]
    }

    /// The views and samplers `material` binds: its textures, or the stand-ins.
    pub fn for_material(&self, device: &wgpu::Device, material: &Material) -> MaterialTextures<'_> {
        let first = self.views.len() - STAND_INS;
        let (white, flat, white_data) = (first, first + 1, first + 2);
        let map = |texture: Option<&MaterialTexture>, stand_in: usize| match texture {
            Some(t) => (t.texture, t.sampler),
            None => (stand_in, TEXEL_SAMPLER),
        };
        let normal = material.normal_texture.as_ref();
        let bound = [
            (
                "base_color",
                map(material.base_color_texture.as_ref(), white),
            ),
            (
                "normal",
                normal.map_or((flat, TEXEL_SAMPLER), |t| (t.texture, t.sampler)),
            ),
            (
                "metallic_roughness",
                map(material.metallic_roughness_texture.as_ref(), white_data),
            ),
            (
                "occlusion",
                map(
                    material.occlusion_texture.as_ref().map(|t| &t.texture),
                    white_data,
                ),
            ),
            ("emissive", map(material.emissive_texture.as_ref(), white)),
        ];
        MaterialTextures {
            maps: bound.map(|(name, (texture, sampler))| {
                let label = format!("SceneTextures::{name}_sampler");
                (
                    &self.views[texture],
                    create_sampler(device, &sampler, &label),
                )
            }),
        }
    }
}

/// The 1x1 textures after the scene's own.
const STAND_INS: usize = 3;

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
    label: &str,
) -> wgpu::Texture {
    let size = wgpu::Extent3d {
        width: image.width,
        height: image.height,
        depth_or_array_layers: 1,
    };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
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

fn create_sampler(device: &wgpu::Device, desc: &SamplerDesc, label: &str) -> wgpu::Sampler {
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
        label: Some(label),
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
