// lighting.wgsl — tiled deferred lighting: per screen tile, cull the lights that may reach it
// into an ordered list in workgroup memory, marking which 8x8-pixel cells of the tile each
// light reaches, then shade each pixel with the listed lights of its cell.
//
// The loader prefixes the constants of a variant: TILE_SIZE (pixels per tile side),
// GROUP_SIZE (invocations per workgroup side; TILE_SIZE / GROUP_SIZE pixels per invocation
// per axis), CULL (false gives the brute-force reference: every pixel visits every light,
// same code), BINNED (a tile's candidates are the lights binning.wgsl set in its coarse
// tile's bitmask, not every light), DEPTH_SLICES (cells also cull by 32 depth slices) and
// CLUSTERED (each pixel shades its froxel's list from the cluster pass, froxels.wgsl: no
// culling, no workgroup memory, no barriers);
// and the numbers shared with Rust (TILE_SIZE, CELL_SIZE, LIGHTS_PER_ROUND, ...).
//
// `main` runs three phases: bound (the world and view bounds of each cell's G-buffer points),
// cull (rounds of LIGHTS_PER_ROUND lights onto the tile's list, in ascending light index) and
// shade (each pixel adds the listed lights that reach its cell).
//
// Multisampled (SAMPLES = 4, the G-buffer in gbuffer_samples.wgsl), a pixel whose samples hold
// one surface is shaded once, at its first sample; an edge pixel (samples of different
// surfaces) is shaded at every sample. Bounding reads every sample, so each cell's bounds and
// depth slices hold all of them. The edge pixels' extra samples form one list per tile, which
// the whole workgroup shades, an even share each: no invocation loops over another's samples
// while the rest wait. The list is not stored: each invocation's edge pixels as bits, and a
// prefix sum of their counts, name an entry's pixel. An edge pixel resolves as the
// tonemap-aware mean of its samples, each weighted 1 / (1 + luminance), so a bright sample
// cannot outweigh the rest and alias again after the tonemap; its alpha holds the samples
// shaded (1 or SAMPLES).
//
// Written for GPUs that branch and for lavapipe, which does not: it runs both sides of every
// `if` under a lane mask, and only loops end early. So work that most lights or pixels skip
// is not put behind an `if` but into loops over just the items that need it, and rounds of
// culling are few and large.
//
// Every workgroup variable is written before it is read, so the pipeline is built without
// the implicit zeroing of workgroup memory, which some devices (SwiftShader) pay for in every
// workgroup.

const SPAN: u32 = TILE_SIZE / GROUP_SIZE;
const PIXELS: u32 = SPAN * SPAN;
const INVOCATIONS: u32 = GROUP_SIZE * GROUP_SIZE;
// Cells: 8x8-pixel blocks, the granularity at which pixels skip lights (1, 4 or 16 a tile;
// CELLS_PER_SIDE and cell_of are in tile_stats.wgsl).
const CELLS: u32 = CELLS_PER_SIDE * CELLS_PER_SIDE;
const INVOCATIONS_PER_CELL: u32 = INVOCATIONS / CELLS;
const BLOCKS_PER_CELL_SIDE: u32 = CELL_SIZE / SPAN;
// A round of culling tests LIGHTS_PER_ROUND consecutive light indices, the lights a summary
// bit of the binning masks stands for.
const ROUND_WORDS: u32 = LIGHTS_PER_ROUND / 32u;
const LIGHTS_PER_INVOCATION: u32 = LIGHTS_PER_ROUND / INVOCATIONS;
// Lights the tile list holds. Rounds run while it has room for a whole round; then the list
// is shaded and emptied: no tile ever drops a light, however many touch it.
const LIST_CAPACITY: u32 = 2048u;
const LIST_WORDS: u32 = LIST_CAPACITY / 32u;
// The samples of an edge pixel after its first: the entries it adds to the tile's sample list.
const EXTRA_SAMPLES: u32 = SAMPLES - 1u;
// The same, at least 1 (a divisor and an array size at one sample, where the list is empty).
const ENTRIES_PER_EDGE: u32 = max(EXTRA_SAMPLES, 1u);
// The most sample-list entries an invocation is handed (every pixel of the tile an edge).
const ENTRY_SLOTS: u32 = PIXELS * ENTRIES_PER_EDGE;
// The resolve passes the shaded entries through the tile list's memory, 3 words (rgb) each, a
// whole number of pixels a batch.
const RESOLVE_BATCH: u32 = LIST_CAPACITY / (3u * ENTRIES_PER_EDGE) * ENTRIES_PER_EDGE;

