//! What a renderer is built for and what each frame asks of it: sizes, tile size, shading
//! mode, culling, tonemap and debug view, with the names the command lines use.

use std::str::FromStr;

use crate::error::OptionsError;
use crate::render::constants::{
    CELL_SIZE, SHADOW_TILE_MAX, TILE_LIGHT_SLOTS, TILE_STATS_HEADER_WORDS,
};

/// What a renderer is built for: its size, tile size, samples a pixel and the format of the
/// views it renders into (a surface format or an offscreen one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RendererConfig {
    pub width: u32,
    pub height: u32,
    pub output_format: wgpu::TextureFormat,
    pub tile_size: TileSize,
    pub msaa: Msaa,
}

/// Samples a pixel of the G-buffer. At 4 the lighting pass shades a pixel once where its
/// samples hold one surface and every sample where they do not (an edge), and resolves the
/// samples with a tonemap-aware weight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Msaa {
    #[default]
    X1,
    X4,
}

impl Msaa {
    pub const ALL: [Self; 2] = [Self::X1, Self::X4];

    pub fn samples(self) -> u32 {
        match self {
            Self::X1 => 1,
            Self::X4 => 4,
        }
    }

    /// The name the command lines and reports use: the sample count.
    pub fn name(self) -> &'static str {
        match self {
            Self::X1 => "1",
            Self::X4 => "4",
        }
    }

    /// Where each sample lies in its pixel (0..1 from the top-left corner): the centre at one
    /// sample, WebGPU's standard pattern at four (the same as Vulkan's and Direct3D's). The
    /// shaders get these as `SAMPLE_OFFSETS` and rebuild each sample's position there.
    pub fn sample_offsets(self) -> &'static [[f32; 2]] {
        match self {
            Self::X1 => &[[0.5, 0.5]],
            Self::X4 => &[
                [0.375, 0.125],
                [0.875, 0.375],
                [0.125, 0.625],
                [0.625, 0.875],
            ],
        }
    }

    /// The other sample count.
    pub fn next(self) -> Self {
        Self::ALL[(self as usize + 1) % Self::ALL.len()]
    }
}

/// Side of a screen tile in pixels. Every tile is one 8x8 workgroup: 1, 2x2 or 4x4 pixels an
/// invocation for tiles of 8, 16 and 32. Small workgroups, because a workgroup barrier costs
/// some devices per invocation: on SwiftShader 256 invocations a 16-pixel tile made the pass
/// cost 3.7 times as much as 64 with 2x2 pixels each, and lavapipe was faster with 64 too.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum TileSize {
    Px8,
    #[default]
    Px16,
    Px32,
}

impl TileSize {
    pub const ALL: [Self; 3] = [Self::Px8, Self::Px16, Self::Px32];

    pub fn pixels(self) -> u32 {
        match self {
            Self::Px8 => 8,
            Self::Px16 => 16,
            Self::Px32 => 32,
        }
    }

    /// Cells along a tile side.
    pub fn cells_per_side(self) -> u32 {
        self.pixels() / CELL_SIZE
    }

    /// Words a tile of the lighting pass's statistics takes (`TILE_STATS_WORDS` in the
    /// shaders): the header (the list length), then a count per cell.
    pub fn stats_words(self) -> u32 {
        TILE_STATS_HEADER_WORDS + self.cells()
    }

    /// Cells a tile.
    pub fn cells(self) -> u32 {
        self.cells_per_side() * self.cells_per_side()
    }

    /// Words a classed tile's own light list takes in the class lists buffer
    /// (`TILE_LIST_WORDS`, shaders/class_lists.wgsl): its length, [`TILE_LIGHT_SLOTS`]
    /// entries, then for each cell a bit an entry, set when its light may reach the cell.
    pub fn list_words(self) -> u32 {
        1 + TILE_LIGHT_SLOTS + self.cells() * TILE_LIGHT_SLOTS / 32
    }

