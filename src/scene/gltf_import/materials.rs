//! Materials (glTF's metallic-roughness, occlusion and emission as they are, and Phong from
//! them, with `extras` overrides) and their textures, decoded within the pixel budget.

use glam::Vec3;

use crate::error::GltfError;
use crate::scene::gltf_import::importer::{display_name, Importer};
use crate::scene::gltf_import::sources;
use crate::scene::material::{
    AlphaMode, Material, MaterialTexture, MipFilter, NormalTexture, OcclusionTexture, SamplerDesc,
    TextureImage, UvTransform, Wrap,
};

/// Phong shininess and specular intensity for a glTF roughness (clamped to 0..1):
/// shininess `2 / r^4 - 2` (the usual Blinn-Phong / GGX correspondence) within 1..4096,
/// specular `(1 - r)^2`, so rough surfaces reflect little.
pub fn phong_from_roughness(roughness: f32) -> (f32, f32) {
    let r = roughness.clamp(0.0, 1.0);
    let shininess = (2.0 / r.powi(4).max(1e-4) - 2.0).clamp(1.0, 4096.0);
    (shininess, (1.0 - r).powi(2))
}

impl Importer<'_> {
    pub(super) fn material(&mut self, material: gltf::Material) -> Result<usize, GltfError> {
        if let Some(&known) = self.materials.get(&material.index()) {
            return Ok(known);
        }
        let pbr = material.pbr_metallic_roughness();
        let [r, g, b, a] = pbr.base_color_factor();
        let (shininess, specular) = phong_from_roughness(pbr.roughness_factor());
        let name = match material.index() {
            Some(index) => display_name(material.name(), index),
            None => "default".into(),
        };
        let alpha_mode = match material.alpha_mode() {
            gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
            gltf::material::AlphaMode::Mask => {
                AlphaMode::Mask(material.alpha_cutoff().unwrap_or(0.5))
            }
            gltf::material::AlphaMode::Blend => AlphaMode::Blend,
        };
        let strength = material.emissive_strength().unwrap_or(1.0);
        let mut converted = Material {
            base_color: Vec3::new(r, g, b),
            base_alpha: a,
            alpha_mode,
            base_color_texture: None,
            normal_texture: None,
            shininess: extra_number(&material, &name, "shininess")?.unwrap_or(shininess),
            specular: extra_number(&material, &name, "specular")?.unwrap_or(specular),
            double_sided: material.double_sided(),
            metallic: pbr.metallic_factor(),
            roughness: pbr.roughness_factor(),
            metallic_roughness_texture: None,
            occlusion_texture: None,
            emissive: Vec3::from(material.emissive_factor()) * strength,
            emissive_texture: None,
            name,
        };
        if let Some(info) = pbr.base_color_texture() {
            // KHR_texture_transform: an affine UV map, and maybe another UV set.
            let (transform, texcoord) = match info.texture_transform() {
                Some(t) => (
                    UvTransform {
                        offset: t.offset().into(),
                        rotation: t.rotation(),
                        scale: t.scale().into(),
                    },
                    t.tex_coord().unwrap_or(info.tex_coord()),
                ),
                None => (UvTransform::default(), info.tex_coord()),
            };
            let texture = info.texture();
            converted.base_color_texture = Some(MaterialTexture {
                texture: self.texture(&texture, true)?,
                sampler: sampler(&texture.sampler()),
                texcoord,
                transform,
            });
        }
        // The other maps read the base colour's UV set (a mesh carries one), each through its
        // own transform.
        let uv_set = converted.base_color_texture.as_ref().map(|t| t.texcoord);
        // A map of any of glTF's texture-info kinds: its texture, sampler and transform.
        macro_rules! map {
            ($info:expr, $what:literal, srgb: $srgb:literal) => {{
                let info = &$info;
                let transform = info.extension_value("KHR_texture_transform");
                let source = (info.texture(), info.tex_coord(), transform);
                self.map(&converted.name, $what, source, uv_set, $srgb)?
            }};
        }
        if let Some(info) = material.normal_texture() {
            let map = map!(info, "normal map", srgb: false);
            converted.normal_texture = Some(NormalTexture {
                texture: map.texture,
                sampler: map.sampler,
                scale: info.scale(),
                transform: map.transform,
            });
        }
        if let Some(info) = pbr.metallic_roughness_texture() {
            let map = map!(info, "metallic-roughness map", srgb: false);
            converted.metallic_roughness_texture = Some(map);
        }
        if let Some(info) = material.occlusion_texture() {
            let texture = map!(info, "occlusion map", srgb: false);
            converted.occlusion_texture = Some(OcclusionTexture {
                texture,
                strength: info.strength(),
            });
        }
        if let Some(info) = material.emissive_texture() {
            converted.emissive_texture = Some(map!(info, "emissive map", srgb: true));
        }
        converted
            .validate()
            .map_err(|reason| GltfError::BadMaterial {
                material: converted.name.clone(),
                reason,
            })?;
        let index = self.scene.add_material(converted);
        self.materials.insert(material.index(), index);
        Ok(index)
    }

    /// A map of material `name` other than the base colour: its texture (sRGB colour or
    /// linear data), sampler and transform, from the file's texture, UV set and
    /// KHR_texture_transform, read with UV set `uv_set` (the base colour's, where it has one; a
    /// map that names another is warned about).
    fn map(
        &mut self,
        name: &str,
        what: &str,
        (texture, tex_coord, transform_json): (gltf::Texture, u32, Option<&serde_json::Value>),
        uv_set: Option<u32>,
        srgb: bool,
    ) -> Result<MaterialTexture, GltfError> {
        let (transform, texcoord) = texture_transform(transform_json);
        let texcoord = texcoord.unwrap_or(tex_coord);
        let uv_set = uv_set.unwrap_or(texcoord);
        if texcoord != uv_set {
            log::warn!(
                "material '{name}': the {what} reads UV set {texcoord} and the base colour set \
                 {uv_set}; both read set {uv_set}"
            );
        }
        Ok(MaterialTexture {
            texture: self.texture(&texture, srgb)?,
            sampler: sampler(&texture.sampler()),
            texcoord: uv_set,
            transform,
        })
    }

    /// Our texture for a glTF texture's image, as sRGB colour or as linear data, decoded once.
    fn texture(&mut self, texture: &gltf::Texture, srgb: bool) -> Result<usize, GltfError> {
        let image = texture.source();
        if let Some(&known) = self.textures.get(&(image.index(), srgb)) {
            return Ok(known);
        }
        let mut decoded = self.decode(&image)?;
        decoded.srgb = srgb;
        self.scene.textures.push(decoded);
        let index = self.scene.textures.len() - 1;
        self.textures.insert((image.index(), srgb), index);
        Ok(index)
    }

    /// Decodes a PNG or JPEG image as RGBA8, refusing one whose header claims more pixels
    /// than the budget has left before any pixel is decoded.
    fn decode(&mut self, image: &gltf::Image) -> Result<TextureImage, GltfError> {
        let bad = |reason: String| GltfError::BadImage {
            image: image.index(),
            reason,
        };
        let bytes = sources::image_bytes(image, self.buffers, self.folder, &self.options.budget)?;
        let reader = image::ImageReader::new(std::io::Cursor::new(&bytes[..]))
            .with_guessed_format()
            .map_err(|e| bad(format!("unreadable: {e}")))?;
        let (width, height) = reader
            .into_dimensions()
            .map_err(|e| bad(format!("not a PNG or JPEG image: {e}")))?;
        let pixels = u64::from(width) * u64::from(height);
        let limit = self.options.budget.texture_pixels;
        self.pixels_left =
            self.pixels_left
                .checked_sub(pixels)
                .ok_or_else(|| GltfError::OverBudget {
                    element: format!("image {}", image.index()),
                    what: "texture pixels",
                    count: (limit - self.pixels_left).saturating_add(pixels),
                    limit,
                })?;
        let mut reader = image::ImageReader::new(std::io::Cursor::new(&bytes[..]))
            .with_guessed_format()
            .map_err(|e| bad(format!("unreadable: {e}")))?;
        let mut limits = image::Limits::default();
        // The decoder's own working memory, beside the RGBA8 result.
        limits.max_alloc = Some(pixels.saturating_mul(8).max(1 << 20));
        reader.limits(limits);
        let decoded = reader
            .decode()
            .map_err(|e| bad(format!("cannot be decoded: {e}")))?;
        Ok(TextureImage {
            name: format!(
                "image {} ('{}')",
                image.index(),
                image.name().unwrap_or("unnamed")
            ),
            width,
            height,
            rgba8: decoded.into_rgba8().into_raw(),
            srgb: true,
        })
    }
}

