// class_lists.wgsl — the layout of the tile class lists, which the classification pass
// (classify.wgsl) fills and the lighting pass reads: CLASS_COUNT counts, then per class
// (CLASS_AMBIENT, CLASS_FEW, ...: the shader ids of `TileClass`) one slot per tile of the
// frame, the first `count` of them holding its tiles' row-major indices. The classes are
// listed in src/render/config.rs (`TileClass`), which the loader takes these numbers from.

// The frame's tiles a row, from its size.
fn tiles_across() -> u32 {
    return (frame.viewport_width + TILE_SIZE - 1u) / TILE_SIZE;
}

// The frame's tiles.
fn tile_count() -> u32 {
    return tiles_across() * ((frame.viewport_height + TILE_SIZE - 1u) / TILE_SIZE);
}

// Where entry i of class `tile_class`'s list lies.
fn class_list_entry(tile_class: u32, i: u32) -> u32 {
    return CLASS_COUNT + tile_class * tile_count() + i;
}

// A tile header's class bits (tile_stats.wgsl): the class's id plus one, 0 left for a frame
// whose tiles are not classed.
fn tile_stats_class(tile_class: u32) -> u32 {
    return (tile_class + 1u) << TILE_STATS_CLASS_SHIFT;
}