    /// Words of a tile's bounds record in the class lists buffer (`TILE_BOUNDS_WORDS`): the
    /// classification's first step merges each pixel column's bounds into its cells' (three
    /// highest, three lowest, a cell), its features into the next word, and its edge pixels
    /// into the last words, a bit a pixel, which the lit classes' lighting reads instead of
    /// testing the pixels again.
    pub fn bounds_words(self) -> u32 {
        6 * self.cells() + 1 + self.pixels() * self.pixels() / 32
    }

    pub fn from_pixels(pixels: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.pixels() == pixels)
    }
}

impl FromStr for TileSize {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let pixels: i64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
        u32::try_from(pixels)
            .ok()
            .and_then(Self::from_pixels)
            .ok_or_else(|| format!("tile must be 8, 16 or 32, not {pixels}"))
    }
}

/// Tiled (culled) shading or the brute-force reference, which runs the same shader code with
/// culling compiled out: every pixel visits every light.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ShadingMode {
    #[default]
    Tiled,
    BruteForce,
}

impl ShadingMode {
    pub const ALL: [Self; 2] = [Self::Tiled, Self::BruteForce];

    /// The name the command lines, reports and benchmarks use.
    pub fn name(self) -> &'static str {
        match self {
            Self::Tiled => "tiled",
            Self::BruteForce => "brute",
        }
    }

    /// The other mode.
    pub fn toggled(self) -> Self {
        match self {
            Self::Tiled => Self::BruteForce,
            Self::BruteForce => Self::Tiled,
        }
    }
}

/// How the tiled lighting pass finds the lights of a tile. Every variant shades the lights
/// that reach a point in ascending order, so all four give the brute-force image bit for bit;
/// they differ in what they cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Culling {
    /// Every tile tests every light of the scene (the baseline).
    Flat,
    /// A pre-pass bins each light into the coarse tiles (64x64 pixels) its range can reach;
    /// a tile tests only its coarse tile's lights.
    #[default]
    Binned,
    /// Binned, and a cell also rejects lights whose depth interval misses the depth slices
    /// its pixels occupy (Harada's 2.5D culling: 32 slices a cell).
    BinnedDepth,
    /// A cluster pass lists, for every froxel (a coarse tile by one of 32 exponential depth
    /// slices), the lights that can reach it, in ascending order and uncapped; each pixel
    /// shades its froxel's list, with no culling of its own.
    Clustered,
}

impl Culling {
    pub const ALL: [Self; 4] = [Self::Flat, Self::Binned, Self::BinnedDepth, Self::Clustered];

    pub fn name(self) -> &'static str {
        match self {
            Self::Flat => "flat",
            Self::Binned => "binned",
            Self::BinnedDepth => "binned-depth",
            Self::Clustered => "clustered",
        }
    }

    /// Whether the light-binning pre-pass runs: every variant but flat (the cluster pass
    /// starts from its masks).
    pub fn needs_binning(self) -> bool {
        self != Self::Flat
    }

    /// Whether a tile's candidates are the lights binned into its coarse tile (`BINNED` in
    /// the lighting pass's tiled variant).
    pub fn tiles_read_masks(self) -> bool {
        matches!(self, Self::Binned | Self::BinnedDepth)
    }

    /// The variant after this one, wrapping round.
    pub fn next(self) -> Self {
        Self::ALL[(self as usize + 1) % Self::ALL.len()]
    }
}

/// The operator that maps HDR radiance into the displayable range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Tonemap {
    /// Clamp to 0..1.
    None,
    /// `c / (1 + c)` per channel.
    Reinhard,
    /// Narkowicz's fit of the ACES filmic curve.
    #[default]
    Aces,
}

impl Tonemap {
    pub const ALL: [Self; 3] = [Self::None, Self::Reinhard, Self::Aces];

    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Reinhard => "reinhard",
            Self::Aces => "aces",
        }
    }

    /// The number the shader switches on (`TONEMAP_*`).
    pub fn shader_id(self) -> u32 {
        self as u32
    }
}