/// A KHR_texture_transform object (as JSON, where the gltf crate gives no typed accessor): the
/// transform and the UV set it may name.
fn texture_transform(json: Option<&serde_json::Value>) -> (UvTransform, Option<u32>) {
    let Some(json) = json else {
        return (UvTransform::default(), None);
    };
    let pair = |key: &str, default: [f32; 2]| {
        json.get(key)
            .and_then(|v| v.as_array())
            .and_then(|a| Some([a.first()?.as_f64()? as f32, a.get(1)?.as_f64()? as f32]))
            .unwrap_or(default)
    };
    let transform = UvTransform {
        offset: pair("offset", [0.0, 0.0]).into(),
        rotation: json.get("rotation").and_then(|v| v.as_f64()).unwrap_or(0.0) as f32,
        scale: pair("scale", [1.0, 1.0]).into(),
    };
    let texcoord = json
        .get("texCoord")
        .and_then(|v| v.as_u64())
        .and_then(|v| u32::try_from(v).ok());
    (transform, texcoord)
}

/// A number from the material's `extras` (`{"shininess": 64}`), if the key is there.
fn extra_number(
    material: &gltf::Material,
    name: &str,
    key: &str,
) -> Result<Option<f32>, GltfError> {
    let Some(extras) = material.extras() else {
        return Ok(None);
    };
    let not_a_number = || GltfError::BadExtras {
        material: name.to_owned(),
        key: key.to_owned(),
    };
    let value: serde_json::Value =
        serde_json::from_str(extras.get()).map_err(|_| not_a_number())?;
    match value.get(key) {
        None => Ok(None),
        Some(v) => v.as_f64().map(|f| Some(f as f32)).ok_or_else(not_a_number),
    }
}

