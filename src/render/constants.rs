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

/// Invocations of a binning workgroup, one a light (`BINNING_GROUP_SIZE`).
pub const BINNING_GROUP_SIZE: u32 = 64;

/// Words at the head of a tile's statistics, before its per-cell counts
/// (`TILE_STATS_HEADER_WORDS`): the length of the tile's list, bit 31 set when the tile has
/// geometry. The stride, `TileSize::stats_words`, reaches the shaders as `TILE_STATS_WORDS`.
pub const TILE_STATS_HEADER_WORDS: u32 = 1;

/// The bit of a tile's header set when the tile has geometry (`TILE_STATS_GEOMETRY`); the
/// bits below it hold the list length.
pub const TILE_STATS_GEOMETRY: u32 = 1 << 31;
