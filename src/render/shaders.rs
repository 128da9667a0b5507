//! Shader loading: each pass's WGSL file, prefixed by the numbers Rust and WGSL share (from
//! `constants.rs` and the enums' shader ids), its variant's switches and the shared files it
//! needs. WGSL has no includes, so modules are assembled by concatenation.

use crate::render::config::{
    Brdf, ClassList, Culling, DebugView, Msaa, ShadingMode, TileClass, TileSize, Tonemap,
};
use crate::render::constants::{
    BINNING_GROUP_SIZE, CELL_SIZE, CLASSIFY_GROUP_SIZE, CLUSTER_GROUP_SIZE, CLUSTER_SLICES,
    CLUSTER_TILE, HEAT_STOPS, LIGHTING_GROUP_SIZE, LIGHTS_PER_ROUND, LIGHT_DIRECTIONAL,
    LIGHT_POINT, LIGHT_SPOT, MAX_GROUPS_PER_DIMENSION, READBACK_GROUP_SIZE,
    READBACK_VEC4S_PER_SAMPLE, SHADOW_NONE, TILE_LIGHTS_BINNED, TILE_LIGHT_SLOTS,
    TILE_STATS_CLASS_SHIFT, TILE_STATS_GEOMETRY, TILE_STATS_HEADER_WORDS, TILE_STATS_SHADOWED,
};
use crate::render::targets::{GBUFFER_PLANES, HDR_FORMAT};

const VIEW: &str = include_str!("../../shaders/view.wgsl");
const COMMON: &str = include_str!("../../shaders/common.wgsl");
const FULLSCREEN: &str = include_str!("../../shaders/fullscreen.wgsl");
const LIGHTING_EQUATIONS: &str = include_str!("../../shaders/lighting_equations.wgsl");
const TILE_STATS: &str = include_str!("../../shaders/tile_stats.wgsl");
const SCENE_RECORDS: &str = include_str!("../../shaders/scene_records.wgsl");
const SURFACE: &str = include_str!("../../shaders/surface.wgsl");
const SHADOW_LOOKUP: &str = include_str!("../../shaders/shadow_lookup.wgsl");
const SHADOW_CASTERS: &str = include_str!("../../shaders/shadow_casters.wgsl");
const GBUFFER: &str = include_str!("../../shaders/gbuffer.wgsl");
const GBUFFER_SAMPLES: &str = include_str!("../../shaders/gbuffer_samples.wgsl");
const SAMPLE_SURFACE: &str = include_str!("../../shaders/sample_surface.wgsl");
const GBUFFER_READBACK: &str = include_str!("../../shaders/gbuffer_readback.wgsl");
const LIGHTING: &str = include_str!("../../shaders/lighting.wgsl");
const LIGHTING_PIXELS: &str = include_str!("../../shaders/lighting_pixels.wgsl");
const TILED_BOUNDS: &str = include_str!("../../shaders/tiled_bounds.wgsl");
const TILED_CULLING: &str = include_str!("../../shaders/tiled_culling.wgsl");
const TILED_SHADING: &str = include_str!("../../shaders/tiled_shading.wgsl");
const BINNED_LIGHTS: &str = include_str!("../../shaders/binned_lights.wgsl");
const CLASS_LISTS: &str = include_str!("../../shaders/class_lists.wgsl");
const CLASSIFY: &str = include_str!("../../shaders/classify.wgsl");
const BINNING: &str = include_str!("../../shaders/binning.wgsl");
const FROXELS: &str = include_str!("../../shaders/froxels.wgsl");
const CLUSTERS: &str = include_str!("../../shaders/clusters.wgsl");
const FROXEL_LIGHTS: &str = include_str!("../../shaders/froxel_lights.wgsl");
const TRANSPARENT: &str = include_str!("../../shaders/transparent.wgsl");
const PRESENT: &str = include_str!("../../shaders/present.wgsl");
const MIPMAP: &str = include_str!("../../shaders/mipmap.wgsl");
const MARKERS: &str = include_str!("../../shaders/markers.wgsl");

/// A number a shader gets from Rust, emitted as `const NAME: u32 = VALUE;`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SharedNumber {
    pub name: String,
    pub value: u32,
}

fn number(name: impl Into<String>, value: u32) -> SharedNumber {
    SharedNumber {
        name: name.into(),
        value,
    }
}