fn sampler(sampler: &gltf::texture::Sampler) -> SamplerDesc {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let wrap = |w| match w {
        WrappingMode::Repeat => Wrap::Repeat,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
    };
    // No min filter: the file leaves it to us, and trilinear is what looks right.
    let (min_linear, mip_filter) = match sampler.min_filter() {
        None | Some(MinFilter::LinearMipmapLinear) => (true, MipFilter::Linear),
        Some(MinFilter::Nearest) => (false, MipFilter::None),
        Some(MinFilter::Linear) => (true, MipFilter::None),
        Some(MinFilter::NearestMipmapNearest) => (false, MipFilter::Nearest),
        Some(MinFilter::LinearMipmapNearest) => (true, MipFilter::Nearest),
        Some(MinFilter::NearestMipmapLinear) => (false, MipFilter::Linear),
    };
    SamplerDesc {
        mag_linear: sampler.mag_filter() != Some(MagFilter::Nearest),
        min_linear,
        mip_filter,
        wrap_u: wrap(sampler.wrap_s()),
        wrap_v: wrap(sampler.wrap_t()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roughness_maps_to_shininess_and_specular() {
        assert_eq!(phong_from_roughness(1.0), (1.0, 0.0));
        let (shininess, specular) = phong_from_roughness(0.5);
        assert!((shininess - 30.0).abs() < 1e-3);
        assert_eq!(specular, 0.25);
        assert_eq!(phong_from_roughness(0.0), (4096.0, 1.0));
        assert_eq!(phong_from_roughness(-3.0), phong_from_roughness(0.0));
    }
}
