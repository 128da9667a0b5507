//! The numbers Rust and WGSL share, each defined once here (the tonemap and debug-view ids are
//! their enums' `shader_id`). `shaders.rs` writes them ahead of every shader module: the shader
//! prefix is the only way they reach WGSL.

/// Light kinds as the shaders number them (`LIGHT_*`).
pub const LIGHT_DIRECTIONAL: u32 = 0;
pub const LIGHT_POINT: u32 = 1;
pub const LIGHT_SPOT: u32 = 2;

/// Side of an 8x8-pixel cell: within a tile, pixels skip lights at this granularity
/// (`CELL_SIZE`).
pub const CELL_SIZE: u32 = 8;

/// Lights the lighting pass culls in one round, and so the lights one summary bit of the
/// binning masks stands for (`LIGHTS_PER_ROUND`): 16 for each invocation of an 8x8 workgroup.
pub const LIGHTS_PER_ROUND: u32 = 1024;

/// Depth slices of the cluster grid (`CLUSTER_SLICES`): each cluster tile's view frustum is
/// cut into this many froxels, exponentially spaced from the near plane to the far one.
pub const CLUSTER_SLICES: u32 = 32;

/// Side of a cluster tile in pixels (`CLUSTER_TILE`); it divides the coarse tile, whose binned
/// lights are a froxel's candidates.
pub const CLUSTER_TILE: u32 = 32;

/// Invocations along each side of a lighting-pass workgroup, one tile (`GROUP_SIZE`): 64 at
/// every tile size, each invocation shading `TILE_SIZE / GROUP_SIZE` pixels a side.
pub const LIGHTING_GROUP_SIZE: u32 = 8;

/// Invocations of a cluster-pass workgroup of the count and fill steps, one a froxel
/// (`CLUSTER_GROUP_SIZE`).
pub const CLUSTER_GROUP_SIZE: u32 = 64;

/// Invocations of a classification workgroup (`CLASSIFY_GROUP_SIZE`): pixel columns in its
/// first step, tiles in its second.
pub const CLASSIFY_GROUP_SIZE: u32 = 64;

/// Invocations of a binning workgroup, one a light (`BINNING_GROUP_SIZE`).
pub const BINNING_GROUP_SIZE: u32 = 64;

/// Invocations along each side of a G-buffer readback workgroup, one a pixel
/// (`READBACK_GROUP_SIZE`).
pub const READBACK_GROUP_SIZE: u32 = 8;

/// The vec4s a G-buffer sample takes in the readback's copy (`READBACK_VEC4S_PER_SAMPLE`):
/// world position, normal, albedo, surface depth, emission.
pub const READBACK_VEC4S_PER_SAMPLE: u32 = 5;

/// Words at the head of a tile's statistics, before its per-cell counts
/// (`TILE_STATS_HEADER_WORDS`): the length of the tile's list, bit 31 set when the tile has
/// geometry. The stride, `TileSize::stats_words`, reaches the shaders as `TILE_STATS_WORDS`.
pub const TILE_STATS_HEADER_WORDS: u32 = 1;

/// The bit of a tile's header set when the tile has geometry (`TILE_STATS_GEOMETRY`).
pub const TILE_STATS_GEOMETRY: u32 = 1 << 31;

/// Where a tile header's class bits start (`TILE_STATS_CLASS_SHIFT`): bits 28 to 30 hold the
/// tile's `TileClass` id plus one (0 in a frame that does not class its tiles), the bits below
/// them the list length.
pub const TILE_STATS_CLASS_SHIFT: u32 = 28;

/// The most lights a classed tile's own list holds (`TILE_LIGHT_SLOTS`, a multiple of 32):
/// the classification lists the lights that may reach a few-light tile's points, with a bit
/// an entry for each cell (`TILE_LIGHT_SLOTS / 32` words a cell), and a tile with more than
/// this many under a higher threshold walks its coarse tile's binned lights instead.
pub const TILE_LIGHT_SLOTS: u32 = 64;

/// The bit of a classed tile's header (and of its list entry) set when some light with shadow
/// views may reach it (`TILE_STATS_SHADOWED`): its list is the shadowed half, whose pipeline
/// has the shadow lookup; the bits below it hold the list length (or the tile index).
pub const TILE_STATS_SHADOWED: u32 = 1 << 27;

/// A tile list's header when the tile walks its coarse tile's binned lights, not a list of its
/// own (`TILE_LIGHTS_BINNED`); otherwise the header is the list's length.
pub const TILE_LIGHTS_BINNED: u32 = u32::MAX;

/// The most workgroups a dispatch may have along one dimension (`MAX_GROUPS_X`, WebGPU's
/// default limit): larger dispatches are rows of this many.
pub const MAX_GROUPS_PER_DIMENSION: u32 = 65535;

/// The sides of a shadow view's square atlas tile in texels, powers of two: the smallest a
/// casting light gets before it counts as unfit, and the largest any view gets.
pub const SHADOW_TILE_MIN: u32 = 32;
pub const SHADOW_TILE_MAX: u32 = 1024;

/// Shadow cascades of a directional light (`SHADOW_CASCADES`): the view distance up to the
/// scene's far side split in this many slices, each with its own orthographic view.
pub const SHADOW_CASCADES: u32 = 3;

/// A light's shadow word when it casts none (`SHADOW_NONE`); otherwise the word holds its
/// first view in the low 24 bits and its view count above them.
pub const SHADOW_NONE: u32 = u32::MAX;

/// The heatmap's colour scale in linear RGB, from no lights to its top, at five even stops;
/// above the top it is white. The shaders get these as `HEAT_STOPS`, and [`heat_colour`] is
/// the same scale for a legend drawn elsewhere (the stress window's panel).
pub const HEAT_STOPS: [[f32; 3]; 5] = [
    [0.02, 0.02, 0.25],
    [0.0, 0.35, 1.0],
    [0.0, 0.85, 0.2],
    [1.0, 0.85, 0.0],
    [1.0, 0.05, 0.0],
];

/// The heatmap's colour at `t` (0 no lights, 1 the scale's top), as the shaders' `heat`.
pub fn heat_colour(t: f32) -> [f32; 3] {
    if t > 1.0 {
        return [1.0; 3];
    }
    let x = t.clamp(0.0, 1.0) * 4.0;
    let i = (x as usize).min(3);
    let f = x - i as f32;
    std::array::from_fn(|c| HEAT_STOPS[i][c] + (HEAT_STOPS[i + 1][c] - HEAT_STOPS[i][c]) * f)
}