/// Every shader module the renderer can build.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShaderVariant {
    GBuffer,
    /// The lighting pass; `culling` only matters for tiled shading, `shadows` builds the
    /// shadow lookup in (a frame without shadow views runs the variant without it, whose light
    /// loops are what they were before shadows), and `class` makes the pipeline of one list of
    /// classed tiles (None: every tile).
    Lighting {
        tile: TileSize,
        msaa: Msaa,
        mode: ShadingMode,
        culling: Culling,
        shadows: bool,
        class: Option<ClassList>,
    },
    /// The tile classification pass.
    Classify {
        tile: TileSize,
        msaa: Msaa,
    },
    Binning,
    /// The cluster pass (count, scan and fill).
    Clusters,
    /// The transparent pass: froxel lists (tiled) or every light (brute force).
    Transparent {
        mode: ShadingMode,
    },
    /// The present pass; `debug_views` builds the debug views instead of the lit image, and
    /// `tile` is the lighting tile whose statistics the heatmap reads.
    Present {
        tile: TileSize,
        msaa: Msaa,
        encode_srgb: bool,
        debug_views: bool,
    },
    Mipmap,
    Markers {
        msaa: Msaa,
    },
    GBufferReadback {
        msaa: Msaa,
    },
    /// The shadow pass: casters into the shadow atlas.
    ShadowCasters,
}

impl ShaderVariant {
    /// All variants, for validation.
    pub fn all() -> Vec<Self> {
        let mut all = vec![
            Self::GBuffer,
            Self::Binning,
            Self::Clusters,
            Self::Mipmap,
            Self::ShadowCasters,
        ];
        all.extend(
            [ShadingMode::Tiled, ShadingMode::BruteForce].map(|mode| Self::Transparent { mode }),
        );
        for msaa in Msaa::ALL {
            all.extend([Self::Markers { msaa }, Self::GBufferReadback { msaa }]);
            for tile in TileSize::ALL {
                all.push(Self::Classify { tile, msaa });
                for shadows in [false, true] {
                    for culling in Culling::ALL {
                        // The class pipelines differ from the others in code paths, not in
                        // the tile's numbers: they are listed at one tile size (each variant
                        // validated costs the shader tests time).
                        let classed = culling.needs_binning() && tile == TileSize::default();
                        let classes = ClassList::of(msaa).filter(move |_| classed);
                        for class in std::iter::once(None).chain(classes.map(Some)) {
                            all.push(Self::Lighting {
                                tile,
                                msaa,
                                mode: ShadingMode::Tiled,
                                culling,
                                shadows,
                                class,
                            });
                        }
                    }
                    all.push(Self::Lighting {
                        tile,
                        msaa,
                        mode: ShadingMode::BruteForce,
                        culling: Culling::Flat,
                        shadows,
                        class: None,
                    });
                }
                for encode_srgb in [true, false] {
                    for debug_views in [false, true] {
                        all.push(Self::Present {
                            tile,
                            msaa,
                            encode_srgb,
                            debug_views,
                        });
                    }
                }
            }
        }
        all
    }

    pub fn label(&self) -> String {
        match self {
            Self::GBuffer => "GBufferPass::shader".into(),
            Self::Lighting {
                tile,
                msaa,
                mode: ShadingMode::Tiled,
                culling,
                shadows,
                class,
            } => format!(
                "LightingPass::shader(tiled, {}, {}px, msaa {}, shadows {shadows}, class {})",
                culling.name(),
                tile.pixels(),
                msaa.name(),
                class.map_or("none", ClassList::name),
            ),
            Self::Lighting {
                tile,
                msaa,
                shadows,
                ..
            } => format!(
                "LightingPass::shader(brute, {}px, msaa {}, shadows {shadows})",
                tile.pixels(),
                msaa.name()
            ),
            Self::Classify { tile, msaa } => format!(
                "ClassifyPass::shader({}px, msaa {})",
                tile.pixels(),
                msaa.name()
            ),
            Self::Binning => "BinningPass::shader".into(),
            Self::Clusters => "ClusterPass::shader".into(),
            Self::Transparent { mode } => format!("TransparentPass::shader({})", mode.name()),
            Self::Present {
                tile,
                msaa,
                encode_srgb,
                debug_views,
            } => format!(
                "PresentPass::shader(srgb={encode_srgb}, debug={debug_views}, {}px, msaa {})",
                tile.pixels(),
                msaa.name()
            ),
            Self::Mipmap => "MipmapPass::shader".into(),
            Self::Markers { msaa } => format!("MarkerPass::shader(msaa {})", msaa.name()),
            Self::GBufferReadback { msaa } => {
                format!("GBufferReadback::shader(msaa {})", msaa.name())
            }
            Self::ShadowCasters => "ShadowPass::shader".into(),
        }
    }

