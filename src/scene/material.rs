//! Surface materials: linear colour tint, Phong shininess and specular intensity, and glTF's
//! metallic-roughness, occlusion and emission, with the textures that vary each.

use glam::{Vec2, Vec3};

use crate::error::MaterialError;

/// An RGBA8 image: a colour texture (base colour, emission: sRGB-encoded) or data (normal,
/// metallic-roughness and occlusion maps: linear). Grey or RGB files are expanded to RGBA as
/// their decoders define (grey into R, G and B), so any channel count reads.
#[derive(Debug, Clone, PartialEq)]
pub struct TextureImage {
    /// What the texture is called in messages (a glTF image's index and name).
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// Tightly packed RGBA8; alpha is always linear.
    pub rgba8: Vec<u8>,
    /// Colour in sRGB encoding (base colour); false for data such as normal maps.
    pub srgb: bool,
}

/// How a base-colour texture is filtered and wrapped (glTF's sampler). The default is
/// trilinear: linear within and between mip levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SamplerDesc {
    pub mag_linear: bool,
    pub min_linear: bool,
    /// How levels of the mip chain are used when the texture shrinks; with
    /// [`MipFilter::None`] only the full-size level is sampled.
    pub mip_filter: MipFilter,
    pub wrap_u: Wrap,
    pub wrap_v: Wrap,
}

impl Default for SamplerDesc {
    fn default() -> Self {
        Self {
            mag_linear: true,
            min_linear: true,
            mip_filter: MipFilter::Linear,
            wrap_u: Wrap::Repeat,
            wrap_v: Wrap::Repeat,
        }
    }
}

/// Which mip levels a minified sample reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MipFilter {
    /// Level 0 only (glTF's plain NEAREST or LINEAR min filter).
    None,
    /// The nearest level.
    Nearest,
    /// A blend of the two nearest levels (trilinear).
    #[default]
    Linear,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Wrap {
    #[default]
    Repeat,
    MirroredRepeat,
    ClampToEdge,
}

/// A material's texture with its sampler, texture-coordinate set and UV transform. Only the
/// base colour's UV set is read: a mesh carries one, and every other texture of the material
/// reads it through its own transform.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialTexture {
    /// Index into `Scene::textures`.
    pub texture: usize,
    pub sampler: SamplerDesc,
    /// Which UV set of the mesh to read (0 or 1).
    pub texcoord: u32,
    pub transform: UvTransform,
}

/// A tangent-space normal map (glTF `normalTexture`): RGB holds the normal, each component
/// mapped from -1..1 to 0..1; it is read with the base-colour texture's UV set.
#[derive(Debug, Clone, PartialEq)]
pub struct NormalTexture {
    /// Index into `Scene::textures` (a linear, not sRGB, image).
    pub texture: usize,
    pub sampler: SamplerDesc,
    /// Scales the map's X and Y: 0 flattens it, 1 is the map as baked.
    pub scale: f32,
    pub transform: UvTransform,
}

/// How a material's alpha (colour x texture x vertex alpha) is used.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum AlphaMode {
    /// Alpha is ignored.
    #[default]
    Opaque,
    /// Fragments with alpha below the cutoff are not drawn (foliage, grilles).
    Mask(f32),
    /// Alpha-blended over what lies behind (glass, water): drawn by the transparent pass after
    /// the opaque image is lit, back to front, not into the G-buffer.
    Blend,
}

/// An affine map of texture coordinates, as glTF's KHR_texture_transform defines it:
/// `uv' = translate(offset) * rotate(rotation) * scale(scale) * uv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UvTransform {
    pub offset: Vec2,
    /// Radians, counter-clockwise in UV space.
    pub rotation: f32,
    pub scale: Vec2,
}

impl Default for UvTransform {
    fn default() -> Self {
        Self {
            offset: Vec2::ZERO,
            rotation: 0.0,
            scale: Vec2::ONE,
        }
    }
}

impl UvTransform {
    /// The two rows of the 2x3 matrix: `uv'.x = row0 . (u, v, 1)`, `uv'.y = row1 . (u, v, 1)`.
    pub fn rows(&self) -> [[f32; 3]; 2] {
        let (sin, cos) = self.rotation.sin_cos();
        [
            [cos * self.scale.x, sin * self.scale.y, self.offset.x],
            [-sin * self.scale.x, cos * self.scale.y, self.offset.y],
        ]
    }

    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let [a, b] = self.rows();
        Vec2::new(
            a[0] * uv.x + a[1] * uv.y + a[2],
            b[0] * uv.x + b[1] * uv.y + b[2],
        )
    }

    pub fn is_finite(&self) -> bool {
        self.offset.is_finite() && self.rotation.is_finite() && self.scale.is_finite()
    }
}

/// glTF's `occlusionTexture`: R holds how much ambient light reaches the surface.
#[derive(Debug, Clone, PartialEq)]
pub struct OcclusionTexture {
    pub texture: MaterialTexture,
    /// `occlusion = 1 + strength * (R - 1)`: 0 ignores the map, 1 applies it fully.
    pub strength: f32,
}