/// The shading model: how a surface reflects a light and what a light's intensity means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Brdf {
    /// Lambert diffuse + Phong specular (shininess, specular intensity), lights as multipliers
    /// windowed by `(1 - d^2/r^2)^2`: the model the built-in scenes and benchmarks are made for.
    #[default]
    Phong,
    /// glTF 2.0's metallic-roughness BRDF (its Appendix B: GGX, height-correlated Smith,
    /// Schlick Fresnel), lights in KHR_lights_punctual's units (candela, lux) with its
    /// inverse-square falloff: what glTF files are made for.
    Pbr,
}

impl Brdf {
    pub const ALL: [Self; 2] = [Self::Phong, Self::Pbr];

    pub fn name(self) -> &'static str {
        match self {
            Self::Phong => "phong",
            Self::Pbr => "pbr",
        }
    }

    /// The number the shaders switch on (`BRDF_*`).
    pub fn shader_id(self) -> u32 {
        self as u32
    }
}

/// What the present pass shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DebugView {
    /// The lit image.
    #[default]
    Lit,
    /// Lights each pixel evaluates (its 8x8 cell's), on a colour scale with a legend.
    Heatmap,
    /// World position, as a 4-unit colour grid.
    Position,
    /// Normal, mapped from -1..1 to 0..1.
    Normal,
    /// Surface colour (linear, shown sRGB-encoded).
    Albedo,
    /// Phong shininess, log2 scaled: black 1, white 4096.
    Shininess,
    /// The pixels the lighting pass shaded at every sample (edges, at four samples), orange
    /// over the dimmed lit image.
    Edges,
    /// The lights each transparent surface's froxel lists, on the heatmap's scale (every light
    /// in brute force), over the lit image as it is (no exposure or tonemap).
    Froxels,
    /// The shadow atlas, each view's tile outlined (nearer the light brighter), beside the
    /// dimmed lit image.
    Shadows,
    /// The shadowed lights each pixel lies in the shadow of (a casting light that reaches it
    /// and is at least partly blocked), on the heatmap's scale.
    Shadowed,
    /// The [`TileClass`] each tile was shaded as, over the dimmed lit image, tiles outlined:
    /// ambient grey, few green, few with edges cyan, many orange, many with edges red (the
    /// legend's swatches, bottom left, in that order); black where tiles are not classed.
    Classes,
}

impl DebugView {
    pub const ALL: [Self; 11] = [
        Self::Lit,
        Self::Heatmap,
        Self::Position,
        Self::Normal,
        Self::Albedo,
        Self::Shininess,
        Self::Edges,
        Self::Froxels,
        Self::Shadows,
        Self::Shadowed,
        Self::Classes,
    ];

    /// The number the shader switches on (`VIEW_*`).
    pub fn shader_id(self) -> u32 {
        self as u32
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Lit => "lit",
            Self::Heatmap => "heatmap",
            Self::Position => "position",
            Self::Normal => "normal",
            Self::Albedo => "albedo",
            Self::Shininess => "shininess",
            Self::Edges => "edges",
            Self::Froxels => "froxels",
            Self::Shadows => "shadows",
            Self::Shadowed => "shadowed",
            Self::Classes => "classes",
        }
    }

    /// The view after this one, wrapping round.
    pub fn next(self) -> Self {
        Self::ALL[(self as usize + 1) % Self::ALL.len()]
    }
}

/// Which lights cast shadows this frame. A light that casts gets shadow views in the shadow
/// atlas, sized from how much of the screen its range covers; one that is asked to but does
/// not fit the atlas at the smallest tile is counted in the frame's shadow statistics (`ShadowStats::unfit`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Shadows {
    /// No light casts.
    Off,
    /// The lights marked [`crate::Light::casts_shadow`]: a glTF file's own lights and the
    /// CLI's default rig; seeded lights are not marked.
    #[default]
    Marked,
    /// The N most important lights of the frame, marked or not: ranked by the share of the
    /// screen their range covers (a directional light covers all of it), ties by index.
    Brightest(u32),
    /// Every light.
    All,
}