    /// The numbers this variant's prefix declares: those every shader shares, then its own.
    pub fn numbers(&self) -> Vec<SharedNumber> {
        let mut numbers = shared_numbers();
        match *self {
            Self::Lighting { tile, .. } => {
                numbers.extend(tile_numbers(tile));
                numbers.push(number("GROUP_SIZE", LIGHTING_GROUP_SIZE));
            }
            Self::Present { tile, .. } | Self::Classify { tile, .. } => {
                numbers.extend(tile_numbers(tile))
            }
            Self::GBuffer
            | Self::Binning
            | Self::Clusters
            | Self::Transparent { .. }
            | Self::Mipmap
            | Self::Markers { .. }
            | Self::GBufferReadback { .. }
            | Self::ShadowCasters => {}
        }
        if let Some(msaa) = self.msaa() {
            numbers.push(number("SAMPLES", msaa.samples()));
        }
        numbers
    }

    /// The sample count of a variant that reads the G-buffer.
    fn msaa(&self) -> Option<Msaa> {
        match *self {
            Self::Lighting { msaa, .. }
            | Self::Classify { msaa, .. }
            | Self::Present { msaa, .. }
            | Self::Markers { msaa }
            | Self::GBufferReadback { msaa } => Some(msaa),
            Self::GBuffer
            | Self::Binning
            | Self::Clusters
            | Self::Transparent { .. }
            | Self::Mipmap
            | Self::ShadowCasters => None,
        }
    }

    /// The complete WGSL source of this variant.
    pub fn source(&self) -> String {
        self.source_with(&self.numbers())
    }

