// class_lists.wgsl — the layout of the tile class lists, which the classification pass
// (classify.wgsl) fills and the lighting pass dispatches its pipelines over: LIST_SLOTS counts,
// then per list slot one entry per tile of the frame, the first `count` of them holding a
// tile's row-major index with its class's header bits (tile_stats_class, TILE_STATS_SHADOWED)
// above it; then per tile its own light list: a header, TILE_LIGHT_SLOTS entries and the
// entries that reach each cell (tile_lights_header); then per tile the record its
// classification bounds its cells in (tile_bounds_record). The slots are the lists
// (LIST_PER_PIXEL, LIST_MANY, LIST_MANY_EDGES, LIST_AMBIENT: the shader ids of `ClassList`,
// LIST_COUNT of them) of the tiles that no light with shadow views may reach, then the same
// lists of the others (`ClassList::slot`): only the second half's pipelines have the shadow
// lookup. CLASS_LISTS maps a class (CLASS_*, `TileClass`) to its list; the loader takes all
// of these from src/render/config.rs and src/render/constants.rs.

// The frame's tiles a row, from its size.
fn tiles_across() -> u32 {
    return (frame.viewport_width + TILE_SIZE - 1u) / TILE_SIZE;
}

// The frame's tiles.
fn tile_count() -> u32 {
    return tiles_across() * ((frame.viewport_height + TILE_SIZE - 1u) / TILE_SIZE);
}

// Where entry i of list `list` lies.
fn class_list_entry(list: u32, i: u32) -> u32 {
    return LIST_SLOTS + list * tile_count() + i;
}

// A tile header's class bits (tile_stats.wgsl), also an entry's: the class's id plus one, 0
// left for a frame whose tiles are not classed.
fn tile_stats_class(tile_class: u32) -> u32 {
    return (tile_class + 1u) << TILE_STATS_CLASS_SHIFT;
}

// The tile index of a list entry (the bits below its class and shadow bits).
const TILE_INDEX_BITS: u32 = TILE_STATS_SHADOWED - 1u;

// Where the light list of tile `tile` (row-major) starts, TILE_LIST_WORDS words: its header,
// the lights the tile's pixels sum (the list's length, 0 for an ambient tile, or
// TILE_LIGHTS_BINNED for every light binned into its coarse tile), TILE_LIGHT_SLOTS light
// indices in ascending order (the first `length` set), then CELL_LIGHT_WORDS words a cell
// (tile_cell_lights) with bit e set when entry e's light may reach the cell.
fn tile_lights_header(tile: u32) -> u32 {
    return LIST_SLOTS * (1u + tile_count()) + tile * TILE_LIST_WORDS;
}

// Words a cell of a tile list's entries that reach it, a bit an entry.
const CELL_LIGHT_WORDS: u32 = TILE_LIGHT_SLOTS / 32u;

// Word `word` of the entries of tile `tile`'s list that may reach cell `cell`.
fn tile_cell_lights(tile: u32, cell: u32, word: u32) -> u32 {
    return tile_lights_header(tile) + 1u + TILE_LIGHT_SLOTS + cell * CELL_LIGHT_WORDS + word;
}

// Where the bounds record of tile `tile` starts, after every tile's light list,
// TILE_BOUNDS_WORDS words: per cell the world bounds of its shading points as order keys
// (common.wgsl), the highest three and then the lowest three inverted, so that both grow by
// atomicMax from the cleared zero; then the tile's feature bits (bit 0: geometry, bit 1: an
// edge pixel); then a bit a pixel, set for an edge pixel (tile_edge_bit).
fn tile_bounds_record(tile: u32) -> u32 {
    return tile_lights_header(tile_count()) + tile * TILE_BOUNDS_WORDS;
}

// The offsets of cell c's bounds within its tile's record, and of the feature bits.
fn cell_bounds_hi(c: u32) -> u32 {
    return 6u * c;
}

fn cell_bounds_lo_inverted(c: u32) -> u32 {
    return 6u * c + 3u;
}

const TILE_FEATURES: u32 = 6u * CELLS;

const TILE_EDGE_BITS: u32 = TILE_FEATURES + 1u;

// The place of pixel `within` (its place in its tile) among its tile's edge bits, which start at
// word TILE_EDGE_BITS of its record: column by column, so that the bits of a pixel column, which
// one invocation of the classification tests, lie in one word (TILE_SIZE is 32 or a divisor of
// it).
fn tile_edge_bit(within: vec2<u32>) -> u32 {
    return within.x * TILE_SIZE + within.y;
}

// Words of a tile's edge bits, a bit a pixel.
const TILE_EDGE_WORDS: u32 = TILE_SIZE * TILE_SIZE / 32u;

// Where word `word` of tile `tile`'s edge bits lies.
fn tile_edge_word(tile: u32, word: u32) -> u32 {
    return tile_bounds_record(tile) + TILE_EDGE_BITS + word;
}

