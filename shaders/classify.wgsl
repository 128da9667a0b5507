// classify.wgsl — the tile classification pass, between the G-buffer and lighting passes of a
// tiled frame with binned culling: each screen tile gets the class its work needs and joins
// that class's list (class_lists.wgsl), and the lighting pass shades each list with a pipeline
// of its own, dispatched indirectly with the arguments written here:
// - CLASS_AMBIENT: no geometry, or no light that may reach the world bounds of its shading
//   points (of those binned into its coarse tile): ambient and emission;
// - CLASS_FEW: at most frame.few_lights lights may reach them: the tile's own list of those
//   lights, written here with the entries that may reach each 8x8 cell, of which each pixel
//   shades its cell's with no shared list and no barriers;
// - CLASS_MANY: the rest, culled per cell as the frame's variant culls;
// the last two split at four samples by whether the tile holds edge pixels (CLASS_FEW_EDGES,
// CLASS_MANY_EDGES), so that only tiles with edges pay for the per-sample path. The few-light
// classes share the per-pixel list (CLASS_LISTS), and each list has a half for the tiles some
// light with shadow views may reach (class_lists.wgsl). A tile's class decides only how it is
// shaded, never what: every class sums the same lights in the same order, and a light left off
// a tile's list adds exactly zero to each of its points (the cull sphere of common.wgsl).

// After the G-buffer (group 1, bindings 0-4, declared by the loader).
@group(1) @binding(5) var<storage, read_write> class_lists: array<atomic<u32>>;

// Per list slot, dispatch_workgroups_indirect's x, y, z.
@group(1) @binding(6) var<storage, read_write> class_arguments: array<u32>;

// Both steps below run without workgroup memory or barriers: the CPU drivers run a workgroup
// that has a barrier as coroutines, one switch per barrier per invocation, which cost them
// more than the pass's reads. A tile's bounds merge through atomics on its record instead.

// Whether any light is binned into the coarse tile whose words start at `base` (a summary bit
// is set): a tile with none is ambient however it is covered.
fn any_binned(base: u32) -> bool {
    var any = false;
    for (var s = 0u; s < frame.summary_words; s++) {
        any = any || coarse_masks[base + s] != 0u;
    }
    return any;
}

// The coarse tile of screen tile `tile`.
fn coarse_base(tile: vec2<u32>) -> u32 {
    return coarse_tile_base(tile * TILE_SIZE / max(frame.coarse_size, 1u));
}

// Whether the summary bit of round `round` of the coarse tile at `base` is set.
fn round_binned(base: u32, round: u32) -> bool {
    return (coarse_masks[base + round / 32u] & (1u << (round % 32u))) != 0u;
}

// Mask word w of the coarse tile at `base`: 0 without reading it where its round's summary
// bit is clear.
fn binned_word(base: u32, w: u32) -> u32 {
    var word = 0u;
    if round_binned(base, w / ROUND_WORDS) {
        word = coarse_masks[base + frame.summary_words + w];
    }
    return word;
}

// The lights binned into the coarse tile at `base`, counted only until they exceed `limit`
// (past it the tile has many, however many more), and not at all unless `needed`.
fn count_binned(base: u32, limit: u32, needed: bool) -> u32 {
    var count = 0u;
    for (var w = 0u; w < select(0u, frame.mask_words, needed) && count <= limit; w++) {
        count += countOneBits(binned_word(base, w));
    }
    return count;
}

