// classify.wgsl — the tile classification pass, between the G-buffer and lighting passes of a
// tiled frame with binned culling: each screen tile (a workgroup) gets the class its work
// needs and joins that class's list (class_lists.wgsl), and the lighting pass shades each list
// with a pipeline of its own, dispatched indirectly with the arguments written here:
// - CLASS_AMBIENT: no geometry, or no light that may reach the world bounds of its shading
//   points (of those binned into its coarse tile): ambient and emission;
// - CLASS_FEW: at most frame.few_lights lights may reach them: the tile's own list of those
//   lights, written here, which each pixel shades with no shared list and no barriers;
// - CLASS_MANY: the rest, culled per cell as the frame's variant culls;
// the last two split at four samples by whether the tile holds edge pixels (CLASS_FEW_EDGES,
// CLASS_MANY_EDGES), so that only tiles with edges pay for the per-sample path. The few-light
// classes share the per-pixel list (CLASS_LISTS). A tile's class decides only how it is shaded, never
// what: every class sums the same lights in the same order, and a light left off a tile's list
// adds exactly zero to each of its points (the cull sphere of common.wgsl).

// After the G-buffer (group 1, bindings 0-4, declared by the loader).
@group(1) @binding(5) var<storage, read_write> class_lists: array<atomic<u32>>;

// Per list, dispatch_workgroups_indirect's x, y, z.
@group(1) @binding(6) var<storage, read_write> class_arguments: array<u32>;

const INVOCATIONS: u32 = 64u;

var<workgroup> binned: atomic<u32>;

// Bit 0: the tile has geometry; bit 1: it has an edge pixel.
var<workgroup> features: atomic<u32>;

// The world bounds of the tile's shading points as order keys (common.wgsl): the highest,
// and the lowest inverted, so that both grow by atomicMax from zero.
var<workgroup> bounds_hi: array<atomic<u32>, 3>;

var<workgroup> bounds_lo_inverted: array<atomic<u32>, 3>;

// The lights that may reach those bounds: each invocation's own (for the list's order), a
// bit an invocation that has some, and in all.
var<workgroup> reaching_own: array<u32, INVOCATIONS>;

var<workgroup> reaching_invocations: array<atomic<u32>, 2>;

var<workgroup> reaching: atomic<u32>;