    /// The source with `numbers` in its prefix instead of the Rust values, so that a test can
    /// change one and see every user of it move.
    pub fn source_with(&self, numbers: &[SharedNumber]) -> String {
        let mut prefix =
            String::from("// Emitted by src/render/shaders.rs from the Rust definitions.\n");
        for n in numbers {
            prefix.push_str(&format!("const {}: u32 = {}u;\n", n.name, n.value));
        }
        // The heatmap's colours, for common.wgsl's `heat`.
        let stops: Vec<String> = HEAT_STOPS
            .iter()
            .map(|[r, g, b]| format!("vec3<f32>({r:?}, {g:?}, {b:?})"))
            .collect();
        prefix.push_str(&format!(
            "const HEAT_STOPS = array<vec3<f32>, {}>({});\n",
            HEAT_STOPS.len(),
            stops.join(", ")
        ));
        // Each tile class's list (`TileClass::list`), for the classification.
        let lists: Vec<String> = TileClass::ALL
            .iter()
            .map(|c| format!("{}u", c.list().shader_id()))
            .collect();
        prefix.push_str(&format!(
            "const CLASS_LISTS = array<u32, {}>({});\n",
            lists.len(),
            lists.join(", ")
        ));
        let switch = |prefix: &mut String, name: &str, on: bool| {
            prefix.push_str(&format!("const {name}: bool = {on};\n"));
        };
        if let Some(msaa) = self.msaa() {
            let (colour, depth) = match msaa {
                Msaa::X1 => ("texture_2d<f32>", "texture_depth_2d"),
                Msaa::X4 => (
                    "texture_multisampled_2d<f32>",
                    "texture_depth_multisampled_2d",
                ),
            };
            prefix.push_str(&format!(
                "alias GBufferColour = {colour};\nalias GBufferDepth = {depth};\n"
            ));
            // The G-buffer's planes at group 1, bindings 0.., as every reader binds them.
            for (binding, plane) in GBUFFER_PLANES.iter().enumerate() {
                let ty = if plane.format.is_depth_stencil_format() {
                    "GBufferDepth"
                } else {
                    "GBufferColour"
                };
                prefix.push_str(&format!(
                    "@group(1) @binding({binding}) var gbuffer_{}: {ty};\n",
                    plane.name
                ));
            }
            let offsets: Vec<String> = msaa
                .sample_offsets()
                .iter()
                .map(|[x, y]| format!("vec2<f32>({x:?}, {y:?})"))
                .collect();
            prefix.push_str(&format!(
                "const SAMPLE_OFFSETS = array<vec2<f32>, {}>({});\n",
                offsets.len(),
                offsets.join(", ")
            ));
        }
        match *self {
            Self::GBuffer => [&prefix, VIEW, COMMON, SCENE_RECORDS, SURFACE, GBUFFER].concat(),
            Self::Lighting {
                culling,
                shadows,
                class,
                ..
            } => {
                switch(&mut prefix, "SHADOWS", shadows);
                switch(&mut prefix, "CLASSED", class.is_some());
                // The list this pipeline shades (any id where tiles are not classed).
                let id = class.map_or(0, ClassList::shader_id);
                prefix.push_str(&format!("const LIST: u32 = {id}u;\n"));
                switch(&mut prefix, "EDGES", class.is_none_or(ClassList::has_edges));
                switch(&mut prefix, "BINNED", culling.tiles_read_masks());
                switch(&mut prefix, "DEPTH_SLICES", culling == Culling::BinnedDepth);
                // The lighting pass writes the HDR image as a storage texture of its format.
                prefix.push_str(&format!(
                    "alias HdrOutput = texture_storage_2d<{}, write>;\n",
                    wgsl_texel_format(HDR_FORMAT)
                ));
                [
                    &prefix,
                    VIEW,
                    COMMON,
                    GBUFFER_SAMPLES,
                    FROXELS,
                    LIGHTING_EQUATIONS,
                    SAMPLE_SURFACE,
                    SHADOW_LOOKUP,
                    BINNED_LIGHTS,
                    FROXEL_LIGHTS,
                    TILE_STATS,
                    CLASS_LISTS,
                    LIGHTING_PIXELS,
                    TILED_BOUNDS,
                    TILED_CULLING,
                    TILED_SHADING,
                    LIGHTING,
                ]
                .concat()
            }
            Self::Classify { .. } => [
                &prefix,
                VIEW,
                COMMON,
                GBUFFER_SAMPLES,
                TILE_STATS,
                CLASS_LISTS,
                CLASSIFY,
            ]
            .concat(),
            Self::Binning => [&prefix, VIEW, COMMON, BINNING].concat(),
            Self::Clusters => [&prefix, VIEW, COMMON, FROXELS, CLUSTERS].concat(),
            Self::Transparent { mode } => {
                switch(&mut prefix, "SHADOWS", true);
                switch(&mut prefix, "CULL", mode == ShadingMode::Tiled);
                [
                    &prefix,
                    VIEW,
                    COMMON,
                    FULLSCREEN,
                    FROXELS,
                    LIGHTING_EQUATIONS,
                    SHADOW_LOOKUP,
                    BINNED_LIGHTS,
                    FROXEL_LIGHTS,
                    SCENE_RECORDS,
                    SURFACE,
                    TRANSPARENT,
                ]
                .concat()
            }
            Self::Present {
                encode_srgb,
                debug_views,
                ..
            } => {
                switch(&mut prefix, "SHADOWS", true);
                switch(&mut prefix, "ENCODE_SRGB", encode_srgb);
                switch(&mut prefix, "DEBUG_VIEWS", debug_views);
                [
                    &prefix,
                    VIEW,
                    COMMON,
                    FULLSCREEN,
                    GBUFFER_SAMPLES,
                    LIGHTING_EQUATIONS,
                    SAMPLE_SURFACE,
                    SHADOW_LOOKUP,
                    TILE_STATS,
                    PRESENT,
                ]
                .concat()
            }
            // Mipmaps read and write texels only: no view, no shared numbers.
            Self::Mipmap => [FULLSCREEN, MIPMAP].concat(),
            Self::Markers { .. } => [&prefix, VIEW, COMMON, GBUFFER_SAMPLES, MARKERS].concat(),
            Self::GBufferReadback { .. } => {
                [&prefix, VIEW, COMMON, GBUFFER_SAMPLES, GBUFFER_READBACK].concat()
            }
            // The shadow pass binds no view group: it writes the atlas the view group samples.
            Self::ShadowCasters => [&prefix, FULLSCREEN, SCENE_RECORDS, SHADOW_CASTERS].concat(),
        }
    }

