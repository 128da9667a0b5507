//! Shader loading: each pass's WGSL file, prefixed by its compile-time constants and the shared
//! files it needs. WGSL has no includes, so modules are assembled by concatenation.

use crate::render::{ShadingMode, TileSize};

const COMMON: &str = include_str!("../../shaders/common.wgsl");
const LIGHTING_EQUATIONS: &str = include_str!("../../shaders/lighting_equations.wgsl");
const GBUFFER: &str = include_str!("../../shaders/gbuffer.wgsl");
const LIGHTING: &str = include_str!("../../shaders/lighting.wgsl");
const PRESENT: &str = include_str!("../../shaders/present.wgsl");

/// Every shader module the renderer can build.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShaderVariant {
    GBuffer,
    Lighting { tile: TileSize, mode: ShadingMode },
    Present { encode_srgb: bool },
}

impl ShaderVariant {
    /// All variants, for validation.
    pub fn all() -> Vec<Self> {
        let mut all = vec![Self::GBuffer];
        for tile in TileSize::ALL {
            for mode in [ShadingMode::Tiled, ShadingMode::BruteForce] {
                all.push(Self::Lighting { tile, mode });
            }
        }
        all.push(Self::Present { encode_srgb: true });
        all.push(Self::Present { encode_srgb: false });
        all
    }

    pub fn label(&self) -> String {
        match self {
            Self::GBuffer => "GBufferPass::shader".into(),
            Self::Lighting { tile, mode } => {
                format!("LightingPass::shader({mode:?}, {}px)", tile.pixels())
            }
            Self::Present { encode_srgb } => format!("PresentPass::shader(srgb={encode_srgb})"),
        }
    }

    /// The complete WGSL source of this variant.
    pub fn source(&self) -> String {
        match *self {
            Self::GBuffer => [COMMON, GBUFFER].concat(),
            Self::Lighting { tile, mode } => {
                let constants = format!(
                    "const TILE_SIZE: u32 = {}u;\nconst GROUP_SIZE: u32 = {}u;\nconst CULL: bool = {};\n",
                    tile.pixels(),
                    tile.group_size(),
                    mode == ShadingMode::Tiled
                );
                [&constants, COMMON, LIGHTING_EQUATIONS, LIGHTING].concat()
            }
            Self::Present { encode_srgb } => {
                let constants = format!("const ENCODE_SRGB: bool = {encode_srgb};\n");
                [&constants, COMMON, PRESENT].concat()
            }
        }
    }

    pub fn create_module(&self, device: &wgpu::Device) -> wgpu::ShaderModule {
        device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(&self.label()),
            source: wgpu::ShaderSource::Wgsl(self.source().into()),
        })
    }
}