impl Shadows {
    /// The name the command lines and reports use: `off`, `marked`, `all` or the count.
    pub fn name(self) -> String {
        match self {
            Self::Off => "off".into(),
            Self::Marked => "marked".into(),
            Self::Brightest(n) => n.to_string(),
            Self::All => "all".into(),
        }
    }
}

impl FromStr for Shadows {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "off" => Ok(Self::Off),
            "marked" => Ok(Self::Marked),
            "all" => Ok(Self::All),
            n => n.parse().map(Self::Brightest).map_err(|_| {
                format!("shadows must be off, marked, all or a light count, not '{s}'")
            }),
        }
    }
}

/// Whether a tiled frame with binned culling (`binned`, `binned-depth`, `clustered`) sorts its
/// tiles into [`TileClass`]es, shaded by pipelines of their own over their lists of tiles
/// ([`ClassList`], dispatched indirectly), or shades every tile with the variant's one pipeline. Either
/// way the image is the same bit for bit; only the cost differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TileClasses {
    /// One pipeline for every tile.
    Off,
    /// Classed, a tile that at most this many lights may reach in the few-light class.
    FewLights(u32),
}

impl TileClasses {
    /// The few-light threshold of the default. A few-light tile's pixels each evaluate the
    /// lights of the tile's own list that may reach their 8x8 cell, as a many-light tile's
    /// do, while the tile is spared the many-light path's bounds, culling and barriers; so
    /// the default is the most the list holds ([`TILE_LIGHT_SLOTS`]). In the bench's
    /// `--classes` sweep on both CPU drivers it is the fastest of 4, 16 and 64 or within the
    /// run's noise of it at every light count, resolution and sample count
    /// (`docs/BENCHMARKS.md`, *Tile classes*).
    pub const DEFAULT_FEW_LIGHTS: u32 = TILE_LIGHT_SLOTS;

    /// The name the command lines and reports use: `off` or the threshold.
    pub fn name(self) -> String {
        match self {
            Self::Off => "off".into(),
            Self::FewLights(n) => n.to_string(),
        }
    }
}

impl std::fmt::Display for TileClasses {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

impl Default for TileClasses {
    fn default() -> Self {
        Self::FewLights(Self::DEFAULT_FEW_LIGHTS)
    }
}

impl FromStr for TileClasses {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "off" => Ok(Self::Off),
            n => n.parse().map(Self::FewLights).map_err(|_| {
                format!("tile classes must be off or a few-light threshold, not '{s}'")
            }),
        }
    }
}

/// The classes a classed frame sorts its tiles into (shaders/classify.wgsl), by the work each
/// needs; at four samples the lit ones split by whether the tile holds edge pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TileClass {
    /// No geometry, or no light that may reach its shading points (of those binned into its
    /// coarse tile): ambient and emission only.
    Ambient,
    /// At most the threshold's lights may reach its shading points: the classification lists
    /// them, and each pixel shades them all, with no shared list and no barriers.
    Few,
    FewEdges,
    /// The rest: culled per cell as the frame's variant culls.
    Many,
    ManyEdges,
}

impl TileClass {
    pub const ALL: [Self; 5] = [
        Self::Ambient,
        Self::Few,
        Self::FewEdges,
        Self::Many,
        Self::ManyEdges,
    ];

    /// The number the shaders know the class by (`CLASS_*`), and its list's place.
    pub fn shader_id(self) -> u32 {
        self as u32
    }

    /// The classes a frame of `msaa` can put tiles in: those with edges only at four samples.
    pub fn of(msaa: Msaa) -> impl Iterator<Item = Self> {
        Self::ALL
            .into_iter()
            .filter(move |class| msaa == Msaa::X4 || !class.has_edges())
    }

    /// Whether the class's tiles hold edge pixels (and so need the per-sample path).
    pub fn has_edges(self) -> bool {
        matches!(self, Self::FewEdges | Self::ManyEdges)
    }