// The G-buffer is group 1, bindings 0-3 (gbuffer_samples.wgsl).
@group(1) @binding(4) var hdr_output: texture_storage_2d<rgba16float, write>;
// Per-tile culling statistics (tile_stats.wgsl), for benchmarks and the heatmap. Atomic for
// the clustered variant, whose invocations take the maximum of their lists without a barrier.
@group(1) @binding(5) var<storage, read_write> tile_stats: array<atomic<u32>>;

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

// Maps a float to a u32 whose unsigned order is the float's order (negatives included), so
// workgroup atomicMin/atomicMax can bound signed coordinates.
fn order_key(f: f32) -> u32 {
    let bits = bitcast<u32>(f);
    return select(bits | 0x80000000u, ~bits, (bits & 0x80000000u) != 0u);
}

fn from_order_key(key: u32) -> f32 {
    return bitcast<f32>(select(~key, key & 0x7fffffffu, (key & 0x80000000u) != 0u));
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


// First test, for every light: can light `i` reach the tile's world-space box? Cheap (16 of
// the light's 64 bytes), and it removes most lights. Directional lights always pass.
fn may_reach_tile(i: u32, tile: TileBox, eye_l1: f32) -> bool {
    let center = lights[i].position;
    let range = lights[i].range;
    let radius = cull_sphere(center, range, eye_l1).radius;
    return lights[i].kind == LIGHT_DIRECTIONAL || sphere_hits_box(center, radius, tile.world_lo, tile.world_hi);
}


// The depth slice (0..31) of view-space z within a box's view-z range. Monotone in z: a
// point inside a light's depth interval lies in a slice of the interval's mask.
fn depth_slice(z: f32, box: TileBox) -> u32 {
    let span = box.view_hi.z - box.view_lo.z;
    let scale = select(0.0, 32.0 / span, span > 1e-20);
    return u32(clamp(floor((z - box.view_lo.z) * scale), 0.0, 31.0));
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
    let center = 0.5 * (box.world_lo + box.world_hi);
    let extent = 0.5 * length(box.world_hi - box.world_lo);
    return box.occupied
        && sphere_hits_box(light.position, sphere.radius, box.world_lo, box.world_hi)
        && sphere_hits_box(view_center, sphere.radius, box.view_lo, box.view_hi)
        && (!DEPTH_SLICES || (slice_mask(view_center.z, sphere.radius, box) & slices) != 0u)
        && !(light.kind == LIGHT_SPOT && sphere_outside_cone(center, extent * 1.0001 + sphere.margin, light));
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

// Sample s of the G-buffer at `coord` as a surface; `valid` is false off screen and for
// background (which is neither bounded nor shaded).
struct Texel {
    surface: Surface,
    // The view distance (CLUSTERED finds the froxel by it).
    distance: f32,
    valid: bool,
}

// The G-buffer point of sample s at `coord` in world and view space, for the bounds.
struct Point {
    world: vec3<f32>,
    view: vec3<f32>,
    valid: bool,
}

fn load_point(coord: vec2<u32>, size: vec2<u32>, s: u32) -> Point {
    var point = Point(vec3<f32>(0.0), vec3<f32>(0.0), false);
    if all(coord < size) {
        let p = load_gbuffer_point(coord, s);
        point = Point(p.world, p.view, p.valid);
    }
    return point;
}

fn load_surface(coord: vec2<u32>, size: vec2<u32>, s: u32) -> Texel {
    var texel: Texel;
    texel.valid = false;
    if all(coord < size) {
        let point = load_gbuffer_point(coord, s);
        texel.valid = point.valid;
        texel.distance = -point.view.z;
        if texel.valid {
            let normal = textureLoad(gbuffer_normal, coord, s);
            let albedo = textureLoad(gbuffer_albedo, coord, s);
            let p = point.world;
            texel.surface = Surface(p, normalize(normal.xyz), normalize(frame.camera_position - p), albedo.rgb, albedo.a, normal.w);
        }
    }
    return texel;
}

// Whether pixel `coord` is an edge pixel of the frame (false off screen).
fn is_edge(coord: vec2<u32>, size: vec2<u32>) -> bool {
    return all(coord < size) && is_edge_pixel(coord);
}

// The radiance of a shaded sample: ambient plus the lights' sum; none for background.
fn sample_color(texel: Texel, total: vec3<f32>) -> vec3<f32> {
    return select(vec3<f32>(0.0), ambient_term(frame.ambient, texel.surface) + total, texel.valid);
}

// Adds a sample's colour to an edge pixel's resolve: rgb the weighted sum, w the weights.
// The weight 1 / (1 + luminance) is the tonemap-aware one (Karis): the mean of c / (1 + l(c))
// is what a Reinhard-like tonemap sees, so an edge against a bright light does not alias
// again after the tonemap.
fn resolve_add(sum: vec4<f32>, color: vec3<f32>) -> vec4<f32> {
    let weight = 1.0 / (1.0 + dot(color, vec3<f32>(0.2126, 0.7152, 0.0722)));
    return sum + vec4<f32>(color * weight, weight);
}

// Pixel k of invocation `index`. An invocation has a SPAN x SPAN block of neighbours in one
// cell, so it bounds its pixels itself before the workgroup atomics; and invocations are
// numbered cell by cell, so consecutive ones (a SIMD group, a warp) share a cell and walk
// the same light list in step.
fn pixel_coord(group: vec3<u32>, index: u32, k: u32) -> vec2<u32> {
    let cell = index / INVOCATIONS_PER_CELL;
    let block = index % INVOCATIONS_PER_CELL;
    let cell_origin = vec2<u32>(cell % CELLS_PER_SIDE, cell / CELLS_PER_SIDE) * CELL_SIZE;
    let block_origin = vec2<u32>(block % BLOCKS_PER_CELL_SIDE, block / BLOCKS_PER_CELL_SIDE) * SPAN;
    return group.xy * TILE_SIZE + cell_origin + block_origin + vec2<u32>(k % SPAN, k / SPAN);
}

// Writes a pixel's radiance and the samples it shaded.
fn write_pixel(coord: vec2<u32>, size: vec2<u32>, color: vec3<f32>, samples: u32) {
    if all(coord < size) {
        textureStore(hdr_output, coord, vec4<f32>(color, f32(samples)));
    }
}

// The pixel and sample of entry `entry` of the tile's sample list: entries 0..EXTRA_SAMPLES-1
// are samples 1.. of the first edge pixel of the first invocation that has one, and so on.
struct ListedSample {
    coord: vec2<u32>,
    sample: u32,
}

fn listed_sample(group: vec3<u32>, entry: u32) -> ListedSample {
    let ordinal = entry / ENTRIES_PER_EDGE;
    // The invocation whose edge pixels hold `ordinal`: the last whose count before it is at
    // most `ordinal` (a binary search of the prefix sum).
    var lo = 0u;
    var hi = INVOCATIONS - 1u;
    while lo < hi {
        let mid = (lo + hi + 1u) / 2u;
        if edges_before[mid] <= ordinal {
            lo = mid;
        } else {
            hi = mid - 1u;
        }
    }
    var bits = edge_bits[lo];
    for (var k = edges_before[lo]; k < ordinal; k++) {
        bits &= bits - 1u;
    }
    return ListedSample(pixel_coord(group, lo, countTrailingZeros(bits)), 1u + entry % ENTRIES_PER_EDGE);
}

// Adds the listed lights of `cell` (entries of the tile list below `length`) to `total`.
fn add_cell_lights(texel: Texel, cell: u32, length: u32, total: vec3<f32>, specular_tint: bool) -> vec3<f32> {
    // Off-screen and background samples shade nothing: their loop is empty.
    let words = select(0u, (length + 31u) / 32u, texel.valid);
    var sum = total;
    for (var word = 0u; word < words; word++) {
        var bits = atomicLoad(&cell_masks[cell][word]);
        while bits != 0u {
            let entry = word * 32u + countTrailingZeros(bits);
            bits &= bits - 1u;
            sum += light_contribution(lights[tile_list[entry]], texel.surface, specular_tint);
        }
    }
    return sum;
}

// Adds the listed lights of each pixel's cell, in list order, to its first sample, and of
// this invocation's share of the sample list (entries index, index + INVOCATIONS, ...) to
// theirs. When `last`, simple pixels are written and the totals become colours, for the
// resolve. The surfaces are read again here rather than kept from before the barriers: values
// held across a barrier are spilled on some devices (lavapipe), which made shading twice as
// slow.
fn shade_cells(group: vec3<u32>, index: u32, size: vec2<u32>, length: u32, entries: u32, totals: ptr<function, array<vec3<f32>, PIXELS>>, sample_totals: ptr<function, array<vec3<f32>, ENTRY_SLOTS>>, last: bool) {
    let specular_tint = frame.specular_tint != 0u;
    let edges = edge_bits[index];
    for (var k = 0u; k < PIXELS; k++) {
        let coord = pixel_coord(group, index, k);
        let texel = load_surface(coord, size, 0u);
        let total = add_cell_lights(texel, cell_of(coord), length, (*totals)[k], specular_tint);
        if last {
            let color = sample_color(texel, total);
            (*totals)[k] = color;
            if (edges & (1u << k)) == 0u {
                write_pixel(coord, size, color, 1u);
            }
        } else {
            (*totals)[k] = total;
        }
    }
    for (var t = 0u; index + t * INVOCATIONS < entries; t++) {
        let listed = listed_sample(group, index + t * INVOCATIONS);
        let texel = load_surface(listed.coord, size, listed.sample);
        let total = add_cell_lights(texel, cell_of(listed.coord), length, (*sample_totals)[t], specular_tint);
        (*sample_totals)[t] = select(total, sample_color(texel, total), last);
    }
}

// Writes the edge pixels: each owner adds its pixels' listed samples, in sample order, to its
// first sample's colour. The listed colours reach their owners through the tile list's
// memory (no longer needed), RESOLVE_BATCH entries at a time.
fn resolve_edges(group: vec3<u32>, index: u32, size: vec2<u32>, entries: u32, colors: ptr<function, array<vec3<f32>, PIXELS>>, sample_colors: ptr<function, array<vec3<f32>, ENTRY_SLOTS>>) {
    let edges = edge_bits[index];
    var sums: array<vec4<f32>, PIXELS>;
    for (var k = 0u; k < PIXELS; k++) {
        sums[k] = resolve_add(vec4<f32>(0.0), (*colors)[k]);
    }
    let batches = (entries + RESOLVE_BATCH - 1u) / RESOLVE_BATCH;
    for (var b = 0u; b < batches; b++) {
        let first = b * RESOLVE_BATCH;
        // Everyone is done with the tile list (or the previous batch).
        workgroupBarrier();
        for (var t = 0u; index + t * INVOCATIONS < entries; t++) {
            let entry = index + t * INVOCATIONS;
            if entry >= first && entry < first + RESOLVE_BATCH {
                let color = (*sample_colors)[t];
                for (var c = 0u; c < 3u; c++) {
                    tile_list[(entry - first) * 3u + c] = bitcast<u32>(color[c]);
                }
            }
        }
        workgroupBarrier();
        var bits = edges;
        var ordinal = edges_before[index];
        while bits != 0u {
            let k = countTrailingZeros(bits);
            bits &= bits - 1u;
            let entry = ordinal * EXTRA_SAMPLES;
            if entry >= first && entry < first + RESOLVE_BATCH {
                for (var e = 0u; e < EXTRA_SAMPLES; e++) {
                    let word = (entry + e - first) * 3u;
                    let color = vec3<f32>(bitcast<f32>(tile_list[word]), bitcast<f32>(tile_list[word + 1u]), bitcast<f32>(tile_list[word + 2u]));
                    sums[k] = resolve_add(sums[k], color);
                }
            }
            ordinal += 1u;
        }
    }
    var bits = edges;
    while bits != 0u {
        let k = countTrailingZeros(bits);
        bits &= bits - 1u;
        write_pixel(pixel_coord(group, index, k), size, sums[k].rgb / sums[k].w, SAMPLES);
    }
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

// The reference: every sample shaded visits every light, in index order, with the same
// shading code, the same edge test and the same resolve.
fn brute_force(group: vec3<u32>, index: u32, size: vec2<u32>) {
    for (var k = 0u; k < PIXELS; k++) {
        let coord = pixel_coord(group, index, k);
        let color = shade_every_light(coord, size, 0u);
        if is_edge(coord, size) {
            var sum = resolve_add(vec4<f32>(0.0), color);
            for (var s = 1u; s < SAMPLES; s++) {
                sum = resolve_add(sum, shade_every_light(coord, size, s));
            }
            write_pixel(coord, size, sum.rgb / sum.w, SAMPLES);
        } else {
            write_pixel(coord, size, color, 1u);
        }
    }
}

fn shade_every_light(coord: vec2<u32>, size: vec2<u32>, s: u32) -> vec3<f32> {
    let specular_tint = frame.specular_tint != 0u;
    let texel = load_surface(coord, size, s);
    var total = vec3<f32>(0.0);
    let count = select(0u, frame.light_count, texel.valid);
    for (var i = 0u; i < count; i++) {
        total += light_contribution(lights[i], texel.surface, specular_tint);
    }
    return sample_color(texel, total);
}

// CLUSTERED: sample s of pixel `coord` shaded with its froxel's list (froxel_lights.wgsl).
// `lights` is the list's length, for the statistics.
struct ListedShade {
    color: vec3<f32>,
    lights: u32,
    valid: bool,
}

fn shade_from_froxel(coord: vec2<u32>, size: vec2<u32>, s: u32) -> ListedShade {
    let texel = load_surface(coord, size, s);
    var sum = FroxelLights(vec3<f32>(0.0), 0u);
    if texel.valid {
        sum = froxel_lights(froxel_of(coord, texel.distance), texel.surface, frame.specular_tint != 0u);
    }
    return ListedShade(sample_color(texel, sum.total), sum.listed, texel.valid);
}

// The clustered variant: each invocation shades its own pixels (every sample of an edge
// pixel) and raises its cell's and tile's statistics to the longest list it read (the
// renderer clears them first).
fn clustered(group: vec3<u32>, index: u32, size: vec2<u32>, tile_index: u32) {
    var longest = 0u;
    var geometry = false;
    for (var k = 0u; k < PIXELS; k++) {
        let coord = pixel_coord(group, index, k);
        let first = shade_from_froxel(coord, size, 0u);
        var most = first.lights;
        geometry = geometry || first.valid;
        if is_edge(coord, size) {
            var sum = resolve_add(vec4<f32>(0.0), first.color);
            for (var s = 1u; s < SAMPLES; s++) {
                let other = shade_from_froxel(coord, size, s);
                sum = resolve_add(sum, other.color);
                most = max(most, other.lights);
                geometry = geometry || other.valid;
            }
            write_pixel(coord, size, sum.rgb / sum.w, SAMPLES);
        } else {
            write_pixel(coord, size, first.color, 1u);
        }
        longest = max(longest, most);
    }
    // Only values above the cleared 0 are written: atomics serialise on some devices.
    if longest > 0u {
        atomicMax(&tile_stats[tile_stats_cell(tile_index, cell_of(pixel_coord(group, index, 0u)))], longest);
    }
    // Invocations without geometry read no list (longest 0), so the maximum of these is the
    // geometry bit and the longest list of the tile.
    let header = longest | select(0u, TILE_STATS_GEOMETRY, geometry);
    if header > 0u {
        atomicMax(&tile_stats[tile_stats_header(tile_index)], header);
    }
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
        for (var s = 0u; s < SAMPLES; s++) {
            let point = load_point(coord, size, s);
            if point.valid {
                world_lo = min(world_lo, point.world);
                world_hi = max(world_hi, point.world);
                view_lo = min(view_lo, point.view);
                view_hi = max(view_hi, point.view);
                occupied = true;
            }
        }
        edges |= u32(is_edge(coord, size)) << k;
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
        for (var k = 0u; k < PIXELS; k++) {
            for (var s = 0u; s < SAMPLES; s++) {
                let point = load_point(pixel_coord(group, index, k), size, s);
                if point.valid {
                    slices |= 1u << depth_slice(point.view.z, box);
                }
            }
        }
        atomicOr(&cell_slices[cell], slices);
    }
    workgroupBarrier();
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
    let coarse_tile = group.xy * TILE_SIZE / max(frame.coarse_size, 1u);
    let coarse = (coarse_tile.y * frame.coarse_tiles_x + coarse_tile.x) * (frame.summary_words + frame.mask_words);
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

@compute @workgroup_size(GROUP_SIZE, GROUP_SIZE, 1)
fn main(
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) index: u32,
) {
    let size = textureDimensions(hdr_output);
    let tile_index = group.y * groups.x + group.x;
    // CULL is a constant: every invocation takes the same branch, and the brute-force variant
    // has no barriers at all.
    if !CULL {
        brute_force(group, index, size);
        if index < TILE_STATS_WORDS {
            atomicStore(&tile_stats[tile_stats_header(tile_index) + index], frame.light_count);
        }
        return;
    }
    if CLUSTERED {
        clustered(group, index, size, tile_index);
        return;
    }
    clear_workgroup(index);
    bound_cells(group, index, size);
    let tile = workgroupUniformLoad(&boxes[0]);
    let counts = cull_and_shade(group, index, size, tile);
    if index < CELLS {
        atomicStore(&tile_stats[tile_stats_cell(tile_index, index)], counts.cell_lights);
    }
    if index == 0u {
        atomicStore(&tile_stats[tile_stats_header(tile_index)], counts.tile_lights | select(0u, TILE_STATS_GEOMETRY, tile.occupied));
    }
}