// Step one, an invocation a pixel column of a tile: the world bounds of the column's shading
// points in each cell it crosses and its features, merged into the tile's record
// (class_lists.wgsl). An invocation reads a column, not a row, so that neighbouring
// invocations read neighbouring pixels.
@compute @workgroup_size(CLASSIFY_GROUP_SIZE, 1, 1)
fn bound_tiles(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = vec2<u32>(frame.viewport_width, frame.viewport_height);
    let tile = vec2<u32>(id.x / TILE_SIZE, id.y);
    // Past the right edge, or over a tile that is ambient anyway: the record stays cleared,
    // which reads as a tile without geometry.
    if id.x >= size.x || !any_binned(coarse_base(tile)) {
        return;
    }
    let record = tile_bounds_record(tile.y * tiles_across() + tile.x);
    let column_cell = (id.x % TILE_SIZE) / CELL_SIZE;
    var found = 0u;
    var column_edges = 0u;
    for (var cell_row = 0u; cell_row < CELLS_PER_SIDE; cell_row++) {
        var lo = vec3<f32>(3.0e38);
        var hi = vec3<f32>(-3.0e38);
        let top = tile.y * TILE_SIZE + cell_row * CELL_SIZE;
        for (var row = top; row < min(top + CELL_SIZE, size.y); row++) {
            let coord = vec2<u32>(id.x, row);
            // The points the lighting pass shades (gbuffer_samples.wgsl): any pixel's centre
            // when its surface depth is set, an edge pixel's every sample instead (a loop of
            // no trips elsewhere, and none at one sample). An edge pixel holds geometry in
            // some sample.
            let edge = is_edge_pixel(coord);
            let centre = load_centre_point(coord);
            if centre.valid && !edge {
                lo = min(lo, centre.world);
                hi = max(hi, centre.world);
            }
            for (var s = 0u; s < select(0u, SAMPLES, edge); s++) {
                let point = load_gbuffer_point(coord, s);
                if point.valid {
                    lo = min(lo, point.world);
                    hi = max(hi, point.world);
                }
            }
            found |= u32(edge || centre.valid) | (u32(edge) << 1u);
            column_edges |= u32(edge) << (row % TILE_SIZE);
        }
        if all(lo <= hi) {
            let cell = cell_row * CELLS_PER_SIDE + column_cell;
            for (var a = 0u; a < 3u; a++) {
                atomicMax(&class_lists[record + cell_bounds_hi(cell) + a], order_key(hi[a]));
                atomicMax(&class_lists[record + cell_bounds_lo_inverted(cell) + a], ~order_key(lo[a]));
            }
        }
    }
    if found != 0u {
        atomicOr(&class_lists[record + TILE_FEATURES], found);
    }
    // The column's edge pixels, kept for the lighting pass (class_lists.wgsl); none is the
    // cleared word.
    if column_edges != 0u {
        let bit = tile_edge_bit(vec2<u32>(id.x % TILE_SIZE, 0u));
        atomicOr(&class_lists[record + TILE_EDGE_BITS + bit / 32u], column_edges << (bit % 32u));
    }
}

// A cell's world bounds from its tile's record. A cell no column wrote (no geometry) keeps
// the cleared keys, which decode to NaN, so it says so itself: a written highest key is never
// 0 (order_key of a number).
struct CellBounds {
    lo: vec3<f32>,
    hi: vec3<f32>,
    occupied: bool,
}

fn cell_bounds(record: u32, cell: u32) -> CellBounds {
    var bounds: CellBounds;
    for (var a = 0u; a < 3u; a++) {
        bounds.lo[a] = from_order_key(~atomicLoad(&class_lists[record + cell_bounds_lo_inverted(cell) + a]));
        bounds.hi[a] = from_order_key(atomicLoad(&class_lists[record + cell_bounds_hi(cell) + a]));
    }
    bounds.occupied = atomicLoad(&class_lists[record + cell_bounds_hi(cell)]) != 0u;
    return bounds;
}

// Whether `light` may reach a point of a cell: its cull sphere meets the cell's bounds (a
// directional light's always does) and, for a spot, the sphere round them meets its cone
// (common.wgsl), as a many-light pipeline culls a cell by its world bounds.
fn light_may_reach_cell(light: GpuLight, sphere: CullSphere, cell: CellBounds) -> bool {
    let meets = light.kind == LIGHT_DIRECTIONAL || sphere_hits_box(light.position, sphere.radius, cell.lo, cell.hi);
    return cell.occupied && meets && !spot_misses_box(light, sphere.margin, cell.lo, cell.hi);
}