// The lights binned into the coarse tile whose words start at `base`, this invocation's share
// of the rounds (every INVOCATIONS-th), counted only until they exceed `limit` (past it the
// tile has many, however many more), and not at all unless `needed`.
fn count_binned(base: u32, index: u32, limit: u32, needed: bool) -> u32 {
    var count = 0u;
    let rounds = select(0u, frame.summary_words * 32u, needed);
    for (var round = index; round < rounds && count <= limit; round += INVOCATIONS) {
        if round_binned(base, round) {
            for (var w = round * ROUND_WORDS; w < min((round + 1u) * ROUND_WORDS, frame.mask_words); w++) {
                count += countOneBits(coarse_masks[base + frame.summary_words + w]);
            }
        }
    }
    return count;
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

// The binned lights of mask word w that may reach the box lo..hi, as bits.
fn reaching_bits(base: u32, w: u32, lo: vec3<f32>, hi: vec3<f32>, eye_l1: f32) -> u32 {
    var bits = binned_word(base, w);
    var hits = 0u;
    while bits != 0u {
        let b = countTrailingZeros(bits);
        bits &= bits - 1u;
        hits |= select(0u, 1u << b, light_may_reach_box(w * 32u + b, lo, hi, eye_l1));
    }
    return hits;
}

@compute @workgroup_size(INVOCATIONS, 1, 1)
fn classify(@builtin(workgroup_id) tile: vec3<u32>, @builtin(local_invocation_index) index: u32) {
    let base = coarse_tile_base(tile.xy * TILE_SIZE / max(frame.coarse_size, 1u));
    // A tile with no light binned (no summary bit set) is ambient however it is covered.
    var any_binned = false;
    for (var s = 0u; s < frame.summary_words; s++) {
        any_binned = any_binned || coarse_masks[base + s] != 0u;
    }
    let tile_index = tile.y * tiles_across() + tile.x;
    // Read-only storage at a uniform index: every invocation agrees, so a tile without a
    // binned light may end the workgroup before its barriers.
    if !any_binned {
        if index == 0u {
            join_list(tile_index, CLASS_AMBIENT, 0u);
        }
        return;
    }
    // The pipeline leaves workgroup memory as it is (zeroing all of it costs SwiftShader more
    // than the pass's work): the counters start at zero here.
    if index == 0u {
        atomicStore(&binned, 0u);
        atomicStore(&features, 0u);
        atomicStore(&reaching, 0u);
    }
    if index < 3u {
        atomicStore(&bounds_hi[index], 0u);
        atomicStore(&bounds_lo_inverted[index], 0u);
    }
    if index < 2u {
        atomicStore(&reaching_invocations[index], 0u);
    }
    workgroupBarrier();
    let pixels = TILE_SIZE * TILE_SIZE;
    let size = vec2<u32>(frame.viewport_width, frame.viewport_height);
    var found = 0u;
    var lo = vec3<f32>(3.0e38);
    var hi = vec3<f32>(-3.0e38);
    for (var p = index; p < pixels; p += INVOCATIONS) {
        let coord = tile.xy * TILE_SIZE + vec2<u32>(p % TILE_SIZE, p / TILE_SIZE);
        if all(coord < size) {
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
            let geometry = edge || centre.valid;
            found |= u32(geometry) | (u32(edge) << 1u);
        }
    }
    if found != 0u {
        atomicOr(&features, found);
    }
    // Only a threshold above the list's slots needs the binned lights counted: a tile with
    // more reaching lights than slots is few when at most the threshold are binned.
    let count = count_binned(base, index, frame.few_lights, frame.few_lights > TILE_LIGHT_SLOTS);
    if count != 0u {
        atomicAdd(&binned, count);
    }
    if all(lo <= hi) {
        for (var a = 0u; a < 3u; a++) {
            atomicMax(&bounds_hi[a], order_key(hi[a]));
            atomicMax(&bounds_lo_inverted[a], ~order_key(lo[a]));
        }
    }
    workgroupBarrier();
    // The binned lights that may reach the bounds, the same test the many-light pipelines
    // cull a tile with first; each invocation takes a run of mask words, so that the list
    // below is in ascending order invocation by invocation.
    let tile_features = atomicLoad(&features);
    let lights = atomicLoad(&binned);
    let lit = (tile_features & 1u) != 0u;
    let box_lo = vec3<f32>(from_order_key(~atomicLoad(&bounds_lo_inverted[0])), from_order_key(~atomicLoad(&bounds_lo_inverted[1])), from_order_key(~atomicLoad(&bounds_lo_inverted[2])));
    let box_hi = vec3<f32>(from_order_key(atomicLoad(&bounds_hi[0])), from_order_key(atomicLoad(&bounds_hi[1])), from_order_key(atomicLoad(&bounds_hi[2])));
    let eye_l1 = camera_l1();
    let run = (frame.mask_words + INVOCATIONS - 1u) / INVOCATIONS;
    let first_word = min(index * run, frame.mask_words);
    let end_word = select(first_word, min(first_word + run, frame.mask_words), lit);
    var own = 0u;
    for (var w = first_word; w < end_word; w++) {
        own += countOneBits(reaching_bits(base, w, box_lo, box_hi, eye_l1));
    }
    reaching_own[index] = own;
    if own != 0u {
        atomicAdd(&reaching, own);
        atomicOr(&reaching_invocations[index / 32u], 1u << (index % 32u));
    }
    workgroupBarrier();
    let total = atomicLoad(&reaching);
    let listed = lit && total <= min(frame.few_lights, TILE_LIGHT_SLOTS);
    let header = tile_lights_header(tile_index);
    // A few-light tile's list: this invocation's lights after those of the invocations
    // before it that have some (at most the threshold's), in loops of no trips elsewhere.
    let write = listed && own != 0u;
    var slot = header + 1u;
    for (var half = 0u; half < select(0u, 2u, write); half++) {
        let below = select(0xffffffffu, (1u << (index % 32u)) - 1u, half == index / 32u);
        var before = select(0u, atomicLoad(&reaching_invocations[half]) & below, half <= index / 32u);
        while before != 0u {
            slot += reaching_own[half * 32u + countTrailingZeros(before)];
            before &= before - 1u;
        }
    }
    for (var w = first_word; w < select(first_word, end_word, write); w++) {
        var bits = reaching_bits(base, w, box_lo, box_hi, eye_l1);
        while bits != 0u {
            atomicStore(&class_lists[slot], w * 32u + countTrailingZeros(bits));
            slot += 1u;
            bits &= bits - 1u;
        }
    }
    if index == 0u {
        let edges = (tile_features & 2u) != 0u;
        var tile_class = select(CLASS_MANY, CLASS_MANY_EDGES, edges);
        // Listed, or (a threshold above the list's slots) at most the threshold binned.
        var length = 0u;
        if listed || (frame.few_lights > TILE_LIGHT_SLOTS && lights <= frame.few_lights) {
            tile_class = select(CLASS_FEW, CLASS_FEW_EDGES, edges);
            length = select(TILE_LIGHTS_BINNED, total, listed);
        }
        if !lit || total == 0u {
            tile_class = CLASS_AMBIENT;
            length = 0u;
        }
        join_list(tile_index, tile_class, length);
    }
}

// Puts tile `tile_index` on the list of its class, with its own list's length.
fn join_list(tile_index: u32, tile_class: u32, length: u32) {
    atomicStore(&class_lists[tile_lights_header(tile_index)], length);
    let list = CLASS_LISTS[tile_class];
    let place = atomicAdd(&class_lists[list], 1u);
    atomicStore(&class_lists[class_list_entry(list, place)], tile_index | tile_stats_class(tile_class));
}

// After `classify`: each list's count as a dispatch of that many workgroups, rows of at most
// MAX_GROUPS_X (the lighting pass numbers them y * x + x and skips those past the count); an
// empty list dispatches nothing.
@compute @workgroup_size(LIST_COUNT, 1, 1)
fn write_arguments(@builtin(local_invocation_index) list: u32) {
    let count = atomicLoad(&class_lists[list]);
    class_arguments[list * 3u] = min(count, MAX_GROUPS_X);
    class_arguments[list * 3u + 1u] = (count + MAX_GROUPS_X - 1u) / MAX_GROUPS_X;
    class_arguments[list * 3u + 2u] = 1u;
}