    /// The name reports, the legend and the prefix (`CLASS_FEW_EDGES`) use.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ambient => "ambient",
            Self::Few => "few",
            Self::FewEdges => "few_edges",
            Self::Many => "many",
            Self::ManyEdges => "many_edges",
        }
    }

    /// The list, and so the pipeline, the class's tiles are shaded from. Few-light tiles with
    /// and without edges share one: its edge test costs a pixel little where there is no
    /// shared sample list to skip.
    pub fn list(self) -> ClassList {
        match self {
            Self::Ambient => ClassList::Ambient,
            Self::Few | Self::FewEdges => ClassList::PerPixel,
            Self::Many => ClassList::Many,
            Self::ManyEdges => ClassList::ManyEdges,
        }
    }
}

/// The lists a classed frame's tiles are dispatched from, one lighting pipeline each.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ClassList {
    /// Few-light tiles: each pixel shades its tile's own list of lights alone.
    PerPixel,
    /// Many-light tiles without edge pixels: the frame's culling variant, no per-sample path.
    Many,
    /// Many-light tiles with edge pixels.
    ManyEdges,
    /// Ambient tiles: each pixel shades ambient and emission, built without the lights' code.
    Ambient,
}

impl ClassList {
    pub const ALL: [Self; 4] = [Self::PerPixel, Self::Many, Self::ManyEdges, Self::Ambient];

    /// The number the shaders know the list by (`LIST_*`), its place among the lists.
    pub fn shader_id(self) -> u32 {
        self as u32
    }

    /// The lists in the class lists buffer (`LIST_SLOTS`): each list twice, for the tiles that
    /// no light with shadow views may reach and then for the others (`slot`).
    pub const SLOTS: usize = 2 * Self::ALL.len();

    /// Where the list's tiles are in the class lists buffer and its dispatches: the first
    /// half for tiles no light with shadow views may reach, shaded by a pipeline without the
    /// shadow lookup, the second for the others (`shadowed`).
    pub fn slot(self, shadowed: bool) -> u32 {
        self.shader_id() + u32::from(shadowed) * Self::ALL.len() as u32
    }

    /// The lists a frame of `msaa` fills: the edge one only at four samples.
    pub fn of(msaa: Msaa) -> impl Iterator<Item = Self> {
        Self::ALL
            .into_iter()
            .filter(move |list| msaa == Msaa::X4 || *list != Self::ManyEdges)
    }

    /// Whether its pipeline keeps the per-sample path.
    pub fn has_edges(self) -> bool {
        self != Self::Many
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::PerPixel => "per_pixel",
            Self::Ambient => "ambient",
            Self::Many => "many",
            Self::ManyEdges => "many_edges",
        }
    }
}

/// `FromStr` by `name()` for the enums above, listing the names on failure.
macro_rules! from_name {
    ($($ty:ty: $what:literal),*) => {$(
        impl FromStr for $ty {
            type Err = String;

            fn from_str(s: &str) -> Result<Self, String> {
                Self::ALL.into_iter().find(|v| v.name() == s).ok_or_else(|| {
                    let names: Vec<&str> = Self::ALL.iter().map(|v| v.name()).collect();
                    format!("{} must be one of {}, not '{s}'", $what, names.join(", "))
                })
            }
        }
    )*};
}
from_name!(ShadingMode: "mode", Culling: "culling", Tonemap: "tonemap", DebugView: "view", Msaa: "msaa", Brdf: "brdf");

