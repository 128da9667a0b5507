//! Shader loading: each pass's WGSL file, prefixed by the constants Rust and WGSL share, its
//! own compile-time constants and the shared files it needs. WGSL has no includes, so modules
//! are assembled by concatenation.

use crate::render::config::{Culling, DebugView, ShadingMode, TileSize, Tonemap, CELL_SIZE};
use crate::render::gpu_data::{LIGHT_DIRECTIONAL, LIGHT_POINT, LIGHT_SPOT};

const COMMON: &str = include_str!("../../shaders/common.wgsl");
const LIGHTING_EQUATIONS: &str = include_str!("../../shaders/lighting_equations.wgsl");
const GBUFFER: &str = include_str!("../../shaders/gbuffer.wgsl");
const LIGHTING: &str = include_str!("../../shaders/lighting.wgsl");
const BINNING: &str = include_str!("../../shaders/binning.wgsl");
const PRESENT: &str = include_str!("../../shaders/present.wgsl");
const MIPMAP: &str = include_str!("../../shaders/mipmap.wgsl");
const MARKERS: &str = include_str!("../../shaders/markers.wgsl");

/// Every shader module the renderer can build.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShaderVariant {
    GBuffer,
    /// The lighting pass; `culling` only matters for tiled shading.
    Lighting {
        tile: TileSize,
        mode: ShadingMode,
        culling: Culling,
    },
    Binning,
    /// The present pass; `debug_views` builds the debug views instead of the lit image.
    Present {
        encode_srgb: bool,
        debug_views: bool,
    },
    Mipmap,
    Markers,
}

impl ShaderVariant {
    /// All variants, for validation.
    pub fn all() -> Vec<Self> {
        let mut all = vec![Self::GBuffer];
        for tile in TileSize::ALL {
            for culling in Culling::ALL {
                all.push(Self::Lighting {
                    tile,
                    mode: ShadingMode::Tiled,
                    culling,
                });
            }
            all.push(Self::Lighting {
                tile,
                mode: ShadingMode::BruteForce,
                culling: Culling::Flat,
            });
        }
        all.push(Self::Binning);
        for encode_srgb in [true, false] {
            for debug_views in [false, true] {
                all.push(Self::Present {
                    encode_srgb,
                    debug_views,
                });
            }
        }
        all.push(Self::Mipmap);
        all.push(Self::Markers);
        all
    }

    pub fn label(&self) -> String {
        match self {
            Self::GBuffer => "GBufferPass::shader".into(),
            Self::Lighting {
                tile,
                mode: ShadingMode::Tiled,
                culling,
            } => format!(
                "LightingPass::shader(tiled, {}, {}px)",
                culling.name(),
                tile.pixels()
            ),
            Self::Lighting { tile, .. } => {
                format!("LightingPass::shader(brute, {}px)", tile.pixels())
            }
            Self::Binning => "BinningPass::shader".into(),
            Self::Present {
                encode_srgb,
                debug_views,
            } => format!("PresentPass::shader(srgb={encode_srgb}, debug={debug_views})"),
            Self::Mipmap => "MipmapPass::shader".into(),
            Self::Markers => "MarkerPass::shader".into(),
        }
    }

    /// The complete WGSL source of this variant.
    pub fn source(&self) -> String {
        let shared = shared_constants();
        match *self {
            Self::GBuffer => [&shared, COMMON, GBUFFER].concat(),
            Self::Lighting {
                tile,
                mode,
                culling,
            } => {
                let constants = format!(
                    "const TILE_SIZE: u32 = {}u;\nconst GROUP_SIZE: u32 = {}u;\nconst CULL: bool = {};\n\
                     const BINNED: bool = {};\nconst DEPTH_SLICES: bool = {};\n",
                    tile.pixels(),
                    tile.group_size(),
                    mode == ShadingMode::Tiled,
                    culling.binned(),
                    culling == Culling::BinnedDepth,
                );
                [&shared, &constants, COMMON, LIGHTING_EQUATIONS, LIGHTING].concat()
            }
            Self::Binning => [&shared, COMMON, BINNING].concat(),
            Self::Present {
                encode_srgb,
                debug_views,
            } => {
                let constants = format!(
                    "const ENCODE_SRGB: bool = {encode_srgb};\nconst DEBUG_VIEWS: bool = {debug_views};\n"
                );
                [&shared, &constants, COMMON, PRESENT].concat()
            }
            Self::Mipmap => MIPMAP.to_owned(),
            Self::Markers => [&shared, COMMON, MARKERS].concat(),
        }
    }

    pub fn create_module(&self, device: &wgpu::Device) -> wgpu::ShaderModule {
        device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(&self.label()),
            source: wgpu::ShaderSource::Wgsl(self.source().into()),
        })
    }
}

/// The constants both sides use, written from their Rust definitions so that the two cannot
/// disagree: light kinds, tonemap and debug-view ids, and the cell size.
pub fn shared_constants() -> String {
    let mut out = String::from("// Emitted by src/render/shaders.rs from the Rust definitions.\n");
    let mut constant = |name: &str, value: u32| {
        out.push_str(&format!("const {name}: u32 = {value}u;\n"));
    };
    constant("LIGHT_DIRECTIONAL", LIGHT_DIRECTIONAL);
    constant("LIGHT_POINT", LIGHT_POINT);
    constant("LIGHT_SPOT", LIGHT_SPOT);
    for tonemap in Tonemap::ALL {
        constant(
            &format!("TONEMAP_{}", tonemap.name().to_uppercase()),
            tonemap.shader_id(),
        );
    }
    for view in DebugView::ALL {
        constant(
            &format!("VIEW_{}", view.name().to_uppercase()),
            view.shader_id(),
        );
    }
    constant("CELL_SIZE", CELL_SIZE);
    out
}
