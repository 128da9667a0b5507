// tiled_bounds.wgsl — the tiled variant's workgroup memory and its first phase, bound: the
// world and view bounds of the points each 8x8 cell is shaded at (pixel centres, every sample
// of an edge pixel), their depth slices (DEPTH_SLICES), and the tile's list of edge pixels.
// Every workgroup variable is written before it is read, so the pipeline is built without the
// implicit zeroing of workgroup memory, which some devices (SwiftShader) pay for in every
// workgroup.

// A round of culling tests LIGHTS_PER_ROUND consecutive light indices (ROUND_WORDS words,
// binned_lights.wgsl), the lights a summary bit of the binning masks stands for.
const LIGHTS_PER_INVOCATION: u32 = LIGHTS_PER_ROUND / INVOCATIONS;

// Lights the tile list holds. Rounds run while it has room for a whole round; then the list
// is shaded and emptied: no tile ever drops a light, however many touch it.
const LIST_CAPACITY: u32 = 2048u;

const LIST_WORDS: u32 = LIST_CAPACITY / 32u;

// The samples of an edge pixel after its first: the entries it adds to the tile's sample list
// (none in a pipeline for tiles without edges).
const EXTRA_SAMPLES: u32 = select(0u, SAMPLES - 1u, EDGES);

// The same, at least 1 (a divisor and an array size at one sample, where the list is empty).
const ENTRIES_PER_EDGE: u32 = max(EXTRA_SAMPLES, 1u);

// The most sample-list entries an invocation is handed (every pixel of the tile an edge).
const ENTRY_SLOTS: u32 = PIXELS * ENTRIES_PER_EDGE;

// The resolve passes the shaded entries through the tile list's memory, 3 words (rgb) each, a
// whole number of pixels a batch.
const RESOLVE_BATCH: u32 = LIST_CAPACITY / (3u * ENTRIES_PER_EDGE) * ENTRIES_PER_EDGE;

// Bounds of each cell's G-buffer points as order-preserving keys, 6 a cell: world x, y, z then
// view x, y, z. Bounds of the actual points are tighter than the tile frustum cut at the depth
// range, and cells tighter than the whole tile.
var<workgroup> bounds_lo: array<atomic<u32>, CELLS * 6u>;

var<workgroup> bounds_hi: array<atomic<u32>, CELLS * 6u>;

// The same bounds decoded once: [0] the whole tile, [1 + c] cell c.
var<workgroup> boxes: array<TileBox, CELLS + 1u>;

// One bit per light of the round that passed the first test, set by atomicOr only on a hit.
var<workgroup> round_words: array<atomic<u32>, ROUND_WORDS>;

// The tile's lights in ascending light index, the brute-force order. Plain memory: every
// invocation reads the list, and atomic loads are serialised per lane on some devices.
var<workgroup> tile_list: array<u32, LIST_CAPACITY>;

var<workgroup> tile_list_length: u32;

// Per cell, one bit per list entry: the entry's light reaches the cell.
var<workgroup> cell_masks: array<array<atomic<u32>, LIST_WORDS>, CELLS>;

// DEPTH_SLICES: per cell, a bit per slice of its view-depth range that holds one of its points.
var<workgroup> cell_slices: array<atomic<u32>, CELLS>;

// The tile's sample list: per invocation a bit per pixel k of its block that is an edge, and
// the edge pixels of the invocations before it; edges_before[INVOCATIONS] is the tile's.
var<workgroup> edge_bits: array<u32, INVOCATIONS>;

var<workgroup> edges_before: array<u32, INVOCATIONS + 1u>;

struct TileBox {
    world_lo: vec3<f32>,
    world_hi: vec3<f32>,
    view_lo: vec3<f32>,
    view_hi: vec3<f32>,
    // False for a cell with no geometry (entirely background or off screen).
    occupied: bool,
}

fn decode_cell(c: u32) -> TileBox {
    var box: TileBox;
    let o = c * 6u;
    box.occupied = atomicLoad(&bounds_lo[o]) <= atomicLoad(&bounds_hi[o]);
    if box.occupied {
        box.world_lo = vec3<f32>(from_order_key(atomicLoad(&bounds_lo[o])), from_order_key(atomicLoad(&bounds_lo[o + 1u])), from_order_key(atomicLoad(&bounds_lo[o + 2u])));
        box.world_hi = vec3<f32>(from_order_key(atomicLoad(&bounds_hi[o])), from_order_key(atomicLoad(&bounds_hi[o + 1u])), from_order_key(atomicLoad(&bounds_hi[o + 2u])));
        box.view_lo = vec3<f32>(from_order_key(atomicLoad(&bounds_lo[o + 3u])), from_order_key(atomicLoad(&bounds_lo[o + 4u])), from_order_key(atomicLoad(&bounds_lo[o + 5u])));
        box.view_hi = vec3<f32>(from_order_key(atomicLoad(&bounds_hi[o + 3u])), from_order_key(atomicLoad(&bounds_hi[o + 4u])), from_order_key(atomicLoad(&bounds_hi[o + 5u])));
    }
    return box;
}

