// tiled_culling.wgsl — the tiled variant's second and third phases, cull and shade: rounds of
// LIGHTS_PER_ROUND lights (every light, or those binned into the tile's coarse tile: BINNED)
// culled against the tile's box, then per cell by its world and view boxes, its depth slices
// (DEPTH_SLICES) and, for a spot, its cone, onto a list in ascending light index; a full list is
// shaded (tiled_shading.wgsl) and emptied before culling goes on, so no light is dropped.

// First test, for every light: can light `i` reach the tile's world-space box? Cheap (16 of
// the light's 64 bytes), and it removes most lights. Directional lights always pass.
fn may_reach_tile(i: u32, tile: TileBox, eye_l1: f32) -> bool {
    return light_may_reach_box(i, tile.world_lo, tile.world_hi, eye_l1);
}

// The slices a depth interval centred on view-space z overlaps, as a mask.
fn slice_mask(z: f32, radius: f32, box: TileBox) -> u32 {
    let first = depth_slice(z - radius, box);
    let last = depth_slice(z + radius, box);
    return (0xffffffffu << first) & (0xffffffffu >> (31u - last));
}

// Conservative: false only when the light adds exactly zero to every point of the box, whose
// points occupy the depth slices `slices` (DEPTH_SLICES only).
fn light_touches_box(light: GpuLight, view_center: vec3<f32>, sphere: CullSphere, box: TileBox, slices: u32) -> bool {
    if light.kind == LIGHT_DIRECTIONAL {
        return box.occupied;
    }
    return box.occupied
        && sphere_hits_box(light.position, sphere.radius, box.world_lo, box.world_hi)
        && sphere_hits_box(view_center, sphere.radius, box.view_lo, box.view_hi)
        && (!DEPTH_SLICES || (slice_mask(view_center.z, sphere.radius, box) & slices) != 0u)
        && !spot_misses_box(light, sphere.margin, box.world_lo, box.world_hi);
}

// Second test, only for survivors of the first: the cells light `i` can reach, by its world
// and view range boxes, the cells' depth slices and, for a spot, its cone.
fn cells_reached(i: u32, eye_l1: f32) -> u32 {
    let light = lights[i];
    let view_center = (frame.view * vec4<f32>(light.position, 1.0)).xyz;
    let sphere = cull_sphere(light.position, light.range, eye_l1);
    var cells = 0u;
    for (var c = 0u; c < CELLS; c++) {
        cells |= u32(light_touches_box(light, view_center, sphere, boxes[1u + c], atomicLoad(&cell_slices[c]))) << c;
    }
    return cells;
}

// The first round at or after `round_index` that may hold candidates for the tile: any round
// for flat culling, the next set summary bit of the coarse tile (at word `coarse`) when binned;
// `rounds` when none is left.
fn next_round(round_index: u32, rounds: u32, coarse: u32) -> u32 {
    if !BINNED {
        return round_index;
    }
    var r = round_index;
    loop {
        if r >= rounds {
            break;
        }
        let bits = coarse_masks[coarse + r / 32u] >> (r % 32u);
        if bits != 0u {
            return min(r + countTrailingZeros(bits), rounds);
        }
        r = (r / 32u + 1u) * 32u;
    }
    return rounds;
}

// This invocation's candidates among lights first.. first + LIGHTS_PER_INVOCATION, as bits:
// every light of the scene (flat), or those binned into the coarse tile.
fn round_candidates(first: u32, light_count: u32, coarse: u32) -> u32 {
    let n = select(0u, min(light_count - first, LIGHTS_PER_INVOCATION), first < light_count);
    let present = (1u << n) - 1u;
    if !BINNED {
        return present;
    }
    let word = coarse_masks[coarse + frame.summary_words + first / 32u];
    return (word >> (first % 32u)) & present;
}

