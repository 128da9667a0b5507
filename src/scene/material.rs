//! Surface materials: linear colour tint, Phong shininess and specular intensity.

use glam::{Vec2, Vec3};

use crate::error::MaterialError;

/// An RGBA8 image: a base-colour texture (sRGB-encoded colour) or a normal map (linear).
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

/// A base-colour texture with its sampler, texture-coordinate set and UV transform.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseColorTexture {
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

/// Phong material. Colours are linear.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    pub name: String,
    /// Linear colour tint (glTF `baseColorFactor`); multiplied by the texture where present.
    pub base_color: Vec3,
    /// The alpha of `baseColorFactor`, multiplied by the texture's and the vertices' alpha.
    pub base_alpha: f32,
    pub base_color_texture: Option<BaseColorTexture>,
    pub normal_texture: Option<NormalTexture>,
    pub alpha_mode: AlphaMode,
    /// Phong exponent, > 0.
    pub shininess: f32,
    /// Specular intensity `s` of the lighting model, >= 0 (1 by default).
    pub specular: f32,
    /// Back faces are drawn (with flipped normals) instead of culled.
    pub double_sided: bool,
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
        }
    }
}

impl Material {
    pub fn new(base_color: Vec3, shininess: f32, specular: f32) -> Self {
        Self {
            base_color,
            shininess,
            specular,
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