/// The perceptual roughness a surface is shaded with at least: below it the GGX lobe is
/// narrower than a half float's normal resolves, and highlights alias (Filament's bound).
pub const MIN_ROUGHNESS: f32 = 0.045;

/// A material: base colour and alpha for both shading models, Phong's shininess and specular
/// intensity, and glTF's metallic-roughness, occlusion and emission. Colours are linear.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    pub name: String,
    /// Linear colour tint (glTF `baseColorFactor`); multiplied by the texture where present.
    pub base_color: Vec3,
    /// The alpha of `baseColorFactor`, multiplied by the texture's and the vertices' alpha.
    pub base_alpha: f32,
    pub base_color_texture: Option<MaterialTexture>,
    pub normal_texture: Option<NormalTexture>,
    pub alpha_mode: AlphaMode,
    /// Phong exponent, > 0.
    pub shininess: f32,
    /// Specular intensity `s` of the lighting model, >= 0 (1 by default).
    pub specular: f32,
    /// Back faces are drawn (with flipped normals) instead of culled.
    pub double_sided: bool,
    /// glTF `metallicFactor`, 0..1: 0 a dielectric, 1 a metal (multiplied by the texture's B).
    pub metallic: f32,
    /// glTF `roughnessFactor`, perceptual roughness 0..1 (multiplied by the texture's G), shaded
    /// at [`MIN_ROUGHNESS`] at least.
    pub roughness: f32,
    /// glTF `metallicRoughnessTexture`: B metallic, G roughness (linear).
    pub metallic_roughness_texture: Option<MaterialTexture>,
    pub occlusion_texture: Option<OcclusionTexture>,
    /// Emitted radiance: glTF `emissiveFactor` times KHR_materials_emissive_strength, >= 0;
    /// multiplied by the emissive texture and added after lighting, in both shading models.
    pub emissive: Vec3,
    /// glTF `emissiveTexture` (sRGB colour).
    pub emissive_texture: Option<MaterialTexture>,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            name: "default".into(),
            base_color: Vec3::splat(0.8),
            base_alpha: 1.0,
            base_color_texture: None,
            normal_texture: None,
            alpha_mode: AlphaMode::Opaque,
            shininess: 32.0,
            specular: 1.0,
            double_sided: false,
            metallic: 0.0,
            roughness: roughness_from_shininess(32.0),
            metallic_roughness_texture: None,
            occlusion_texture: None,
            emissive: Vec3::ZERO,
            emissive_texture: None,
        }
    }
}

/// The perceptual roughness whose Phong lobe has `shininess`: the inverse of the importer's
/// `shininess = 2 / r^4 - 2` (the Blinn-Phong / GGX correspondence), within 0..1. How a Phong
/// material is shaded under the metallic-roughness model (as a dielectric).
pub fn roughness_from_shininess(shininess: f32) -> f32 {
    (2.0 / (shininess.max(0.0) + 2.0))
        .powf(0.25)
        .clamp(0.0, 1.0)
}

impl Material {
    pub fn new(base_color: Vec3, shininess: f32, specular: f32) -> Self {
        Self {
            base_color,
            shininess,
            specular,
            roughness: roughness_from_shininess(shininess),
            ..Default::default()
        }
    }

    pub fn validate(&self) -> Result<(), MaterialError> {
        if !(self.base_color.is_finite() && self.base_color.min_element() >= 0.0) {
            return Err(MaterialError::BaseColor(self.base_color));
        }
        if !(self.shininess.is_finite() && self.shininess > 0.0) {
            return Err(MaterialError::Shininess(self.shininess));
        }
        if !(self.specular.is_finite() && self.specular >= 0.0) {
            return Err(MaterialError::Specular(self.specular));
        }
        if let Some(t) = &self.base_color_texture {
            if !t.transform.is_finite() {
                return Err(MaterialError::UvTransform);
            }
        }
        if let Some(t) = &self.normal_texture {
            if !(t.transform.is_finite() && t.scale.is_finite()) {
                return Err(MaterialError::UvTransform);
            }
        }
        for (name, value) in [("metallic", self.metallic), ("roughness", self.roughness)] {
            if !(0.0..=1.0).contains(&value) {
                return Err(MaterialError::OutOfUnitRange { name, value });
            }
        }
        if !(self.emissive.is_finite() && self.emissive.min_element() >= 0.0) {
            return Err(MaterialError::Emissive(self.emissive));
        }
        let transforms = [&self.metallic_roughness_texture, &self.emissive_texture];
        if transforms
            .iter()
            .flat_map(|t| t.iter())
            .any(|t| !t.transform.is_finite())
        {
            return Err(MaterialError::UvTransform);
        }
        if let Some(t) = &self.occlusion_texture {
            if !(t.texture.transform.is_finite() && (0.0..=1.0).contains(&t.strength)) {
                return Err(MaterialError::Occlusion(t.strength));
            }
        }
        let alpha_ok = match self.alpha_mode {
            AlphaMode::Opaque | AlphaMode::Blend => true,
            AlphaMode::Mask(cutoff) => cutoff.is_finite() && cutoff >= 0.0,
        };
        if !(alpha_ok && self.base_alpha.is_finite() && self.base_alpha >= 0.0) {
            return Err(MaterialError::Alpha);
        }
        Ok(())
    }
}