    pub fn create_module(&self, device: &wgpu::Device) -> wgpu::ShaderModule {
        device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(&self.label()),
            source: wgpu::ShaderSource::Wgsl(self.source().into()),
        })
    }
}

/// A storage texture format's WGSL name.
fn wgsl_texel_format(format: wgpu::TextureFormat) -> &'static str {
    match format {
        wgpu::TextureFormat::Rgba16Float => "rgba16float",
        wgpu::TextureFormat::Rgba32Float => "rgba32float",
        other => unreachable!("no storage texture of {other:?} is written"),
    }
}

/// The numbers every shader gets: light kinds, tonemap and debug-view ids, the cell size, the
/// lights of a culling round, the binning workgroup and the statistics' header.
fn shared_numbers() -> Vec<SharedNumber> {
    let mut numbers = vec![
        number("LIGHT_DIRECTIONAL", LIGHT_DIRECTIONAL),
        number("LIGHT_POINT", LIGHT_POINT),
        number("LIGHT_SPOT", LIGHT_SPOT),
    ];
    for tonemap in Tonemap::ALL {
        let name = format!("TONEMAP_{}", tonemap.name().to_uppercase());
        numbers.push(number(name, tonemap.shader_id()));
    }
    for brdf in Brdf::ALL {
        let name = format!("BRDF_{}", brdf.name().to_uppercase());
        numbers.push(number(name, brdf.shader_id()));
    }
    for class in TileClass::ALL {
        let name = format!("CLASS_{}", class.name().to_uppercase());
        numbers.push(number(name, class.shader_id()));
    }
    numbers.push(number("CLASS_COUNT", TileClass::ALL.len() as u32));
    for list in ClassList::ALL {
        let name = format!("LIST_{}", list.name().to_uppercase());
        numbers.push(number(name, list.shader_id()));
    }
    numbers.push(number("LIST_COUNT", ClassList::ALL.len() as u32));
    numbers.push(number("LIST_SLOTS", ClassList::SLOTS as u32));
    for view in DebugView::ALL {
        let name = format!("VIEW_{}", view.name().to_uppercase());
        numbers.push(number(name, view.shader_id()));
    }
    numbers.extend([
        number("CELL_SIZE", CELL_SIZE),
        number("LIGHTS_PER_ROUND", LIGHTS_PER_ROUND),
        number("BINNING_GROUP_SIZE", BINNING_GROUP_SIZE),
        number("CLASSIFY_GROUP_SIZE", CLASSIFY_GROUP_SIZE),
        number("CLUSTER_GROUP_SIZE", CLUSTER_GROUP_SIZE),
        number("READBACK_GROUP_SIZE", READBACK_GROUP_SIZE),
        number("READBACK_VEC4S_PER_SAMPLE", READBACK_VEC4S_PER_SAMPLE),
        number("CLUSTER_SLICES", CLUSTER_SLICES),
        number("CLUSTER_TILE", CLUSTER_TILE),
        number("TILE_STATS_HEADER_WORDS", TILE_STATS_HEADER_WORDS),
        number("TILE_STATS_GEOMETRY", TILE_STATS_GEOMETRY),
        number("TILE_STATS_CLASS_SHIFT", TILE_STATS_CLASS_SHIFT),
        number("TILE_STATS_SHADOWED", TILE_STATS_SHADOWED),
        number("MAX_GROUPS_X", MAX_GROUPS_PER_DIMENSION),
        number("TILE_LIGHT_SLOTS", TILE_LIGHT_SLOTS),
        number("TILE_LIGHTS_BINNED", TILE_LIGHTS_BINNED),
        number("SHADOW_NONE", SHADOW_NONE),
    ]);
    numbers
}

/// The numbers of a pass built for one tile size: its side, its statistics' stride and the
/// strides of its class lists' tile records.
fn tile_numbers(tile: TileSize) -> [SharedNumber; 4] {
    [
        number("TILE_SIZE", tile.pixels()),
        number("TILE_STATS_WORDS", tile.stats_words()),
        number("TILE_LIST_WORDS", tile.list_words()),
        number("TILE_BOUNDS_WORDS", tile.bounds_words()),
    ]
}