fn union_box(a: TileBox, b: TileBox) -> TileBox {
    if !a.occupied {
        return b;
    }
    if !b.occupied {
        return a;
    }
    return TileBox(min(a.world_lo, b.world_lo), max(a.world_hi, b.world_hi), min(a.view_lo, b.view_lo), max(a.view_hi, b.view_hi), true);
}

// The depth slice (0..31) of view-space z within a box's view-z range. Monotone in z: a
// point inside a light's depth interval lies in a slice of the interval's mask.
fn depth_slice(z: f32, box: TileBox) -> u32 {
    let span = box.view_hi.z - box.view_lo.z;
    let scale = select(0.0, 32.0 / span, span > 1e-20);
    return u32(clamp(floor((z - box.view_lo.z) * scale), 0.0, 31.0));
}

// Empties every workgroup variable that is filled by atomics.
fn clear_workgroup(index: u32) {
    for (var w = index; w < CELLS * 6u; w += INVOCATIONS) {
        atomicStore(&bounds_lo[w], 0xffffffffu);
        atomicStore(&bounds_hi[w], 0u);
    }
    if index < ROUND_WORDS {
        atomicStore(&round_words[index], 0u);
    }
    clear_cell_masks(index);
    if index < CELLS {
        atomicStore(&cell_slices[index], 0u);
    }
    workgroupBarrier();
}

// Phase 1, bound: the world and view bounds of each cell's points into `boxes` (the tile's in
// boxes[0]) and, for DEPTH_SLICES, the depth slices they occupy. Off-screen pixels of edge
// tiles stay in the workgroup with nothing to do: every invocation must reach every barrier.
fn bound_cells(group: vec3<u32>, index: u32, size: vec2<u32>) {
    // The bounds of this invocation's pixels first, then one atomic per axis and side for all
    // of them (an invocation's pixels share a cell).
    var world_lo = vec3<f32>(3.0e38);
    var world_hi = vec3<f32>(-3.0e38);
    var view_lo = vec3<f32>(3.0e38);
    var view_hi = vec3<f32>(-3.0e38);
    var occupied = false;
    var edges = 0u;
    for (var k = 0u; k < PIXELS; k++) {
        let coord = pixel_coord(group, index, k);
        let edge = is_edge(coord, size);
        for (var s = 0u; s < select(1u, SAMPLES, edge); s++) {
            let point = load_point(coord, size, s, edge);
            if point.valid {
                world_lo = min(world_lo, point.world);
                world_hi = max(world_hi, point.world);
                view_lo = min(view_lo, point.view);
                view_hi = max(view_hi, point.view);
                occupied = true;
            }
        }
        edges |= u32(edge) << k;
    }
    edge_bits[index] = edges;
    let cell = cell_of(pixel_coord(group, index, 0u));
    if occupied {
        let o = cell * 6u;
        for (var axis = 0u; axis < 3u; axis++) {
            atomicMin(&bounds_lo[o + axis], order_key(world_lo[axis]));
            atomicMax(&bounds_hi[o + axis], order_key(world_hi[axis]));
            atomicMin(&bounds_lo[o + axis + 3u], order_key(view_lo[axis]));
            atomicMax(&bounds_hi[o + axis + 3u], order_key(view_hi[axis]));
        }
    }
    workgroupBarrier();
    if index < CELLS {
        boxes[1u + index] = decode_cell(index);
    }
    // The sample list's prefix sum, by an invocation that decodes no cell where there is one.
    if index == INVOCATIONS - 1u {
        var count = 0u;
        for (var i = 0u; i < INVOCATIONS; i++) {
            edges_before[i] = count;
            count += countOneBits(edge_bits[i]);
        }
        edges_before[INVOCATIONS] = count;
    }
    workgroupBarrier();
    if index == 0u {
        var tile: TileBox;
        tile.occupied = false;
        for (var c = 0u; c < CELLS; c++) {
            tile = union_box(tile, boxes[1u + c]);
        }
        boxes[0] = tile;
    }
    if DEPTH_SLICES {
        let box = boxes[1u + cell];
        var slices = 0u;
        let edges = edge_bits[index];
        for (var k = 0u; k < PIXELS; k++) {
            let edge = (edges & (1u << k)) != 0u;
            for (var s = 0u; s < select(1u, SAMPLES, edge); s++) {
                let point = load_point(pixel_coord(group, index, k), size, s, edge);
                if point.valid {
                    slices |= 1u << depth_slice(point.view.z, box);
                }
            }
        }
        atomicOr(&cell_slices[cell], slices);
    }
    workgroupBarrier();
}