/// Per-frame choices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    pub mode: ShadingMode,
    /// How tiled shading culls (brute force does not).
    pub culling: Culling,
    pub tonemap: Tonemap,
    /// Multiplies the HDR radiance before the tonemap; within [`RenderOptions::EXPOSURE`].
    pub exposure: f32,
    /// Tint specular highlights by the surface colour (off: white highlights).
    pub specular_tint: bool,
    pub debug_view: DebugView,
    /// Lights per pixel at the top of the heatmap's scale; 0 means the scene's light count.
    pub heatmap_max: u32,
    /// Draw a small glowing disc at every point and spot light.
    pub show_lights: bool,
    /// Which lights cast shadows.
    pub shadows: Shadows,
    /// The side of the shadow atlas in texels: a power of two from
    /// [`RenderOptions::SHADOW_ATLAS`], at most the device's largest 2D texture (else
    /// [`crate::Error::ExceedsDevice`]). The atlas (4 bytes a texel) is made at the first
    /// frame that casts a shadow.
    pub shadow_atlas: u32,
    /// The shading model. Phong by default; a glTF file's materials and lights are written
    /// for [`Brdf::Pbr`].
    pub brdf: Brdf,
    /// Whether tiles are classed and shaded by class, and the few-light threshold.
    pub tile_classes: TileClasses,
}

impl RenderOptions {
    /// The exposures accepted: 2^-20 to 2^20 (±20 stops) keeps every product with an HDR
    /// value (at most 65504) finite in f32.
    pub const EXPOSURE: std::ops::RangeInclusive<f32> = (1.0 / 1048576.0)..=1048576.0;

    /// The shadow atlas sides accepted (powers of two): from one largest tile up to 16384.
    pub const SHADOW_ATLAS: std::ops::RangeInclusive<u32> = SHADOW_TILE_MAX..=16384;

    pub fn validate(&self) -> Result<(), OptionsError> {
        if !Self::EXPOSURE.contains(&self.exposure) {
            return Err(OptionsError::Exposure(self.exposure));
        }
        if !Self::SHADOW_ATLAS.contains(&self.shadow_atlas) || !self.shadow_atlas.is_power_of_two()
        {
            return Err(OptionsError::ShadowAtlas(self.shadow_atlas));
        }
        Ok(())
    }
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            mode: ShadingMode::Tiled,
            culling: Culling::Binned,
            tonemap: Tonemap::Aces,
            exposure: 1.0,
            specular_tint: false,
            debug_view: DebugView::Lit,
            heatmap_max: 0,
            show_lights: false,
            shadows: Shadows::Marked,
            shadow_atlas: 4096,
            brdf: Brdf::Phong,
            tile_classes: TileClasses::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for mode in ShadingMode::ALL {
            assert_eq!(mode.name().parse(), Ok(mode));
        }
        for culling in Culling::ALL {
            assert_eq!(culling.name().parse(), Ok(culling));
        }
        for tonemap in Tonemap::ALL {
            assert_eq!(tonemap.name().parse(), Ok(tonemap));
        }
        for view in DebugView::ALL {
            assert_eq!(view.name().parse(), Ok(view));
        }
        for msaa in Msaa::ALL {
            assert_eq!(msaa.name().parse(), Ok(msaa));
        }
        for brdf in Brdf::ALL {
            assert_eq!(brdf.name().parse(), Ok(brdf));
        }
        assert_eq!("32".parse(), Ok(TileSize::Px32));
        assert_eq!(
            "-16".parse::<TileSize>(),
            Err("tile must be 8, 16 or 32, not -16".into())
        );
        assert!("fast"
            .parse::<ShadingMode>()
            .unwrap_err()
            .contains("tiled, brute"));
    }

    #[test]
    fn exposure_outside_its_range_is_refused() {
        for exposure in [0.0, -1.0, f32::NAN, f32::INFINITY, 1e30] {
            let options = RenderOptions {
                exposure,
                ..Default::default()
            };
            assert!(options.validate().is_err(), "{exposure}");
        }
        assert_eq!(RenderOptions::default().validate(), Ok(()));
    }

    #[test]
    fn tile_statistics_layout() {
        assert_eq!(TileSize::Px8.stats_words(), 2);
        assert_eq!(TileSize::Px16.stats_words(), 5);
        assert_eq!(TileSize::Px32.stats_words(), 17);
        assert_eq!(DebugView::Shadowed.next(), DebugView::Classes);
        assert_eq!(DebugView::Classes.next(), DebugView::Lit);
    }
}
