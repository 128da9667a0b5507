// tile_stats.wgsl — the layout of the per-tile culling statistics, which the lighting pass
// writes and the heatmap reads (and src/render/readback.rs decodes): per tile, row-major,
// TILE_STATS_WORDS words; first TILE_STATS_HEADER_WORDS of header (the length of the tile's
// list, with the bit TILE_STATS_GEOMETRY set when the tile has geometry and, in a classed
// frame, the class bits and TILE_STATS_SHADOWED: class_lists.wgsl), then the lights each
// 8x8 cell shades, row-major within the tile. The loader emits these numbers and TILE_SIZE
// from the Rust definitions.

const CELLS_PER_SIDE: u32 = TILE_SIZE / CELL_SIZE;

// Cells: 8x8-pixel blocks, the granularity at which pixels skip lights (1, 4 or 16 a tile).
const CELLS: u32 = CELLS_PER_SIDE * CELLS_PER_SIDE;

// The cell of its tile that pixel `coord` lies in.
fn cell_of(coord: vec2<u32>) -> u32 {
    let within = (coord % TILE_SIZE) / CELL_SIZE;
    return within.y * CELLS_PER_SIDE + within.x;
}

// The header of tile `tile` (its row-major index).
fn tile_stats_header(tile: u32) -> u32 {
    return tile * TILE_STATS_WORDS;
}

// The count of cell `cell` of tile `tile`.
fn tile_stats_cell(tile: u32, cell: u32) -> u32 {
    return tile * TILE_STATS_WORDS + TILE_STATS_HEADER_WORDS + cell;
}
