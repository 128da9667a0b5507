// classify.wgsl — the tile classification pass, between the G-buffer and lighting passes of a
// tiled frame with binned culling: each screen tile (a workgroup) gets the class its work
// needs and joins that class's list (class_lists.wgsl), and the lighting pass shades each list
// with a pipeline of its own, dispatched indirectly with the arguments written here:
// - CLASS_AMBIENT: no geometry, or no light binned into its coarse tile: ambient and emission;
// - CLASS_FEW: at most frame.few_lights lights binned there: each pixel shades all of them,
//   with no shared list and no barriers;
// - CLASS_MANY: the rest, culled per cell as the frame's variant culls;
// the last two split at four samples by whether the tile holds edge pixels (CLASS_FEW_EDGES,
// CLASS_MANY_EDGES), so that only tiles with edges pay for the per-sample path. The first three
// share the per-pixel list (CLASS_LISTS). A tile's class decides only how it is shaded, never
// what: every class sums the same lights in the same order.

// After the G-buffer (group 1, bindings 0-4, declared by the loader).
@group(1) @binding(5) var<storage, read_write> class_lists: array<atomic<u32>>;

// Per list, dispatch_workgroups_indirect's x, y, z.
@group(1) @binding(6) var<storage, read_write> class_arguments: array<u32>;

const INVOCATIONS: u32 = 64u;

var<workgroup> binned: atomic<u32>;

// Bit 0: the tile has geometry; bit 1: it has an edge pixel.
var<workgroup> features: atomic<u32>;

// The lights binned into the coarse tile whose words start at `base`, this invocation's share
// of the rounds (every INVOCATIONS-th), counted only until they exceed `limit`: past it the
// tile has many, however many more.
fn count_binned(base: u32, index: u32, limit: u32) -> u32 {
    var count = 0u;
    for (var round = index; round < frame.summary_words * 32u && count <= limit; round += INVOCATIONS) {
        if (coarse_masks[base + round / 32u] & (1u << (round % 32u))) != 0u {
            for (var w = round * ROUND_WORDS; w < min((round + 1u) * ROUND_WORDS, frame.mask_words); w++) {
                count += countOneBits(coarse_masks[base + frame.summary_words + w]);
            }
        }
    }
    return count;
}

@compute @workgroup_size(INVOCATIONS, 1, 1)
fn classify(@builtin(workgroup_id) tile: vec3<u32>, @builtin(local_invocation_index) index: u32) {
    let base = coarse_tile_base(tile.xy * TILE_SIZE / max(frame.coarse_size, 1u));
    let count = count_binned(base, index, frame.few_lights);
    if count != 0u {
        atomicAdd(&binned, count);
    }
    workgroupBarrier();
    // A tile with no light binned is ambient however it is covered, so its pixels are read
    // only when some light may reach it (a loop bound, not an `if`: devices without branches
    // skip only loops).
    let lights = atomicLoad(&binned);
    let pixels = select(0u, TILE_SIZE * TILE_SIZE, lights != 0u);
    let size = vec2<u32>(frame.viewport_width, frame.viewport_height);
    var found = 0u;
    for (var p = index; p < pixels; p += INVOCATIONS) {
        let coord = tile.xy * TILE_SIZE + vec2<u32>(p % TILE_SIZE, p / TILE_SIZE);
        if all(coord < size) {
            // An edge pixel holds geometry in some sample; any other holds it at its centre
            // when its surface depth is set (gbuffer_samples.wgsl).
            let edge = is_edge_pixel(coord);
            let geometry = edge || textureLoad(gbuffer_surface, coord, 0u).r > 0.0;
            found |= u32(geometry) | (u32(edge) << 1u);
        }
    }
    if found != 0u {
        atomicOr(&features, found);
    }
    workgroupBarrier();
    if index == 0u {
        let features = atomicLoad(&features);
        let edges = (features & 2u) != 0u;
        var tile_class = select(CLASS_MANY, CLASS_MANY_EDGES, edges);
        if lights <= frame.few_lights {
            tile_class = select(CLASS_FEW, CLASS_FEW_EDGES, edges);
        }
        if (features & 1u) == 0u || lights == 0u {
            tile_class = CLASS_AMBIENT;
        }
        let list = CLASS_LISTS[tile_class];
        let slot = atomicAdd(&class_lists[list], 1u);
        let entry = (tile.y * tiles_across() + tile.x) | tile_stats_class(tile_class);
        atomicStore(&class_lists[class_list_entry(list, slot)], entry);
    }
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