// Step two, an invocation a tile: its class from its record and the lights binned into its
// coarse tile that may reach its bounds (the test the many-light pipelines cull a tile with
// first), listed in ascending index while they fit the slots, and for a listed tile the
// entries that may reach each cell.
@compute @workgroup_size(CLASSIFY_GROUP_SIZE, 1, 1)
fn classify(@builtin(global_invocation_id) id: vec3<u32>) {
    let tile_index = id.x;
    if tile_index >= tile_count() {
        return;
    }
    let across = tiles_across();
    let base = coarse_base(vec2<u32>(tile_index % across, tile_index / across));
    let record = tile_bounds_record(tile_index);
    let features = atomicLoad(&class_lists[record + TILE_FEATURES]);
    let lit = (features & 1u) != 0u;
    // The tile's bounds, the union of its cells'.
    var cells: array<CellBounds, CELLS>;
    var lo = vec3<f32>(3.0e38);
    var hi = vec3<f32>(-3.0e38);
    for (var c = 0u; c < CELLS; c++) {
        cells[c] = cell_bounds(record, c);
        if cells[c].occupied {
            lo = min(lo, cells[c].lo);
            hi = max(hi, cells[c].hi);
        }
    }
    let eye_l1 = camera_l1();
    let header = tile_lights_header(tile_index);
    // Counted until they pass what a list may hold: past it the tile is many (or, under a
    // threshold above the slots, few by its binned count).
    let listable = min(frame.few_lights, TILE_LIGHT_SLOTS);
    var reaching = 0u;
    for (var w = 0u; w < select(0u, frame.mask_words, lit) && reaching <= listable; w++) {
        var bits = binned_word(base, w);
        while bits != 0u {
            let light = w * 32u + countTrailingZeros(bits);
            bits &= bits - 1u;
            if light_may_reach_box(light, lo, hi, eye_l1) {
                if reaching < TILE_LIGHT_SLOTS {
                    atomicStore(&class_lists[header + 1u + reaching], light);
                }
                reaching += 1u;
            }
        }
    }
    let listed = reaching <= listable;
    // A listed tile's entries by the cells they may reach, as the many-light pipelines cull
    // each cell: a pixel then shades only its cell's.
    // With them, whether a light with shadow views (the lighting order's last, from
    // first_shadowed) may reach a cell: only then is the tile shaded by a pipeline with the
    // shadow lookup.
    var cell_lights: array<u32, CELLS * CELL_LIGHT_WORDS>;
    var shadowed = false;
    let first = frame.first_shadowed;
    for (var e = 0u; e < select(0u, reaching, listed); e++) {
        let index = atomicLoad(&class_lists[header + 1u + e]);
        let light = lights[index];
        let sphere = cull_sphere(light.position, light.range, eye_l1);
        var cells_reached = 0u;
        for (var c = 0u; c < CELLS; c++) {
            let reaches = u32(light_may_reach_cell(light, sphere, cells[c]));
            cell_lights[c * CELL_LIGHT_WORDS + e / 32u] |= reaches << (e % 32u);
            cells_reached |= reaches;
        }
        shadowed = shadowed || (index >= first && cells_reached != 0u);
    }
    // Only the words a list of this length uses: the lighting reads no others.
    for (var w = 0u; w < (select(0u, reaching, listed) + 31u) / 32u; w++) {
        for (var c = 0u; c < CELLS; c++) {
            atomicStore(&class_lists[tile_cell_lights(tile_index, c, w)], cell_lights[c * CELL_LIGHT_WORDS + w]);
        }
    }
    // A tile without a list of its own: whether a light with views may reach its bounds, a
    // walk of its own over just those lights (lights without views reach most tiles).
    for (var w = first / 32u; w < select(0u, frame.mask_words, lit && !listed) && !shadowed; w++) {
        var bits = binned_word(base, w) & ~bits_below(w, first);
        while bits != 0u && !shadowed {
            let light = w * 32u + countTrailingZeros(bits);
            bits &= bits - 1u;
            shadowed = light_may_reach_box(light, lo, hi, eye_l1);
        }
    }
    // Only a threshold above the list's slots needs the binned lights counted.
    let overflow = frame.few_lights > TILE_LIGHT_SLOTS;
    let binned = count_binned(base, frame.few_lights, overflow && !listed);
    let edges = (features & 2u) != 0u;
    var tile_class = select(CLASS_MANY, CLASS_MANY_EDGES, edges);
    var length = 0u;
    if listed || (overflow && binned <= frame.few_lights) {
        tile_class = select(CLASS_FEW, CLASS_FEW_EDGES, edges);
        length = select(TILE_LIGHTS_BINNED, reaching, listed);
    }
    if !lit || reaching == 0u {
        tile_class = CLASS_AMBIENT;
        length = 0u;
    }
    join_list(tile_index, tile_class, shadowed && tile_class != CLASS_AMBIENT, length);
}

// Puts tile `tile_index` on the list of its class, in the half of those some light with
// shadow views may reach when `shadowed`, with its own list's length.
fn join_list(tile_index: u32, tile_class: u32, shadowed: bool, length: u32) {
    atomicStore(&class_lists[tile_lights_header(tile_index)], length);
    let list = CLASS_LISTS[tile_class] + select(0u, LIST_COUNT, shadowed);
    let place = atomicAdd(&class_lists[list], 1u);
    let bits = tile_stats_class(tile_class) | select(0u, TILE_STATS_SHADOWED, shadowed);
    atomicStore(&class_lists[class_list_entry(list, place)], tile_index | bits);
}

// After `classify`: each list's count as a dispatch of that many workgroups, rows of at most
// MAX_GROUPS_X (the lighting pass numbers them y * x + x and skips those past the count); an
// empty list dispatches nothing.
@compute @workgroup_size(LIST_SLOTS, 1, 1)
fn write_arguments(@builtin(local_invocation_index) list: u32) {
    let count = atomicLoad(&class_lists[list]);
    class_arguments[list * 3u] = min(count, MAX_GROUPS_X);
    class_arguments[list * 3u + 1u] = (count + MAX_GROUPS_X - 1u) / MAX_GROUPS_X;
    class_arguments[list * 3u + 2u] = 1u;
}