// Culls round `round_index` (lights round_index * LIGHTS_PER_ROUND..) onto the end of the tile
// list (`start` entries long) in ascending light index, marks the cells each new entry
// reaches, and returns the list's new length; ready after the last barrier.
fn cull_round(round_index: u32, start: u32, light_count: u32, index: u32, tile: TileBox, eye_l1: f32, coarse: u32) -> u32 {
    // First test, for this invocation's candidates; a loop over them, not an `if` per light.
    let first = round_index * LIGHTS_PER_ROUND + index * LIGHTS_PER_INVOCATION;
    var candidates = round_candidates(first, light_count, coarse);
    var hits = 0u;
    while candidates != 0u {
        let k = countTrailingZeros(candidates);
        candidates &= candidates - 1u;
        hits |= select(0u, 1u << k, may_reach_tile(first + k, tile, eye_l1));
    }
    let slot = index * LIGHTS_PER_INVOCATION;
    atomicOr(&round_words[slot / 32u], hits << (slot % 32u));
    workgroupBarrier();
    // Invocation w appends the survivors of word w after those of words 0..w-1 (a prefix sum
    // of their counts), low bit to high: the list stays in ascending light index, and no
    // invocation walks the whole round.
    if index < ROUND_WORDS {
        var end = start;
        for (var w = 0u; w < index; w++) {
            end += countOneBits(atomicLoad(&round_words[w]));
        }
        var bits = atomicLoad(&round_words[index]);
        while bits != 0u {
            tile_list[end] = round_index * LIGHTS_PER_ROUND + index * 32u + countTrailingZeros(bits);
            end += 1u;
            bits &= bits - 1u;
        }
        if index == ROUND_WORDS - 1u {
            tile_list_length = end;
        }
    }
    let end = workgroupUniformLoad(&tile_list_length);
    // Every word has been read: clear them for the next round.
    if index < ROUND_WORDS {
        atomicStore(&round_words[index], 0u);
    }
    // Second test, a new entry per invocation: the cells each one reaches.
    for (var e = start + index; e < end; e += INVOCATIONS) {
        var cells = cells_reached(tile_list[e], eye_l1);
        while cells != 0u {
            atomicOr(&cell_masks[countTrailingZeros(cells)][e / 32u], 1u << (e % 32u));
            cells &= cells - 1u;
        }
    }
    workgroupBarrier();
    return end;
}

fn clear_cell_masks(index: u32) {
    for (var w = index; w < CELLS * LIST_WORDS; w += INVOCATIONS) {
        atomicStore(&cell_masks[w / LIST_WORDS][w % LIST_WORDS], 0u);
    }
}

// Adds each cell's share of the list to `cell_lights` (invocation c counts cell c) and, when
// `clear`, empties the cell masks for the next fill.
fn count_and_clear_cells(index: u32, length: u32, cell_lights: ptr<function, u32>, clear: bool) {
    let words = (length + 31u) / 32u;
    if index < CELLS {
        for (var word = 0u; word < words; word++) {
            *cell_lights += countOneBits(atomicLoad(&cell_masks[index][word]));
        }
    }
    workgroupBarrier();
    if clear {
        clear_cell_masks(index);
    }
}

// Lights the tile listed and the cell of invocation `index` (< CELLS) shaded.
struct Counts {
    tile_lights: u32,
    cell_lights: u32,
}

// Phases 2 and 3, cull and shade: rounds of culling onto the tile list while it has room for a
// whole round; then the list is shaded and emptied, so no tile ever drops a light, however
// many touch it. `tile`, and so everything that steers a loop round a barrier, is the same in
// every invocation (read through workgroupUniformLoad, as WGSL's uniformity analysis
// requires).
fn cull_and_shade(group: vec3<u32>, index: u32, size: vec2<u32>, tile: TileBox) -> Counts {
    let light_count = select(0u, frame.light_count, tile.occupied);
    let eye_l1 = camera_l1();
    var totals: array<vec3<f32>, PIXELS>;
    var sample_totals: array<vec3<f32>, ENTRY_SLOTS>;
    let entries = workgroupUniformLoad(&edges_before[INVOCATIONS]) * EXTRA_SAMPLES;
    var tile_lights = 0u;
    var cell_lights = 0u;
    // The coarse tile's first word in the binning masks.
    let coarse = coarse_tile_base(group.xy * TILE_SIZE / max(frame.coarse_size, 1u));
    let rounds = (light_count + LIGHTS_PER_ROUND - 1u) / LIGHTS_PER_ROUND;
    var round_index = next_round(0u, rounds, coarse);
    var length = 0u;
    loop {
        loop {
            if round_index >= rounds || length + LIGHTS_PER_ROUND > LIST_CAPACITY {
                break;
            }
            length = cull_round(round_index, length, light_count, index, tile, eye_l1, coarse);
            round_index = next_round(round_index + 1u, rounds, coarse);
        }
        if round_index >= rounds {
            break;
        }
        // The list is nearly full and lights remain (a tile touched by very many lights):
        // shade what it holds, then empty it.
        shade_cells(group, index, size, length, entries, &totals, &sample_totals, false);
        tile_lights += length;
        count_and_clear_cells(index, length, &cell_lights, true);
        length = 0u;
        workgroupBarrier();
    }
    shade_cells(group, index, size, length, entries, &totals, &sample_totals, true);
    tile_lights += length;
    count_and_clear_cells(index, length, &cell_lights, false);
    resolve_edges(group, index, size, entries, &totals, &sample_totals);
    return Counts(tile_lights, cell_lights);
}
